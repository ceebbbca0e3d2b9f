//! `Real`: the few operations the polynomial solvers need, for `f32` (the kernel's
//! precision) and `f64` (references, and the wide-range test sets of the solvers).

use crate::float;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A binary floating-point type: IEEE-754 `f32` or `f64`.
///
/// Every method is the correctly rounded IEEE operation except `cbrt`, `acos` and
/// `cos` (the platform's or libm's, within an ulp or two), and `mul_add`, which is
/// [`float::mul_add`] for `f32` (exact for the error terms of error-free
/// transformations) and a true fused multiply-add for `f64`.
pub trait Real:
    Copy
    + PartialOrd
    + core::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// The unit roundoff u (2⁻²⁴ for `f32`, 2⁻⁵³ for `f64`).
    const UNIT_ROUNDOFF: Self;
    /// The largest finite value.
    const MAX: Self;
    /// The smallest positive normal value.
    const MIN_POSITIVE: Self;
    /// +∞.
    const INFINITY: Self;
    /// The number of significand bits (24, 53).
    const MANTISSA_DIGITS: u32;

    /// The precision the bracketed root solver evaluates polynomials of `Self`
    /// coefficients in where Horner's rule overflows `Self`: `f64` for both.
    /// For `f32` input a degree ≤ 4 Horner evaluation in `f64` neither
    /// overflows nor underflows (see `polynomial_roots`).
    type Wide: Real;

    /// `self` in [`Real::Wide`] (exact).
    #[inline(always)]
    fn widen(self) -> Self::Wide {
        Self::Wide::from_f64(self.to_f64())
    }
    /// The nearest `Self` to a [`Real::Wide`] value.
    #[inline(always)]
    fn narrow(w: Self::Wide) -> Self {
        Self::from_f64(w.to_f64())
    }

    /// The nearest value to `x`.
    fn from_f64(x: f64) -> Self;
    /// The value as an `f64` (exact).
    fn to_f64(self) -> f64;
    /// |x|.
    fn abs(self) -> Self;
    /// √x.
    fn sqrt(self) -> Self;
    /// ∛x (any sign).
    fn cbrt(self) -> Self;
    /// arccos x.
    fn acos(self) -> Self;
    /// cos x.
    fn cos(self) -> Self;
    /// a·b + c, see the trait documentation.
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// |x| with the sign of `sign`.
    fn copysign(self, sign: Self) -> Self;
    /// Whether neither infinite nor NaN.
    fn is_finite(self) -> bool;
    /// Whether NaN.
    fn is_nan(self) -> bool;
    /// Whether the sign bit is set (−0 and negative values, and NaNs with it).
    fn is_sign_negative(self) -> bool;
    /// The larger (NaN-ignoring, as `f32::max`).
    fn max(self, o: Self) -> Self;
    /// The smaller (NaN-ignoring, as `f32::min`).
    fn min(self, o: Self) -> Self;
    /// 2^−⌊log₂|x|⌋ clamped to the normal range: the exact power-of-two factor that
    /// brings a normal `x` into [1, 2) (1 for 0, ∞ and NaN).
    fn pow2_recip(self) -> Self;
    /// The midpoint of `a` and `b` in ulps: the value halfway between them in the
    /// ordered bit patterns of floats, for `a`, `b` of the same sign (0 counts as
    /// either); 0 when they differ in sign. Bisecting by it halves the number of
    /// floats in a bracket, so any bracket shrinks to adjacent floats in at most
    /// `8·size_of::<Self>()` steps (wide brackets such as [10⁻³⁰, 10³⁰] included,
    /// where the arithmetic midpoint would need hundreds).
    fn ulp_midpoint(a: Self, b: Self) -> Self;
    /// The next float toward +∞.
    fn next_up(self) -> Self;
    /// The next float toward −∞.
    fn next_down(self) -> Self;
    /// γ(n) = n·u / (1 − n·u) (Higham's Lemma 3.1), +∞ when n·u ≥ 1.
    #[inline]
    fn gamma(n: u32) -> Self {
        let nu = Self::from_f64(n as f64) * Self::UNIT_ROUNDOFF;
        if nu >= Self::ONE { Self::INFINITY } else { nu / (Self::ONE - nu) }
    }
}

macro_rules! real_impl {
    ($t:ty, $bits:ty, $exp_bits:expr, $frac_bits:expr, $sqrt:path, $cbrt:path, $acos:path, $cos:path, $fma:path) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const UNIT_ROUNDOFF: Self = <$t>::EPSILON * 0.5;
            const MAX: Self = <$t>::MAX;
            const MIN_POSITIVE: Self = <$t>::MIN_POSITIVE;
            const INFINITY: Self = <$t>::INFINITY;
            const MANTISSA_DIGITS: u32 = <$t>::MANTISSA_DIGITS;
            type Wide = f64;

            #[inline(always)]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                $sqrt(self)
            }
            #[inline(always)]
            fn cbrt(self) -> Self {
                $cbrt(self)
            }
            #[inline(always)]
            fn acos(self) -> Self {
                $acos(self)
            }
            #[inline(always)]
            fn cos(self) -> Self {
                $cos(self)
            }
            #[inline(always)]
            fn mul_add(self, b: Self, c: Self) -> Self {
                $fma(self, b, c)
            }
            #[inline(always)]
            fn copysign(self, sign: Self) -> Self {
                <$t>::copysign(self, sign)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline(always)]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }
            #[inline(always)]
            fn is_sign_negative(self) -> bool {
                <$t>::is_sign_negative(self)
            }
            #[inline(always)]
            fn max(self, o: Self) -> Self {
                <$t>::max(self, o)
            }
            #[inline(always)]
            fn min(self, o: Self) -> Self {
                <$t>::min(self, o)
            }
            #[inline(always)]
            fn ulp_midpoint(a: Self, b: Self) -> Self {
                if (a < 0.0 && b > 0.0) || (a > 0.0 && b < 0.0) {
                    return 0.0;
                }
                let negative = a < 0.0 || b < 0.0;
                let (x, y) = (a.abs().to_bits(), b.abs().to_bits());
                let m = <$t>::from_bits(x / 2 + y / 2 + (x & y & 1));
                if negative { -m } else { m }
            }
            #[inline(always)]
            fn next_up(self) -> Self {
                <$t>::next_up(self)
            }
            #[inline(always)]
            fn next_down(self) -> Self {
                <$t>::next_down(self)
            }
            #[inline(always)]
            fn pow2_recip(self) -> Self {
                const MAX_EXP: i64 = (1 << $exp_bits) - 2;
                let biased = ((self.to_bits() >> $frac_bits) & ((1 << $exp_bits) - 1)) as i64;
                if biased == 0 && self == 0.0 || biased == MAX_EXP + 1 {
                    return 1.0;
                }
                let bias = MAX_EXP / 2;
                // 2^(bias − (biased − bias)) has the biased exponent 2·bias − biased.
                <$t>::from_bits(((2 * bias - biased).clamp(1, MAX_EXP) as $bits) << $frac_bits)
            }
        }
    };
}

real_impl!(f32, u32, 8, 23, float::sqrt, float::cbrt, float::acos, float::cos, float::mul_add);
real_impl!(f64, u64, 11, 52, float::sqrt_f64, float::cbrt_f64, float::acos_f64, float::cos_f64, float::mul_add_f64);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pow2_recip_brings_values_into_one_two() {
        for x in [1.0f64, 3.0, 1e-300, 1e300, 0.75, 5e-324, f64::MAX] {
            let y = x * x.pow2_recip();
            assert!((1.0..4.0).contains(&y) || x < f64::MIN_POSITIVE, "{x} -> {y}");
        }
        for x in [1.0f32, 3.0, 1e-30, 1e30, 0.75] {
            let y = x * x.pow2_recip();
            assert!((1.0..2.0).contains(&y), "{x} -> {y}");
        }
        assert_eq!(0.0f32.pow2_recip(), 1.0);
        assert_eq!(f64::INFINITY.pow2_recip(), 1.0);
    }

    #[test]
    fn ulp_midpoint_halves_the_floats_between() {
        assert_eq!(f64::ulp_midpoint(1.0, 4.0), 2.0);
        assert_eq!(f64::ulp_midpoint(-1.0, -4.0), -2.0);
        assert_eq!(f32::ulp_midpoint(-1.0, 4.0), 0.0);
        let m = f64::ulp_midpoint(1e-30, 1e30);
        assert!(m > 0.1 && m < 10.0, "{m}");
        let (a, b) = (1.0f32, 1.0f32.next_up());
        assert!(f32::ulp_midpoint(a, b) == a || f32::ulp_midpoint(a, b) == b);
        assert!(f64::ulp_midpoint(0.0, 1.0) > 0.0);
    }

    #[test]
    fn gamma_matches_the_f32_helper() {
        assert_eq!(<f32 as Real>::gamma(3), crate::numeric::gamma(3));
        assert!(<f64 as Real>::gamma(4) > 4.0 * f64::EPSILON / 2.0);
    }

    #[test]
    fn mul_add_f64_is_fused() {
        let (a, b) = (1.0f64 + f64::EPSILON, 1.0f64 - f64::EPSILON);
        let p = a * b;
        assert_eq!(a.mul_add(b, -p), -f64::EPSILON * f64::EPSILON);
    }
}
