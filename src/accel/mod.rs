//! Acceleration structures: one trait, one module per structure.
//!
//! An accelerator is built over a [`Primitives`] set (a triangle mesh, a list of
//! shapes, a scene of instances) and answers the two queries of a ray tracer:
//! the closest hit ([`Accel::intersect`]) and any hit in the interval
//! ([`Accel::occluded`], the shadow ray's query, which stops at the first hit).
//! Every structure returns the same answers as [`BruteForce`] — the differential
//! tests in `tests/accel_differential.rs` hold them to it.

mod any;
mod brute;
mod bsp;
mod bvh;
mod clip;
pub mod counters;
mod grid;
mod in_order;
mod kdtree;
mod mailbox;
mod octree;
mod prim_info;
mod primitives;
mod stats;
#[cfg(test)]
mod test_rng;
mod wide_bvh;

pub use any::{AUTO_BRUTE_MAX, AccelKind, AnyAccel};
pub use brute::BruteForce;
pub use bsp::{Bsp, BspConfig, BspNaive};
pub use bvh::{Bvh, BvhConfig, SahBuilder, WIDE_NODE_SHARE};
pub use grid::{Grid, GridConfig};
pub use kdtree::{KdTree, KdTreeConfig};
pub use octree::{LeafVisit, MAX_DEPTH as OCTREE_MAX_DEPTH, Octree, OctreeConfig};
pub use primitives::{Primitives, ShapeList};
pub use stats::AccelStats;
pub use wide_bvh::WideBvh;

use crate::{Hit, Ray};

/// An acceleration structure over a primitive set `P`.
///
/// The structure does not own the primitives: every query borrows them, so one
/// mesh can be accelerated once and instanced many times
/// ([`Accelerated`] bundles the two when ownership is simpler).
pub trait Accel<P: Primitives + ?Sized>: Sized {
    /// The build parameters (depth caps, leaf sizes, SAH costs, ...).
    type Config: Default + Clone;

    /// Builds the structure. Never fails: primitives with empty bounds are never
    /// hit and are left out; primitives with infinite bounds (planes) are tested by
    /// every ray. Builders cap their depth and their reference duplication, so
    /// adversarial input costs bounded time and memory.
    fn build(prims: &P, config: &Self::Config) -> Self;

    /// The closest hit in the ray's open interval (t_min, t_max), as
    /// [`Shape::intersect`](crate::Shape::intersect) defines it.
    fn intersect(&self, prims: &P, ray: &Ray) -> Option<Hit>;

    /// Whether any primitive is hit in the open interval; may stop at the first.
    fn occluded(&self, prims: &P, ray: &Ray) -> bool;

    /// Size and shape of the structure.
    fn stats(&self) -> AccelStats;
}

/// A primitive set with its accelerator: a [`Shape`](crate::Shape) again, so that
/// accelerated meshes and scenes nest (an accelerated mesh inside an instance inside
/// an accelerated scene: the two-level structure).
#[derive(Clone, Debug)]
pub struct Accelerated<P, A> {
    prims: P,
    accel: A,
}

impl<P: Primitives, A: Accel<P>> Accelerated<P, A> {
    /// Builds `A` over `prims` with the default configuration.
    pub fn new(prims: P) -> Self {
        Self::with_config(prims, &A::Config::default())
    }

    /// Builds `A` over `prims`.
    pub fn with_config(prims: P, config: &A::Config) -> Self {
        let accel = A::build(&prims, config);
        Accelerated { prims, accel }
    }

    /// The primitives.
    pub fn primitives(&self) -> &P {
        &self.prims
    }

    /// The accelerator.
    pub fn accel(&self) -> &A {
        &self.accel
    }
}

impl<P: Primitives, A: Accel<P>> crate::Shape for Accelerated<P, A> {
    fn bounds(&self) -> crate::Aabb {
        self.prims.total_bounds()
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        self.accel.intersect(&self.prims, ray)
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.accel.occluded(&self.prims, ray)
    }

    fn shading_normal(&self, hit: &Hit) -> glam::Vec3 {
        self.prims.prim_shading_normal(hit)
    }

    fn primitive_count(&self) -> u32 {
        self.prims.primitive_ids()
    }
}
