//! The infinite plane.

use super::Shape;
use super::planar::{planar_spawn_error, ray_plane_t};
use crate::{Aabb, Hit, Ray, orthonormal_basis};
use glam::Vec3;

/// The plane through `point` with unit normal `normal`.
///
/// Surface parameters: `(u, v)` are the coordinates of the hit point in the plane's
/// tangent frame ([`orthonormal_basis`] of the normal) relative to `point`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    point: Vec3,
    normal: Vec3,
    tangent: Vec3,
    bitangent: Vec3,
}

impl Plane {
    /// The plane through `point` with normal `normal` (normalised here). `None` if
    /// the normal is zero or anything is not finite.
    ///
    /// ```
    /// use lancer::{Plane, Ray, Shape, glam::Vec3};
    /// let floor = Plane::new(Vec3::ZERO, Vec3::Y).unwrap();
    /// let hit = floor.intersect(&Ray::new(Vec3::new(0.0, 2.0, 0.0), -Vec3::Y)).unwrap();
    /// assert_eq!(hit.t, 2.0);
    /// ```
    pub fn new(point: Vec3, normal: Vec3) -> Option<Plane> {
        // In f64: the f32 squared length of a tiny normal is subnormal (too few
        // bits to normalise by), of a huge one infinite.
        let normal = normal.as_dvec3().try_normalize()?.as_vec3();
        if !point.is_finite() {
            return None;
        }
        let (tangent, bitangent) = orthonormal_basis(normal);
        Some(Plane { point, normal, tangent, bitangent })
    }

    /// A point of the plane.
    pub fn point(&self) -> Vec3 {
        self.point
    }

    /// The unit normal.
    pub fn normal(&self) -> Vec3 {
        self.normal
    }

    /// The hit's t and its point relative to `point`; a miss when that point is
    /// beyond the f32 range (an unbounded plane can be hit there, with a finite t,
    /// by rays from near f32::MAX), which would give NaN surface parameters.
    fn hit(&self, ray: &Ray) -> Option<(f32, Vec3)> {
        let t = ray_plane_t(ray, self.point, self.normal)?;
        let rel = ray.at(t) - self.point;
        rel.is_finite().then_some((t, rel))
    }
}

impl Shape for Plane {
    fn spawn_error(&self, p: Vec3, _hit: &Hit) -> Option<f32> {
        planar_spawn_error(self.point, self.normal, p)
    }

    fn bounds(&self) -> Aabb {
        // Axis-aligned planes have a flat box; all others fill space. Aligned
        // means the other two components are 0: a normal tilted by up to ~2⁻¹²
        // still has a component that rounds to exactly ±1 (found by the `shapes`
        // fuzz target: a flat box around a tilted plane, hits far outside it).
        let mut b = Aabb::INFINITE;
        for axis in 0..3 {
            let aligned = (0..3).all(|k| k == axis || self.normal[k] == 0.0);
            if aligned {
                b.min[axis] = self.point[axis];
                b.max[axis] = self.point[axis];
            }
        }
        b
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let (t, rel) = self.hit(ray)?;
        Some(Hit { t, prim: 0, u: rel.dot(self.tangent), v: rel.dot(self.bitangent), normal: self.normal })
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.hit(ray).is_some()
    }
}
