//! The sphere, with the numerically stable forms of Haines, Günther & Akenine-Möller,
//! "Precision Improvements for Ray/Sphere Intersection" (Ray Tracing Gems, ch. 7).

use super::Shape;
use crate::float::{acos, atan2, sqrt};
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
/// the rounding of l, a priori ≤ γ(4)·|f|, measured ≤ 1.2u·|f|. So the f32 kernel
/// never misses a ray whose exact perpendicular distance is below r − 2u·|f|
/// (tested to |f|/r = 1e5 in `tests/sphere.rs`), and the exact point o + t·d at the
/// returned t lies within 8u·(|o − c| + r) of the sphere (u = 2⁻²⁴; measured in f64
/// by the same test: max 5.5u·(|o − c| + r) over 5·10⁶ rays of log-uniform scale,
/// from inside, from 10⁻⁷·r above the surface and from up to 10⁵·r away). Forming
/// that point in f32 (`Ray::at`) adds its own rounding, ≤ u·|o + t·d| per
/// coordinate.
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
        // Powers of two (exact) that bring the direction's length and the radius
        // near 1: the squares and products below then stay in the normal range for
        // any magnitudes (with |f|/r below ~1e19), where in f32 a product of four
        // lengths such as a·r² underflows already for |d|·r < 1e-19. The roundings
        // are, bit for bit, those of the unscaled formulas, so the bounds above
        // hold at every scale. For the roots τ of the scaled quadratic, t = τ·sd/sr.
        let sd = pow2_recip(ray.dir.abs().max_element());
        let sr = pow2_recip(self.radius);
        let unscale = |tau: f32| (tau as f64 * sd as f64 / sr as f64) as f32;
        let f = (ray.origin - self.center) * sr;
        let d = ray.dir * sd;
        let a = d.length_squared();
        let h = f.dot(d); // half of b
        // RT Gems eq. 7.5: the perpendicular offset of the centre from the ray line.
        let l = f - d * (h / a);
        let r = self.radius * sr;
        let r2 = r * r;
        let discrim = a * (r2 - l.length_squared());
        if !(discrim >= 0.0) || !discrim.is_finite() || !a.is_finite() {
            return None;
        }
        // RT Gems eq. 7.7: q-form, no subtraction of nearly equal values.
        let c = f.length_squared() - r2;
        let q = -(h + sqrt(discrim).copysign(h));
        if q == 0.0 {
            return Some((0.0, 0.0));
        }
        let (t0, t1) = (unscale(c / q), unscale(q / a));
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

/// 2^−⌊log₂ x⌋ for a positive finite `x`: the power of two that brings a normal `x`
/// into [1, 2) (a subnormal one only part of the way, a huge one to [2, 4)).
#[inline(always)]
fn pow2_recip(x: f32) -> f32 {
    let biased_exponent = ((x.to_bits() >> 23) & 0xff) as i32;
    f32::from_bits(((254 - biased_exponent).clamp(1, 254) as u32) << 23)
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
