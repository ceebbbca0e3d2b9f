//! Real roots of polynomials of degree ≤ 4, each *bracketed*: the guaranteed
//! solver of the kernel (the torus uses it).
//!
//! The method is Yuksel's, "High-Performance Polynomial Root Finding for Graphics"
//! (HPG 2022): the roots of the derivative (found the same way, recursively, down
//! to a quadratic solved in closed form) cut the search interval into pieces on
//! which the polynomial is monotone; a piece whose ends differ in sign holds
//! exactly one root, found by Newton's method safeguarded by bisection, and
//! returned only once a bracket of width ≤ 2u·|x| (one or two ulps) holds it, as
//! the end where the computed |p| is smaller. Departures
//! from the paper, for robustness:
//!
//! - bisection is in *ulps* ([`Real::ulp_midpoint`]), so even a bracket
//!   [10⁻³⁰, 10³⁰] closes in at most 64 (`f64`) or 32 (`f32`) halvings;
//! - values are computed by Horner's rule in the input precision, and where
//!   that overflows, in `f64` ([`Real::Wide`]) for `f32` input; for `f64`
//!   input, as xⁿ·r(1/x) with r the reversed polynomial (Newton steps
//!   likewise), so the whole `f64` range is usable (Orellana & De Michele's test
//!   set has roots of 10¹⁵⁴). Horner's error bound counts underflow: each of
//!   the n products may lose η, half the smallest subnormal, amplified by |x|ᵏ
//!   (k < n) later, so U(x) = 16η·max(1, |x|)ⁿ⁻¹ (twice n·η·max(1, |x|)ⁿ⁻¹ for
//!   n ≤ 4, the rest for U's rounding) is added to it. For `f32`
//!   input the `f64` evaluation can neither overflow nor
//!   underflow: |Σ cᵢxⁱ| < 5·2⁶⁴⁰ ≪ 2¹⁰²⁴, and every intermediate is 0 or
//!   ≥ 2⁻⁹⁰¹ ≫ 2⁻¹⁰²²: f32 values are multiples of 2⁻¹⁴⁹, and a step
//!   s ↦ s·x + c takes an s that is 0 or ≥ 2⁻ᵉ (so a multiple of 2^−(e+52))
//!   to a multiple of 2^−(e+52+149), hence 0 or at least that (the rounding is
//!   monotone): 2⁻¹⁴⁹, 2⁻²⁹⁸ (f32·f32 is exact), 2⁻⁴⁹⁹, 2⁻⁷⁰⁰, 2⁻⁹⁰¹. So
//!   Horner's bound holds there with no underflow term. The `f32` reversed
//!   form, used before, underflowed where it was needed: its values are
//!   p(x)/xⁿ, at a critical point −4.3·10³¹ of 10⁻⁴⁵x³ + 9.1·10⁻¹⁴x² − 359x
//!   about 10⁻⁴⁵, computed as exactly 0, which read as a touching double root
//!   and lost the root 0 (found by the `roots` fuzz target);
//! - an extremum whose value is within Horner's rounding bound *of the input
//!   precision* (γ(2n)·Σ|cᵢ||x|ⁱ + U(x) with the input's u) of zero, with no sign
//!   change around it, is reported as a double root: within rounding the
//!   polynomial touches zero there (a tangent ray; a double root of the test
//!   set). The input precision's band, not `f64`'s: the critical point is only
//!   as accurate as its own precision.
//!
//! # The guarantee
//!
//! For cubics and quartics, each returned root x̂ is an end of a final bracket
//! [a, b] with b − a ≤ 2u·max(|a|, |b|) (or a, b adjacent floats) over which the
//! *computed* value of the polynomial changes sign (or x̂ is where it is exactly
//! 0), so |x̂ − x_s| ≤ 2u·|x̂| for a computed sign change x_s (u the unit
//! roundoff of the input precision). Where |p̂(x)| exceeds Horner's bound with
//! the underflow floor, e(x) = γ(2n)·Σ|cᵢ||x|ⁱ + U(x) (Higham, *Accuracy and
//! Stability of Numerical Algorithms*, eq. 5.3, and U above), the computed sign
//! is the exact one (where `f32` input fell back to `f64`, beyond `f64`'s far
//! smaller bound); so for a simple root x* of the given coefficients,
//!
//! |x̂ − x*| / |x*| ≤ 2u + γ(2n)·κ(x*) + U(x*)/(|x*|·|p′(x*)|),
//! κ(x) = Σ|cᵢ||x|ⁱ / (|x|·|p′(x)|)
//!
//! to first order: two ulps plus the root's relative condition number times the
//! evaluation's rounding, plus the underflow floor (which matters only for
//! polynomials whose values near x* are ~10⁻⁴⁵ in `f32`). A root is missed only
//! when it and a neighbour are so close that the computed critical point between
//! them falls outside them, or
//! the extremum between them lies within the double-root band above
//! (near-double roots, within the input precision's conditioning band). For
//! `f64` input all this assumes no underflow: where Horner overflows and the
//! reversed form's terms fall below 2⁻¹⁰²² (coefficients some 10³⁰⁰ apart in
//! ratio to the root's powers) the computed sign can be lost, the same failure
//! as `f32`'s above, with no wider type to escape to. Degree ≤ 2 uses closed
//! forms (q-form quadratic in `f64`, see [`solve_quadratic`](super::solve_quadratic)).
//!
//! `tests/quartic.rs` holds both solvers to this on the 24 hard cases of Orellana
//! & De Michele (ACM TOMS 2020, Table 1) and prints the errors reached.

use super::real::Real;

/// At most four real roots, in ascending order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Roots<T> {
    len: usize,
    values: [T; 4],
}

impl<T: Real> Default for Roots<T> {
    fn default() -> Self {
        Roots::new()
    }
}

impl<T: Real> Roots<T> {
    /// No roots.
    pub fn new() -> Roots<T> {
        Roots { len: 0, values: [T::ZERO; 4] }
    }

    /// The roots, ascending.
    pub fn as_slice(&self) -> &[T] {
        &self.values[..self.len]
    }

    /// How many.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The smallest root in the open interval (lo, hi).
    #[inline]
    pub fn first_in(&self, lo: T, hi: T) -> Option<T> {
        self.as_slice().iter().copied().find(|&x| x > lo && x < hi)
    }

    /// Appends `x` (dropped when four are held); keeps the order if `x` is not
    /// below the last one, see [`Roots::sort`].
    #[inline]
    pub fn push(&mut self, x: T) {
        if self.len < 4 {
            self.values[self.len] = x;
            self.len += 1;
        }
    }

    /// Sorts ascending (insertion sort: at most four).
    #[inline]
    pub fn sort(&mut self) {
        for i in 1..self.len {
            let mut j = i;
            while j > 0 && self.values[j - 1] > self.values[j] {
                self.values.swap(j - 1, j);
                j -= 1;
            }
        }
    }
}

/// Σ cᵢ xⁱ by Horner's rule (`coeffs[i]` multiplies xⁱ).
#[inline]
pub fn eval_polynomial<T: Real>(coeffs: &[T], x: T) -> T {
    coeffs.iter().rev().fold(T::ZERO, |acc, &c| acc * x + c)
}

/// Horner's a priori error bound for [`eval_polynomial`]: γ(2n)·Σ|cᵢ||x|ⁱ
/// (Higham 2002, eq. 5.3), n the degree.
#[inline]
pub fn eval_error_bound<T: Real>(coeffs: &[T], x: T) -> T {
    let n = coeffs.len().saturating_sub(1) as u32;
    let ax = x.abs();
    T::gamma(2 * n) * coeffs.iter().rev().fold(T::ZERO, |acc, &c| acc * ax + c.abs())
}

/// Real roots of Σ cᵢ xⁱ (`coeffs[i]` multiplies xⁱ, degree ≤ 4) in the closed
/// interval [lo, hi], ascending, within the bound of the module documentation.
///
/// Leading zero coefficients lower the degree. No roots are returned for
/// non-finite coefficients or bounds, more than five coefficients, an empty
/// interval or the zero polynomial.
///
/// ```
/// use lancer::numeric::polynomial_roots_in;
/// // (x − 1)(x − 2)(x − 3)(x − 4) = x⁴ − 10x³ + 35x² − 50x + 24
/// let c = [24.0f32, -50.0, 35.0, -10.0, 1.0];
/// let r = polynomial_roots_in(&c, 0.0, 10.0);
/// assert_eq!(r.len(), 4);
/// // Each root within 2u plus γ(8)·κ, κ ≤ 20 here (the doc's bound): ≤ 1e-5.
/// for (x, want) in r.as_slice().iter().zip([1.0, 2.0, 3.0, 4.0]) {
///     assert!((x - want).abs() <= 1e-5 * want);
/// }
/// assert_eq!(polynomial_roots_in(&c, 1.5, 3.5).len(), 2);
/// ```
pub fn polynomial_roots_in<T: Real>(coeffs: &[T], lo: T, hi: T) -> Roots<T> {
    let mut out = Roots::new();
    if !(lo <= hi) || !lo.is_finite() || !hi.is_finite() {
        return out;
    }
    if let Some(p) = Poly::new(coeffs) {
        roots_rec(&p, &p, lo, hi, &mut out);
    }
    out
}

/// [`polynomial_roots_in`] with the polynomial's *signs* taken from a more
/// accurate evaluation of the same function: `value(x)` returns (v, e), v an
/// approximation of p(x) (same scale: v ≈ Σ cᵢ xⁱ) and e a bound on its error.
///
/// The coefficients still give the structure — the critical points that cut
/// [lo, hi] into monotone pieces, and the derivative of each Newton step — but
/// every sign that decides whether a root exists (at the ends of the pieces and
/// in the refinement) and every "touches zero" test at an extremum is `value`'s.
/// This is the refinement Orellana & De Michele (TOMS 2020, §4) recommend: the
/// coefficients of a quartic formed in working precision carry rounding of the
/// size of Σ|cᵢ||x|ⁱ, which can dwarf the function's own rounding near its
/// zeros (a torus: the factored F is accurate to its tube's size, the expanded
/// quartic to the bounding sphere's fourth power). With it, the guarantee of the
/// module documentation holds with `value`'s bound e in place of Horner's:
/// each root is bracketed to 2u·|x| by a sign change of v, and so lies within
/// e(x)/|p′(x)| of a true root of the function `value` evaluates, to first order.
///
/// Degree ≤ 2 is solved in closed form from the coefficients (`value` unused).
///
/// ```
/// use lancer::numeric::{eval_error_bound, eval_polynomial, polynomial_roots_in_with};
/// // (x − 1)(x − 2)(x − 3)(x − 4), its values from the factored form.
/// let c = [24.0f32, -50.0, 35.0, -10.0, 1.0];
/// let f = |x: f32| ((x - 1.0) * (x - 2.0) * (x - 3.0) * (x - 4.0), 8.0 * f32::EPSILON * eval_error_bound(&c, x));
/// let r = polynomial_roots_in_with(&c, 0.0, 10.0, f);
/// assert_eq!(r.as_slice(), &[1.0, 2.0, 3.0, 4.0]);
/// ```
pub fn polynomial_roots_in_with<T: Real, F: Fn(T) -> (T, T)>(coeffs: &[T], lo: T, hi: T, value: F) -> Roots<T> {
    let mut out = Roots::new();
    if !(lo <= hi) || !lo.is_finite() || !hi.is_finite() {
        return out;
    }
    if let Some(p) = Poly::new(coeffs) {
        let ev = Oracle { d: p.derivative_or_zero(), f: value };
        roots_rec(&p, &ev, lo, hi, &mut out);
    }
    out
}

/// All real roots of Σ cᵢ xⁱ (degree ≤ 4): [`polynomial_roots_in`] over
/// [−B, B] with B Fujiwara's bound on the roots' magnitude,
/// 2·max(|c_{n−1}/c_n|, |c_{n−2}/c_n|^½, …, |c₀/(2c_n)|^{1/n}).
///
/// ```
/// use lancer::numeric::polynomial_roots;
/// // Roots 10⁹, 10⁶, 10³, 1: Orellana & De Michele's first hard case.
/// let r = polynomial_roots(&[1e18f64, -1001001001e9, 1001002001001000.0, -1001001001.0, 1.0]);
/// let want = [1.0, 1e3, 1e6, 1e9];
/// for (x, w) in r.as_slice().iter().zip(want) {
///     assert!((x - w).abs() <= 4e-16 * w);
/// }
/// ```
pub fn polynomial_roots<T: Real>(coeffs: &[T]) -> Roots<T> {
    let Some(p) = Poly::new(coeffs) else { return Roots::new() };
    let b = p.root_bound();
    let mut out = Roots::new();
    roots_rec(&p, &p, -b, b, &mut out);
    out
}

/// A polynomial of degree `n` with `c[n] != 0`, all coefficients finite.
#[derive(Clone, Copy, Debug)]
struct Poly<T> {
    c: [T; 5],
    n: usize,
}

/// Hard cap on the refinement loop; never reached in the tests (ulp bisection
/// alone needs ≤ 64 halvings, and it is forced whenever Newton is slow; the
/// Newton steps in between shrink at least fourfold each).
const MAX_ITERATIONS: usize = 200;

impl<T: Real> Poly<T> {
    fn new(coeffs: &[T]) -> Option<Poly<T>> {
        if coeffs.len() > 5 || coeffs.iter().any(|c| !c.is_finite()) {
            return None;
        }
        let mut c = [T::ZERO; 5];
        c[..coeffs.len()].copy_from_slice(coeffs);
        let n = coeffs.iter().rposition(|&x| x != T::ZERO)?;
        Some(Poly::from_parts(c, n))
    }

    fn from_parts(c: [T; 5], n: usize) -> Poly<T> {
        Poly { c, n }
    }

    /// p′, or p′/n where i·cᵢ overflows (same roots: the critical points are
    /// all the derivative is used for). Without the fallback a coefficient near
    /// the top of the range gave an infinite derivative, no critical points, and
    /// missed roots (found by the `roots` fuzz target: −1.7·10⁻⁴x + 3.4·10³⁸x³
    /// lost its roots ±7·10⁻²²).
    fn derivative(&self) -> Poly<T> {
        let mut d = [T::ZERO; 5];
        for i in 1..=self.n {
            d[i - 1] = self.c[i] * T::from_f64(i as f64);
        }
        if d.iter().any(|x| !x.is_finite()) {
            for i in 1..=self.n {
                d[i - 1] = self.c[i] * T::from_f64(i as f64 / self.n as f64);
            }
        }
        Poly::from_parts(d, self.n - 1)
    }

    /// The derivative, or the zero polynomial (n = 0, c = 0) for a constant.
    fn derivative_or_zero(&self) -> Poly<T> {
        if self.n == 0 { Poly::from_parts([T::ZERO; 5], 0) } else { self.derivative() }
    }

    fn coeffs(&self) -> &[T] {
        &self.c[..=self.n]
    }

    /// Fujiwara's bound (1916), clamped to the finite range. Each term
    /// |c_{n−k}/c_n|^{1/k} is taken as |c_{n−k}|^{1/k} / |c_n|^{1/k}, so that
    /// it neither underflows nor overflows where the ratio itself would (for
    /// −4·10⁻²⁶ + 8·10²⁴x³ the ratio 5·10⁻⁵¹ was 0 in f32, the bound collapsed to
    /// the smallest normal and the root 1.7·10⁻¹⁷ was missed; found by the
    /// `roots` fuzz target); padded by γ(8) for the roots' rounding.
    fn root_bound(&self) -> T {
        let n = self.n;
        let root = |x: T, k: usize| match k {
            1 => x,
            2 => x.sqrt(),
            3 => x.cbrt(),
            _ => x.sqrt().sqrt(),
        };
        let lead = self.c[n].abs();
        let mut b = T::ZERO;
        for k in 1..=n {
            let mut term = root(self.c[n - k].abs(), k) / root(lead, k);
            if k == n {
                // (|c₀|/2)^{1/n}: the half applied after the root (|c₀|/2 may
                // underflow).
                term *= root(T::from_f64(0.5), n);
            }
            b = b.max(term);
        }
        let b = b * T::from_f64(2.0) * (T::ONE + T::gamma(8));
        if b.is_finite() { b.max(T::MIN_POSITIVE) } else { T::MAX }
    }

    /// U(x) = 16η·max(1, |x|)ⁿ⁻¹, η half the smallest subnormal of `T`: a bound
    /// (with a factor 2 to spare for its own rounding) on what underflow can add
    /// to Horner's error in `T`: each of the n products may lose η, amplified by
    /// |x|ᵏ (k < n) in the later steps, n·η·max(1, |x|)ⁿ⁻¹ in all; additions
    /// with subnormal results are exact. +∞ where the power overflows.
    #[inline(always)]
    fn underflow_floor(&self, x: T) -> T {
        let m = x.abs().max(T::ONE);
        let mut f = T::MIN_POSITIVE * T::UNIT_ROUNDOFF * T::from_f64(16.0);
        for _ in 1..self.n {
            f *= m;
        }
        f
    }

    /// (v, e) in [`Real::Wide`]: v has the sign of p(x), e is the band within
    /// which an extremum's v counts as zero (a touching double root), both on the
    /// same scale. Horner's rule in `T` where it is finite (then e is its error
    /// bound γ(2n)·Σ|cᵢ||x|ⁱ + U(x): Higham eq. 5.3 plus underflow); otherwise
    /// Horner's rule in `W`, and where that overflows too (`f64` input only, see
    /// the module documentation) r(1/x)·sign(x)ⁿ with r the reversed polynomial
    /// (p(x) = xⁿ·r(1/x)). In `W` the band stays that of `T`, γ_T(2n)·Σ|cᵢ||x|ⁱ:
    /// what an evaluation in the input's own precision could not tell from zero
    /// (an `f32` critical point is itself only f32-accurate, so a tangent ray's
    /// double root is not narrowed away by the wider evaluation).
    #[inline]
    fn value_and_bound(&self, x: T) -> (T::Wide, T::Wide) {
        let v = eval_polynomial(self.coeffs(), x);
        if v.is_finite() {
            // The bound in `W`: in `T` its sum Σ|cᵢ||x|ⁱ can overflow where p̂
            // does not (p̂ = −5.2·10³⁷ at x = −3.6·10¹⁰ of −2.9·10³⁸ − 1.1·10²⁸x
            // − 7.9·10¹⁶x² + 1.5·10⁶x³, Σ = 8.7·10³⁸), and an infinite band
            // made that point a touching double root (`roots` fuzz target).
            let (c, xw) = (self.c.map(T::widen), x.widen());
            let e = T::gamma(2 * self.n as u32).widen() * magnitude_sum(&c[..=self.n], xw);
            return (v.widen(), e + self.underflow_floor(x).widen());
        }
        self.value_and_bound_wide(x)
    }

    /// `value_and_bound`'s evaluation in `W` (out of line: only where Horner
    /// overflows `T`).
    #[cold]
    #[inline(never)]
    fn value_and_bound_wide(&self, x: T) -> (T::Wide, T::Wide) {
        let w = self.c.map(T::widen);
        let c = &w[..=self.n];
        let xw = x.widen();
        let band = T::gamma(2 * self.n as u32).widen();
        let v = eval_polynomial(c, xw);
        if v.is_finite() {
            return (v, band * magnitude_sum(c, xw));
        }
        let y = <T::Wide as Real>::ONE / xw;
        let (mut r, mut e) = (<T::Wide as Real>::ZERO, <T::Wide as Real>::ZERO);
        for &ci in c {
            r = r * y + ci;
            e = e * y.abs() + ci.abs();
        }
        let one = <T::Wide as Real>::ONE;
        let sign = if x < T::ZERO && self.n % 2 == 1 { -one } else { one };
        (r * sign, e * T::gamma(2 * self.n as u32 + 1).widen())
    }

    /// (v, s): v in [`Real::Wide`] with the sign of p(x) (as in
    /// `value_and_bound`) and the Newton step s = p(x)/p′(x), rounded to `T`.
    #[inline]
    fn value_and_step(&self, x: T) -> (T::Wide, T) {
        let (mut p, mut d) = (T::ZERO, T::ZERO);
        for &ci in self.coeffs().iter().rev() {
            d = d * x + p;
            p = p * x + ci;
        }
        if p.is_finite() && d.is_finite() {
            return (p.widen(), p / d);
        }
        self.value_and_step_wide(x)
    }

    /// `value_and_step`'s evaluation in `W` (out of line: only where Horner
    /// overflows `T`).
    #[cold]
    #[inline(never)]
    fn value_and_step_wide(&self, x: T) -> (T::Wide, T) {
        let w = self.c.map(T::widen);
        let c = &w[..=self.n];
        let xw = x.widen();
        let zero = <T::Wide as Real>::ZERO;
        let (mut p, mut d) = (zero, zero);
        for &ci in c.iter().rev() {
            d = d * xw + p;
            p = p * xw + ci;
        }
        if p.is_finite() && d.is_finite() {
            return (p, T::narrow(p / d));
        }
        // p(x) = xⁿ·r(y), y = 1/x: p′(x) = x^(n−1)·(n·r(y) − y·r′(y)).
        let y = <T::Wide as Real>::ONE / xw;
        let (mut r, mut dr) = (zero, zero);
        for &ci in c {
            dr = dr * y + r;
            r = r * y + ci;
        }
        let one = <T::Wide as Real>::ONE;
        let sign = if x < T::ZERO && self.n % 2 == 1 { -one } else { one };
        let step = xw * r / (<T::Wide as Real>::from_f64(self.n as f64) * r - y * dr);
        (r * sign, T::narrow(step))
    }
}

/// Σ|cᵢ||x|ⁱ (Horner's rule on the absolute values).
#[inline(always)]
fn magnitude_sum<T: Real>(coeffs: &[T], x: T) -> T {
    let ax = x.abs();
    coeffs.iter().rev().fold(T::ZERO, |acc, &c| acc * ax + c.abs())
}

/// How the refinement evaluates the polynomial: its sign with an error bound,
/// and its sign with a Newton step, the values in the precision `V`.
trait Evaluate<T> {
    /// The type the values are computed in.
    type V: Real;
    /// (v, e): v with the sign of p(x), e the band within which v counts as
    /// zero at an extremum (same scale).
    fn value_and_bound(&self, x: T) -> (Self::V, Self::V);
    /// (v, s): v as above and the Newton step s ≈ p(x)/p′(x).
    fn value_and_step(&self, x: T) -> (Self::V, T);
}

impl<T: Real> Evaluate<T> for Poly<T> {
    type V = T::Wide;
    #[inline]
    fn value_and_bound(&self, x: T) -> (T::Wide, T::Wide) {
        Poly::value_and_bound(self, x)
    }
    #[inline]
    fn value_and_step(&self, x: T) -> (T::Wide, T) {
        Poly::value_and_step(self, x)
    }
}

/// A caller's accurate evaluation of p, with the derivative from the
/// coefficients for the Newton steps.
struct Oracle<T: Real, F> {
    d: Poly<T>,
    f: F,
}

impl<T: Real, F: Fn(T) -> (T, T)> Evaluate<T> for Oracle<T, F> {
    type V = T;
    #[inline]
    fn value_and_bound(&self, x: T) -> (T, T) {
        (self.f)(x)
    }
    #[inline]
    fn value_and_step(&self, x: T) -> (T, T) {
        let (v, _) = (self.f)(x);
        let dv = eval_polynomial(self.d.coeffs(), x);
        // A zero or non-finite derivative gives an infinite or NaN step, which
        // the refinement rejects (it bisects instead).
        (v, v / dv)
    }
}

/// The roots of `p` in [lo, hi] appended to `out`, ascending; the signs of `p`
/// from `ev` (`p` itself, or an oracle for it).
fn roots_rec<T: Real, E: Evaluate<T>>(p: &Poly<T>, ev: &E, lo: T, hi: T, out: &mut Roots<T>) {
    match p.n {
        0 => {}
        1 => {
            let x = -p.c[0] / p.c[1];
            if x >= lo && x <= hi {
                out.push(x);
            }
        }
        2 => quadratic(p.c[2], p.c[1], p.c[0], lo, hi, out),
        _ => {
            let mut crit = Roots::new();
            let dp = p.derivative();
            roots_rec(&dp, &dp, lo, hi, &mut crit);
            // The ends of the monotone pieces: lo, the critical points, hi.
            let mut xs = [T::ZERO; 6];
            let mut k = 0;
            xs[k] = lo;
            k += 1;
            for &c in crit.as_slice() {
                xs[k] = c;
                k += 1;
            }
            xs[k] = hi;
            k += 1;
            let zero = <E::V as Real>::ZERO;
            let mut vs = [(zero, zero); 6];
            for i in 0..k {
                vs[i] = ev.value_and_bound(xs[i]);
            }
            let mut last_end_root: Option<T> = None;
            for i in 0..k {
                let (x0, (y0, e0)) = (xs[i], vs[i]);
                // An extremum at zero, or within rounding of it, with no sign
                // change around it: a double root (p touches zero there).
                let touches = i > 0 && i + 1 < k && {
                    let (yl, yr) = (vs[i - 1].0, vs[i + 1].0);
                    y0.abs() <= e0 && same_sign(yl, yr) && (y0 == zero || same_sign(yl, y0))
                };
                if y0 == zero {
                    if last_end_root != Some(x0) {
                        out.push(x0);
                        if touches {
                            out.push(x0);
                        }
                        last_end_root = Some(x0);
                    }
                    continue;
                }
                if touches {
                    out.push(x0);
                    out.push(x0);
                }
                if i + 1 < k {
                    let y1 = vs[i + 1].0;
                    if y1 != zero && !same_sign(y0, y1) {
                        out.push(refine(ev, x0, xs[i + 1], y0, y1));
                    }
                }
            }
            out.sort();
        }
    }
}

#[inline(always)]
fn same_sign<T: Real>(a: T, b: T) -> bool {
    (a < T::ZERO) == (b < T::ZERO) && a != T::ZERO && b != T::ZERO
}

/// The root in [a, b], where p(a) has the sign of `va` and p(b) the other:
/// Newton's method inside the bracket, bisection (in ulps) whenever a step leaves
/// it or converges only linearly, until the bracket is at most 2u·|x| wide (adjacent
/// floats, or one float between); then the end of smaller |p̂|.
fn refine<T: Real, E: Evaluate<T>>(p: &E, mut a: T, mut b: T, mut va: E::V, mut vb: E::V) -> T {
    let two_u = T::UNIT_ROUNDOFF * T::from_f64(2.0);
    let zero = <E::V as Real>::ZERO;
    let a_negative = va < zero;
    let closed = |a: T, b: T| b - a <= two_u * a.abs().max(b.abs()) || a.next_up() >= b;
    let mut x = T::ulp_midpoint(a, b);
    let mut last_step = b - a;
    for _ in 0..MAX_ITERATIONS {
        let (v, step) = p.value_and_step(x);
        if v == zero {
            return x;
        }
        if (v < zero) == a_negative {
            (a, va) = (x, v);
        } else {
            (b, vb) = (x, v);
        }
        if closed(a, b) {
            break;
        }
        let xn = x - step;
        // Newton only while it converges faster than linearly (each step under a
        // quarter of the last): far from the root, or at a multiple root, its
        // steps shrink by about half (x ↦ x/2 on the flanks of x⁴), slower than
        // bisection in ulps, which takes over.
        if xn > a && xn < b && step.abs() <= last_step.abs() * T::from_f64(0.25) {
            last_step = step;
            if step.abs() <= two_u * xn.abs() {
                // Converged by Newton: close the bracket by probing one tolerance
                // beyond xn, on the side where the root is.
                let (vn, _) = p.value_and_step(xn);
                if vn == zero {
                    return xn;
                }
                let root_above = (vn < zero) == a_negative;
                if root_above {
                    (a, va) = (xn, vn);
                } else {
                    (b, vb) = (xn, vn);
                }
                if closed(a, b) {
                    break;
                }
                let tol = two_u * xn.abs();
                x = if root_above { (xn + tol).min(b) } else { (xn - tol).max(a) };
                if x <= a || x >= b {
                    x = T::ulp_midpoint(a, b);
                }
                continue;
            }
            x = xn;
        } else {
            last_step = b - a;
            x = T::ulp_midpoint(a, b);
            if x <= a || x >= b {
                break;
            }
        }
    }
    if va.abs() <= vb.abs() { a } else { b }
}

/// The real roots of a·x² + b·x + c in [lo, hi] (a ≠ 0), by the q-form after an
/// exact power-of-two scaling (no overflow for any finite coefficients), in
/// `f64` whatever `T` is: the coefficients are exact there, and for `f32` input
/// nothing can underflow. (In `f32` the scaled h² or a·c underflowed for
/// coefficients far apart in magnitude: 7.1x + 1.2·10³⁰x² lost h² = 9·10⁻⁶⁰ and
/// returned half its root −5.9·10⁻³⁰; 6.9·10³⁴ − 1.7·10⁻²⁸x² lost a and returned
/// the double root 0 instead of ±6.4·10³⁰; found by the `roots` fuzz target.) A
/// discriminant negative by less than its rounding bound counts as zero: the
/// double root of a tangent.
fn quadratic<T: Real>(a: T, b: T, c: T, lo: T, hi: T, out: &mut Roots<T>) {
    let (a, b, c) = (a.to_f64(), b.to_f64(), c.to_f64());
    let s = a.abs().max(b.abs()).max(c.abs()).pow2_recip();
    let (a, h, c) = (a * s, b * s * 0.5, c * s);
    // Kahan's difference of products h² − a·c (≤ 1.5 ulp, Jeannerod et al. 2013).
    let ac = a * c;
    let err = (-a).mul_add(c, ac);
    let mut disc = h.mul_add(h, -ac) + err;
    if disc < 0.0 {
        if -disc <= <f64 as Real>::gamma(3) * (h * h + ac.abs()) {
            disc = 0.0;
        } else {
            return;
        }
    }
    let q = -(h + disc.sqrt().copysign(h));
    let (r0, r1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    let (r0, r1) = if r0 <= r1 { (r0, r1) } else { (r1, r0) };
    for r in [r0, r1] {
        let r = T::from_f64(r);
        if r >= lo && r <= hi && r.is_finite() {
            out.push(r);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_roots() {
        // Roots 1..4: within 2u + γ(8)·κ (κ = Σ|cᵢ||x|ⁱ/(|x||p′(x)|) ≤ 20 here).
        let r = polynomial_roots(&[24.0f64, -50.0, 35.0, -10.0, 1.0]);
        assert_eq!(r.len(), 4);
        for (x, w) in r.as_slice().iter().zip([1.0, 2.0, 3.0, 4.0]) {
            assert!((x - w).abs() <= 2e-14 * w, "{x}");
        }
        // x³ − x = x(x − 1)(x + 1)
        let r = polynomial_roots(&[0.0f32, -1.0, 0.0, 1.0]);
        assert_eq!(r.as_slice(), &[-1.0, 0.0, 1.0]);
        // x⁴ + 1: none.
        assert!(polynomial_roots(&[1.0f64, 0.0, 0.0, 0.0, 1.0]).is_empty());
        // (x − 1)⁴ exactly: the quadruple root, found at the exact zero.
        let r = polynomial_roots(&[1.0f64, -4.0, 6.0, -4.0, 1.0]);
        assert!(!r.is_empty() && r.as_slice().iter().all(|&x| x == 1.0), "{r:?}");
        // (x − 2)²(x² + 1): a double root with no sign change.
        let c = [4.0f64, -4.0, 5.0, -4.0, 1.0];
        let r = polynomial_roots(&c);
        assert_eq!(r.len(), 2, "{r:?}");
        assert!(r.as_slice().iter().all(|&x| (x - 2.0).abs() < 1e-7), "{r:?}");
    }

    #[test]
    fn degenerate_inputs() {
        assert!(polynomial_roots::<f32>(&[]).is_empty());
        assert!(polynomial_roots(&[0.0f32, 0.0]).is_empty());
        assert!(polynomial_roots(&[1.0f32, f32::NAN, 1.0]).is_empty());
        assert!(polynomial_roots_in(&[1.0f32, -1.0], 2.0, 1.0).is_empty());
        assert!(polynomial_roots_in(&[1.0f32, -1.0], 0.0, f32::INFINITY).is_empty());
        assert_eq!(polynomial_roots(&[-3.0f32, 0.0, 0.0, 0.0, 0.0, 1.0]).len(), 0, "degree 5 refused");
        assert_eq!(polynomial_roots(&[-2.0f64, 1.0, 0.0, 0.0]).as_slice(), &[2.0]);
    }

    #[test]
    fn wide_range_without_overflow() {
        // Roots ±1e30, 1, 1e-30 (O&DM case 24): Horner overflows near 1e30 in
        // f32, the reversed form does not.
        let s = 1e30f64;
        let c = [-s, s * s + s, 1.0 / s - s * s, -(1.0 + 1.0 / s), 1.0];
        let r = polynomial_roots(&c);
        let want = [-1e30, 1e-30, 1.0, 1e30];
        assert_eq!(r.len(), 4, "{r:?}");
        for (x, w) in r.as_slice().iter().zip(want) {
            assert!(((x - w) / w).abs() < 1e-15, "{x} vs {w}");
        }
    }
}
