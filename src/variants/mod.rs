//! Deliberately weaker (or merely different) implementations of kernel routines,
//! kept for comparison: the accuracy harness (`lancer accuracy`) measures each of
//! them against the kernel's own routine and an f64 reference
//! ([`crate::reference`]), and a testkit can use them as implementations that a
//! verifier must catch.
//!
//! One file per routine; each has a `…Variant` enum whose `ALL` lists the
//! variants, the kernel's own form last, with a stable `name()` used in tables:
//!
//! | routine | variants | what differs |
//! |---|---|---|
//! | [`sphere`] | textbook, coefficient q-form, perpendicular + textbook roots, f64 offset (a candidate), kernel | how Δ, c₀ and the roots are formed |
//! | [`quadratic`] | textbook, q-form (plain Δ), q-form (one-FMA Δ), kernel | Δ without/with FMA, roots with/without cancellation |
//! | [`quadratic`] (discriminant alone) | plain, one FMA, Kahan | b² − 4ac with 0, 1, 2 fused operations |
//! | [`quadric`] | textbook and coefficient q-form on ten world-origin f32 coefficients (the kernel's own: [`crate::Quadric`], [`crate::Ellipsoid`]) | where the coefficients are formed |
//! | [`triangle`] | Möller–Trumbore edges excluded / included / FMA products, watertight | consistency at shared edges, product rounding |
//! | torus: [`QuarticSolver`] (run by [`crate::Torus::intersect_with`]) | Ferrari, bracketed on the expanded quartic, bracketed with the factored F's signs (kernel) | closed form vs bracketed roots; whose rounding decides the signs |
//!
//! "With FMA" means [`crate::float::mul_add`]: the hardware instruction when the
//! crate is compiled with the `fma` target feature (e.g. `-C target-cpu=native` on
//! a CPU that has it), else an exact-product `f64` emulation that rounds the same
//! way for the error-free transformations used here ([`crate::float::mul_add`]'s
//! documentation); the accuracy is the same, the speed is not.
//! [`MUL_ADD_BACKEND`] says which one a build uses.

pub mod quadratic;
pub mod quadric;
pub mod sphere;
pub mod triangle;

pub use crate::shape::QuarticSolver;
pub use quadratic::{DiscriminantVariant, QuadraticVariant};
pub use quadric::{QuadricVariant, TextbookQuadric};
pub use sphere::SphereVariant;
pub use triangle::{EdgeRule, TriangleVariant};

/// Which implementation [`crate::float::mul_add`] compiles to in this build:
/// `"hardware FMA"` or `"f64 emulation"`.
pub const MUL_ADD_BACKEND: &str =
    if cfg!(any(all(target_arch = "x86_64", target_feature = "fma"), all(target_arch = "aarch64", feature = "std"))) {
        "hardware FMA"
    } else {
        "f64 emulation"
    };
