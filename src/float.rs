//! The float shim: the few `f32`/`f64` functions `core` lacks, taken from `std`
//! when the `std` feature is on and from `libm` otherwise (kurbo's approach).
//!
//! `abs`, `copysign`, `min`, `max`, `clamp` and `signum` are in `core` and are used
//! directly; everything here is what a `#![no_std]` build would otherwise miss.

macro_rules! shim {
    ($(#[$doc:meta])* $name:ident, $std:ident, $libm:ident) => {
        $(#[$doc])*
        #[inline(always)]
        pub fn $name(x: f32) -> f32 {
            #[cfg(feature = "std")]
            {
                x.$std()
            }
            #[cfg(not(feature = "std"))]
            {
                libm::$libm(x)
            }
        }
    };
}

shim!(/// Square root (IEEE-754 correctly rounded in both backends).
    sqrt, sqrt, sqrtf);
shim!(/// Largest integer not above `x`.
    floor, floor, floorf);
shim!(/// Smallest integer not below `x`.
    ceil, ceil, ceilf);
shim!(/// Nearest integer, ties away from zero.
    round, round, roundf);
shim!(/// Sine (radians).
    sin, sin, sinf);
shim!(/// Cosine (radians).
    cos, cos, cosf);
shim!(/// Tangent (radians).
    tan, tan, tanf);
shim!(/// Arc cosine, radians in [0, π].
    acos, acos, acosf);
shim!(/// Natural exponential.
    exp, exp, expf);
shim!(/// Natural logarithm.
    ln, ln, logf);

/// `y.atan2(x)`: the angle of (x, y) in (−π, π].
#[inline(always)]
pub fn atan2(y: f32, x: f32) -> f32 {
    #[cfg(feature = "std")]
    {
        y.atan2(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::atan2f(y, x)
    }
}

/// `x` raised to the power `p`.
#[inline(always)]
pub fn powf(x: f32, p: f32) -> f32 {
    #[cfg(feature = "std")]
    {
        x.powf(p)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::powf(x, p)
    }
}

/// `f64` square root.
#[inline(always)]
pub fn sqrt_f64(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.sqrt()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrt(x)
    }
}

/// Fused multiply-add `a·b + c`.
///
/// With the `fma` target feature this is the hardware instruction (one rounding).
/// Without it, the product is formed exactly in `f64` (24 + 24 bits fit in 53), the
/// sum rounds once in `f64` and once more to `f32`. That is *exact* whenever the true
/// result is an `f32` — the case the error-free transformations behind
/// [`difference_of_products`](crate::numeric::difference_of_products) rely on — and
/// otherwise within 0.5 ulp + 2⁻²⁹ relative (double rounding). It avoids the slow
/// software `fmaf` call that `f32::mul_add` becomes on baseline x86-64.
#[inline(always)]
pub fn mul_add(a: f32, b: f32, c: f32) -> f32 {
    #[cfg(all(target_arch = "x86_64", target_feature = "fma"))]
    {
        use core::arch::x86_64::{_mm_cvtss_f32, _mm_fmadd_ss, _mm_set_ss};
        // SAFETY: the `fma` target feature is enabled at compile time.
        unsafe { _mm_cvtss_f32(_mm_fmadd_ss(_mm_set_ss(a), _mm_set_ss(b), _mm_set_ss(c))) }
    }
    #[cfg(all(target_arch = "aarch64", feature = "std"))]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(any(
        all(target_arch = "x86_64", target_feature = "fma"),
        all(target_arch = "aarch64", feature = "std")
    )))]
    {
        (a as f64 * b as f64 + c as f64) as f32
    }
}

/// `f64` cube root.
#[inline(always)]
pub fn cbrt_f64(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.cbrt()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::cbrt(x)
    }
}

/// `f32` cube root.
#[inline(always)]
pub fn cbrt(x: f32) -> f32 {
    #[cfg(feature = "std")]
    {
        x.cbrt()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::cbrtf(x)
    }
}

/// `f64` arc cosine, radians in [0, π].
#[inline(always)]
pub fn acos_f64(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.acos()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::acos(x)
    }
}

/// `f64` cosine (radians).
#[inline(always)]
pub fn cos_f64(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.cos()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::cos(x)
    }
}

/// `f64` tangent (radians).
#[inline(always)]
pub fn tan_f64(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.tan()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::tan(x)
    }
}

/// `f64` two-argument arc tangent: the angle of (x, y) in (−π, π].
#[inline(always)]
pub fn atan2_f64(y: f64, x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        y.atan2(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::atan2(y, x)
    }
}

/// Fused multiply-add `a·b + c` in `f64`: the hardware instruction with the `fma`
/// target feature (or on aarch64), else `libm::fma` (correctly rounded, slower).
#[inline(always)]
pub fn mul_add_f64(a: f64, b: f64, c: f64) -> f64 {
    #[cfg(all(target_arch = "x86_64", target_feature = "fma"))]
    {
        use core::arch::x86_64::{_mm_cvtsd_f64, _mm_fmadd_sd, _mm_set_sd};
        // SAFETY: the `fma` target feature is enabled at compile time.
        unsafe { _mm_cvtsd_f64(_mm_fmadd_sd(_mm_set_sd(a), _mm_set_sd(b), _mm_set_sd(c))) }
    }
    #[cfg(all(target_arch = "aarch64", feature = "std"))]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(any(
        all(target_arch = "x86_64", target_feature = "fma"),
        all(target_arch = "aarch64", feature = "std")
    )))]
    {
        libm::fma(a, b, c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mul_add_is_exact_for_the_product_error_term() {
        // a·b is not an f32; fma(a, b, −round(a·b)) must be its exact rounding error.
        let (a, b) = (1.0f32 + f32::EPSILON, 1.0f32 - f32::EPSILON);
        let p = a * b;
        let err = mul_add(a, b, -p);
        let exact = a as f64 * b as f64 - p as f64;
        assert_eq!(err as f64, exact);
        assert!(err != 0.0);
    }

    #[test]
    fn shims_agree_with_known_values() {
        assert_eq!(sqrt(4.0), 2.0);
        assert_eq!(floor(-1.5), -2.0);
        assert_eq!(ceil(-1.5), -1.0);
        assert!((atan2(1.0, 0.0) - core::f32::consts::FRAC_PI_2).abs() < 1e-7);
    }
}
