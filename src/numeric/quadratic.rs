//! The quadratic a·t² + b·t + c = 0 solved without catastrophic cancellation:
//! the discriminant by Kahan's difference of products (≤ 1.5 ulp) and the roots by
//! the "q-form" (Press et al., Numerical Recipes §5.6; pbrt-v4 §6.8.2): the root of
//! larger magnitude from −(b + sign(b)·√Δ)/2a, the other as c/q, so neither root
//! subtracts nearly equal numbers.

use crate::float::sqrt;
use crate::numeric::difference_of_products;

/// Real roots `(t0, t1)`, `t0 ≤ t1`, of a·t² + b·t + c = 0, or `None` when the
/// discriminant is negative or an input is not finite.
///
/// A linear equation (`a == 0`, `b != 0`) returns its single root twice; `a == b == 0`
/// returns `None` (no isolated root). Each root carries the relative error of a few
/// roundings after the discriminant's 1.5 ulp: |δt/t| ≤ γ(6) when Δ is not itself
/// cancelling, more only near a double root, where the root is ill-conditioned
/// (√ of the discriminant's error).
///
/// ```
/// use lancer::numeric::solve_quadratic;
/// // (t − 1e-4)(t − 1e4): the naive formula loses the small root to cancellation.
/// let (t0, t1) = solve_quadratic(1.0, -(1e4 + 1e-4), 1.0).unwrap();
/// assert!((t0 - 1e-4).abs() / 1e-4 < 1e-6);
/// assert!((t1 - 1e4).abs() / 1e4 < 1e-6);
/// ```
#[inline]
pub fn solve_quadratic(a: f32, b: f32, c: f32) -> Option<(f32, f32)> {
    if !(a.is_finite() && b.is_finite() && c.is_finite()) {
        return None;
    }
    if a == 0.0 {
        if b == 0.0 {
            return None;
        }
        let t = -c / b;
        return Some((t, t));
    }
    // Δ = b² − 4ac; 4a is exact (a power-of-two scaling).
    let discrim = difference_of_products(b, b, 4.0 * a, c);
    if !(discrim >= 0.0) || !discrim.is_finite() {
        return None;
    }
    let root = sqrt(discrim);
    let q = -0.5 * (b + root.copysign(b));
    order(q, a, c)
}

/// Like [`solve_quadratic`] with the middle coefficient given halved,
/// a·t² + 2·h·t + c = 0: the natural form of ray–quadric equations (h = o·d), which
/// saves the factors 2 and 4 and their overflow headroom.
#[inline]
pub fn solve_quadratic_half_b(a: f32, half_b: f32, c: f32) -> Option<(f32, f32)> {
    if !(a.is_finite() && half_b.is_finite() && c.is_finite()) {
        return None;
    }
    if a == 0.0 {
        if half_b == 0.0 {
            return None;
        }
        let t = -c / (2.0 * half_b);
        return Some((t, t));
    }
    let discrim = difference_of_products(half_b, half_b, a, c);
    if !(discrim >= 0.0) || !discrim.is_finite() {
        return None;
    }
    let q = -(half_b + sqrt(discrim).copysign(half_b));
    order(q, a, c)
}

/// [`solve_quadratic_half_b`] in f64: a·t² + 2·h·t + c = 0, q-form roots,
/// ordered; a linear equation's single root twice; `None` for a negative or
/// non-finite discriminant or no isolated root. For coefficients formed in f64
/// from f32 data (the f64 quadric kernels): there h² − a·c needs no Kahan
/// difference, its rounding being 2⁻²⁹ of the f32 result's.
#[inline(always)]
pub fn solve_quadratic_half_b_f64(a: f64, h: f64, c: f64) -> Option<(f64, f64)> {
    if !(a.is_finite() && h.is_finite() && c.is_finite()) {
        return None;
    }
    if a == 0.0 {
        if h == 0.0 {
            return None;
        }
        let t = -c / (2.0 * h);
        return Some((t, t));
    }
    let discrim = h * h - a * c;
    if !(discrim >= 0.0) || !discrim.is_finite() {
        return None;
    }
    let q = -(h + crate::float::sqrt_f64(discrim).copysign(h));
    if q == 0.0 {
        return Some((0.0, 0.0));
    }
    let (t0, t1) = (q / a, c / q);
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

/// Roots q/a and c/q, ordered. `q == 0` only when b = 0 and Δ = 0, i.e. c = 0:
/// the double root 0.
#[inline(always)]
fn order(q: f32, a: f32, c: f32) -> Option<(f32, f32)> {
    if q == 0.0 {
        return Some((0.0, 0.0));
    }
    let t0 = q / a;
    let t1 = c / q;
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn rel(a: f32, b: f64) -> f64 {
        ((a as f64 - b) / b).abs()
    }

    proptest! {
        // Roots built from known r0, r1 (well separated): each comes back within a
        // few ulps of the root of the *rounded* coefficients, computed in f64.
        #[test]
        fn recovers_separated_roots(r0 in -1e4f32..1e4, sep in 1e-2f32..1e4, s in 0.1f32..10.0) {
            let r1 = r0 + sep;
            let (a, b, c) = (s, -s * (r0 + r1), s * r0 * r1);
            let (a64, b64, c64) = (a as f64, b as f64, c as f64);
            let d = b64 * b64 - 4.0 * a64 * c64;
            prop_assume!(d > 0.0);
            let q = -0.5 * (b64 + d.sqrt().copysign(b64));
            let (mut e0, mut e1) = (q / a64, c64 / q);
            if e0 > e1 { core::mem::swap(&mut e0, &mut e1); }
            // Conditioning: a root's relative error grows with |t|/|t0 − t1|; bound
            // in units of u times that factor plus γ(6).
            let (t0, t1) = solve_quadratic(a, b, c).unwrap();
            let cond = (e0.abs().max(e1.abs()) / (e1 - e0)).max(1.0);
            let tol = 8.0 * f32::EPSILON as f64 * cond;
            if e0.abs() > 1e-12 { prop_assert!(rel(t0, e0) <= tol, "t0 {t0} vs {e0}"); }
            if e1.abs() > 1e-12 { prop_assert!(rel(t1, e1) <= tol, "t1 {t1} vs {e1}"); }
        }

        #[test]
        fn half_b_form_agrees(a in 0.1f32..10.0, h in -1e3f32..1e3, c in -1e3f32..1e3) {
            let full = solve_quadratic(a, 2.0 * h, c);
            let half = solve_quadratic_half_b(a, h, c);
            prop_assert_eq!(full.is_some(), half.is_some());
            if let (Some(f), Some(g)) = (full, half) {
                prop_assert!((f.0 - g.0).abs() <= 1e-4 * f.0.abs().max(1.0));
                prop_assert!((f.1 - g.1).abs() <= 1e-4 * f.1.abs().max(1.0));
            }
        }
    }

    #[test]
    fn degenerate_inputs_do_not_invent_roots() {
        assert_eq!(solve_quadratic(0.0, 0.0, 1.0), None);
        assert_eq!(solve_quadratic(f32::NAN, 1.0, 1.0), None);
        assert_eq!(solve_quadratic(1.0, 0.0, 1.0), None);
        assert_eq!(solve_quadratic(0.0, 2.0, -4.0), Some((2.0, 2.0)));
        assert_eq!(solve_quadratic(1.0, 0.0, 0.0), Some((0.0, 0.0)));
        assert_eq!(solve_quadratic(1.0, f32::INFINITY, 0.0), None);
    }
}
