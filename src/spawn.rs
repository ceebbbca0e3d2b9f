//! Secondary-ray origins that never re-hit the surface they leave: the point
//! is offset along the geometric normal by a bound on its own error, not by a
//! fixed epsilon (pbrt-v4's `OffsetRayOrigin`, Pharr, Jakob & Humphreys §6.8.6;
//! Wächter & Binder, Ray Tracing Gems ch. 6).
//!
//! Each shape states, through [`Shape::spawn_error`], a bound e on how far a
//! point near one of its hits may be from the surface, *plus* how far from the
//! surface a ray must start for the shape's own intersection routine to resolve
//! it (its error band for a ray starting there): a posteriori from the point
//! where the shape can (the implicit surfaces: |F̂| + F's rounding over |∇F|;
//! triangles: the f64 distance to their plane), else from the shape's stated
//! a priori bound. [`SurfacePoint::spawn_ray`] then starts the new ray at
//! p + 2e·n on the side the direction goes to, each coordinate rounded away
//! from the surface. The factor 2 covers the rounding of the normal (a few u)
//! and the curvature of the surface within e of p (e ≪ the radii of
//! curvature); `tests/spawn.rs` measures it.
//!
//! ```
//! use lancer::{Ray, Shape, Sphere, SurfacePoint, glam::Vec3};
//! let ball = Sphere::new(Vec3::new(1e4, 0.0, 0.0), 1.0).unwrap();
//! let ray = Ray::new(Vec3::new(1e4, 0.0, 10.0), -Vec3::Z);
//! let hit = ball.intersect(&ray).unwrap();
//! let sp = SurfacePoint::new(&ball, &ray, &hit);
//! // Reflected: leaves the sphere; refracted (straight on here): hits the far side.
//! assert!(ball.intersect(&sp.spawn_ray(Vec3::Z)).is_none());
//! let through = ball.intersect(&sp.spawn_ray(-Vec3::Z)).unwrap();
//! assert!((through.t - 2.0).abs() < 1e-3);
//! ```

use crate::numeric::gamma;
use crate::{Hit, Ray, Shape};
use glam::Vec3;

/// A point on a surface from which secondary rays start: the hit point, the
/// bound on its error that its shape states, and the geometric normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The hit point, `ray.at(hit.t)`.
    pub p: Vec3,
    /// The shape's [`Shape::spawn_error`] at `p` (or the fallback bound).
    pub error: f32,
    /// The unit geometric normal of the hit (either orientation works).
    pub normal: Vec3,
}

impl SurfacePoint {
    /// The surface point of `hit`, which `shape` returned for `ray`.
    ///
    /// Shapes that state no [`Shape::spawn_error`] get a conservative fallback,
    /// 64u·(|o| + |t·d|) in the max norm: the rounding of a hit point formed
    /// from the ray in a few dozen operations.
    pub fn new<S: Shape + ?Sized>(shape: &S, ray: &Ray, hit: &Hit) -> SurfacePoint {
        let p = ray.at(hit.t);
        let error = shape.spawn_error(p, hit).unwrap_or_else(|| {
            let scale = ray.origin.abs().max_element() + (ray.dir * hit.t).abs().max_element();
            gamma(64) * scale
        });
        SurfacePoint { p, error, normal: hit.normal }
    }

    /// The origin for a ray leaving in direction `dir` (any length):
    /// [`offset_ray_origin`].
    #[inline]
    pub fn spawn_origin(&self, dir: Vec3) -> Vec3 {
        offset_ray_origin(self.p, self.error, self.normal, dir)
    }

    /// A ray leaving the surface in direction `dir`, over (0, +∞).
    #[inline]
    pub fn spawn_ray(&self, dir: Vec3) -> Ray {
        Ray::new(self.spawn_origin(dir), dir)
    }

    /// A shadow ray toward `target` (a light's position): the segment from the
    /// offset origin to `target`, open at both ends (t in (0, 1)).
    #[inline]
    pub fn spawn_ray_to(&self, target: Vec3) -> Ray {
        let o = self.spawn_origin(target - self.p);
        Ray::segment(o, target)
    }
}

/// p moved by 2·`error` along ±`normal`, toward the side `dir` points to, each
/// coordinate then rounded one float further away from p (so that the rounding
/// of the sum never brings it back). `normal` must be unit; a direction in the
/// tangent plane (dir·n = 0) goes to the normal's side. Non-finite input gives
/// p unchanged.
///
/// ```
/// use lancer::{offset_ray_origin, glam::Vec3};
/// let p = Vec3::new(1.0, 2.0, 3.0);
/// let o = offset_ray_origin(p, 1e-6, Vec3::Z, Vec3::new(0.3, 0.0, -1.0));
/// assert!(o.z < 3.0 - 2e-6 && o.x == 1.0 && o.y == 2.0);
/// ```
#[inline]
pub fn offset_ray_origin(p: Vec3, error: f32, normal: Vec3, dir: Vec3) -> Vec3 {
    let d = 2.0 * error;
    if !(d.is_finite() && normal.is_finite() && dir.is_finite() && p.is_finite()) {
        return p;
    }
    let n = if dir.dot(normal) < 0.0 { -normal } else { normal };
    let offset = n * d;
    let mut o = p + offset;
    for i in 0..3 {
        if offset[i] > 0.0 {
            o[i] = o[i].next_up();
        } else if offset[i] < 0.0 {
            o[i] = o[i].next_down();
        }
    }
    o
}
