//! What every builder computes first: each primitive's box and centroid, and which
//! primitives are bounded, unbounded (tested by every ray) or never hit.

use super::Primitives;
use crate::Aabb;
use alloc::vec::Vec;
use glam::Vec3;

/// The build-time view of a primitive set.
pub(crate) struct PrimInfo {
    /// Box of every primitive (indexed by primitive number).
    pub bounds: Vec<Aabb>,
    /// Centre of every box (zero for the unbounded and empty ones).
    pub centroids: Vec<Vec3>,
    /// Primitives with a finite, non-empty box: what the structure is built over.
    pub bounded: Vec<u32>,
    /// Primitives with an infinite box (planes): every ray tests them.
    pub unbounded: Vec<u32>,
    /// The union of the bounded boxes.
    pub scene: Aabb,
}

impl PrimInfo {
    pub fn new<P: Primitives + ?Sized>(prims: &P) -> PrimInfo {
        let n = prims.len();
        let mut info = PrimInfo {
            bounds: Vec::with_capacity(n),
            centroids: Vec::with_capacity(n),
            bounded: Vec::with_capacity(n),
            unbounded: Vec::new(),
            scene: Aabb::EMPTY,
        };
        for i in 0..n {
            let b = prims.prim_bounds(i);
            // An empty (or NaN) box cannot be hit: leave the primitive out.
            let c = if b.is_empty() {
                Vec3::ZERO
            } else if b.is_finite() {
                info.bounded.push(i as u32);
                info.scene = info.scene.union(b);
                b.center()
            } else {
                info.unbounded.push(i as u32);
                Vec3::ZERO
            };
            info.bounds.push(b);
            info.centroids.push(c);
        }
        info
    }
}
