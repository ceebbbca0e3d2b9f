//! The lecture's BSP tree: binary space partitioning by **arbitrary planes** taken
//! from the primitives themselves (Fuchs, Kedem & Naylor 1980's autopartition;
//! each triangle's supporting plane, axis-aligned planes through the box faces of
//! primitives that are not planar), chosen among a random sample by a surface-area
//! cost over the nodes' convex cells; primitives straddling a plane are referenced
//! on both sides, never split; built once.
//!
//! The traversal visits the near child first — the side of the plane the ray
//! origin lies on — and **clips the ray's interval per node**: the lecture's
//! pseudo-code returns the first hit found in the near child even when it lies
//! beyond the splitting plane, where a far-side primitive can be closer. That
//! naive traversal is kept, documented and tested as [`BspNaive`] so the bug it
//! has stays demonstrable (it is not an [`AccelKind`](super::AccelKind)).
//!
//! ```
//! use lancer::accel::{Accel, Bsp, BspConfig, BruteForce};
//! use lancer::procedural::icosphere;
//! use lancer::{Ray, glam::Vec3};
//!
//! let mesh = icosphere(Vec3::ZERO, 1.0, 3);
//! let bsp = Bsp::build(&mesh, &BspConfig::default());
//! let ray = Ray::new(Vec3::new(0.1, 0.2, 5.0), -Vec3::Z);
//! let hit = bsp.intersect(&mesh, &ray).unwrap();
//! assert_eq!(Some(hit.t), BruteForce::build(&mesh, &()).intersect(&mesh, &ray).map(|h| h.t));
//! assert!(Accel::<lancer::TriangleMesh>::stats(&bsp).depth <= 64);
//! ```

mod build;
mod cell;
mod classify;
mod naive;
mod traverse;

pub use naive::BspNaive;

use super::prim_info::PrimInfo;
use super::stats::timed;
use super::{Accel, AccelStats, Primitives};
use crate::{Aabb, Hit, Ray};
use alloc::vec::Vec;

/// BSP build parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BspConfig {
    /// A node with at most this many references becomes a leaf (default 2).
    pub max_leaf: usize,
    /// Depth cap; `None` (default): 8 + 1.3·log₂ N, the k-d tree rule of thumb
    /// (Havran 2000). Never more than 64 (`MAX_DEPTH`).
    pub max_depth: Option<usize>,
    /// Reference duplication cap: the tree never holds more than this many
    /// references per bounded primitive (default 4). Each node gets a share of the
    /// budget proportional to its references; a node whose best plane would exceed
    /// its share stays a leaf. (At least 1.)
    pub max_ref_factor: f32,
    /// Candidate planes sampled per node (default 24): planes of that many
    /// references drawn at random.
    pub candidates: usize,
    /// References the cost of each candidate is estimated on (default 384; all of
    /// them below that). With the sample the build is O(K·S) per node plus O(n) for
    /// the chosen plane: O(N log N) overall.
    pub sample: usize,
    /// Cost of visiting a node, relative to one primitive test (the SAH's C_t,
    /// default 0.5: two dot products and two divisions against a triangle test).
    pub traversal_cost: f32,
    /// Seed of the candidate sampling (builds are deterministic).
    pub seed: u64,
}

impl Default for BspConfig {
    fn default() -> Self {
        BspConfig {
            max_leaf: 2,
            max_depth: None,
            max_ref_factor: 4.0,
            candidates: 24,
            sample: 384,
            traversal_cost: 0.5,
            seed: 0x0B5B_7EE5,
        }
    }
}

impl BspConfig {
    /// The depth cap for `n` primitives.
    pub fn depth_for(&self, n: usize) -> usize {
        let auto = 8 + (1.3 * libm::log2(n.max(1) as f64)) as usize;
        self.max_depth.unwrap_or(auto).min(MAX_DEPTH)
    }
}

/// The deepest a BSP tree goes (and the traversal stack's size).
pub const MAX_DEPTH: usize = 64;

/// Marks an interior node in `Node::count`.
const INTERIOR: u32 = u32::MAX;

/// A node: 24 bytes.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
pub(crate) struct Node {
    /// Interior: the plane's unit normal n (n·p = d); the positive child holds
    /// n·p ≥ d.
    pub n: [f32; 3],
    /// Interior: the plane's offset d.
    pub d: f32,
    /// Interior: index of the positive child (the negative child follows its
    /// parent). Leaf: index of the first reference.
    pub offset: u32,
    /// Leaf: reference count (possibly 0). Interior: [`INTERIOR`].
    pub count: u32,
}

impl Node {
    #[inline(always)]
    fn is_leaf(&self) -> bool {
        self.count != INTERIOR
    }
}

/// A BSP tree with arbitrary splitting planes over any [`Primitives`].
#[derive(Clone, Debug)]
pub struct Bsp {
    pub(crate) nodes: Vec<Node>,
    /// Primitive numbers in leaf order (a straddler appears once per leaf).
    pub(crate) refs: Vec<u32>,
    /// Primitives with infinite bounds, tested by every ray.
    pub(crate) unbounded: Vec<u32>,
    /// The box of the bounded primitives: rays missing it skip the tree.
    pub(crate) root: Aabb,
    /// Largest |coordinate| of `root` and largest |d| of the planes: the scales of
    /// the traversal's rounding slack.
    pub(crate) scene_abs: f32,
    pub(crate) plane_abs: f32,
    stats: AccelStats,
}

impl<P: Primitives + ?Sized> Accel<P> for Bsp {
    type Config = BspConfig;

    fn build(prims: &P, config: &BspConfig) -> Bsp {
        let (mut bsp, secs) = timed(|| {
            let info = PrimInfo::new(prims);
            build::build(prims, &info, config)
        });
        bsp.stats.build_seconds = secs;
        bsp.stats.primitives = prims.len();
        bsp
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

impl Bsp {
    /// The lecture's traversal, with its bug: see [`BspNaive`].
    pub fn naive_intersect<P: Primitives + ?Sized>(&self, prims: &P, ray: &Ray) -> Option<Hit> {
        naive::intersect(self, prims, ray)
    }

    /// The splitting planes `(n, d)` from the root down, depth first (negative
    /// child first): for tests and visualisation.
    pub fn planes(&self) -> impl Iterator<Item = (glam::Vec3, f32)> + '_ {
        self.nodes.iter().filter(|n| !n.is_leaf()).map(|n| (glam::Vec3::from(n.n), n.d))
    }

    fn from_parts(nodes: Vec<Node>, refs: Vec<u32>, unbounded: Vec<u32>, root: Aabb) -> Bsp {
        let mut stats = AccelStats {
            name: "bsp",
            nodes: nodes.len(),
            references: refs.len() + unbounded.len(),
            bytes: nodes.capacity() * core::mem::size_of::<Node>() + (refs.capacity() + unbounded.capacity()) * 4,
            ..AccelStats::default()
        };
        let mut plane_abs = 0.0f32;
        let mut stack = Vec::new();
        if !nodes.is_empty() {
            stack.push((0usize, 0usize));
        }
        while let Some((i, depth)) = stack.pop() {
            let n = &nodes[i];
            if n.is_leaf() {
                stats.leaves += 1;
                stats.depth = stats.depth.max(depth);
                stats.max_leaf = stats.max_leaf.max(n.count as usize);
            } else {
                plane_abs = plane_abs.max(n.d.abs());
                stack.push((i + 1, depth + 1));
                stack.push((n.offset as usize, depth + 1));
            }
        }
        let scene_abs = if root.is_empty() { 0.0 } else { root.max_abs() };
        Bsp { nodes, refs, unbounded, root, scene_abs, plane_abs, stats }
    }
}
