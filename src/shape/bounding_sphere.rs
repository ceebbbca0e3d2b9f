//! The lecture's "test conservateur rapide": a bounding sphere tested before an
//! expensive solve, conservative against rounding so that it never rejects a ray
//! that the exact sphere would let through.

use crate::numeric::gamma;
use crate::{Aabb, Ray};
use glam::Vec3;

/// A sphere around a finite shape, for the quick reject.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BoundingSphere {
    pub center: Vec3,
    pub radius: f32,
}

impl BoundingSphere {
    /// The sphere through the corners of `b` (its half-diagonal), grown by a few
    /// ulps of its size and position; `None` for an infinite or empty box.
    pub fn around(b: &Aabb) -> Option<BoundingSphere> {
        if !b.is_finite() || b.is_empty() {
            return None;
        }
        let c = b.center();
        let r = (b.extent().as_dvec3() * 0.5).length() as f32;
        let pad = 4.0 * f32::EPSILON * (r + c.abs().max_element());
        Some(BoundingSphere { center: c, radius: r + pad })
    }

    /// False only if the ray's line certainly misses the sphere: its exact
    /// distance from the centre exceeds the radius. The perpendicular offset
    /// l = f − d·(f·d / d·d), f = o − c, is computed with an error ≤ γ(4)·|f|
    /// (RT Gems ch. 7's form, see `Sphere`), so the ray is rejected only when
    /// |l̂| > r + γ(8)·|f|, compared in squares with a further γ(4).
    /// `d` must be pre-scaled so that d·d neither overflows nor underflows.
    #[inline(always)]
    pub fn may_hit(&self, o: Vec3, d: Vec3) -> bool {
        let f = o - self.center;
        let a = d.length_squared();
        let l = f - d * (f.dot(d) / a);
        let l2 = l.length_squared();
        let reach = self.radius + gamma(8) * f.abs().max_element() * 1.8;
        // 1.8 > √3: |f| ≤ √3·max|fᵢ|.
        let reach2 = reach * reach * (1.0 + gamma(4));
        if l2.is_finite() && reach2.is_finite() {
            return !(l2 > reach2);
        }
        // Squares beyond the f32 range (origins ~1e19 radii away): in f64.
        let (f, d) = (f.as_dvec3(), d.as_dvec3());
        let l = f - d * (f.dot(d) / d.length_squared());
        let reach = reach as f64;
        !(l.length_squared() > reach * reach * (1.0 + gamma(4) as f64))
    }

    /// [`BoundingSphere::may_hit`] in f64 (for the f64 kernels: no f32 lane of
    /// theirs then meets leftover f64 bits, whose denormal patterns cost a
    /// microcode assist per operation). `d` pre-scaled as there; l is within
    /// ~6u₆₄·|f| of the exact offset, covered by the reach's 16u₆₄·|f|.
    #[inline(always)]
    pub fn may_hit_f64(&self, o: glam::DVec3, d: glam::DVec3) -> bool {
        let f = o - self.center.as_dvec3();
        let l = f - d * (f.dot(d) / d.length_squared());
        let reach = self.radius as f64 + 16.0 * (f64::EPSILON / 2.0) * 1.8 * f.abs().max_element();
        !(l.length_squared() > reach * reach)
    }

    /// [`BoundingSphere::may_hit`] for a ray, with its direction scaled by a power
    /// of two first (exact).
    #[inline]
    pub fn may_hit_ray(&self, ray: &Ray) -> bool {
        let s = crate::numeric::Real::pow2_recip(ray.dir.abs().max_element());
        self.may_hit(ray.origin, ray.dir * s)
    }
}
