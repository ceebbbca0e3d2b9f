//! The wide triangle BVH: the binary SAH tree collapsed into nodes of four or
//! eight children ([`BvhConfig::width`]) whose boxes are stored as SIMD lanes
//! (structure of arrays) and tested together, with the triangles gathered in leaf
//! order (no index chasing in the inner loop). The layout of Embree's BVH4 (Wald et al., "Embree: A Kernel
//! Framework for Efficient CPU Ray Tracing", 2014) and of Dammertz et al.,
//! "Shallow Bounding Volume Hierarchies for Fast SIMD Ray Tracing" (2008).
//!
//! Only for triangle meshes ([`Primitives::triangles`]); the generic [`Bvh`]
//! serves every other primitive set.
//!
//! [`Bvh`]: super::Bvh

mod collapse;
mod presplit;
mod traverse;

use super::bvh::{BvhConfig, LeafCost, WIDE_NODE_SHARE, build_binary_refs};
use super::prim_info::PrimInfo;
use super::stats::timed;
use super::{Accel, AccelStats, Primitives};
use crate::shape::Coords4;
use crate::{Hit, Ray, TriangleMesh};
use alloc::vec::Vec;

/// A node: the boxes of `W` (4 or 8) children as lanes, and where each child is.
///
/// `bounds` rows: lo_x, hi_x, lo_y, hi_y, lo_z, hi_z. A child is an inner node
/// (`count == 0`, `child` = node index), a leaf (`count` triangles from
/// `child`), or unused (`count == EMPTY`, an empty box that no ray enters).
/// 128 bytes (two cache lines) for W = 4, 256 (four) for W = 8, aligned to a
/// line so that a node spans no more (the occlusion query prefetches whole
/// nodes: `traverse::prefetch_node`; 32-byte alignment let large trees start
/// at 32 mod 64, found in review; no clear change in speed in an A/B: within
/// ±4%, docs/accel.md).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Node<const W: usize> {
    pub bounds: [[f32; W]; 6],
    pub child: [u32; W],
    pub count: [u32; W],
}

/// The nodes of a tree of either width.
#[derive(Clone, Debug)]
pub(crate) enum Nodes {
    W4(Vec<Node<4>>),
    W8(Vec<Node<8>>),
}

impl Nodes {
    fn is_empty(&self) -> bool {
        match self {
            Nodes::W4(n) => n.is_empty(),
            Nodes::W8(n) => n.is_empty(),
        }
    }
}

/// `count` of an unused child slot.
pub(crate) const EMPTY: u32 = u32::MAX;

/// Four triangles of a leaf as it stores them, by coordinate for the four-lane
/// watertight test ([`Coords4`]), with their numbers in the mesh. A leaf of
/// `count` triangles is `Tri4::blocks_of(count)` blocks from its `child`; the lanes
/// past `count` in its last are zero and never tested.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub(crate) struct Tri4 {
    pub v: Coords4,
    pub prim: [u32; 4],
}

impl Tri4 {
    /// Triangles per block.
    const LANES: usize = 4;

    /// The blocks a leaf of `count` triangles takes.
    pub(crate) fn blocks_of(count: u32) -> u32 {
        count.div_ceil(Tri4::LANES as u32)
    }

    /// The blocks of the triangles `prims` of `mesh`, in order.
    fn push_leaf(blocks: &mut Vec<Tri4>, mesh: &TriangleMesh, prims: &[u32]) {
        for chunk in prims.chunks(Tri4::LANES) {
            let mut block = Tri4 { v: [[[0.0; 4]; 3]; 3], prim: [0; 4] };
            for (lane, &p) in chunk.iter().enumerate() {
                for (j, vertex) in mesh.triangle(p as usize).iter().enumerate() {
                    for k in 0..3 {
                        block.v[j][k][lane] = vertex[k];
                    }
                }
                block.prim[lane] = p;
            }
            blocks.push(block);
        }
    }
}

/// The SAH cost of the second block of a leaf's pair, tested with the first in
/// eight AVX lanes (`shape/triangle8.rs`), relative to a block alone. Measured
/// against leaves of one block (callgrind, docs/accel.md), `thin_triangles`
/// bounce rays: 0 (a pair costs one block) −11% instructions, 0.25 −13%,
/// 0.5 −8%, 0.75 −0.3%; `cornell_box` shadow rays: 0 +65% (its walls kept in
/// leaves of eight), 0.25 and 0.5 +8%.
const PAIRED_BLOCK_COST: f32 = 0.25;

/// The wide BVH over a triangle mesh.
#[derive(Clone, Debug)]
pub struct WideBvh {
    /// Every inner child's index (`count == 0`) is below the length: the
    /// traversal reads them unchecked (`traverse::node`). Only the collapse
    /// makes nodes, and it asserts this (`Collapser::run`).
    pub(crate) nodes: Nodes,
    pub(crate) blocks: Vec<Tri4>,
    /// The root when the tree is a single leaf (`nodes` empty): (first block, count).
    pub(crate) root_leaf: Option<(u32, u32)>,
    /// Whether the 8-wide box test may use AVX ([`has_avx`], checked at build).
    pub(crate) avx: bool,
    stats: AccelStats,
}

/// Whether this CPU has AVX and POPCNT (the AVX traversal's features; every
/// AVX CPU has POPCNT): detected at run time with `std`, else whether the build
/// targets them.
pub(crate) fn has_avx() -> bool {
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    {
        std::is_x86_feature_detected!("avx") && std::is_x86_feature_detected!("popcnt")
    }
    #[cfg(not(all(target_arch = "x86_64", feature = "std")))]
    {
        cfg!(all(target_feature = "avx", target_feature = "popcnt"))
    }
}

impl<P: Primitives + ?Sized> Accel<P> for WideBvh {
    type Config = BvhConfig;

    /// Builds over `prims.triangles()`; a set that is not a triangle mesh gives an
    /// empty structure (use [`Bvh`](super::Bvh) for those).
    fn build(prims: &P, config: &BvhConfig) -> WideBvh {
        let (mut bvh, secs) = timed(|| match prims.triangles() {
            Some(mesh) => {
                let info = PrimInfo::new(mesh);
                let refs = presplit::presplit(mesh, &info.bounded, &info.bounds, config.split_budget);
                // With AVX, an 8-wide tree's leaves hold up to two blocks, tested
                // at once in eight lanes.
                let eight = config.width == 8 && has_avx();
                let binary_config = BvhConfig {
                    traversal_cost: config.traversal_cost * WIDE_NODE_SHARE,
                    max_leaf: if eight { 2 * config.max_leaf } else { config.max_leaf },
                    ..*config
                };
                let leaf = if eight { LeafCost::pairs(4, PAIRED_BLOCK_COST) } else { LeafCost::blocks(4) };
                let (binary, order) = build_binary_refs(refs.into_iter(), &binary_config, leaf);
                collapse::collapse(mesh, &binary, &order, config.width, eight)
            }
            None => WideBvh {
                nodes: Nodes::W4(Vec::new()),
                blocks: Vec::new(),
                root_leaf: None,
                avx: false,
                stats: AccelStats::default(),
            },
        });
        bvh.stats.build_seconds = secs;
        bvh.stats.primitives = prims.len();
        bvh
    }

    fn intersect(&self, prims: &P, ray: &Ray) -> Option<Hit> {
        let mesh = prims.triangles()?;
        traverse::intersect(self, ray).map(|h| mesh.hit(h.prim, (h.t, h.u, h.v), ray.dir))
    }

    fn occluded(&self, prims: &P, ray: &Ray) -> bool {
        prims.triangles().is_some() && traverse::occluded(self, ray)
    }

    fn stats(&self) -> AccelStats {
        self.stats
    }
}
