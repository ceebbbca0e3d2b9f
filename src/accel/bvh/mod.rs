//! The bounding volume hierarchy: a binary tree of boxes built by the surface area
//! heuristic (MacDonald & Booth 1990; binned as in Wald 2007, or by a full sweep),
//! flattened depth-first (the left child follows its parent), and traversed
//! nearest-child-first with a small stack and the conservative slab test (Ize 2013).

mod build;
mod traverse;

pub(crate) use build::{LeafCost, build_binary_refs};

use super::prim_info::PrimInfo;
use super::stats::timed;
use super::{Accel, AccelStats, Primitives};
use crate::{Aabb, Hit, Ray};
use alloc::vec::Vec;

/// How the SAH split of each node is searched.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SahBuilder {
    /// Centroids binned into this many bins per axis (Wald 2007): O(N log N).
    Binned(u32),
    /// Every split between sorted centroids on every axis: the best SAH tree,
    /// O(N log² N).
    Sweep,
}

/// BVH build parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BvhConfig {
    /// The split search.
    pub builder: SahBuilder,
    /// A node with at most this many primitives may become a leaf (twice this
    /// in the 8-wide [`WideBvh`](crate::accel::WideBvh) on CPUs with AVX, which
    /// tests two blocks of four triangles at once).
    pub max_leaf: usize,
    /// Cost of visiting a node, relative to one primitive test (SAH's C_t).
    /// The wide BVH builds its binary tree with [`WIDE_NODE_SHARE`] of it,
    /// relative to one block of four triangles.
    pub traversal_cost: f32,
    /// Nodes this deep become leaves whatever their size (and bound the stack).
    pub max_depth: usize,
    /// Triangle pre-splitting (4-wide BVH over meshes only): at most this fraction
    /// of extra references, given to the triangles whose boxes most exceed their
    /// area (`wide_bvh/presplit.rs`); 0 turns it off.
    pub split_budget: f32,
    /// Children per node of the wide BVH over triangle meshes
    /// ([`WideBvh`](crate::accel::WideBvh)): 8, or 4 for any other value.
    pub width: usize,
}

impl Default for BvhConfig {
    fn default() -> Self {
        BvhConfig {
            builder: SahBuilder::Binned(16),
            max_leaf: 4,
            traversal_cost: 1.0,
            max_depth: MAX_DEPTH,
            split_budget: 7.0,
            width: 8,
        }
    }
}

/// The share of [`BvhConfig::traversal_cost`] that a binary node costs in the
/// SAH of the tree the wide BVH collapses: there a binary node has no test of
/// its own, its box being one lane of its wide parent's test, and about three
/// binary levels share one wide node. Measured (callgrind, docs/accel.md):
/// 0.2 against 1.0 takes 20–37% fewer instructions on `cornell_box` camera
/// and shadow rays (walls far apart are no longer kept in one leaf of four)
/// and 0–1% fewer on the other shared meshes; 0.33 is worse than both on
/// `cornell_box` camera rays.
pub const WIDE_NODE_SHARE: f32 = 0.2;

/// The deepest a BVH goes (and the traversal stack's size).
pub const MAX_DEPTH: usize = 64;

/// A node: 32 bytes, two per cache line.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
pub(crate) struct Node {
    pub min: [f32; 3],
    /// Interior: index of the right child (the left is the next node).
    /// Leaf: index of the first reference.
    pub offset: u32,
    pub max: [f32; 3],
    /// Leaf: reference count (> 0). Interior: 0.
    pub count: u32,
}

impl Node {
    #[inline(always)]
    pub fn aabb(&self) -> Aabb {
        Aabb { min: self.min.into(), max: self.max.into() }
    }
}

/// A BVH over any [`Primitives`].
#[derive(Clone, Debug)]
pub struct Bvh {
    pub(crate) nodes: Vec<Node>,
    /// Primitive numbers in leaf order.
    pub(crate) refs: Vec<u32>,
    /// Primitives with infinite bounds, tested by every ray.
    pub(crate) unbounded: Vec<u32>,
    stats: AccelStats,
}

impl<P: Primitives + ?Sized> Accel<P> for Bvh {
    type Config = BvhConfig;

    fn build(prims: &P, config: &BvhConfig) -> Bvh {
        let (mut bvh, secs) = timed(|| {
            let info = PrimInfo::new(prims);
            build::build(&info, config)
        });
        bvh.stats.build_seconds = secs;
        bvh.stats.primitives = prims.len();
        bvh
    }

    fn intersect(&self, prims: &P, ray: &Ray) -> Option<Hit> {
        traverse::intersect(self, prims, ray)
    }

    fn occluded(&self, prims: &P, ray: &Ray) -> bool {
        traverse::occluded(self, prims, ray)
    }

    fn stats(&self) -> AccelStats {
        self.stats
    }
}

impl Bvh {
    fn from_parts(nodes: Vec<Node>, refs: Vec<u32>, unbounded: Vec<u32>) -> Bvh {
        let mut stats = AccelStats {
            name: "bvh",
            nodes: nodes.len(),
            references: refs.len() + unbounded.len(),
            bytes: nodes.capacity() * core::mem::size_of::<Node>() + (refs.capacity() + unbounded.capacity()) * 4,
            ..AccelStats::default()
        };
        // Leaves, depth and the largest leaf by one walk.
        let mut stack = Vec::new();
        if !nodes.is_empty() {
            stack.push((0usize, 0usize));
        }
        while let Some((i, d)) = stack.pop() {
            let n = &nodes[i];
            if n.count > 0 {
                stats.leaves += 1;
                stats.depth = stats.depth.max(d);
                stats.max_leaf = stats.max_leaf.max(n.count as usize);
            } else {
                stack.push((i + 1, d + 1));
                stack.push((n.offset as usize, d + 1));
            }
        }
        Bvh { nodes, refs, unbounded, stats }
    }
}
