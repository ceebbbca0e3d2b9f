//! From the binary SAH tree to wide nodes: each node adopts its two children, then
//! repeatedly opens the inner child of largest surface area (the one a ray is most
//! likely to enter) until it has four or eight (the greedy collapse of Wald et al.
//! 2008, "Getting Rid of Packets").

use super::{EMPTY, LeafTri, Node, Nodes, WideBvh};
use crate::accel::AccelStats;
use crate::accel::bvh::Node as BinaryNode;
use crate::{Aabb, TriangleMesh};
use alloc::vec::Vec;

/// The wide tree of `width` 8 (or 4 for any other value) over the binary tree.
pub(super) fn collapse(mesh: &TriangleMesh, binary: &[BinaryNode], order: &[u32], width: usize) -> WideBvh {
    let tris: Vec<LeafTri> = order
        .iter()
        .map(|&p| {
            let [a, b, c] = mesh.triangle(p as usize);
            LeafTri { v: [a.to_array(), b.to_array(), c.to_array()], prim: p }
        })
        .collect();
    let mut out = WideBvh {
        nodes: Nodes::W4(Vec::new()),
        tris,
        root_leaf: None,
        avx: width == 8 && super::has_avx(),
        stats: AccelStats::default(),
    };
    let name = if width == 8 { "bvh8" } else { "bvh4" };
    let mut stats = AccelStats { name, references: order.len(), ..AccelStats::default() };
    if binary.is_empty() {
        // nothing to hit
    } else if binary[0].count > 0 {
        out.root_leaf = Some((binary[0].offset, binary[0].count));
        stats.leaves = 1;
        stats.max_leaf = binary[0].count as usize;
    } else if width == 8 {
        out.nodes = Nodes::W8(Collapser::<8>::run(binary, &mut stats));
    } else {
        out.nodes = Nodes::W4(Collapser::<4>::run(binary, &mut stats));
    }
    let (count, bytes) = match &out.nodes {
        Nodes::W4(n) => (n.len(), n.capacity() * core::mem::size_of::<Node<4>>()),
        Nodes::W8(n) => (n.len(), n.capacity() * core::mem::size_of::<Node<8>>()),
    };
    stats.nodes = count + stats.leaves;
    stats.bytes = bytes + out.tris.capacity() * core::mem::size_of::<LeafTri>();
    out.stats = stats;
    out
}

struct Collapser<'a, const W: usize> {
    binary: &'a [BinaryNode],
    nodes: Vec<Node<W>>,
    stats: &'a mut AccelStats,
}

impl<const W: usize> Collapser<'_, W> {
    /// The wide nodes of a binary tree whose root is an inner node.
    fn run(binary: &[BinaryNode], stats: &mut AccelStats) -> Vec<Node<W>> {
        let mut c = Collapser::<W> { binary, nodes: Vec::with_capacity(2 * binary.len() / W + 1), stats };
        c.node(0, 0);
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
                        (kn.aabb(), kn.offset, kn.count)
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
