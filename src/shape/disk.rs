//! The disk: a plane hit inside a radius.

use super::Shape;
use super::planar::{planar_spawn_error, ray_plane_t, t_in_box};
use crate::float::atan2;
use crate::{Aabb, Hit, Ray};
use glam::Vec3;

/// The disk of `radius` around `center` in the plane of unit `normal`.
///
/// Surface parameters (pbrt's): `u` = distance from the centre / radius in [0, 1],
/// `v` = angle around the normal / 2π in [0, 1), measured from the tangent of
/// [`crate::orthonormal_basis`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disk {
    center: Vec3,
    normal: Vec3,
    radius: f32,
}

impl Disk {
    /// `None` unless the normal is non-zero, the radius positive and all finite.
    pub fn new(center: Vec3, normal: Vec3, radius: f32) -> Option<Disk> {
        // In f64, as for `Plane::new`: tiny or huge normals normalise exactly.
        let normal = normal.as_dvec3().try_normalize()?.as_vec3();
        (center.is_finite() && radius.is_finite() && radius > 0.0).then_some(Disk { center, normal, radius })
    }

    /// Half the disk's extent along each axis: r·|n × e_a|/|n| = r·√((n_b² + n_c²)/|n|²),
    /// in f64. Not r·√(1 − n_a²): where n_a rounds to 1 (n = (0, 2.4·10⁻⁴, 1)
    /// as stored) that cancels to 0 and gave a flat box although the disk is
    /// tilted: hits 12 to 77 box tolerances outside it (`shapes` fuzz target).
    fn half_extent(&self) -> Vec3 {
        let n = self.normal.as_dvec3();
        let n2 = n * n;
        let len2 = n2.x + n2.y + n2.z;
        let e = glam::DVec3::new(n2.y + n2.z, n2.z + n2.x, n2.x + n2.y) / len2;
        (glam::DVec3::new(crate::float::sqrt_f64(e.x), crate::float::sqrt_f64(e.y), crate::float::sqrt_f64(e.z))
            * self.radius as f64)
            .as_vec3()
    }

    fn hit_t(&self, ray: &Ray) -> Option<(f32, Vec3)> {
        let t = ray_plane_t(ray, self.center, self.normal)?;
        let rel = ray.at(t) - self.center;
        // Project out the normal component left by rounding before the radius test.
        let rel = rel - self.normal * rel.dot(self.normal);
        // Squares in f64: in f32, r² overflows for r above ~1.8e19 (every plane hit
        // would count) and is subnormal below ~1e-19.
        let r = self.radius as f64;
        // Not `>`: a NaN (a plane point beyond f32, 0·∞ in the projection) misses.
        if !(rel.as_dvec3().length_squared() <= r * r) {
            return None;
        }
        // Clamped into the disk's box, as the polygons' t (`t_in_box`): the f32
        // plane point rounds by u·|o + t·d|, or by a whole subnormal step for a
        // disk of radius 10⁻⁴⁵, whose rim it then met though the ray passes
        // beside the disk (fuzzed: 2.3·10⁶ box tolerances outside).
        Some((t_in_box(ray, t, &self.bounds())?, rel))
    }
}

impl Shape for Disk {
    fn spawn_error(&self, p: Vec3, _hit: &Hit) -> Option<f32> {
        planar_spawn_error(self.center, self.normal, p)
    }

    fn bounds(&self) -> Aabb {
        // Pad by a few ulps of the extent so that rounded hit points stay inside.
        let h = self.half_extent() * (1.0 + 4.0 * f32::EPSILON) + self.center.abs() * (4.0 * f32::EPSILON);
        Aabb { min: self.center - h, max: self.center + h }
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let (t, rel) = self.hit_t(ray)?;
        let (tan, bit) = crate::orthonormal_basis(self.normal);
        let mut phi = atan2(rel.dot(bit), rel.dot(tan));
        if phi < 0.0 {
            phi += core::f32::consts::TAU;
        }
        let u = (rel.length() / self.radius).min(1.0);
        Some(Hit {
            t,
            prim: 0,
            u,
            v: (phi / core::f32::consts::TAU).min(1.0 - f32::EPSILON / 2.0),
            normal: self.normal,
        })
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.hit_t(ray).is_some()
    }
}
