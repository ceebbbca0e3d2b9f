//! Front-to-back traversal without recursion (Havran 2000; pbrt-v4 `KdTreeAggregate`).
//!
//! The ray's interval is clipped to the root voxel by the conservative slab test,
//! then every interior node splits the current interval [t_a, t_b] at the plane's
//! t_s: the child the ray is in before the plane (below it when d ≥ 0 on that axis)
//! gets [t_a, t_s], the other [t_s, t_b]; the first is entered, the second pushed
//! on a fixed stack of [`MAX_DEPTH`] entries (one per level: it cannot overflow).
//!
//! Rounding, so that no cell the exact ray touches is skipped:
//! - t_s = (split − o)·(1/d) carries three roundings, |t_s − t̂_s| ≤ γ(3)|t_s|; each
//!   child's interval is widened by [`WIDEN`]·|t_s| (plus the smallest normal, for
//!   underflow), so the two overlap around the plane and both are visited when the
//!   exact crossing could fall in either; the root voxel's slabs are widened the
//!   same way.
//! - The primitive tests themselves round: the watertight triangle test may report
//!   a hit for a triangle the exact ray passes at up to ≈7u·R (R: the distance to
//!   the scene), and at a shared edge it must be free to pick either triangle. So
//!   the ray is treated as a cylinder of radius η = [`FAT`]·R: the plane's t is
//!   widened by η/|d_k| as well, and a ray parallel to a plane (d_k = ±0) visits
//!   both children when it passes within η of it (a ray lying in the plane
//!   included), else its side only. Subnormal d, whose reciprocal overflows, is
//!   divided instead.
//! - Any hit a leaf reports is kept, even slightly outside the leaf's interval, and
//!   the interval bounds only which nodes are entered: a popped node is skipped
//!   when its entry t lies beyond the best hit. So a hit just past a leaf's exit is
//!   never lost, and a closer one in a later leaf is never skipped: the search
//!   ends when every remaining node starts beyond the best hit, which is "best hit
//!   ≤ exit of the current leaf" made safe for the widened intervals.

use super::{KdTree, MAX_DEPTH};
use crate::accel::{Primitives, counters};
use crate::{Aabb, Hit, Ray};

/// Relative widening of plane and entry distances: 4ε = 8u bounds γ(3)/(1 − γ(3))
/// (the error of t_s) plus the rounding of the widening product itself.
pub(super) const WIDEN: f32 = 4.0 * f32::EPSILON;

/// The interval `[lo, hi]` that surely holds the exact value of a t computed with
/// three roundings. Infinities stay infinite; no NaN for non-NaN input.
#[inline(always)]
pub(super) fn widen(t: f32) -> (f32, f32) {
    let (a, b) = (t * (1.0 - WIDEN), t * (1.0 + WIDEN));
    (a.min(b) - f32::MIN_POSITIVE, a.max(b) + f32::MIN_POSITIVE)
}

/// A pushed subtree and its interval.
#[derive(Clone, Copy, Default)]
struct Todo {
    node: u32,
    t0: f32,
    t1: f32,
}

/// The ray as the traversal needs it: arrays of 4 so `axis` needs no bounds check.
struct KdRay {
    origin: [f32; 4],
    dir: [f32; 4],
    inv: [f32; 4],
    /// Whether the ray runs downwards on the axis (d < 0 or d = −0).
    negative: [bool; 4],
    /// Some 0 < |d| has an infinite reciprocal: divide instead.
    divide: bool,
    /// The lateral reach of the primitive tests around the ray ([`FAT`]), in world
    /// units, and along the ray per axis (η/|d_k|, at most `f32::MAX`).
    eta: f32,
    eta_t: [f32; 4],
}

/// How far from the exact ray a primitive test may still report a hit, relative to
/// R = the largest |vertex − origin| coordinate (bounded by the root voxel's
/// corners): the watertight test (Woop et al. 2013) is exact for vertices and a
/// ray perturbed by its roundings, v − o (u·R), the shear a_x − S_x·a_z (≈ 5u·R)
/// and the edge products (≈ u·R), ≈ 7u·R in all; 16u leaves margin. A cell the
/// exact ray misses by less than this may hold the primitive the test picks at a
/// shared edge, so the traversal treats the ray as a cylinder of that radius:
/// without it a ray grazing a splitting plane through a mesh edge leaks.
pub(super) const FAT: f32 = 8.0 * f32::EPSILON;

impl KdRay {
    fn new(ray: &Ray, bounds: &Aabb) -> KdRay {
        let d = ray.dir;
        let inv = [1.0 / d.x, 1.0 / d.y, 1.0 / d.z, 1.0];
        let divide = (0..3).any(|k| d[k] != 0.0 && !inv[k].is_finite());
        let reach = (bounds.min - ray.origin).abs().max((bounds.max - ray.origin).abs()).max_element();
        let eta = FAT * reach;
        let eta_t = |k: usize| (eta * inv[k].abs()).min(f32::MAX);
        KdRay {
            origin: [ray.origin.x, ray.origin.y, ray.origin.z, 0.0],
            dir: [d.x, d.y, d.z, 1.0],
            inv,
            negative: [d.x.is_sign_negative(), d.y.is_sign_negative(), d.z.is_sign_negative(), false],
            divide,
            eta,
            eta_t: [eta_t(0), eta_t(1), eta_t(2), 0.0],
        }
    }

    /// The t at which the ray meets the plane x_axis = split (d_axis ≠ 0).
    #[inline(always)]
    fn plane_t(&self, axis: usize, split: f32) -> f32 {
        let diff = split - self.origin[axis & 3];
        if self.divide { diff / self.dir[axis & 3] } else { diff * self.inv[axis & 3] }
    }

    /// The t interval over which the (fat) ray may meet the plane: [lo, hi] holds
    /// the exact crossing widened by η/|d_k|. For d_axis ≠ 0.
    #[inline(always)]
    fn plane_interval(&self, axis: usize, split: f32) -> (f32, f32) {
        let (lo, hi) = widen(self.plane_t(axis, split));
        (lo - self.eta_t[axis & 3], hi + self.eta_t[axis & 3])
    }
}

impl KdTree {
    /// The fat ray's interval inside the root voxel: the slab test of Kay & Kajiya
    /// with every slab distance widened like a plane's (so conservative, as Ize
    /// 2013's), and with true reciprocals: `SlabRay` clamps |d| below 1e-30, which
    /// is not conservative for such directions (their t reach 1e30 and beyond).
    #[inline]
    fn clip(&self, ray: &KdRay, t_min: f32, t_max: f32) -> Option<(f32, f32)> {
        if self.nodes.is_empty() {
            return None;
        }
        let (mut ta, mut tb) = (t_min, t_max);
        for k in 0..3 {
            let (lo, hi) = (self.bounds.min[k], self.bounds.max[k]);
            if ray.dir[k] == 0.0 {
                // Parallel: inside the slab for all t, or never.
                if ray.origin[k] < lo - ray.eta || ray.origin[k] > hi + ray.eta {
                    return None;
                }
                continue;
            }
            let ((a0, a1), (b0, b1)) = (ray.plane_interval(k, lo), ray.plane_interval(k, hi));
            ta = ta.max(a0.min(b0));
            tb = tb.min(a1.max(b1));
        }
        (ta <= tb).then_some((ta, tb))
    }
}

/// The outcome of an interior node: which children to enter, with what intervals.
enum Step {
    /// Enter `node` over [t0, t1] and push `push` for later.
    Both { node: usize, t1: f32, push: Todo },
    /// Enter one child over [t0, t1].
    One { node: usize, t0: f32, t1: f32 },
}

/// The split of interval [ta, tb] (ta ≤ tb) at interior node `idx`.
#[inline(always)]
fn step(tree: &KdTree, ray: &KdRay, idx: usize, ta: f32, tb: f32) -> Step {
    let n = tree.nodes[idx];
    let axis = n.axis();
    let (below, above) = (idx + 1, n.above());
    if ray.dir[axis & 3] == 0.0 {
        // Parallel to the plane: the origin's side, or both when the fat ray
        // touches the plane (a ray lying in it included).
        let dist = n.split() - ray.origin[axis & 3];
        return if dist.abs() <= ray.eta {
            Step::Both { node: below, t1: tb, push: Todo { node: above as u32, t0: ta, t1: tb } }
        } else if dist > 0.0 {
            Step::One { node: below, t0: ta, t1: tb }
        } else {
            Step::One { node: above, t0: ta, t1: tb }
        };
    }
    let (first, second) = if ray.negative[axis & 3] { (above, below) } else { (below, above) };
    let (lo, hi) = ray.plane_interval(axis, n.split());
    // One of the two holds whenever ta ≤ tb (lo ≤ hi).
    match (ta <= hi, lo <= tb) {
        (true, true) => {
            Step::Both { node: first, t1: tb.min(hi), push: Todo { node: second as u32, t0: ta.max(lo), t1: tb } }
        }
        (true, false) => Step::One { node: first, t0: ta, t1: tb.min(hi) },
        _ => Step::One { node: second, t0: ta.max(lo), t1: tb },
    }
}

pub(super) fn intersect<P: Primitives + ?Sized>(tree: &KdTree, prims: &P, ray: &Ray) -> Option<Hit> {
    let prepared = prims.prepare(ray)?;
    let mut t_max = ray.t_max;
    let mut best: Option<Hit> = None;
    for &i in &tree.unbounded {
        counters::prim_test();
        if let Some(h) = prims.prim_intersect(i as usize, &prepared, t_max) {
            t_max = h.t;
            best = Some(h);
        }
    }
    let kr = KdRay::new(ray, &tree.bounds);
    let Some((mut ta, mut tb)) = tree.clip(&kr, ray.t_min, t_max) else {
        return best.map(|h| prims.finish(ray, h));
    };
    let mut stack = [Todo::default(); MAX_DEPTH];
    let mut sp = 0usize;
    let mut node = 0usize;
    loop {
        counters::node_visit();
        let n = tree.nodes[node];
        if !n.is_leaf() {
            match step(tree, &kr, node, ta, tb) {
                Step::Both { node: near, t1, push } => {
                    stack[sp] = push;
                    sp += 1;
                    (node, tb) = (near, t1);
                }
                Step::One { node: next, t0, t1 } => (node, ta, tb) = (next, t0, t1),
            }
            continue;
        }
        for &r in tree.leaf_refs(&n) {
            counters::prim_test();
            if let Some(h) = prims.prim_intersect(r as usize, &prepared, t_max) {
                t_max = h.t;
                best = Some(h);
            }
        }
        // The next subtree that starts no later than the best hit.
        loop {
            if sp == 0 {
                return best.map(|h| prims.finish(ray, h));
            }
            sp -= 1;
            let e = stack[sp];
            if e.t0 <= t_max {
                (node, ta, tb) = (e.node as usize, e.t0, e.t1.min(t_max));
                break;
            }
        }
    }
}

pub(super) fn occluded<P: Primitives + ?Sized>(tree: &KdTree, prims: &P, ray: &Ray) -> bool {
    let Some(prepared) = prims.prepare(ray) else { return false };
    let t_max = ray.t_max;
    if tree.unbounded.iter().any(|&i| {
        counters::prim_test();
        prims.prim_occluded(i as usize, &prepared, t_max)
    }) {
        return true;
    }
    let kr = KdRay::new(ray, &tree.bounds);
    let Some((mut ta, mut tb)) = tree.clip(&kr, ray.t_min, t_max) else { return false };
    let mut stack = [Todo::default(); MAX_DEPTH];
    let mut sp = 0usize;
    let mut node = 0usize;
    loop {
        counters::node_visit();
        let n = tree.nodes[node];
        if !n.is_leaf() {
            match step(tree, &kr, node, ta, tb) {
                Step::Both { node: near, t1, push } => {
                    stack[sp] = push;
                    sp += 1;
                    (node, tb) = (near, t1);
                }
                Step::One { node: next, t0, t1 } => (node, ta, tb) = (next, t0, t1),
            }
            continue;
        }
        for &r in tree.leaf_refs(&n) {
            counters::prim_test();
            if prims.prim_occluded(r as usize, &prepared, t_max) {
                return true;
            }
        }
        if sp == 0 {
            return false;
        }
        sp -= 1;
        let e = stack[sp];
        (node, ta, tb) = (e.node as usize, e.t0, e.t1);
    }
}
