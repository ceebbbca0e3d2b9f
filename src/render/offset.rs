//! Secondary-ray origins: the hit point moved off the surface by a bound on its
//! rounding error, so that a reflected, refracted or shadow ray cannot hit the
//! surface it leaves (pbrt-v4's `OffsetRayOrigin`, Pharr, Jakob & Humphreys §6.8.6).
//!
//! TEMPORARY — the error bound here is the integrator's own, generic one. The
//! implicit-surfaces work (issue 3) gives every shape its own conservative bound and
//! a spawn-ray API; once that is on main, [`hit_error`] is replaced by it and this
//! file shrinks to the call. Until then the bound is deliberately generous (see
//! [`hit_error`]); there is no fixed epsilon anywhere.

use crate::numeric::{UNIT_ROUNDOFF, next_float_down, next_float_up};
use crate::{Aabb, Ray};
use glam::Vec3;

/// A bound on the error of the hit point `p` = fl(o + t·d) of `ray` on an object of
/// bounding box `bounds`, per coordinate.
///
/// Why this covers the kernel's shapes: the point's distance from the true surface
/// is at most the error of t times |d| plus the rounding of forming p (≤ γ(2)·(|o| +
/// |t·d|) per coordinate). The shapes' measured bounds are all relative to the
/// magnitudes involved: the sphere's is 8u·(|o − c| + r) (`Sphere`'s doc), the
/// triangle's and the planar shapes' are a few u times the vertex and origin
/// magnitudes. |o − c| + r ≤ |o| + (largest coordinate of the object's box)·√3 + r,
/// and r is at most the box's extent, so 16u·(|o| + |p| + 2·extent) bounds them all
/// with a factor ≥ 2 to spare. Infinite boxes (planes) contribute |p|, which bounds
/// the plane's offset at the hit.
#[inline]
pub fn hit_error(ray: &Ray, p: Vec3, bounds: &Aabb) -> Vec3 {
    let extent = if bounds.is_finite() { bounds.min.abs().max(bounds.max.abs()).max_element() } else { 0.0 };
    let scale = ray.origin.abs() + p.abs() + Vec3::splat(2.0 * extent);
    scale * (16.0 * UNIT_ROUNDOFF)
}

/// The origin of a ray leaving `p` (error bound `error`) in direction `dir`: `p`
/// moved along the geometric normal `ng` (either orientation) to the side `dir`
/// goes, by |ng|·error, then rounded away from the surface.
#[inline]
pub fn offset_origin(p: Vec3, error: Vec3, ng: Vec3, dir: Vec3) -> Vec3 {
    let d = ng.abs().dot(error);
    let mut offset = ng * d;
    if dir.dot(ng) < 0.0 {
        offset = -offset;
    }
    let mut po = p + offset;
    for k in 0..3 {
        if offset[k] > 0.0 {
            po[k] = next_float_up(po[k]);
        } else if offset[k] < 0.0 {
            po[k] = next_float_down(po[k]);
        }
    }
    po
}

/// A ray from `p` in direction `dir` over (0, ∞), offset off the surface.
#[inline]
pub fn spawn_ray(p: Vec3, error: Vec3, ng: Vec3, dir: Vec3) -> Ray {
    Ray::new(offset_origin(p, error, ng, dir), dir)
}

/// The shadow segment from `p` toward `target` over (0, 1), offset off the surface.
#[inline]
pub fn spawn_segment(p: Vec3, error: Vec3, ng: Vec3, target: Vec3) -> Ray {
    Ray::segment(offset_origin(p, error, ng, target - p), target)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Shape, Sphere};

    /// Rays leaving random hit points of spheres of many scales, from cameras near
    /// and far, never re-hit the sphere on the side they leave (reflected rays from
    /// the outside, rays continuing inward from the inside).
    #[test]
    fn spawned_rays_do_not_rehit_spheres() {
        let mut rng = crate::render::Pcg32::new(5, 5);
        let mut f = || rng.next_f32();
        let mut tested = 0;
        for _ in 0..20_000 {
            let scale = 10f32.powf(f() * 6.0 - 3.0);
            let center = Vec3::new(f() - 0.5, f() - 0.5, f() - 0.5) * scale * 100.0;
            let s = Sphere::new(center, scale).unwrap();
            let dist = scale * 10f32.powf(f() * 4.0);
            let dir = Vec3::new(f() - 0.5, f() - 0.5, f() - 0.5).normalize();
            let origin = center - dir * (dist + scale) + Vec3::new(f() - 0.5, f() - 0.5, f() - 0.5) * scale;
            let ray = Ray::new(origin, dir);
            let Some(h) = s.intersect(&ray) else { continue };
            tested += 1;
            let p = ray.at(h.t);
            let err = hit_error(&ray, p, &s.bounds());
            let out = crate::optics::reflect(dir, h.normal);
            assert!(!s.occluded(&spawn_ray(p, err, h.normal, out)), "reflected ray re-hit at scale {scale}");
            // Into the sphere: the next hit is the far side, 2r·cos α away, not the
            // entry point (skipping grazing chords shorter than r/50).
            if dir.dot(h.normal).abs() > 0.01 {
                let inward = spawn_ray(p, err, h.normal, dir);
                let h2 = s.intersect(&inward).expect("the far side");
                assert!((inward.at(h2.t) - p).length() > scale * 0.01, "re-hit the entry point at scale {scale}");
            }
        }
        assert!(tested > 5_000);
    }
}
