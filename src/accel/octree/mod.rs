//! The octree: the scene box split at its centre into 8 children, recursively,
//! each primitive referenced in every child its clipped box overlaps, traversed
//! front to back.
//!
//! - **Build** (breadth first, so a reference budget is spent on the shallow levels
//!   first): a node becomes a leaf when it holds at most
//!   [`OctreeConfig::max_leaf`] references, at [`OctreeConfig::max_depth`], when
//!   splitting would multiply its references by more than
//!   [`OctreeConfig::max_split_growth`], when a child would keep all of them (no
//!   progress: identical or coincident primitives), or when the tree's references
//!   would pass [`OctreeConfig::max_refs_per_prim`]·N. So 10⁵ identical triangles or
//!   10⁴ long needles cost bounded memory: the duplication caps stop the splits that
//!   only copy references. Straddling triangles are clipped to each child
//!   ([`Primitives::clipped_bounds`]), so they follow the surface, not their boxes.
//!   An axis whose extent can no longer be halved (a flat scene, or a node at the
//!   f32 resolution) is not split: its high children stay empty.
//! - **Nodes**: 8 bytes each, the 8 children of a node contiguous; boxes are not
//!   stored but recomputed from the parent's by the same halving as the build.
//! - **Traversal**: the children of a node that pass the conservative slab test
//!   (Ize 2013) are visited in the order the ray enters them (sorted by entry t,
//!   pushed far first), so leaves come front to back. A hit found in a leaf may lie
//!   beyond that leaf (a primitive referenced in several); it is kept as the best so
//!   far, and the search goes on into every node whose entry is not beyond it,
//!   which is exactly the "hit must lie in this node's interval" rule.

mod build;
mod traverse;

use super::prim_info::PrimInfo;
use super::stats::timed;
use super::{Accel, AccelStats, Primitives};
use crate::{Aabb, Hit, Ray};
use alloc::vec::Vec;
use glam::Vec3;

/// The deepest an octree goes (bounds the traversal stack).
pub const MAX_DEPTH: usize = 20;

/// Octree build parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OctreeConfig {
    /// Nodes this deep become leaves (clamped to [`MAX_DEPTH`]).
    pub max_depth: usize,
    /// A node with at most this many references becomes a leaf.
    pub max_leaf: usize,
    /// A node is split only if its children together hold at most this many times
    /// its references (a line crosses at most 4 of the 8 octants: 4 lets long thin
    /// primitives be separated, the total budget still bounds them).
    pub max_split_growth: f32,
    /// The whole tree holds at most `max_refs_per_prim · N + 64` references.
    pub max_refs_per_prim: f32,
}

impl Default for OctreeConfig {
    fn default() -> Self {
        OctreeConfig { max_depth: 16, max_leaf: 8, max_split_growth: 4.0, max_refs_per_prim: 8.0 }
    }
}

/// A node: a leaf's reference range, or an interior node's first child.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Node {
    /// Leaf: first reference. Interior: index of child 0 (children 0..8 follow).
    pub first: u32,
    /// Leaf: reference count (0 for an empty child). Interior: [`INTERIOR`].
    pub count: u32,
}

/// The `count` of an interior node.
pub(crate) const INTERIOR: u32 = u32::MAX;

impl Node {
    #[inline(always)]
    pub fn is_interior(&self) -> bool {
        self.count == INTERIOR
    }
}

/// Where a node is split: its centre, and which axes can be halved (a zero or
/// f32-indivisible extent cannot). Child `k` takes the high half of axis `a` when
/// bit `a` of `k` is set; children with a bit set on an unsplit axis are empty.
#[inline(always)]
pub(crate) fn split(b: &Aabb) -> (Vec3, [bool; 3]) {
    let mid = b.min * 0.5 + b.max * 0.5;
    let can = [0, 1, 2].map(|a| b.min[a] < mid[a] && mid[a] < b.max[a]);
    (mid, can)
}

/// The box of child `k` of a node with box `b` split at `mid` on the axes `can`.
#[inline(always)]
pub(crate) fn child_box(b: &Aabb, mid: Vec3, can: [bool; 3], k: usize) -> Aabb {
    let mut c = *b;
    for a in 0..3 {
        if can[a] {
            if k & (1 << a) != 0 {
                c.min[a] = mid[a];
            } else {
                c.max[a] = mid[a];
            }
        }
    }
    c
}

/// Whether child `k` exists on the axes `can` (no high half of an unsplit axis).
#[inline(always)]
pub(crate) fn child_exists(can: [bool; 3], k: usize) -> bool {
    (0..3).all(|a| can[a] || k & (1 << a) == 0)
}

/// An octree over any [`Primitives`].
///
/// ```
/// use lancer::accel::{Accel, Octree, OctreeConfig};
/// use lancer::procedural::icosphere;
/// use lancer::{Ray, glam::Vec3};
/// let mesh = icosphere(Vec3::ZERO, 1.0, 3);
/// let tree = Octree::build(&mesh, &OctreeConfig::default());
/// let hit = tree.intersect(&mesh, &Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z)).unwrap();
/// assert!((hit.t - 4.0).abs() < 0.05);
/// assert!(Accel::<lancer::TriangleMesh>::stats(&tree).depth >= 2);
/// ```
#[derive(Clone, Debug)]
pub struct Octree {
    /// The root box (empty when nothing is bounded).
    bounds: Aabb,
    /// Root first; empty when nothing is bounded.
    nodes: Vec<Node>,
    /// Primitive numbers, leaf after leaf.
    refs: Vec<u32>,
    /// Primitives with infinite bounds, tested by every ray.
    unbounded: Vec<u32>,
    stats: AccelStats,
}

/// One leaf met by a ray (see [`Octree::leaves_along`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeafVisit {
    /// The leaf's box.
    pub bounds: Aabb,
    /// The ray's conservative interval in it, clipped to the ray's.
    pub t_enter: f32,
    /// See `t_enter`.
    pub t_exit: f32,
    /// Its references.
    pub count: usize,
}

impl<P: Primitives + ?Sized> Accel<P> for Octree {
    type Config = OctreeConfig;

    fn build(prims: &P, config: &OctreeConfig) -> Octree {
        let (mut tree, secs) = timed(|| {
            let info = PrimInfo::new(prims);
            build::build(prims, &info, config)
        });
        tree.stats.build_seconds = secs;
        tree.stats.primitives = prims.len();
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

impl Octree {
    fn from_parts(bounds: Aabb, nodes: Vec<Node>, refs: Vec<u32>, unbounded: Vec<u32>) -> Octree {
        let mut stats = AccelStats {
            name: "octree",
            nodes: nodes.len(),
            references: refs.len() + unbounded.len(),
            bytes: nodes.capacity() * core::mem::size_of::<Node>() + (refs.capacity() + unbounded.capacity()) * 4,
            ..AccelStats::default()
        };
        // Non-empty leaves, their depth and size, by one walk.
        let mut stack = Vec::new();
        if !nodes.is_empty() {
            stack.push((0usize, 0usize));
        }
        while let Some((i, d)) = stack.pop() {
            let n = nodes[i];
            if n.is_interior() {
                stack.extend((0..8).map(|k| (n.first as usize + k, d + 1)));
            } else if n.count > 0 {
                stats.leaves += 1;
                stats.depth = stats.depth.max(d);
                stats.max_leaf = stats.max_leaf.max(n.count as usize);
            }
        }
        Octree { bounds, nodes, refs, unbounded, stats }
    }

    /// The root box (empty when no primitive is bounded).
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The primitives with infinite bounds, which every ray tests.
    pub fn unbounded(&self) -> &[u32] {
        &self.unbounded
    }

    /// Every non-empty leaf: its box, its depth (root = 0) and its references
    /// (depth-first, children in order): the diagnostic view of the build.
    pub fn leaves(&self) -> Vec<(Aabb, usize, &[u32])> {
        let mut out = Vec::new();
        let mut stack = Vec::new();
        if !self.nodes.is_empty() {
            stack.push((0usize, self.bounds, 0usize));
        }
        while let Some((i, b, d)) = stack.pop() {
            let n = self.nodes[i];
            if n.is_interior() {
                let (mid, can) = split(&b);
                for k in (0..8).rev().filter(|&k| child_exists(can, k)) {
                    stack.push((n.first as usize + k, child_box(&b, mid, can, k), d + 1));
                }
            } else if n.count > 0 {
                out.push((b, d, self.leaf_refs(n)));
            }
        }
        out
    }

    /// The non-empty leaves the closest-hit search enters for `ray` when nothing is
    /// hit, in visiting order: the diagnostic view of the traversal.
    pub fn leaves_along(&self, ray: &Ray) -> Vec<LeafVisit> {
        let mut out = Vec::new();
        if ray.is_valid() {
            traverse::walk(self, ray, ray.t_max, |bounds, t_enter, t_exit, refs| {
                out.push(LeafVisit { bounds, t_enter, t_exit, count: refs.len() });
                Some(ray.t_max)
            });
        }
        out
    }

    #[inline(always)]
    fn leaf_refs(&self, n: Node) -> &[u32] {
        &self.refs[n.first as usize..(n.first + n.count) as usize]
    }
}
