//! The k-d tree: axis-aligned splitting planes chosen by the surface area heuristic,
//! built in O(N log N) after Wald & Havran, "On building fast kd-trees for ray
//! tracing, and on doing that in O(N log N)" (IEEE RT 2006), with perfect splits
//! (straddling triangles clipped to each child, Havran 2000), the empty-space bonus
//! and pbrt's depth cap; traversed front to back without recursion.
//!
//! - [`build`](self::build): the event sweep, the split, the termination rules.
//! - [`traverse`](self::traverse): the near/far interval traversal.
//!
//! ```
//! use lancer::accel::{Accel, KdTree, KdTreeConfig};
//! use lancer::procedural::icosphere;
//! use lancer::{Ray, glam::Vec3};
//! let mesh = icosphere(Vec3::ZERO, 1.0, 3);
//! let tree = KdTree::build(&mesh, &KdTreeConfig::default());
//! let hit = tree.intersect(&mesh, &Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z)).unwrap();
//! assert!((hit.t - 4.0).abs() < 0.05); // the facets lie just inside the unit sphere
//! assert!(<KdTree as Accel<lancer::TriangleMesh>>::stats(&tree).depth <= KdTreeConfig::default().depth_cap(mesh.triangle_count()));
//! ```

mod build;
mod traverse;

#[cfg(test)]
mod tests;

use super::stats::timed;
use super::{Accel, AccelStats, Primitives};
use crate::{Aabb, Hit, Ray};
use alloc::vec::Vec;

/// The deepest any k-d tree goes, whatever the configuration: the size of the
/// traversal stack (one entry per level), so it cannot overflow.
pub const MAX_DEPTH: usize = 64;

/// k-d tree build parameters.
///
/// The SAH cost of splitting a node V at a plane into V_L, V_R holding N_L, N_R
/// primitives (Wald & Havran 2006, eq. 3) is
/// λ · (K_T + K_I · (SA(V_L)·N_L + SA(V_R)·N_R) / SA(V)), against K_I · N for a
/// leaf, with λ = 1 − `empty_bonus` when one side is empty and 1 otherwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KdTreeConfig {
    /// K_T: the cost of one traversal step. Default 1.
    pub traversal_cost: f32,
    /// K_I: the cost of one primitive test. Default 1.5: a watertight triangle
    /// test costs more than an interior-node step (W&H's 15 : 20 is the same
    /// order). `KD_TUNE=1 cargo test --release --test accel_kdtree -- --ignored
    /// --nocapture` prints build time, memory and Mrays/s under other constants to
    /// re-tune from.
    pub intersection_cost: f32,
    /// The fraction of the cost waived when a split cuts off empty space. Default
    /// 0.2, i.e. λ = 0.8 on the whole cost, Wald & Havran's value (pbrt-v4 waives
    /// 0.5 of the intersection term only).
    pub empty_bonus: f32,
    /// A node with at most this many primitives becomes a leaf without a split
    /// search (pbrt's `maxPrims`). Larger nodes split while the SAH says a split
    /// pays, so leaves can be larger when no plane separates their primitives
    /// (identical triangles). Default 1.
    pub leaf_size: usize,
    /// Nodes this deep become leaves. `None` (the default): pbrt's rule
    /// round(8 + 1.3·⌊log₂ N⌋) ([`KdTreeConfig::depth_cap`]). Never more than
    /// 64 (`MAX_DEPTH`).
    pub max_depth: Option<usize>,
    /// The cap on reference duplication: the leaves hold at most this many
    /// references per bounded primitive. Each node passes its budget to its children
    /// in proportion to their reference counts and only splits that fit the budget
    /// are considered, so the cap holds for the whole tree by construction.
    /// Default 8: a bound against adversarial input (needles, overlapping long
    /// triangles), not a tuning knob; ordinary meshes stay well below it (`lancer
    /// bench` reports references per primitive).
    pub max_refs_per_prim: f32,
}

impl Default for KdTreeConfig {
    fn default() -> Self {
        KdTreeConfig {
            traversal_cost: 1.0,
            intersection_cost: 1.5,
            empty_bonus: 0.2,
            leaf_size: 1,
            max_depth: None,
            max_refs_per_prim: 8.0,
        }
    }
}

impl KdTreeConfig {
    /// The depth limit for `n` primitives: `max_depth`, or pbrt's
    /// round(8 + 1.3·⌊log₂ n⌋), at most 64 (`MAX_DEPTH`).
    pub fn depth_cap(&self, n: usize) -> usize {
        let rule = || {
            let log2 = if n == 0 { 0 } else { n.ilog2() };
            libm::roundf(8.0 + 1.3 * log2 as f32) as usize
        };
        self.max_depth.unwrap_or_else(rule).min(MAX_DEPTH)
    }
}

/// A k-d tree node: 8 bytes, as in pbrt.
///
/// `flags` low 2 bits: the split axis 0..2, or 3 for a leaf. Interior: `data` is the
/// split position's bits and `flags >> 2` the index of the child above the plane
/// (the child below is the next node). Leaf: `flags >> 2` is the primitive count;
/// `data` the primitive itself when there is one, else the first index into the
/// reference array.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C)]
pub(crate) struct Node {
    data: u32,
    flags: u32,
}

const LEAF: u32 = 3;

/// Node indices, leaf counts and primitive numbers must fit in 30 bits.
pub(crate) const MAX_INDEX: usize = (1 << 30) - 1;

impl Node {
    fn leaf(data: u32, count: usize) -> Node {
        debug_assert!(count <= MAX_INDEX);
        Node { data, flags: (count as u32) << 2 | LEAF }
    }

    fn interior(axis: usize, split: f32, above: usize) -> Node {
        debug_assert!(axis < 3 && above <= MAX_INDEX);
        Node { data: split.to_bits(), flags: (above as u32) << 2 | axis as u32 }
    }

    #[inline(always)]
    pub(crate) fn is_leaf(self) -> bool {
        self.flags & 3 == LEAF
    }

    /// The split axis (interior nodes).
    #[inline(always)]
    pub(crate) fn axis(self) -> usize {
        (self.flags & 3) as usize
    }

    /// The split position (interior nodes).
    #[inline(always)]
    pub(crate) fn split(self) -> f32 {
        f32::from_bits(self.data)
    }

    /// The child above the plane (interior nodes).
    #[inline(always)]
    pub(crate) fn above(self) -> usize {
        (self.flags >> 2) as usize
    }

    /// The primitive count (leaves).
    #[inline(always)]
    pub(crate) fn count(self) -> usize {
        (self.flags >> 2) as usize
    }
}

/// A k-d tree over any [`Primitives`].
#[derive(Clone, Debug)]
pub struct KdTree {
    /// Depth-first: the child below a node's plane follows the node.
    pub(crate) nodes: Vec<Node>,
    /// The reference lists of leaves with two or more primitives.
    pub(crate) refs: Vec<u32>,
    /// Primitives with infinite bounds, tested by every ray.
    pub(crate) unbounded: Vec<u32>,
    /// The root voxel: the union of the bounded primitives' boxes.
    pub(crate) bounds: Aabb,
    stats: AccelStats,
}

impl<P: Primitives + ?Sized> Accel<P> for KdTree {
    type Config = KdTreeConfig;

    fn build(prims: &P, config: &KdTreeConfig) -> KdTree {
        let (mut tree, secs) = timed(|| build::build(prims, config));
        tree.stats.build_seconds = secs;
        tree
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

impl KdTree {
    /// The references of a leaf.
    #[inline(always)]
    pub(crate) fn leaf_refs<'a>(&'a self, n: &'a Node) -> &'a [u32] {
        let c = n.count();
        if c == 1 { core::slice::from_ref(&n.data) } else { &self.refs[n.data as usize..n.data as usize + c] }
    }

    fn from_parts(nodes: Vec<Node>, refs: Vec<u32>, unbounded: Vec<u32>, bounds: Aabb, primitives: usize) -> KdTree {
        let mut tree = KdTree { nodes, refs, unbounded, bounds, stats: AccelStats::default() };
        let mut stats = AccelStats {
            name: "kdtree",
            nodes: tree.nodes.len(),
            references: tree.unbounded.len(),
            primitives,
            bytes: tree.nodes.capacity() * core::mem::size_of::<Node>()
                + (tree.refs.capacity() + tree.unbounded.capacity()) * 4,
            ..AccelStats::default()
        };
        // Leaves (empty ones included), depth, references and the largest leaf by one
        // walk; the stack holds one entry per level.
        let mut stack = Vec::new();
        if !tree.nodes.is_empty() {
            stack.push((0usize, 0usize));
        }
        while let Some((i, d)) = stack.pop() {
            let n = tree.nodes[i];
            if n.is_leaf() {
                stats.leaves += 1;
                stats.depth = stats.depth.max(d);
                stats.references += n.count();
                stats.max_leaf = stats.max_leaf.max(n.count());
            } else {
                stack.push((i + 1, d + 1));
                stack.push((n.above(), d + 1));
            }
        }
        tree.stats = stats;
        tree
    }
}
