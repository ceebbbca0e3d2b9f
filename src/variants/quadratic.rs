//! The quadratic a·t² + b·t + c = 0 and its discriminant b² − 4ac, solved the
//! textbook way and with each repair alone, against the kernel's
//! [`solve_quadratic`] (Kahan's discriminant, q-form).
//!
//! The discriminant without FMA rounds b² and 4ac separately: when they nearly
//! cancel (near a double root; every far-away sphere) the result keeps only their
//! rounding errors, ≈ u·b², unbounded in ulps of Δ. One FMA, fl(b² − fl(4ac)),
//! still carries 4ac's rounding. Kahan's algorithm recovers that rounding exactly
//! with a second FMA and is within 1.5 ulp (Jeannerod, Louvet & Muller, Math.
//! Comp. 2013). The roots by (−b ± √Δ)/2a subtract nearly equal numbers for the
//! root of smaller magnitude when b² ≫ |4ac|; the q-form (Press et al., Numerical
//! Recipes §5.6) does not.

use crate::float::{mul_add, sqrt};
use crate::numeric::{difference_of_products, solve_quadratic};

/// The discriminant variants, weakest first, the kernel's last.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DiscriminantVariant {
    /// `b*b - 4*a*c`: three roundings, no FMA.
    Plain,
    /// `mul_add(b, b, -(4*a*c))`: one FMA, 4ac still rounded.
    OneFma,
    /// Kahan's difference of products (two FMAs), the kernel's: ≤ 1.5 ulp.
    Kahan,
}

impl DiscriminantVariant {
    /// Every variant, the kernel's last.
    pub const ALL: [DiscriminantVariant; 3] =
        [DiscriminantVariant::Plain, DiscriminantVariant::OneFma, DiscriminantVariant::Kahan];

    /// A short stable name.
    pub fn name(self) -> &'static str {
        match self {
            DiscriminantVariant::Plain => "plain",
            DiscriminantVariant::OneFma => "one-fma",
            DiscriminantVariant::Kahan => "kahan-fma",
        }
    }

    /// b² − 4ac.
    ///
    /// ```
    /// use lancer::variants::DiscriminantVariant;
    /// // (t − 1)(t − (1 + 2⁻¹²)): Δ = 2⁻²⁴ exactly; b² and 4ac agree to 24 bits.
    /// let (a, b, c) = (1.0f32, -(2.0 + 1.0 / 4096.0), 1.0 + 1.0 / 4096.0);
    /// assert_eq!(DiscriminantVariant::Kahan.eval(a, b, c), 1.0 / 16_777_216.0);
    /// assert_eq!(DiscriminantVariant::Plain.eval(a, b, c), 0.0); // lost
    /// ```
    #[inline]
    pub fn eval(self, a: f32, b: f32, c: f32) -> f32 {
        match self {
            DiscriminantVariant::Plain => discriminant_plain(a, b, c),
            DiscriminantVariant::OneFma => discriminant_one_fma(a, b, c),
            DiscriminantVariant::Kahan => discriminant_kahan(a, b, c),
        }
    }
}

/// b² − 4ac with plain f32 operations.
#[inline]
pub fn discriminant_plain(a: f32, b: f32, c: f32) -> f32 {
    b * b - 4.0 * a * c
}

/// b² − 4ac with one fused multiply-add: fl(b·b − fl(4ac)).
#[inline]
pub fn discriminant_one_fma(a: f32, b: f32, c: f32) -> f32 {
    mul_add(b, b, -(4.0 * a * c))
}

/// b² − 4ac by Kahan's difference of products (the kernel's form).
#[inline]
pub fn discriminant_kahan(a: f32, b: f32, c: f32) -> f32 {
    difference_of_products(b, b, 4.0 * a, c)
}

/// The quadratic solvers, weakest first, the kernel's last. All return ordered
/// roots and treat degenerate input as [`solve_quadratic`] does (non-finite
/// coefficients: `None`; a = 0: the linear root twice).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum QuadraticVariant {
    /// Plain Δ, (−b ∓ √Δ)/2a.
    Textbook,
    /// Plain Δ, q-form roots.
    QformPlain,
    /// One-FMA Δ, q-form roots.
    QformOneFma,
    /// [`solve_quadratic`]: Kahan Δ, q-form roots.
    Kernel,
}

impl QuadraticVariant {
    /// Every variant, the kernel's last.
    pub const ALL: [QuadraticVariant; 4] = [
        QuadraticVariant::Textbook,
        QuadraticVariant::QformPlain,
        QuadraticVariant::QformOneFma,
        QuadraticVariant::Kernel,
    ];

    /// A short stable name.
    pub fn name(self) -> &'static str {
        match self {
            QuadraticVariant::Textbook => "textbook",
            QuadraticVariant::QformPlain => "qform-plain",
            QuadraticVariant::QformOneFma => "qform-one-fma",
            QuadraticVariant::Kernel => "kernel",
        }
    }

    /// The real roots `(t0, t1)`, `t0 ≤ t1`, or `None`.
    ///
    /// ```
    /// use lancer::variants::QuadraticVariant;
    /// // (t − 1e-4)(t − 1e4): the textbook small root is (1e4 − √Δ)/2, all noise.
    /// let (a, b, c) = (1.0f32, -(1e4 + 1e-4), 1.0);
    /// let (t0, _) = QuadraticVariant::Kernel.solve(a, b, c).unwrap();
    /// assert!((t0 - 1e-4).abs() < 1e-10);
    /// let (t0, _) = QuadraticVariant::Textbook.solve(a, b, c).unwrap();
    /// assert!((t0 - 1e-4).abs() > 1e-5);
    /// ```
    #[inline]
    pub fn solve(self, a: f32, b: f32, c: f32) -> Option<(f32, f32)> {
        match self {
            QuadraticVariant::Textbook => textbook(a, b, c),
            QuadraticVariant::QformPlain => qform_with(a, b, c, discriminant_plain),
            QuadraticVariant::QformOneFma => qform_with(a, b, c, discriminant_one_fma),
            QuadraticVariant::Kernel => solve_quadratic(a, b, c),
        }
    }
}

/// The degenerate cases shared by every solver: `Err(answer)` when there is
/// nothing quadratic to solve.
#[inline(always)]
fn degenerate(a: f32, b: f32, c: f32) -> Result<(), Option<(f32, f32)>> {
    if !(a.is_finite() && b.is_finite() && c.is_finite()) {
        return Err(None);
    }
    if a == 0.0 {
        if b == 0.0 {
            return Err(None);
        }
        let t = -c / b;
        return Err(Some((t, t)));
    }
    Ok(())
}

/// Plain Δ, t = (−b ∓ √Δ)/2a.
#[inline]
pub fn textbook(a: f32, b: f32, c: f32) -> Option<(f32, f32)> {
    if let Err(answer) = degenerate(a, b, c) {
        return answer;
    }
    let discrim = discriminant_plain(a, b, c);
    if !(discrim >= 0.0) || !discrim.is_finite() {
        return None;
    }
    let root = sqrt(discrim);
    let (t0, t1) = ((-b - root) / (2.0 * a), (-b + root) / (2.0 * a));
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

/// The q-form roots with the discriminant `discrim`.
#[inline(always)]
fn qform_with(a: f32, b: f32, c: f32, discrim: fn(f32, f32, f32) -> f32) -> Option<(f32, f32)> {
    if let Err(answer) = degenerate(a, b, c) {
        return answer;
    }
    let d = discrim(a, b, c);
    if !(d >= 0.0) || !d.is_finite() {
        return None;
    }
    let q = -0.5 * (b + sqrt(d).copysign(b));
    if q == 0.0 {
        return Some((0.0, 0.0));
    }
    let (t0, t1) = (q / a, c / q);
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solvers_agree_on_an_exact_case_and_on_degenerate_input() {
        for v in QuadraticVariant::ALL {
            assert_eq!(v.solve(2.0, -6.0, 4.0), Some((1.0, 2.0)), "{}", v.name());
            assert_eq!(v.solve(0.0, 2.0, -4.0), Some((2.0, 2.0)));
            assert_eq!(v.solve(0.0, 0.0, 1.0), None);
            assert_eq!(v.solve(1.0, 0.0, 1.0), None);
            assert_eq!(v.solve(f32::NAN, 1.0, 1.0), None);
        }
        for v in DiscriminantVariant::ALL {
            assert_eq!(v.eval(2.0, -6.0, 4.0), 4.0, "{}", v.name());
        }
    }
}
