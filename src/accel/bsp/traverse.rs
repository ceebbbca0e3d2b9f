//! Closest-hit and any-hit traversal, near child first, the ray's interval clipped
//! per node.
//!
//! # Why the interval logic is correct
//!
//! Notation: a node's plane n·p = d, s(p) = n·p − d; along the ray
//! s(t) = s_o + t·δ with s_o = n·o − d and δ = n·dir. The negative child's cell
//! is s ≤ 0, the positive child's s ≥ 0 (both closed).
//!
//! **What must be visited.** The builder's invariant (`classify.rs`): every point Y
//! of a primitive P lies, for some leaf L referencing P, in L's cell with every
//! plane on its path relaxed by P's tolerance τ ≤ 8u·(‖P‖₁ + |d|). The primitive
//! test itself does not test the exact ray against the exact P: the watertight
//! test translates and shears the vertices in f32 (Woop et al. 2013), i.e. tests
//! the exact ray against vertices moved by ≲ 4u·‖p − o‖∞, and rounds its t; a
//! well-conditioned hit it reports (not grazing) is therefore a point within
//! a few u·‖p − o‖ of P. So a leaf must be entered for every t at which the
//! ray is within a slack E of its cell, each plane taken separately.
//!
//! **The slack.** Per ray, with O = ‖o‖∞, D = ‖dir‖∞, S the largest |coordinate|
//! of the root box, Λ the largest |d| of the planes and T = max(|a|, |b|) of the
//! root interval: E = γ₆₄·(√3·(O + T·D + S) + Λ), twice the sum of
//! - the primitive test's displacement, ≲ 4u·√3·(O + S);
//! - τ ≤ 8u·(3S + Λ);
//! - this code's own rounding of s(t) for |t| ≤ T: s_o and δ are dot products,
//!   |fl(s_o) − s_o| ≤ γ₄·(√3·O + Λ), |fl(δ) − δ|·T ≤ γ₃·√3·D·T, and E − s_o
//!   rounds by u·|E − s_o|.
//!
//! The root box is widened by γ₆₄·√3·(O + S) before the slab test for the same
//! reason (Ize 2013's test is conservative for exact boxes only).
//!
//! **The children's intervals.** Given the node's interval [a, b]:
//! negative child {t ∈ [a, b] : s(t) ≤ +E}, positive child {t ∈ [a, b] : s(t) ≥ −E}.
//! For δ > 0 these are [a, min(b, (E − s_o)/δ)] and [max(a, (−E − s_o)/δ), b]
//! (mirrored for δ < 0); each quotient is stepped one ulp outward (`next_up` /
//! `next_down`), which covers the division's rounding (≤ ½ ulp) even when it
//! underflows or overflows to ±∞ (min/max with ±∞ are exact). So:
//! - **the plane-crossing t** is never trusted as a point: both intervals overlap
//!   by 2E/|δ| around it. Too large costs a test; never too small.
//! - **a ray parallel to the plane** (δ = 0) has no crossing: each child gets all of
//!   [a, b] or nothing, by s_o ≤ E and s_o ≥ −E — both when the ray runs within E of
//!   the plane. A nearly parallel ray gets long overlapping intervals (quotients
//!   huge or ±∞): correct, merely slower.
//! - **an origin on the plane** (s_o = 0) gets [a, E/δ] and [−E/δ, b]: both children
//!   around t = 0; the near child is then the side the ray heads into.
//! - Rays with coordinates so large that E or T overflow (O or D beyond 10³⁷) skip
//!   the analysis: every child gets [a, b].
//!
//! **The order and the stop.** The near child — the side of the origin, as the
//! lecture says (order only affects speed) — is entered first, the far one pushed
//! with its interval. A hit found anywhere shrinks t_best, and every primitive test
//! is bounded by t_best, not by the leaf's interval: a hit beyond the leaf is still
//! a genuine hit. What the hit must not do is end the search (the lecture's
//! pseudo-code does, `naive.rs`): a popped subtree is skipped only when its
//! interval starts beyond t_best, i.e. when the ray reaches that part of space
//! only after the best hit. A hit found in the near child beyond the plane leaves
//! t_best above the far child's start, so the far child is still searched.
//!
//! What this does not promise: for a grazing hit the primitive test's own t is
//! uncertain by more than E along the ray; there the result can differ from brute
//! force's by that uncertainty (another primitive within it), as for any spatial
//! structure.

use super::{Bsp, MAX_DEPTH, Node};
use crate::accel::{Primitives, counters};
use crate::numeric::gamma;
use crate::{Aabb, Hit, Ray, SlabRay};
use glam::Vec3;

/// √3 rounded up: ‖v‖₁ ≤ √3·‖v‖₂ bounds for unit normals.
const SQRT3: f32 = 1.732_051;
/// Above this a ray's coordinates (or direction) are not analysed.
const LIMIT: f32 = 1e37;

/// The per-ray constants of the interval logic, and the root interval.
struct Frame {
    origin: Vec3,
    dir: Vec3,
    slack: f32,
    /// Visit every child with the whole interval (coordinates beyond analysis).
    all: bool,
    a: f32,
    b: f32,
}

impl Frame {
    /// `None` when the ray misses the (widened) root box within (t_min, t_max).
    #[inline]
    fn new(bsp: &Bsp, ray: &Ray, t_max: f32) -> Option<Frame> {
        let g = gamma(64);
        let o_abs = ray.origin.abs().max_element();
        let d_abs = ray.dir.abs().max_element();
        let widen = g * SQRT3 * (o_abs + bsp.scene_abs);
        let root = Aabb { min: bsp.root.min - widen, max: bsp.root.max + widen };
        let (a, b) = SlabRay::new(ray).intersect(&root, ray.t_min, t_max)?;
        let t_abs = a.abs().max(b.abs());
        let slack = g * (SQRT3 * (o_abs + t_abs * d_abs + bsp.scene_abs) + bsp.plane_abs);
        let all = !(slack.is_finite() && o_abs <= LIMIT && d_abs <= LIMIT);
        Some(Frame { origin: ray.origin, dir: ray.dir, slack, all, a, b })
    }

    /// The negative and positive children's intervals within [a, b] (empty when
    /// lo > hi), and whether the positive child is the near one.
    #[inline(always)]
    fn split(&self, node: &Node, a: f32, b: f32) -> ([f32; 2], [f32; 2], bool) {
        let n = Vec3::from(node.n);
        let s_o = n.dot(self.origin) - node.d;
        let den = n.dot(self.dir);
        let pos_near = s_o > 0.0 || (s_o == 0.0 && den > 0.0);
        if self.all {
            return ([a, b], [a, b], pos_near);
        }
        let e = self.slack;
        const NONE: [f32; 2] = [f32::INFINITY, f32::NEG_INFINITY];
        let (neg, pos) = if den > 0.0 {
            ([a, b.min(((e - s_o) / den).next_up())], [a.max(((-e - s_o) / den).next_down()), b])
        } else if den < 0.0 {
            ([a.max(((e - s_o) / den).next_down()), b], [a, b.min(((-e - s_o) / den).next_up())])
        } else {
            (if s_o <= e { [a, b] } else { NONE }, if s_o >= -e { [a, b] } else { NONE })
        };
        (neg, pos, pos_near)
    }
}

/// A pending subtree: node and interval.
type Entry = (u32, f32, f32);

/// The children to enter: near first.
#[inline(always)]
fn children(f: &Frame, node: usize, n: &Node, a: f32, b: f32) -> (Option<Entry>, Option<Entry>) {
    let (neg, pos, pos_near) = f.split(n, a, b);
    let neg = (neg[0] <= neg[1]).then_some((node as u32 + 1, neg[0], neg[1]));
    let pos = (pos[0] <= pos[1]).then_some((n.offset, pos[0], pos[1]));
    if pos_near { (pos, neg) } else { (neg, pos) }
}

pub(super) fn intersect<P: Primitives + ?Sized>(bsp: &Bsp, prims: &P, ray: &Ray) -> Option<Hit> {
    let prepared = prims.prepare(ray)?;
    let mut t_best = ray.t_max;
    let mut best: Option<Hit> = None;
    for &i in &bsp.unbounded {
        counters::prim_test();
        if let Some(h) = prims.prim_intersect(i as usize, &prepared, t_best) {
            t_best = h.t;
            best = Some(h);
        }
    }
    let finish = |best: Option<Hit>| best.map(|h| prims.finish(ray, h));
    if bsp.nodes.is_empty() {
        return finish(best);
    }
    let Some(f) = Frame::new(bsp, ray, t_best) else { return finish(best) };
    let mut stack: [Entry; MAX_DEPTH] = [(0, 0.0, 0.0); MAX_DEPTH];
    let mut sp = 0;
    let (mut node, mut a, mut b) = (0usize, f.a, f.b);
    loop {
        counters::node_visit();
        let n = &bsp.nodes[node];
        if n.is_leaf() {
            for &r in &bsp.refs[n.offset as usize..(n.offset + n.count) as usize] {
                counters::prim_test();
                if let Some(h) = prims.prim_intersect(r as usize, &prepared, t_best) {
                    t_best = h.t;
                    best = Some(h);
                }
            }
        } else {
            match children(&f, node, n, a, b) {
                (Some(near), far) => {
                    if let Some(far) = far {
                        stack[sp] = far;
                        sp += 1;
                    }
                    (node, a, b) = (near.0 as usize, near.1, near.2);
                    continue;
                }
                (None, Some(far)) => {
                    (node, a, b) = (far.0 as usize, far.1, far.2);
                    continue;
                }
                (None, None) => {}
            }
        }
        // The next pending subtree the ray reaches before its best hit.
        loop {
            if sp == 0 {
                return finish(best);
            }
            sp -= 1;
            let (c, ca, cb) = stack[sp];
            let cb = cb.min(t_best);
            if ca <= cb {
                (node, a, b) = (c as usize, ca, cb);
                break;
            }
        }
    }
}

pub(super) fn occluded<P: Primitives + ?Sized>(bsp: &Bsp, prims: &P, ray: &Ray) -> bool {
    let Some(prepared) = prims.prepare(ray) else { return false };
    let t_max = ray.t_max;
    if bsp.unbounded.iter().any(|&i| {
        counters::prim_test();
        prims.prim_occluded(i as usize, &prepared, t_max)
    }) {
        return true;
    }
    if bsp.nodes.is_empty() {
        return false;
    }
    let Some(f) = Frame::new(bsp, ray, t_max) else { return false };
    let mut stack: [Entry; MAX_DEPTH] = [(0, 0.0, 0.0); MAX_DEPTH];
    let mut sp = 0;
    let (mut node, mut a, mut b) = (0usize, f.a, f.b);
    loop {
        counters::node_visit();
        let n = &bsp.nodes[node];
        if n.is_leaf() {
            for &r in &bsp.refs[n.offset as usize..(n.offset + n.count) as usize] {
                counters::prim_test();
                if prims.prim_occluded(r as usize, &prepared, t_max) {
                    return true;
                }
            }
        } else {
            match children(&f, node, n, a, b) {
                (Some(near), far) => {
                    if let Some(far) = far {
                        stack[sp] = far;
                        sp += 1;
                    }
                    (node, a, b) = (near.0 as usize, near.1, near.2);
                    continue;
                }
                (None, Some(far)) => {
                    (node, a, b) = (far.0 as usize, far.1, far.2);
                    continue;
                }
                (None, None) => {}
            }
        }
        if sp == 0 {
            return false;
        }
        sp -= 1;
        (node, a, b) = (stack[sp].0 as usize, stack[sp].1, stack[sp].2);
    }
}
