//! Shapes: one trait, one file per shape.
//!
//! Every shape answers the same four questions: its bounds, the closest hit in a
//! ray's open interval (t_min, t_max), whether *any* hit exists there (the shadow
//! ray's query, which may stop early), and the shading normal at a hit. The tests
//! hold every implementation to the same invariants (`tests/shape_invariants.rs`).

pub(crate) mod axial;
mod behind;
mod bounding_sphere;
mod box_clamp;
mod cone;
mod convex_polygon;
mod cylinder;
mod disk;
mod ellipsoid;
mod hyperboloid;
mod implicit;
mod mesh;
mod paraboloid;
mod plane;
mod polygon;
mod quadric;
mod sphere;
mod torus;
mod triangle;
mod triangle4;
#[cfg(target_arch = "x86_64")]
mod triangle8;

pub use cone::Cone;
pub use convex_polygon::{ConvexPolygon, PolygonError};
pub use cylinder::Cylinder;
pub use disk::Disk;
pub use ellipsoid::Ellipsoid;
pub use hyperboloid::{Hyperboloid, Sheets};
pub use implicit::{Implicit, normal_from_gradient};
pub use mesh::{MeshError, TriangleMesh};
pub use paraboloid::Paraboloid;
pub use plane::Plane;
pub use polygon::{FillRule, Polygon};
pub use quadric::Quadric;
pub use sphere::Sphere;
pub use torus::{QuarticSolver, Torus, TorusQuartic};
pub(crate) use triangle::Axes;
pub use triangle::{Triangle, WatertightRay};
pub(crate) use triangle4::{Coords4, Edges};

pub(crate) mod planar;

use crate::{Aabb, Hit, Ray};
use alloc::boxed::Box;
use alloc::sync::Arc;
use glam::Vec3;

/// A surface that rays can hit.
///
/// Contract, for every implementation:
/// - `intersect` returns the hit of smallest `t` with `ray.t_min < t < ray.t_max`, or
///   `None`; `t` is finite, `normal` is unit length, and `prim < primitive_count()`.
/// - `occluded(ray) == intersect(ray).is_some()`, but may stop at the first hit.
/// - An invalid ray ([`Ray::is_valid`]: NaN, infinite or zero direction, empty
///   interval) is a miss, never a panic or a NaN hit.
/// - `bounds` contains every point `intersect` can report (conservatively).
pub trait Shape {
    /// A box containing the whole surface (may be infinite, e.g. a plane).
    fn bounds(&self) -> Aabb;

    /// The closest hit in the ray's open interval.
    fn intersect(&self, ray: &Ray) -> Option<Hit>;

    /// Whether any hit lies in the ray's open interval.
    fn occluded(&self, ray: &Ray) -> bool {
        self.intersect(ray).is_some()
    }

    /// The unit shading normal at a hit this shape returned: the geometric normal
    /// unless the shape interpolates one (meshes with vertex normals).
    fn shading_normal(&self, hit: &Hit) -> Vec3 {
        hit.normal
    }

    /// How many primitive ids this shape uses (`Hit::prim` is below it).
    fn primitive_count(&self) -> u32 {
        1
    }

    /// How far a secondary ray leaving `hit` from `p` (the hit point as
    /// computed, `ray.at(hit.t)`) must start from `p` not to re-hit this
    /// surface: a bound on p's distance from the surface plus the error band
    /// of this shape's own intersection for a ray starting there. `None` if the
    /// shape states none ([`crate::SurfacePoint`] then falls back to a
    /// conservative bound). See [`crate::spawn`](crate::SurfacePoint).
    fn spawn_error(&self, p: Vec3, hit: &Hit) -> Option<f32> {
        let _ = (p, hit);
        None
    }
}

/// The error bound of a float result e computed in f64, rounded up to f32 (with
/// a relative margin for the f64 arithmetic that produced it); `None` if not
/// finite.
#[inline]
pub(crate) fn bound_f32(e: f64) -> Option<f32> {
    let e = (e * (1.0 + 1e-9)) as f32;
    e.is_finite().then(|| e.next_up())
}

/// [`Shape::spawn_error`] of an implicit surface: its a posteriori distance
/// bound at p ([`Implicit::distance_bound`]) plus the intersection's band.
#[inline]
pub(crate) fn implicit_spawn_error<S: Implicit + ?Sized>(s: &S, p: Vec3, band: f64) -> Option<f32> {
    bound_f32(s.distance_bound(p) as f64 + band)
}

macro_rules! forward_shape {
    ($($ptr:ty),*) => {$(
        impl<S: Shape + ?Sized> Shape for $ptr {
            #[inline]
            fn bounds(&self) -> Aabb { (**self).bounds() }
            #[inline]
            fn intersect(&self, ray: &Ray) -> Option<Hit> { (**self).intersect(ray) }
            #[inline]
            fn occluded(&self, ray: &Ray) -> bool { (**self).occluded(ray) }
            #[inline]
            fn shading_normal(&self, hit: &Hit) -> Vec3 { (**self).shading_normal(hit) }
            #[inline]
            fn primitive_count(&self) -> u32 { (**self).primitive_count() }
            #[inline]
            fn spawn_error(&self, p: Vec3, hit: &Hit) -> Option<f32> { (**self).spawn_error(p, hit) }
        }
    )*};
}

forward_shape!(&S, Box<S>, Arc<S>);
