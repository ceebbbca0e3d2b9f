//! The quadratic's reference: exact discriminant sign, roots to a few u₆₄.

/// b² − 4ac of f32 coefficients, correctly rounded to f64.
///
/// Exact in all but the last rounding: b and a·c are products of 24-bit
/// significands, 48 bits, so b·b and (4a)·c are exact in f64 (and in range for
/// every finite f32, 2⁻²⁹⁸..2²⁵⁶), and the one f64 subtraction rounds once. So the
/// relative error is ≤ u₆₄ and the **sign is exact** — no case is too close to
/// call. (f64 alone, as `b as f64 * b as f64 - …` with a different association or
/// with a rounded 4a·c, would not guarantee this.)
///
/// ```
/// use lancer::reference::discriminant;
/// // Δ = 2⁻²⁴ exactly, where f32 rounds b² to 4ac and gets 0.
/// assert_eq!(discriminant(1.0, -(2.0 + 1.0 / 4096.0), 1.0 + 1.0 / 4096.0), 2f64.powi(-24));
/// ```
#[inline]
pub fn discriminant(a: f32, b: f32, c: f32) -> f64 {
    let (a, b, c) = (a as f64, b as f64, c as f64);
    b * b - (4.0 * a) * c
}

/// The reference solution of a·t² + b·t + c = 0 (f32 coefficients).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadraticReference {
    /// [`discriminant`]: b² − 4ac, correctly rounded, exact sign.
    pub discriminant: f64,
    /// The real roots `t0 ≤ t1`, `None` when Δ < 0 (a = 0: the linear root twice).
    pub roots: Option<(f64, f64)>,
    /// Bounds on |t0 − exact| and |t1 − exact|: 4u₆₄·|t| each.
    pub root_err: (f64, f64),
}

/// The reference roots by the q-form with the correctly rounded discriminant:
/// Δ ≤ u₆₄ relative, √Δ ≤ 1.5u₆₄, q = −(b + sign(b)·√Δ)/2 adds same-signed terms
/// (≤ 2.5u₆₄), and q/a, c/q one division each: every root within 3.5u₆₄ relative,
/// rounded up to 4u₆₄ — *whatever the conditioning*, because the discriminant
/// carries no cancellation error (the f32 routines' roots near a double root
/// are as ill-conditioned as the problem; this one is not). `None` when a
/// coefficient is not finite or a = b = 0.
///
/// ```
/// use lancer::reference::quadratic;
/// let q = quadratic(1.0, -3.0, 2.0).unwrap();
/// assert_eq!((q.discriminant, q.roots), (1.0, Some((1.0, 2.0))));
/// ```
pub fn quadratic(a: f32, b: f32, c: f32) -> Option<QuadraticReference> {
    if !(a.is_finite() && b.is_finite() && c.is_finite()) || (a == 0.0 && b == 0.0) {
        return None;
    }
    let delta = discriminant(a, b, c);
    let (a, b, c) = (a as f64, b as f64, c as f64);
    const REL: f64 = 4.0 * super::U64;
    if a == 0.0 {
        let t = -c / b;
        return Some(QuadraticReference {
            discriminant: delta,
            roots: Some((t, t)),
            root_err: (REL * t.abs(), REL * t.abs()),
        });
    }
    if delta < 0.0 {
        return Some(QuadraticReference { discriminant: delta, roots: None, root_err: (0.0, 0.0) });
    }
    let q = -0.5 * (b + crate::float::sqrt_f64(delta).copysign(b));
    let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
    Some(QuadraticReference { discriminant: delta, roots: Some((t0, t1)), root_err: (REL * t0.abs(), REL * t1.abs()) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discriminant_is_exact_where_f64_products_are() {
        // b² = (2²⁴ + 1)² and 4ac = 2⁴⁸ + 2²⁵: Δ = 1 needs 49 bits in each term.
        let b = 16_777_217.0f32; // rounds to 2²⁴ in f32
        assert_eq!(b, 16_777_216.0);
        let (a, c) = (1.0f32, 67_108_864.0f32); // 4ac = 2²⁸ = b²/2²⁰: no cancellation here
        assert_eq!(discriminant(a, b, c), 2f64.powi(48) - 2f64.powi(28));
        assert_eq!(discriminant(1.0, 2.0, 1.0), 0.0);
    }

    #[test]
    fn roots_near_a_double_root_are_still_accurate() {
        // (t − 1)(t − (1 + 2⁻²⁰)): condition ~2²⁰, but Δ is exact.
        let e = 2f32.powi(-20);
        let q = quadratic(1.0, -(2.0 + e), 1.0 + e).unwrap();
        let (t0, t1) = q.roots.unwrap();
        assert_eq!(t0, 1.0);
        assert_eq!(t1, 1.0 + e as f64);
        assert!(quadratic(1.0, 0.0, 1.0).unwrap().roots.is_none());
        assert!(quadratic(0.0, 0.0, 1.0).is_none());
        assert_eq!(quadratic(0.0, 2.0, -4.0).unwrap().roots, Some((2.0, 2.0)));
    }
}
