//! Breadth-first octree construction with clipped references and duplication caps.

use super::{INTERIOR, MAX_DEPTH, Node, Octree, OctreeConfig, child_box, child_exists, split};
use crate::Aabb;
use crate::accel::Primitives;
use crate::accel::prim_info::PrimInfo;
use alloc::collections::VecDeque;
use alloc::vec::Vec;

/// References allowed on top of `max_refs_per_prim · N`.
const EXTRA_REFS: u64 = 64;

/// A node waiting to be split or made a leaf: its references with their boxes
/// clipped to the node.
struct Pending {
    node: usize,
    bounds: Aabb,
    depth: usize,
    refs: Vec<(u32, Aabb)>,
}

pub(super) fn build<P: Primitives + ?Sized>(prims: &P, info: &PrimInfo, cfg: &OctreeConfig) -> Octree {
    let n = info.bounded.len();
    if n == 0 {
        return Octree::from_parts(Aabb::EMPTY, Vec::new(), Vec::new(), info.unbounded.clone());
    }
    let max_depth = cfg.max_depth.min(MAX_DEPTH);
    let growth = if cfg.max_split_growth >= 1.0 { cfg.max_split_growth as f64 } else { 1.0 };
    let per = if cfg.max_refs_per_prim >= 1.0 { cfg.max_refs_per_prim as f64 } else { 1.0 };
    let budget = ((per * n as f64) as u64).saturating_add(EXTRA_REFS);
    let mut total = n as u64;

    let mut nodes = alloc::vec![Node::default()];
    let mut refs: Vec<u32> = Vec::with_capacity(n);
    let root: Vec<(u32, Aabb)> = info.bounded.iter().map(|&p| (p, info.bounds[p as usize])).collect();
    let mut queue = VecDeque::new();
    queue.push_back(Pending { node: 0, bounds: info.scene, depth: 0, refs: root });
    let mut children: [Vec<(u32, Aabb)>; 8] = Default::default();

    while let Some(p) = queue.pop_front() {
        let count = p.refs.len();
        let (mid, can) = split(&p.bounds);
        let mut is_leaf = count <= cfg.max_leaf || p.depth >= max_depth || !can.iter().any(|&c| c);
        if !is_leaf {
            // The children may hold at most this many references together: the growth
            // cap and what is left of the budget. Distribution stops as soon as it
            // would pass that (10⁵ identical triangles: one pass, not eight clips each).
            let limit = ((growth * count as f64) as u64).min(count as u64 + budget.saturating_sub(total));
            // No progress (some child would hold every reference: identical or
            // coincident primitives): deeper splits would only copy them.
            is_leaf =
                !distribute(prims, &p, mid, can, limit, &mut children) || children.iter().any(|c| c.len() == count);
            if !is_leaf {
                // (A reference can also drop out: a sliver within the node's padding
                // that overlaps no child.)
                let sum = children.iter().map(|c| c.len() as u64).sum::<u64>();
                total = (total + sum).saturating_sub(count as u64);
                let first = nodes.len();
                nodes[p.node] = Node { first: first as u32, count: INTERIOR };
                nodes.resize(first + 8, Node::default());
                for (k, c) in children.iter_mut().enumerate() {
                    if !c.is_empty() {
                        let bounds = child_box(&p.bounds, mid, can, k);
                        queue.push_back(Pending {
                            node: first + k,
                            bounds,
                            depth: p.depth + 1,
                            refs: core::mem::take(c),
                        });
                    }
                }
            }
        }
        if is_leaf {
            nodes[p.node] = Node { first: refs.len() as u32, count: count as u32 };
            refs.extend(p.refs.iter().map(|&(r, _)| r));
        }
    }
    nodes.shrink_to_fit();
    refs.shrink_to_fit();
    Octree::from_parts(info.scene, nodes, refs, info.unbounded.clone())
}

/// Sorts the references of `p` into the children they overlap (closed: touching
/// counts). A box inside one child goes there as it is; a straddler is clipped to
/// each candidate child and kept where the clipped part is not empty. Returns false
/// (the node stays a leaf) as soon as the children would hold more than `limit`.
fn distribute<P: Primitives + ?Sized>(
    prims: &P,
    p: &Pending,
    mid: glam::Vec3,
    can: [bool; 3],
    limit: u64,
    children: &mut [Vec<(u32, Aabb)>; 8],
) -> bool {
    for c in children.iter_mut() {
        c.clear();
    }
    let mut sum = 0u64;
    for &(r, b) in &p.refs {
        // Per axis: may the box reach the low half, the high half?
        let side = |a: usize| -> (bool, bool) {
            if can[a] { (b.min[a] <= mid[a], b.max[a] >= mid[a]) } else { (true, false) }
        };
        let sides = [side(0), side(1), side(2)];
        let candidates = (0..8).filter(|&k| (0..3).all(|a| if k & (1 << a) != 0 { sides[a].1 } else { sides[a].0 }));
        let single = sides.iter().all(|&(lo, hi)| lo != hi);
        for k in candidates {
            debug_assert!(child_exists(can, k));
            if single {
                children[k].push((r, b));
                sum += 1;
                continue;
            }
            let cb = child_box(&p.bounds, mid, can, k);
            let clipped = prims.clipped_bounds(r as usize, &pad(cb)).intersection(b);
            if !clipped.is_empty() {
                children[k].push((r, clipped));
                sum += 1;
            }
        }
        if sum > limit {
            return false;
        }
    }
    true
}

/// Children are filled against their box grown by 4 ulps of its coordinates: the
/// stage-by-stage rounding of triangle clipping must not drop a sliver that
/// touches a child (the grid does the same).
fn pad(b: Aabb) -> Aabb {
    let pad = b.min.abs().max(b.max.abs()) * (f32::EPSILON * 4.0);
    Aabb { min: b.min - pad, max: b.max + pad }
}
