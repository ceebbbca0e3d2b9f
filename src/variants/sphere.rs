//! Ray–sphere variants: the textbook quadratic and two half-way repairs, against
//! the kernel's [`Sphere::roots`] (Haines, Günther & Akenine-Möller, "Precision
//! Improvements for Ray/Sphere Intersection", Ray Tracing Gems ch. 7).
//!
//! With f = o − c the ray meets the sphere where a·t² + b·t + c₀ = 0, a = d·d,
//! b = 2 f·d, c₀ = f·f − r². Two things go wrong in f32 (RT Gems §7.2):
//!
//! - **far away** (|f| ≫ r): c₀ subtracts r² from |f|² and keeps only the rounding
//!   error of |f|² (≈ u·|f|², already r² at |f|/r ≈ 4000), so b² − 4a·c₀ decides
//!   hit or miss by noise. Solving the rounded coefficients more accurately
//!   ([`coefficient_qform_roots`]: Kahan's discriminant, q-form) does not help:
//!   the information is gone before the solve. The perpendicular form
//!   Δ = a·(r² − |l|²), l = f − (f·d / a)·d, only rounds l (≈ u·|f| in f32,
//!   [`perpendicular_qform_f32_roots`]; the kernel forms it in f64).
//! - **near the surface** (c₀ ≈ 0): the root (−b + √Δ)/2a of small magnitude is a
//!   difference of nearly equal numbers; the q-form q = −(b + sign(b)·√Δ)/2,
//!   roots c₀/q and q/a, subtracts nothing.

use crate::float::sqrt;
use crate::numeric::solve_quadratic;
use crate::{Ray, Sphere};

/// The sphere variants, weakest first, the kernel's last.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SphereVariant {
    /// [`textbook_roots`]: b² − 4ac from the raw coefficients, (−b ∓ √Δ)/2a.
    Textbook,
    /// [`coefficient_qform_roots`]: the raw coefficients, solved by the kernel's
    /// stable quadratic (Kahan Δ with FMA, q-form).
    CoefficientQform,
    /// [`perpendicular_textbook_roots`]: the kernel's Δ, textbook roots.
    PerpendicularTextbook,
    /// [`f64_offset_roots`]: the perpendicular Δ and q-form in f32 with
    /// f = o − c and c₀ = |f|² − r² in f64.
    F64Offset,
    /// [`perpendicular_qform_f32_roots`]: the perpendicular Δ and the q-form
    /// all in f32 (power-of-two scaled): the kernel until it moved to f64.
    PerpendicularQformF32,
    /// [`Sphere::roots`]: the kernel (perpendicular Δ, q-form, in f64 from the
    /// f32 inputs, the roots rounded once).
    Kernel,
}

impl SphereVariant {
    /// Every variant, the kernel's last.
    pub const ALL: [SphereVariant; 6] = [
        SphereVariant::Textbook,
        SphereVariant::CoefficientQform,
        SphereVariant::PerpendicularTextbook,
        SphereVariant::F64Offset,
        SphereVariant::PerpendicularQformF32,
        SphereVariant::Kernel,
    ];

    /// A short stable name (tables, CSV, command line).
    pub fn name(self) -> &'static str {
        match self {
            SphereVariant::Textbook => "textbook",
            SphereVariant::CoefficientQform => "coeff-kahan-qform",
            SphereVariant::PerpendicularTextbook => "perp-textbook",
            SphereVariant::F64Offset => "f64-offset",
            SphereVariant::PerpendicularQformF32 => "perp-qform-f32",
            SphereVariant::Kernel => "kernel",
        }
    }

    /// Both roots `t0 ≤ t1` of the ray's quadratic, unclipped, or `None`.
    #[inline]
    pub fn roots(self, sphere: &Sphere, ray: &Ray) -> Option<(f32, f32)> {
        match self {
            SphereVariant::Textbook => textbook_roots(sphere, ray),
            SphereVariant::CoefficientQform => coefficient_qform_roots(sphere, ray),
            SphereVariant::PerpendicularTextbook => perpendicular_textbook_roots(sphere, ray),
            SphereVariant::F64Offset => f64_offset_roots(sphere, ray),
            SphereVariant::PerpendicularQformF32 => perpendicular_qform_f32_roots(sphere, ray),
            SphereVariant::Kernel => sphere.roots(ray),
        }
    }

    /// The first root in the ray's open interval (the closest hit's t), or `None`.
    ///
    /// ```
    /// use lancer::variants::SphereVariant;
    /// use lancer::{Ray, Sphere, glam::Vec3};
    /// let s = Sphere::new(Vec3::ZERO, 1.0).unwrap();
    /// let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
    /// for v in SphereVariant::ALL {
    ///     assert_eq!(v.first_hit(&s, &ray), Some(4.0), "{}", v.name());
    /// }
    /// ```
    #[inline]
    pub fn first_hit(self, sphere: &Sphere, ray: &Ray) -> Option<f32> {
        first_in_interval(self.roots(sphere, ray), ray)
    }
}

/// The first of the ordered `roots` inside the ray's open interval.
#[inline(always)]
pub fn first_in_interval(roots: Option<(f32, f32)>, ray: &Ray) -> Option<f32> {
    let (t0, t1) = roots?;
    if ray.contains(t0) {
        Some(t0)
    } else if ray.contains(t1) {
        Some(t1)
    } else {
        None
    }
}

/// The textbook form: a = d·d, b = 2·f·d, c = f·f − r², Δ = b² − 4ac in plain f32,
/// t = (−b ∓ √Δ)/2a. Loses hit/miss far away and the small root near the surface.
#[inline]
pub fn textbook_roots(sphere: &Sphere, ray: &Ray) -> Option<(f32, f32)> {
    if !ray.is_valid() {
        return None;
    }
    let f = ray.origin - sphere.center;
    let a = ray.dir.dot(ray.dir);
    let b = 2.0 * f.dot(ray.dir);
    let c = f.dot(f) - sphere.radius * sphere.radius;
    let discrim = b * b - 4.0 * a * c;
    if !(discrim >= 0.0) || !discrim.is_finite() || !a.is_finite() {
        return None;
    }
    let root = sqrt(discrim);
    let two_a = 2.0 * a;
    Some(((-b - root) / two_a, (-b + root) / two_a))
}

/// The raw coefficients of [`textbook_roots`] solved by the kernel's stable
/// quadratic ([`solve_quadratic`]: Kahan's discriminant, q-form): right near the
/// surface, still wrong far away (c's rounding is already in the coefficients).
#[inline]
pub fn coefficient_qform_roots(sphere: &Sphere, ray: &Ray) -> Option<(f32, f32)> {
    if !ray.is_valid() {
        return None;
    }
    let f = ray.origin - sphere.center;
    let a = ray.dir.dot(ray.dir);
    let b = 2.0 * f.dot(ray.dir);
    let c = f.dot(f) - sphere.radius * sphere.radius;
    solve_quadratic(a, b, c)
}

/// The kernel's discriminant Δ = a·(r² − |l|²) (RT Gems eq. 7.5) with textbook
/// roots (−h ∓ √Δ)/a, h = f·d: right far away, loses the small root near the
/// surface.
#[inline]
pub fn perpendicular_textbook_roots(sphere: &Sphere, ray: &Ray) -> Option<(f32, f32)> {
    if !ray.is_valid() {
        return None;
    }
    let f = ray.origin - sphere.center;
    let d = ray.dir;
    let a = d.dot(d);
    let h = f.dot(d);
    let l = f - d * (h / a);
    let r = sphere.radius;
    let discrim = a * (r * r - l.dot(l));
    if !(discrim >= 0.0) || !discrim.is_finite() || !a.is_finite() {
        return None;
    }
    let root = sqrt(discrim);
    Some(((-h - root) / a, (-h + root) / a))
}

/// The kernel's perpendicular discriminant and q-form, but with the offset
/// f = o − c and c₀ = |f|² − r² formed in f64 (the difference of two f32 is
/// exact there unless their exponents differ by more than 29, each square is
/// exact, and the three additions round by a few u₆₄) and rounded to f32 once. Near the surface (|f| ≈ r) c₀ is a small
/// difference of large numbers: in f32 it keeps only the rounding of |f|²
/// (≈ u·r² absolute), so the small root c₀/q is off by a large *relative* error
/// although the point o + t·d is off by only ≈ u·r; from f64 the small root is
/// within a few ulps. (Without the kernel's power-of-two scaling: magnitudes
/// beyond ~1e±19 under- or overflow here.)
#[inline]
pub fn f64_offset_roots(sphere: &Sphere, ray: &Ray) -> Option<(f32, f32)> {
    if !ray.is_valid() {
        return None;
    }
    let f64_f = ray.origin.as_dvec3() - sphere.center.as_dvec3();
    let r = sphere.radius;
    let f = f64_f.as_vec3();
    let d = ray.dir;
    let a = d.dot(d);
    let h = f.dot(d);
    let l = f - d * (h / a);
    let discrim = a * (r * r - l.dot(l));
    if !(discrim >= 0.0) || !discrim.is_finite() || !a.is_finite() {
        return None;
    }
    let c = (f64_f.length_squared() - r as f64 * r as f64) as f32;
    let q = -(h + sqrt(discrim).copysign(h));
    if q == 0.0 {
        return Some((0.0, 0.0));
    }
    let (t0, t1) = (c / q, q / a);
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

/// The perpendicular discriminant Δ = a·(r² − |l|²) and the q-form entirely
/// in f32 — the kernel's form before it moved to f64. The ray and the sphere
/// are first scaled by powers of two (exact) that bring |d| and r near 1, so
/// that no product of four lengths under- or overflows; for the roots τ of
/// the scaled quadratic, t = τ·sd/sr. Its l carries ≈ u·|f| of rounding (the
/// f32 offset f = o − c, then f − (h/a)·d), so it may miss a ray that passes
/// within ~2u·|f| inside tangency: at |f|/r = 10⁴, 2 of 12,696 hits in
/// `lancer accuracy`.
#[inline]
pub fn perpendicular_qform_f32_roots(sphere: &Sphere, ray: &Ray) -> Option<(f32, f32)> {
    use crate::numeric::Real;
    if !ray.is_valid() {
        return None;
    }
    let sd = ray.dir.abs().max_element().pow2_recip();
    let sr = sphere.radius.pow2_recip();
    let unscale = |tau: f32| (tau as f64 * sd as f64 / sr as f64) as f32;
    let f = (ray.origin - sphere.center) * sr;
    let d = ray.dir * sd;
    let a = d.length_squared();
    let h = f.dot(d);
    let l = f - d * (h / a);
    let r = sphere.radius * sr;
    let r2 = r * r;
    let discrim = a * (r2 - l.length_squared());
    if !(discrim >= 0.0) || !discrim.is_finite() || !a.is_finite() {
        return None;
    }
    let c = f.length_squared() - r2;
    let q = -(h + sqrt(discrim).copysign(h));
    if q == 0.0 {
        return Some((0.0, 0.0));
    }
    let (t0, t1) = (unscale(c / q), unscale(q / a));
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn all_variants_agree_on_easy_rays_and_refuse_invalid_ones() {
        let s = Sphere::new(Vec3::new(1.0, 2.0, 3.0), 2.0).unwrap();
        let ray = Ray::new(Vec3::new(1.0, 2.0, 13.0), Vec3::new(0.0, 0.0, -2.0));
        for v in SphereVariant::ALL {
            assert_eq!(v.roots(&s, &ray), Some((4.0, 6.0)), "{}", v.name());
            assert_eq!(v.first_hit(&s, &Ray { t_min: 5.0, ..ray }), Some(6.0));
            assert_eq!(v.first_hit(&s, &Ray { dir: Vec3::Z, ..ray }), None);
            assert_eq!(v.roots(&s, &Ray { dir: Vec3::ZERO, ..ray }), None);
            assert_eq!(v.roots(&s, &Ray { origin: Vec3::NAN, ..ray }), None);
        }
    }

    #[test]
    fn the_textbook_form_misses_far_away_where_the_kernel_hits() {
        // A unit sphere seen from 2e4 radii, rays aimed within 0.9 r of the
        // centre: c₀ = |f|² − r² has lost r² = 1 to rounding (ulp(|f|²) = 32), so
        // the textbook Δ is noise and misses often; the kernel never.
        let s = Sphere::new(Vec3::new(0.3, 0.7, 0.1), 1.0).unwrap();
        let o = Vec3::new(12345.6, 9876.5, 11111.1);
        let (mut textbook, mut coefficient, mut kernel) = (0, 0, 0);
        let mut seed = 12345u32;
        let mut next = || {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 8) as f32 / (1 << 24) as f32 - 0.5
        };
        for _ in 0..1000 {
            let aim = s.center + Vec3::new(next(), next(), next()) * 1.0;
            let ray = Ray::new(o, aim - o);
            textbook += textbook_roots(&s, &ray).is_none() as u32;
            coefficient += coefficient_qform_roots(&s, &ray).is_none() as u32;
            kernel += s.roots(&ray).is_none() as u32;
        }
        assert!(textbook > 100, "{textbook}");
        assert!(coefficient > 100, "{coefficient}");
        assert_eq!(kernel, 0);
    }
}
