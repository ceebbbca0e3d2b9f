//! The sphere, with the numerically stable forms of Haines, Günther & Akenine-Möller,
//! "Precision Improvements for Ray/Sphere Intersection" (Ray Tracing Gems, ch. 7).

use super::Shape;
use crate::float::{acos, atan2, sqrt_f64};
use crate::{Aabb, Hit, Ray};
use glam::Vec3;

/// The sphere of `radius` around `center`.
///
/// Surface parameters: `u` = φ/2π with φ = atan2(z, x) about the +y axis, in [0, 1);
/// `v` = θ/π with θ the angle from +y, in [0, 1]. Normals point outward.
///
/// # Error bound
///
/// With f = o − c, the discriminant is formed from the perpendicular offset
/// l = f − (f·d / d·d)·d, i.e. Δ = d·d·(r² − l·l), instead of (f·d)² − d·d·(f·f − r²):
/// the latter cancels catastrophically when |f| ≫ r, the former only loses
/// the rounding of l. All of it is evaluated in f64 from the f32 inputs
/// (f = o − c exactly, the products of f32 values exactly, about ten
/// roundings of u₆₄ = 2⁻⁵³), and only the roots are rounded to f32: l is
/// within ~6u₆₄·|f| of the exact perpendicular distance, so the kernel
/// decides hit or miss exactly wherever the exact line passes farther than
/// 16u₆₄·|f| from tangency (the f64 reference's own resolution; in f32 the
/// same forms are off by ~u·|f|, which at |f|/r = 10⁴ is 6·10⁻⁴·r: 2 of
/// 12,696 hits missed in `lancer accuracy`, 0 now), and a returned t is the
/// f64 root (within a few u₆₄ relative, times the root's conditioning near
/// tangency) rounded once: the exact point o + t·d lies within about
/// u·|t|·|d| ≤ u·(|o − c| + r) of the sphere (u = 2⁻²⁴; `tests/sphere.rs`
/// asserts 8u·(|o − c| + r), the bound of the former f32 forms, and measures
/// max 0.99u·(|o − c| + r) over 4.8·10⁶ rays of log-uniform scale, from
/// inside, from 10⁻⁷·r above the surface and from up to 10⁵·r away).
/// The f32 form is kept as a variant
/// ([`crate::variants::sphere::perpendicular_qform_f32_roots`]) for the
/// harness. Forming the hit point in f32 (`Ray::at`) adds its own rounding,
/// ≤ u·|o + t·d| per coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius (positive).
    pub radius: f32,
}

impl Sphere {
    /// `None` unless `radius > 0` and everything is finite.
    ///
    /// ```
    /// use lancer::{Ray, Shape, Sphere, glam::Vec3};
    /// let s = Sphere::new(Vec3::ZERO, 1.0).unwrap();
    /// let hit = s.intersect(&Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z)).unwrap();
    /// assert_eq!(hit.t, 4.0);
    /// assert_eq!(hit.normal, Vec3::Z);
    /// ```
    pub fn new(center: Vec3, radius: f32) -> Option<Sphere> {
        (center.is_finite() && radius.is_finite() && radius > 0.0).then_some(Sphere { center, radius })
    }

    /// Both roots `t0 ≤ t1` of the ray's quadratic, unclipped, or `None`.
    #[inline]
    pub fn roots(&self, ray: &Ray) -> Option<(f32, f32)> {
        if !ray.is_valid() {
            return None;
        }
        // In f64 from the f32 inputs: f = o − c is exact (unless the exponents
        // of o and c differ by more than 29: then within u₆₄|f|), and no
        // product of four f32 lengths leaves f64's range, so no scaling.
        let f = ray.origin.as_dvec3() - self.center.as_dvec3();
        let d = ray.dir.as_dvec3();
        let a = d.length_squared();
        let h = f.dot(d); // half of b
        // RT Gems eq. 7.5: the perpendicular offset of the centre from the ray line.
        let l = f - d * (h / a);
        let r = self.radius as f64;
        let r2 = r * r;
        let discrim = a * (r2 - l.length_squared());
        if !(discrim >= 0.0) || !discrim.is_finite() {
            return None;
        }
        // RT Gems eq. 7.7: q-form, no subtraction of nearly equal values.
        let c = f.length_squared() - r2;
        let q = -(h + sqrt_f64(discrim).copysign(h));
        if q == 0.0 {
            return Some((0.0, 0.0));
        }
        let (t0, t1) = ((c / q) as f32, (q / a) as f32);
        Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
    }

    #[inline]
    fn first_t(&self, ray: &Ray) -> Option<f32> {
        let (t0, t1) = self.roots(ray)?;
        if ray.contains(t0) {
            Some(t0)
        } else if ray.contains(t1) {
            Some(t1)
        } else {
            None
        }
    }
}

impl Shape for Sphere {
    /// ||p − c| − r| in f64 plus the kernel's band for a ray from p,
    /// 8u·(|p − c| + r).
    fn spawn_error(&self, p: Vec3, _hit: &Hit) -> Option<f32> {
        let l = (p.as_dvec3() - self.center.as_dvec3()).length();
        let r = self.radius as f64;
        super::bound_f32((l - r).abs() + 8.0 * crate::numeric::UNIT_ROUNDOFF as f64 * (l + r))
    }

    fn bounds(&self) -> Aabb {
        // The hit-point bound above for origins within 3r of the centre
        // (8u·(3r + r) = 32u·r), plus 32u·|c| for rounding the point's coordinates.
        // From farther away t itself carries ≈ u·|o − c| of error, which no box
        // independent of the ray can absorb.
        let pad = self.radius * (1.0 + 16.0 * f32::EPSILON) + self.center.abs().max_element() * 16.0 * f32::EPSILON;
        Aabb { min: self.center - Vec3::splat(pad), max: self.center + Vec3::splat(pad) }
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let t = self.first_t(ray)?;
        let rel = (ray.origin - self.center) + ray.dir * t;
        // A subnormal squared length (radius below ~1e-19) has too few bits to
        // normalise by in f32: do that one in f64.
        let normal = if rel.length_squared() >= f32::MIN_POSITIVE {
            rel.try_normalize()
        } else {
            rel.as_dvec3().try_normalize().map(|n| n.as_vec3())
        }
        .unwrap_or(Vec3::Y);
        let mut phi = atan2(normal.z, normal.x);
        if phi < 0.0 {
            phi += core::f32::consts::TAU;
        }
        let u = (phi / core::f32::consts::TAU).min(1.0 - f32::EPSILON / 2.0);
        let v = acos(normal.y.clamp(-1.0, 1.0)) / core::f32::consts::PI;
        Some(Hit { t, prim: 0, u, v, normal })
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.first_t(ray).is_some()
    }
}
