//! The closed-form quartic: Ferrari's method through the resolvent cubic, solved
//! by Cardano's formula — the classic of ray tracers (Schwarze, "Cubic and Quartic
//! Roots", Graphics Gems I, 1990), kept as the **fast but fragile** comparison for
//! the guaranteed solver of [`polynomial_roots`](super::polynomial_roots).
//!
//! Fragile how: the depressed coefficients p, q, r are sums of terms of the size
//! of A⁴ (A = c₃/c₄) that cancel when the roots are spread or clustered; one
//! root of the resolvent cubic is taken from Cardano's formula, whose own
//! cancellation (√D − q) and the square roots √(z² − r), √(2z − p) lose digits at
//! double roots of the resolvent; the two quadratics are solved by the textbook
//! formula; and "is zero" is decided by absolute thresholds (Schwarze's 10⁻⁹ in
//! `f64`, 10⁻⁶ in `f32`), which are right only for coefficients near 1. No root is
//! bracketed: a root can be missed, invented, or wrong in every digit.
//! `tests/quartic.rs` records where, on Orellana & De Michele's hard cases.

use super::polynomial_roots::Roots;
use super::real::Real;

/// Schwarze's "is zero" threshold.
#[inline(always)]
fn eps<T: Real>() -> T {
    T::from_f64(if T::MANTISSA_DIGITS > 24 { 1e-9 } else { 1e-6 })
}

#[inline(always)]
fn is_zero<T: Real>(x: T) -> bool {
    x.abs() < eps()
}

#[inline(always)]
fn k<T: Real>(x: f64) -> T {
    T::from_f64(x)
}

/// Real roots of c₀ + c₁x + c₂x² + c₃x³ + c₄x⁴ by Ferrari's method, ascending
/// (a double root may appear twice). Degree below 4 (c₄ = 0) goes to
/// [`cardano_cubic_roots`]; non-finite input gives none.
///
/// ```
/// use lancer::numeric::ferrari_quartic_roots;
/// let r = ferrari_quartic_roots(&[24.0f64, -50.0, 35.0, -10.0, 1.0]);
/// assert_eq!(r.len(), 4);
/// for (x, w) in r.as_slice().iter().zip([1.0, 2.0, 3.0, 4.0]) {
///     assert!((x - w).abs() < 1e-9);
/// }
/// ```
pub fn ferrari_quartic_roots<T: Real>(c: &[T; 5]) -> Roots<T> {
    let mut out = Roots::new();
    if c.iter().any(|x| !x.is_finite()) {
        return out;
    }
    if c[4] == T::ZERO {
        return cardano_cubic_roots(&[c[0], c[1], c[2], c[3]]);
    }
    // x⁴ + A x³ + B x² + C x + D, then x = y − A/4: y⁴ + p y² + q y + r.
    let (a, b, cc, d) = (c[3] / c[4], c[2] / c[4], c[1] / c[4], c[0] / c[4]);
    let sq = a * a;
    let p = k::<T>(-3.0 / 8.0) * sq + b;
    let q = k::<T>(1.0 / 8.0) * sq * a - k::<T>(0.5) * a * b + cc;
    let r = k::<T>(-3.0 / 256.0) * sq * sq + k::<T>(1.0 / 16.0) * sq * b - k::<T>(0.25) * a * cc + d;
    let shift = k::<T>(0.25) * a;
    let mut ys = Roots::new();
    if is_zero(r) {
        // y·(y³ + p·y + q) = 0
        ys.push(T::ZERO);
        for &y in cardano_cubic_roots(&[q, p, T::ZERO, T::ONE]).as_slice() {
            ys.push(y);
        }
    } else {
        // The resolvent cubic z³ − ½p·z² − r·z + (½r·p − ⅛q²) = 0; any real root
        // serves in exact arithmetic, Schwarze takes the largest.
        let cubic = [k::<T>(0.5) * r * p - k::<T>(0.125) * q * q, -r, k::<T>(-0.5) * p, T::ONE];
        let Some(&z) = cardano_cubic_roots(&cubic).as_slice().last() else { return out };
        let mut u = z * z - r;
        let mut v = k::<T>(2.0) * z - p;
        if is_zero(u) {
            u = T::ZERO;
        } else if u > T::ZERO {
            u = u.sqrt();
        } else {
            return out;
        }
        if is_zero(v) {
            v = T::ZERO;
        } else if v > T::ZERO {
            v = v.sqrt();
        } else {
            return out;
        }
        let v1 = if q < T::ZERO { -v } else { v };
        textbook_quadratic(z - u, v1, &mut ys);
        textbook_quadratic(z + u, -v1, &mut ys);
    }
    for &y in ys.as_slice() {
        out.push(y - shift);
    }
    out.sort();
    out
}

/// y² + b·y + c = 0 by the textbook formula (−b ± √(b² − 4c))/2, with
/// Schwarze's zero test on the discriminant.
fn textbook_quadratic<T: Real>(c: T, b: T, out: &mut Roots<T>) {
    let hb = k::<T>(0.5) * b;
    let disc = hb * hb - c;
    if is_zero(disc) {
        out.push(-hb);
    } else if disc > T::ZERO {
        let s = disc.sqrt();
        out.push(-hb - s);
        out.push(-hb + s);
    }
}

/// Real roots of c₀ + c₁x + c₂x² + c₃x³ by Cardano's formula (trigonometric
/// form for three real roots), ascending; lower degrees by the textbook formulas.
/// Part of the fragile comparison, like [`ferrari_quartic_roots`].
pub fn cardano_cubic_roots<T: Real>(c: &[T; 4]) -> Roots<T> {
    let mut out = Roots::new();
    if c.iter().any(|x| !x.is_finite()) {
        return out;
    }
    if c[3] == T::ZERO {
        if c[2] != T::ZERO {
            textbook_quadratic(c[0] / c[2], c[1] / c[2], &mut out);
        } else if c[1] != T::ZERO {
            out.push(-c[0] / c[1]);
        }
        out.sort();
        return out;
    }
    // x³ + A x² + B x + C, then x = y − A/3: y³ + 3p·y + 2q = 0.
    let (a, b, cc) = (c[2] / c[3], c[1] / c[3], c[0] / c[3]);
    let sq = a * a;
    let p = k::<T>(1.0 / 3.0) * (k::<T>(-1.0 / 3.0) * sq + b);
    let q = k::<T>(0.5) * (k::<T>(2.0 / 27.0) * a * sq - k::<T>(1.0 / 3.0) * a * b + cc);
    let cb_p = p * p * p;
    let d = q * q + cb_p;
    let shift = k::<T>(1.0 / 3.0) * a;
    if is_zero(d) {
        if is_zero(q) {
            out.push(-shift);
        } else {
            let u = (-q).cbrt();
            out.push(k::<T>(2.0) * u - shift);
            out.push(-u - shift);
        }
    } else if d < T::ZERO {
        let phi = k::<T>(1.0 / 3.0) * (-q / (-cb_p).sqrt()).max(-T::ONE).min(T::ONE).acos();
        let t = k::<T>(2.0) * (-p).sqrt();
        let third = k::<T>(core::f64::consts::PI / 3.0);
        out.push(t * phi.cos() - shift);
        out.push(-t * (phi + third).cos() - shift);
        out.push(-t * (phi - third).cos() - shift);
    } else {
        let s = d.sqrt();
        let u = (s - q).cbrt();
        let v = -(s + q).cbrt();
        out.push(u + v - shift);
    }
    out.sort();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn easy_cases() {
        let r = cardano_cubic_roots(&[-6.0f64, 11.0, -6.0, 1.0]);
        assert_eq!(r.len(), 3);
        for (x, w) in r.as_slice().iter().zip([1.0, 2.0, 3.0]) {
            assert!((x - w).abs() < 1e-12, "{x}");
        }
        let r = cardano_cubic_roots(&[-1.0f32, 0.0, 0.0, 1.0]);
        assert_eq!(r.as_slice(), &[1.0]);
        // x⁴ − 5x² + 4 = (x² − 1)(x² − 4)
        let r = ferrari_quartic_roots(&[4.0f32, 0.0, -5.0, 0.0, 1.0]);
        assert_eq!(r.len(), 4, "{r:?}");
        for (x, w) in r.as_slice().iter().zip([-2.0, -1.0, 1.0, 2.0]) {
            assert!((x - w).abs() < 1e-5, "{x}");
        }
        assert!(ferrari_quartic_roots(&[1.0f64, 0.0, 0.0, 0.0, 1.0]).is_empty());
        assert!(ferrari_quartic_roots(&[f32::NAN, 0.0, 0.0, 0.0, 1.0]).is_empty());
    }
}
