//! Rounding-error bounds in the style of Higham (2002) §3.1 and pbrt-v4 §6.8.

/// The unit roundoff u = 2⁻²⁴ of `f32` (half of `f32::EPSILON`): every basic
/// operation satisfies fl(a ∘ b) = (a ∘ b)(1 + δ), |δ| ≤ u.
pub const UNIT_ROUNDOFF: f32 = f32::EPSILON * 0.5;

/// γ(n) = n·u / (1 − n·u): the relative error bound of a chain of `n` roundings
/// (Higham's Lemma 3.1). For n·u ≥ 1 the bound is meaningless and +∞ is returned.
///
/// ```
/// use lancer::numeric::gamma;
/// assert!(gamma(3) > 3.0 * f32::EPSILON / 2.0);
/// assert!(gamma(3) < 3.0001 * f32::EPSILON / 2.0);
/// ```
#[inline]
pub fn gamma(n: i32) -> f32 {
    let nu = n as f32 * UNIT_ROUNDOFF;
    if nu >= 1.0 { f32::INFINITY } else { nu / (1.0 - nu) }
}

/// The smallest `f32` greater than `x` (`+∞` stays, NaN stays NaN; −0 and +0 both
/// step to the smallest positive subnormal).
#[inline]
pub fn next_float_up(x: f32) -> f32 {
    x.next_up()
}

/// The largest `f32` less than `x`.
#[inline]
pub fn next_float_down(x: f32) -> f32 {
    x.next_down()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_bounds_repeated_rounding() {
        // (1+u)^n − 1 ≤ γ(n): checked in f64 for the n the kernel uses.
        for n in 1..=16 {
            let bound = (1.0 + UNIT_ROUNDOFF as f64).powi(n) - 1.0;
            assert!(bound <= gamma(n) as f64, "n = {n}");
        }
        assert_eq!(gamma(1 << 25), f32::INFINITY);
    }

    #[test]
    fn next_float_steps_one_ulp() {
        assert_eq!(next_float_up(1.0), 1.0 + f32::EPSILON);
        assert_eq!(next_float_down(1.0), 1.0 - f32::EPSILON / 2.0);
        assert!(next_float_up(0.0) > 0.0);
        assert_eq!(next_float_up(f32::INFINITY), f32::INFINITY);
    }
}
