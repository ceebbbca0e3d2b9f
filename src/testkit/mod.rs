//! lancer as a test suite for *other* kernels (feature `testkit`, needs `std`):
//! the proptest strategies, stress-ray generators, f64 references and invariant
//! checkers that lancer's own tests use, taking your implementation through
//! lancer's traits or a closure.
//!
//! Every checker returns a [`Report`]: cases run, cases scored (the reference could
//! decide them), failures by kind, the t error in ulps where measured, and the worst
//! failing case with its inputs. [`Report::assert_passed`] is the one line a
//! property test needs.
//!
//! | checker | what it holds a kernel to |
//! |---|---|
//! | [`check_triangle_intersector`] | hit/miss, t and barycentrics of one triangle vs [`reference::triangle`](crate::reference::triangle), outside the f32 blur of its edges |
//! | [`check_watertight`] | no leak through shared edges or vertices of a closed mesh (rays aimed at them, [`ClosedMesh::aimed_rays`]) |
//! | [`check_accel_against_brute`] | an acceleration structure = brute force over the same primitive tests (ties aside) |
//! | [`check_sphere_intersector`] | sphere hit/miss and t vs [`reference::sphere`](crate::reference::sphere), far from the sphere too |
//! | [`check_refraction`] | Snell, unit length, coplanarity, far side, total internal reflection |
//!
//! Strategies are in [`strategies`]; [`suite`] generates the adversarial ray sets
//! with reference answers that `lancer verify` runs against any engine.
//!
//! # Example: a naive Möller–Trumbore leaks
//!
//! The textbook test, in f32 with edges excluded, computes each triangle's
//! barycentrics from its own edge vectors, so the two triangles of a shared edge
//! round it differently and a ray through the edge can miss both:
//!
//! ```
//! use lancer::procedural::icosphere;
//! use lancer::testkit::check_watertight;
//! use lancer::{Ray, Shape, glam::Vec3};
//!
//! fn naive_mt(v0: Vec3, v1: Vec3, v2: Vec3, r: &Ray) -> Option<f32> {
//!     let (e1, e2) = (v1 - v0, v2 - v0);
//!     let p = r.dir.cross(e2);
//!     let inv = 1.0 / e1.dot(p);
//!     let s = r.origin - v0;
//!     let (u, q) = (s.dot(p) * inv, s.cross(e1));
//!     let v = r.dir.dot(q) * inv;
//!     let t = e2.dot(q) * inv;
//!     (u > 0.0 && v > 0.0 && u + v < 1.0 && r.contains(t)).then_some(t)
//! }
//!
//! let mesh = icosphere(Vec3::new(0.3, -0.2, 0.1), 1.0, 2);
//! let closest = |r: &Ray| {
//!     (0..mesh.triangle_count())
//!         .filter_map(|i| { let [a, b, c] = mesh.triangle(i); naive_mt(a, b, c, r) })
//!         .min_by(f32::total_cmp)
//! };
//! let naive = check_watertight(&mesh, 500, 1, closest).unwrap();
//! assert!(naive.count("leak") > 0, "{naive}");
//! println!("{naive}"); // ... failures (leak N); worst: leak ...: edge ray at ...
//!
//! // lancer's watertight test, same rays: none.
//! check_watertight(&mesh, 500, 1, |r| mesh.intersect(r).map(|h| h.t)).unwrap().assert_passed();
//! ```

mod check_accel;
mod check_refraction;
mod check_sphere;
mod check_triangle;
mod check_watertight;
mod closed;
mod mesh_reference;
mod report;
mod rng;
pub mod strategies;
pub mod suite;

pub use check_accel::{check_accel_against_brute, check_intersector_against_brute};
pub use check_refraction::{RefractionCase, check_refraction};
pub use check_sphere::check_sphere_intersector;
pub use check_triangle::check_triangle_intersector;
pub use check_watertight::check_watertight;
pub use closed::{Aim, AimedRay, ClosedMesh};
pub use mesh_reference::{ClosestReference, MeshReference, Patch};
pub use report::{Failure, Report, percentile};
pub use rng::Rng;
