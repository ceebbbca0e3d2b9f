//! Single-ray traversal of the wide BVH: four slab tests at once (SSE lanes via
//! glam's `Vec4`, scalar elsewhere; an 8-wide node is two such groups), children
//! entered nearest first, the others pushed with their entry distance so that a
//! pop beyond the best hit is skipped without touching the node again.

use super::{EMPTY, LeafTri, Node, Nodes, WideBvh};
use crate::accel::counters;
use crate::numeric::gamma;
use crate::shape::WatertightRay;
use crate::{Ray, SlabRay};
use glam::{Vec3, Vec4};

/// A closest hit before its normal is computed.
pub(super) struct RawHit {
    pub t: f32,
    pub u: f32,
    pub v: f32,
    pub prim: u32,
}

/// The per-ray constants of the box test.
struct Slab4 {
    org: [Vec4; 3],
    inv: [Vec4; 3],
    /// Row of the near plane per axis (0/1, 2/3, 4/5); the far row is `near ^ 1`.
    near: [usize; 3],
    t_min: Vec4,
    /// Axes where the direction is exactly ±0: no slab distances there (the safe
    /// reciprocal would make an origin on a face plane miss), only whether the
    /// origin lies in the closed slab (see [`SlabRay`]).
    parallel: [bool; 3],
    /// Axes where it is non-zero but below 10⁻³⁰: `SlabRay`'s clamped
    /// reciprocal, so only the slab ends on the far side of 0 are kept (see
    /// [`SlabRay`]).
    tiny: [bool; 3],
    /// Any axis parallel or tiny: the traversal's `SPECIAL` copy, which tests
    /// for them (the common copy has no per-axis branches).
    special: bool,
}

/// Ize 2013: the far distances padded by 1 + 2γ(3) make the test conservative.
const FAR_PAD: f32 = 1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

impl Slab4 {
    fn new(ray: &Ray) -> Slab4 {
        debug_assert!((FAR_PAD - (1.0 + 2.0 * gamma(3))).abs() <= f32::EPSILON);
        let s = SlabRay::new(ray);
        let o = s.origin;
        let i = s.inv_dir;
        let row = |axis: usize, inv: f32| 2 * axis + usize::from(inv < 0.0);
        let parallel = [ray.dir.x == 0.0, ray.dir.y == 0.0, ray.dir.z == 0.0];
        let tiny = [0, 1, 2].map(|k| ray.dir[k] != 0.0 && ray.dir[k].abs() < crate::aabb::MIN_DIR);
        Slab4 {
            org: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            inv: [Vec4::splat(i.x), Vec4::splat(i.y), Vec4::splat(i.z)],
            near: [row(0, i.x), row(1, i.y), row(2, i.z)],
            t_min: Vec4::splat(ray.t_min),
            parallel,
            tiny,
            special: parallel.iter().chain(&tiny).any(|&b| b),
        }
    }

    /// Entry distances of a node's `W` children and the mask of those entered
    /// before `t_max`.
    #[inline(always)]
    fn test<const W: usize, const SPECIAL: bool>(&self, node: &Node<W>, t_max: f32) -> ([f32; W], u32) {
        let mut tn = [0.0; W];
        let mut mask = 0;
        for g in 0..W / 4 {
            let row = |r: usize| Vec4::from_slice(&node.bounds[r][4 * g..4 * g + 4]);
            let (t, m) = self.test4::<SPECIAL>(row, t_max);
            t.write_to_slice(&mut tn[4 * g..4 * g + 4]);
            mask |= m << (4 * g);
        }
        (tn, mask)
    }

    /// Entry distances of four boxes (`row(r)`: row r of their bounds) and the mask
    /// of those entered before `t_max`.
    #[inline(always)]
    fn test4<const SPECIAL: bool>(&self, row: impl Fn(usize) -> Vec4, t_max: f32) -> (Vec4, u32) {
        let mut tn = self.t_min;
        let mut tf = Vec4::splat(f32::INFINITY);
        let mut inside = 0b1111;
        for axis in 0..3 {
            if SPECIAL && self.parallel[axis] {
                let (lo, hi) = (row(2 * axis), row(2 * axis + 1));
                inside &= (lo.cmple(self.org[axis]) & self.org[axis].cmple(hi)).bitmask();
                continue;
            }
            let near = row(self.near[axis]);
            let far = row(self.near[axis] ^ 1);
            let (mut a, mut b) = ((near - self.org[axis]) * self.inv[axis], (far - self.org[axis]) * self.inv[axis]);
            if SPECIAL && self.tiny[axis] {
                a = Vec4::select(a.cmpgt(Vec4::ZERO), a, Vec4::NEG_INFINITY);
                b = Vec4::select(b.cmplt(Vec4::ZERO), b, Vec4::INFINITY);
            }
            tn = tn.max(a);
            tf = tf.min(b);
        }
        // Negative far distances (t_min < 0) are padded toward +∞ (see `SlabRay`).
        let pad = Vec4::select(tf.cmplt(Vec4::ZERO), Vec4::splat(crate::aabb::FAR_PAD_NEG), Vec4::splat(FAR_PAD));
        let tf = (tf * pad).min(Vec4::splat(t_max));
        (tn, tn.cmple(tf).bitmask() & inside)
    }
}

#[inline(always)]
fn test_leaf(tris: &[LeafTri], w: &mut WatertightRay, best: &mut Option<RawHit>) {
    for tri in tris {
        counters::prim_test();
        let [a, b, c] = tri.v.map(Vec3::from_array);
        if let Some((t, u, v)) = w.intersect(a, b, c) {
            w.t_max = t;
            *best = Some(RawHit { t, u, v, prim: tri.prim });
        }
    }
}

/// A pushed subtree: (child, count, entry distance).
type Entry = (u32, u32, f32);

/// Stack depth: up to seven pushes per level (8-wide) of a tree at most 64 deep.
const STACK: usize = 7 * 64 + 4;

/// The traversal stack, left uninitialised: zeroing 2 KiB per ray cost more than
/// the traversal of a typical primary ray.
struct Stack<T: Copy>([core::mem::MaybeUninit<T>; STACK]);

impl<T: Copy> Stack<T> {
    #[inline(always)]
    fn new() -> Stack<T> {
        Stack([const { core::mem::MaybeUninit::uninit() }; STACK])
    }

    #[inline(always)]
    fn set(&mut self, i: usize, e: T) {
        self.0[i] = core::mem::MaybeUninit::new(e);
    }

    /// Reads slot `i`, which must have been `set` since the stack was made.
    #[inline(always)]
    fn get(&self, i: usize) -> T {
        // SAFETY: the traversal pops only slots it pushed (sp counts them).
        unsafe { self.0[i].assume_init() }
    }
}

pub(super) fn intersect(bvh: &WideBvh, ray: &Ray) -> Option<RawHit> {
    let mut w = WatertightRay::new(ray)?;
    let mut best = None;
    if let Some((first, count)) = bvh.root_leaf {
        test_leaf(&bvh.tris[first as usize..(first + count) as usize], &mut w, &mut best);
        return best;
    }
    if bvh.nodes.is_empty() {
        return None;
    }
    let slab = Slab4::new(ray);
    match (&bvh.nodes, slab.special) {
        (Nodes::W4(nodes), false) => closest::<4, false>(nodes, &bvh.tris, &slab, w),
        (Nodes::W4(nodes), true) => closest::<4, true>(nodes, &bvh.tris, &slab, w),
        (Nodes::W8(nodes), false) => closest::<8, false>(nodes, &bvh.tris, &slab, w),
        (Nodes::W8(nodes), true) => closest::<8, true>(nodes, &bvh.tris, &slab, w),
    }
}

/// The closest hit below the root `nodes[0]`.
#[inline(always)]
fn closest<const W: usize, const SPECIAL: bool>(
    nodes: &[Node<W>],
    tris: &[LeafTri],
    slab: &Slab4,
    mut w: WatertightRay,
) -> Option<RawHit> {
    let mut best = None;
    let mut stack = Stack::<Entry>::new();
    let mut sp = 0;
    let mut node = 0u32;
    loop {
        counters::node_visit();
        let n = &nodes[node as usize];
        let (tn, mut mask) = slab.test::<W, SPECIAL>(n, w.t_max);
        // Hit children sorted by entry distance (insertion sort of ≤ W); all but the
        // nearest pushed farthest first, so they pop nearest first.
        let mut hits: [Entry; W] = [(0, 0, 0.0); W];
        let mut k = 0;
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let e = (n.child[lane], n.count[lane], tn[lane]);
            let mut i = k;
            while i > 0 && hits[i - 1].2 > e.2 {
                hits[i] = hits[i - 1];
                i -= 1;
            }
            hits[i] = e;
            k += 1;
        }
        for i in (1..k).rev() {
            stack.set(sp, hits[i]);
            sp += 1;
        }
        let next = (k > 0).then_some(hits[0]);
        let mut go = next;
        loop {
            match go {
                Some((child, 0, _)) => {
                    node = child;
                    break;
                }
                Some((child, count, _)) => {
                    debug_assert!(count != EMPTY);
                    test_leaf(&tris[child as usize..(child + count) as usize], &mut w, &mut best);
                }
                None => {}
            }
            // Pop the next subtree still worth entering.
            loop {
                if sp == 0 {
                    return best;
                }
                sp -= 1;
                let e = stack.get(sp);
                if e.2 <= w.t_max {
                    go = Some(e);
                    break;
                }
            }
        }
    }
}

pub(super) fn occluded(bvh: &WideBvh, ray: &Ray) -> bool {
    let Some(w) = WatertightRay::new(ray) else { return false };
    if let Some((first, count)) = bvh.root_leaf {
        return any_hit(&bvh.tris[first as usize..(first + count) as usize], &w);
    }
    if bvh.nodes.is_empty() {
        return false;
    }
    let slab = Slab4::new(ray);
    let (tris, t_max) = (&bvh.tris, ray.t_max);
    match (&bvh.nodes, slab.special) {
        (Nodes::W4(nodes), false) => any_below::<4, false>(nodes, tris, &slab, &w, t_max),
        (Nodes::W4(nodes), true) => any_below::<4, true>(nodes, tris, &slab, &w, t_max),
        (Nodes::W8(nodes), false) => any_below::<8, false>(nodes, tris, &slab, &w, t_max),
        (Nodes::W8(nodes), true) => any_below::<8, true>(nodes, tris, &slab, &w, t_max),
    }
}

#[inline(always)]
fn any_hit(tris: &[LeafTri], w: &WatertightRay) -> bool {
    tris.iter().any(|tri| {
        counters::prim_test();
        let [a, b, c] = tri.v.map(Vec3::from_array);
        w.intersect(a, b, c).is_some()
    })
}

/// Whether any triangle below the root `nodes[0]` is hit (children in lane order:
/// the first hit ends the query, so ordering would cost without paying).
#[inline(always)]
fn any_below<const W: usize, const SPECIAL: bool>(
    nodes: &[Node<W>],
    tris: &[LeafTri],
    slab: &Slab4,
    w: &WatertightRay,
    t_max: f32,
) -> bool {
    let mut stack = Stack::<u32>::new();
    let mut sp = 0;
    let mut node = 0u32;
    loop {
        counters::node_visit();
        let n = &nodes[node as usize];
        let (_, mut mask) = slab.test::<W, SPECIAL>(n, t_max);
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            if n.count[lane] == 0 {
                stack.set(sp, n.child[lane]);
                sp += 1;
            } else if any_hit(&tris[n.child[lane] as usize..(n.child[lane] + n.count[lane]) as usize], w) {
                return true;
            }
        }
        if sp == 0 {
            return false;
        }
        sp -= 1;
        node = stack.get(sp);
    }
}
