//! # lancer — a ray-tracing geometry kernel
//!
//! The routines a ray tracer stands on, each with its error stated and tested:
//! camera rays as the classic lecture defines them, robust ray–shape intersection
//! (the watertight triangle test, stable sphere and quadratic forms, a conservative
//! slab test), reflection and refraction, transforms and instances.
//!
//! `#![no_std]` + `alloc` unless the `std` feature (on by default) is enabled; the
//! `scene` feature (default) adds the TOML scene-file loader, the `parallel`
//! feature (default, std) builds the BVHs on rayon's threads, giving the same
//! tree as one thread.
//!
//! ```
//! use lancer::{Camera, Ray, Shape, Sphere, glam::Vec3};
//! let cam = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 45.0, 8, 8).unwrap();
//! let ball = Sphere::new(Vec3::ZERO, 1.0).unwrap();
//! let hit = ball.intersect(&cam.ray(4, 4)).expect("the centre pixel sees the sphere");
//! assert!(hit.t > 3.0 && hit.t < 3.1); // off-centre: a little beyond 3
//! ```

#![no_std]
#![warn(missing_docs)]
// `!(x >= 0.0)` is the deliberate NaN-rejecting idiom of numeric code.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

extern crate alloc;
#[cfg(feature = "std")]
extern crate std;

pub use glam;

pub mod accel;
pub mod float;
pub mod io;
pub mod numeric;
pub mod optics;
pub mod procedural;
pub mod reference;
pub mod render;
pub mod scene;
#[cfg(feature = "testkit")]
pub mod testkit;
pub mod variants;

mod aabb;
mod basis;
mod camera;
mod hit;
mod instance;
mod ray;
mod shape;
mod spawn;
mod transform;

pub use aabb::{Aabb, SlabRay};
pub use basis::orthonormal_basis;
pub use camera::{Camera, CameraError};
pub use hit::Hit;
pub use instance::Instance;
pub use ray::Ray;
pub use shape::{
    Cone, ConvexPolygon, Cylinder, Disk, Ellipsoid, FillRule, Hyperboloid, Implicit, MeshError, Paraboloid, Plane,
    Polygon, PolygonError, Quadric, QuarticSolver, Shape, Sheets, Sphere, Torus, TorusQuartic, Triangle, TriangleMesh,
    WatertightRay, normal_from_gradient,
};
pub use spawn::{SurfacePoint, offset_ray_origin};
pub use transform::Transform;
