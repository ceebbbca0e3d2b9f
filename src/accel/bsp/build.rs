//! Top-down construction with sampled candidate planes.
//!
//! At a node with n references and convex cell C:
//! 1. **Candidates**: the planes of K references drawn at random (all of them when
//!    n ≤ K): a triangle's supporting plane ([`Primitives::plane`]); for a primitive
//!    without one, a random face of its (clipped) box.
//! 2. **Cost** of each candidate, estimated on a random sample of S references
//!    (all when n ≤ S): the SAH over cells, C = C_t + (A(C⁻)·n⁻ + A(C⁺)·n⁺)/A(C),
//!    against a leaf's n (MacDonald & Booth 1990; for convex cells the area ratio is
//!    the probability that a ray crossing C crosses the child). n⁻, n⁺ count the
//!    sample's references on each side (straddlers on both), scaled to n. Cells
//!    cut away by a plane shrink the area even when all references stay on one
//!    side, so empty space is cut off when that pays.
//! 3. **Split** by the best: every reference classified exactly (`classify.rs`),
//!    straddlers' boxes clipped to each side; the cost recomputed with the true
//!    counts. The node stays a leaf unless that cost beats n, the split leaves
//!    fewer references on at least one side, and it fits the node's reference
//!    budget.
//!
//! Termination: n ≤ `max_leaf`, the depth cap, or the budget. The root's budget is
//! `max_ref_factor`·N; a split node hands it to its children in proportion to
//! their references, so the leaves' budgets partition the root's and the whole tree
//! holds at most `max_ref_factor`·N references, whatever the input (10⁵ identical
//! triangles: one leaf; 10⁴ long needles: a bounded, shallow tree).

use super::cell::Cell;
use super::classify::{Side, SplitPlane, classify, split_boxes};
use super::{Bsp, BspConfig, INTERIOR, Node};
use crate::Aabb;
use crate::accel::Primitives;
use crate::accel::prim_info::PrimInfo;
use alloc::vec::Vec;

/// A reference during the build: the primitive and a box containing its part in
/// the node's cell (relaxed by the classification tolerance).
#[derive(Clone, Copy, Debug)]
struct Ref {
    prim: u32,
    bounds: Aabb,
}

pub(super) fn build<P: Primitives + ?Sized>(prims: &P, info: &PrimInfo, cfg: &BspConfig) -> Bsp {
    let n = info.bounded.len();
    let refs: Vec<Ref> = info.bounded.iter().map(|&i| Ref { prim: i, bounds: info.bounds[i as usize] }).collect();
    let mut b = Builder {
        prims,
        info,
        cfg,
        max_depth: cfg.depth_for(n),
        nodes: Vec::new(),
        out: Vec::new(),
        rng: SplitMix(cfg.seed),
    };
    if n > 0 {
        let budget = n as f64 * cfg.max_ref_factor.max(1.0) as f64;
        b.node(refs, Cell::from_box(&info.scene), 0, budget);
    }
    let (mut nodes, mut out) = (b.nodes, b.out);
    nodes.shrink_to_fit();
    out.shrink_to_fit();
    Bsp::from_parts(nodes, out, info.unbounded.clone(), info.scene)
}

struct Builder<'a, P: ?Sized> {
    prims: &'a P,
    info: &'a PrimInfo,
    cfg: &'a BspConfig,
    max_depth: usize,
    nodes: Vec<Node>,
    out: Vec<u32>,
    rng: SplitMix,
}

/// The best candidate of a node, with its children's cells.
struct Candidate {
    plane: SplitPlane,
    cells: [Cell; 2],
    areas: [f64; 2],
}

impl<P: Primitives + ?Sized> Builder<'_, P> {
    fn leaf(&mut self, idx: usize, refs: &[Ref]) {
        let first = self.out.len() as u32;
        self.out.extend(refs.iter().map(|r| r.prim));
        self.nodes[idx] = Node { n: [0.0; 3], d: 0.0, offset: first, count: refs.len() as u32 };
    }

    fn node(&mut self, refs: Vec<Ref>, cell: Cell, depth: usize, budget: f64) {
        let idx = self.nodes.len();
        self.nodes.push(Node::default());
        let n = refs.len();
        if n <= self.cfg.max_leaf.max(1) || depth >= self.max_depth {
            return self.leaf(idx, &refs);
        }
        let area = cell.area();
        let Some(best) = self.best_candidate(&refs, &cell, area) else { return self.leaf(idx, &refs) };
        let [left, right] = self.partition(&refs, &best.plane);
        let (nl, nr) = (left.len(), right.len());
        let cost = self.cost(area, best.areas, nl as f64, nr as f64);
        let progress = nl < n || nr < n;
        if !(cost < n as f64) || !progress || (nl + nr) as f64 > budget {
            return self.leaf(idx, &refs);
        }
        drop(refs);
        let share = budget * nl as f64 / (nl + nr) as f64;
        let [cl, cr] = best.cells;
        self.node(left, cl, depth + 1, share);
        let right_idx = self.nodes.len() as u32;
        self.node(right, cr, depth + 1, budget - share);
        self.nodes[idx] = Node { n: best.plane.n.into(), d: best.plane.d, offset: right_idx, count: INTERIOR };
    }

    /// C_t + (A⁻·n⁻ + A⁺·n⁺)/A; a degenerate (zero-area) cell weighs both sides fully.
    fn cost(&self, area: f64, areas: [f64; 2], nl: f64, nr: f64) -> f64 {
        let (wl, wr) = if area > 0.0 { (areas[0] / area, areas[1] / area) } else { (1.0, 1.0) };
        self.cfg.traversal_cost as f64 + wl * nl + wr * nr
    }

    fn candidate_plane(&mut self, r: &Ref) -> Option<SplitPlane> {
        if let Some((n, d)) = self.prims.plane(r.prim as usize) {
            return SplitPlane::new(n, d);
        }
        let face = self.rng.below(6);
        let axis = face % 3;
        let d = if face < 3 { r.bounds.min[axis] } else { r.bounds.max[axis] };
        d.is_finite().then(|| SplitPlane::axis(axis, d))
    }

    fn side(&self, r: &Ref, plane: &SplitPlane) -> Side {
        let poly = self.prims.polygon(r.prim as usize);
        classify(poly.as_ref(), &r.bounds, &self.info.bounds[r.prim as usize], plane)
    }

    fn best_candidate(&mut self, refs: &[Ref], cell: &Cell, area: f64) -> Option<Candidate> {
        let n = refs.len();
        let k = self.cfg.candidates.max(1);
        let s = self.cfg.sample.max(1);
        let sample: Vec<usize> = if n <= s { (0..n).collect() } else { (0..s).map(|_| self.rng.below(n)).collect() };
        let scale = n as f64 / sample.len() as f64;
        let picks: Vec<usize> = if n <= k { (0..n).collect() } else { (0..k).map(|_| self.rng.below(n)).collect() };
        let mut best: Option<(f64, Candidate)> = None;
        for pick in picks {
            let Some(plane) = self.candidate_plane(&refs[pick]) else { continue };
            if best.as_ref().is_some_and(|(_, b)| b.plane == plane) {
                continue; // coplanar neighbours propose the same plane
            }
            let (mut nl, mut nr) = (0usize, 0usize);
            for &i in &sample {
                match self.side(&refs[i], &plane) {
                    Side::Neg => nl += 1,
                    Side::Pos => nr += 1,
                    Side::Both => {
                        nl += 1;
                        nr += 1
                    }
                }
            }
            if nl == sample.len() && nr == sample.len() {
                continue; // cuts everything: no use
            }
            let cells = cell.split(&plane);
            let areas = [cells[0].area(), cells[1].area()];
            let cost = self.cost(area, areas, nl as f64 * scale, nr as f64 * scale);
            if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                best = Some((cost, Candidate { plane, cells, areas }));
            }
        }
        best.map(|(_, c)| c)
    }

    /// Every reference to its side(s), straddlers with their clipped boxes.
    fn partition(&self, refs: &[Ref], plane: &SplitPlane) -> [Vec<Ref>; 2] {
        let mut out = [Vec::with_capacity(refs.len() / 2 + 1), Vec::with_capacity(refs.len() / 2 + 1)];
        for r in refs {
            match self.side(r, plane) {
                Side::Neg => out[0].push(*r),
                Side::Pos => out[1].push(*r),
                Side::Both => {
                    let poly = self.prims.polygon(r.prim as usize);
                    let full = &self.info.bounds[r.prim as usize];
                    match split_boxes(poly.as_ref(), &r.bounds, full, plane) {
                        [None, None] => {
                            // Cannot happen for a true straddler; keep both, unclipped.
                            out[0].push(*r);
                            out[1].push(*r);
                        }
                        boxes => {
                            for (side, b) in boxes.into_iter().enumerate() {
                                if let Some(bounds) = b {
                                    out[side].push(Ref { prim: r.prim, bounds });
                                }
                            }
                        }
                    }
                }
            }
        }
        out
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): the build's deterministic sampling.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in 0..n (n > 0), by the multiply-shift reduction (Lemire 2019).
    fn below(&mut self, n: usize) -> usize {
        (((self.next() >> 32) * n as u64) >> 32) as usize
    }
}
