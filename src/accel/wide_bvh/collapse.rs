//! From the binary SAH tree to wide nodes: each node adopts its two children, then
//! repeatedly opens the inner child of largest surface area (the one a ray is most
//! likely to enter) until it has four or eight (the greedy collapse of Wald et al.
//! 2008, "Getting Rid of Packets").

use super::{EMPTY, Node, Nodes, Tri4, WideBvh};
use crate::accel::AccelStats;
use crate::accel::bvh::Node as BinaryNode;
use crate::{Aabb, TriangleMesh};
use alloc::vec::Vec;

/// The wide tree of `width` 8 (or 4 for any other value) over the binary tree;
/// `avx` (only with width 8, where the CPU has AVX and POPCNT,
/// [`super::has_avx`]): traversed with the AVX box and leaf tests.
pub(super) fn collapse(mesh: &TriangleMesh, binary: &[BinaryNode], order: &[u32], width: usize, avx: bool) -> WideBvh {
    debug_assert!(!avx || (width == 8 && super::has_avx()));
    let mut out = WideBvh {
        nodes: Nodes::W4(Vec::new()),
        blocks: Vec::with_capacity(order.len() / 2 + 1),
        root_leaf: None,
        avx,
        stats: AccelStats::default(),
    };
    let name = if width == 8 { "bvh8" } else { "bvh4" };
    let mut stats = AccelStats { name, references: order.len(), ..AccelStats::default() };
    if binary.is_empty() {
        // nothing to hit
    } else if binary[0].count > 0 {
        out.root_leaf = Some((0, binary[0].count));
        fill_blocks(&mut out.blocks, mesh, order, &[(binary[0].offset, binary[0].count)]);
        stats.leaves = 1;
        stats.max_leaf = binary[0].count as usize;
    } else {
        let mut leaves = Vec::new();
        out.nodes = if width == 8 {
            Nodes::W8(Collapser::<8>::run(binary, &mut leaves, &mut stats))
        } else {
            Nodes::W4(Collapser::<4>::run(binary, &mut leaves, &mut stats))
        };
        fill_blocks(&mut out.blocks, mesh, order, &leaves);
    }
    let (count, bytes) = match &out.nodes {
        Nodes::W4(n) => (n.len(), n.capacity() * core::mem::size_of::<Node<4>>()),
        Nodes::W8(n) => (n.len(), n.capacity() * core::mem::size_of::<Node<8>>()),
    };
    stats.nodes = count + stats.leaves;
    out.blocks.shrink_to_fit();
    stats.bytes = bytes + out.blocks.capacity() * core::mem::size_of::<Tri4>();
    out.stats = stats;
    out
}

/// The blocks of the `leaves` (first reference in `order`, count), in order,
/// appended to `blocks`; runs of leaves on rayon's threads where worth it (the
/// triangles' vertices are read in tree order, not memory order: the
/// collapse's largest cost), joined in order: the same blocks.
fn fill_blocks(blocks: &mut Vec<Tri4>, mesh: &TriangleMesh, order: &[u32], leaves: &[(u32, u32)]) {
    /// Leaves per task.
    const RUN: usize = 256;
    let push = |r: core::ops::Range<usize>, out: &mut Vec<Tri4>| {
        let run = &leaves[r];
        out.reserve(run.iter().map(|l| Tri4::blocks_of(l.1) as usize).sum());
        for &(first, count) in run {
            Tri4::push_leaf(out, mesh, &order[first as usize..][..count as usize]);
        }
    };
    crate::accel::in_order::gather(leaves.len(), RUN, push, blocks);
}

struct Collapser<'a, const W: usize> {
    binary: &'a [BinaryNode],
    nodes: Vec<Node<W>>,
    /// The leaves met, in block order: (first reference, count).
    leaves: &'a mut Vec<(u32, u32)>,
    /// Blocks the leaves met so far take.
    blocks: u32,
    stats: &'a mut AccelStats,
}

impl<const W: usize> Collapser<'_, W> {
    /// The wide nodes of a binary tree whose root is an inner node, and its
    /// leaves in the order of their blocks.
    fn run(binary: &[BinaryNode], leaves: &mut Vec<(u32, u32)>, stats: &mut AccelStats) -> Vec<Node<W>> {
        let nodes = Vec::with_capacity(2 * binary.len() / W + 1);
        let mut c = Collapser::<W> { binary, nodes, leaves, blocks: 0, stats };
        c.node(0, 0);
        // The traversal reads inner children without a bounds check
        // (`traverse::node`): every one is an index `node` returned, that of a
        // node it pushed; checked once per build all the same (O(nodes)).
        let len = c.nodes.len();
        assert!(
            c.nodes.iter().all(|n| (0..W).all(|j| n.count[j] != 0 || (n.child[j] as usize) < len)),
            "an inner child beyond the nodes"
        );
        c.nodes
    }

    /// Emits the wide node for binary inner node `b`; returns its index.
    fn node(&mut self, b: usize, depth: usize) -> u32 {
        let n = &self.binary[b];
        let mut kids: Vec<usize> = alloc::vec![b + 1, n.offset as usize];
        while kids.len() < W {
            // The inner child of largest area, if any.
            let open = kids
                .iter()
                .enumerate()
                .filter(|(_, k)| self.binary[**k].count == 0)
                .max_by(|a, b| {
                    let area = |k: usize| self.binary[k].aabb().surface_area();
                    area(*a.1).partial_cmp(&area(*b.1)).unwrap_or(core::cmp::Ordering::Equal)
                })
                .map(|(i, _)| i);
            let Some(i) = open else { break };
            let k = kids.swap_remove(i);
            kids.push(k + 1);
            kids.push(self.binary[k].offset as usize);
        }
        let idx = self.nodes.len();
        self.nodes.push(Node { bounds: [[f32::INFINITY; W]; 6], child: [0; W], count: [EMPTY; W] });
        for lane in 0..W {
            let e = Aabb::EMPTY;
            let (bb, child, count) = match kids.get(lane) {
                None => (e, 0, EMPTY),
                Some(&k) => {
                    let kn = &self.binary[k];
                    if kn.count > 0 {
                        self.stats.leaves += 1;
                        self.stats.depth = self.stats.depth.max(depth + 1);
                        self.stats.max_leaf = self.stats.max_leaf.max(kn.count as usize);
                        let first = self.blocks;
                        self.blocks += Tri4::blocks_of(kn.count);
                        self.leaves.push((kn.offset, kn.count));
                        (kn.aabb(), first, kn.count)
                    } else {
                        (kn.aabb(), self.node(k, depth + 1), 0)
                    }
                }
            };
            let node = &mut self.nodes[idx];
            node.bounds[0][lane] = bb.min.x;
            node.bounds[1][lane] = bb.max.x;
            node.bounds[2][lane] = bb.min.y;
            node.bounds[3][lane] = bb.max.y;
            node.bounds[4][lane] = bb.min.z;
            node.bounds[5][lane] = bb.max.z;
            node.child[lane] = child;
            node.count[lane] = count;
        }
        idx as u32
    }
}

#[cfg(all(test, feature = "parallel"))]
mod tests {
    use super::*;
    use crate::accel::bvh::{BvhConfig, LeafCost, build_binary_refs};
    use crate::accel::prim_info::PrimInfo;

    /// Blocks gathered on rayon's threads and joined give the one-thread
    /// collapse's blocks, nodes and counts, at both widths.
    #[test]
    fn the_parallel_collapse_is_the_sequential_collapse() {
        let mesh = crate::procedural::triangle_soup(5000, 0.01, 0.3, 3);
        let info = PrimInfo::new(&mesh);
        let refs = info.bounded.iter().map(|&i| (info.bounds[i as usize], i));
        let (binary, order) = build_binary_refs(refs, &BvhConfig::default(), LeafCost::blocks(4));
        for width in [4, 8] {
            let run = |threads: usize| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let w = pool.install(|| collapse(&mesh, &binary, &order, width, false));
                let nodes: Vec<_> = match &w.nodes {
                    Nodes::W4(n) => n.iter().map(|n| (n.bounds.concat(), n.child.to_vec(), n.count.to_vec())).collect(),
                    Nodes::W8(n) => n.iter().map(|n| (n.bounds.concat(), n.child.to_vec(), n.count.to_vec())).collect(),
                };
                let blocks: Vec<_> = w.blocks.iter().map(|b| (b.v, b.prim)).collect();
                (nodes, blocks, (w.stats.leaves, w.stats.depth, w.stats.max_leaf, w.stats.nodes))
            };
            let (one, two) = (run(1), run(2));
            assert!(one.1.len() > 1000, "{}", one.1.len());
            assert_eq!(one, two);
        }
    }
}
