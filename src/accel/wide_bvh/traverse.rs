//! Single-ray traversal of the 4-wide BVH: four slab tests at once (SSE lanes via
//! glam's `Vec4`, scalar elsewhere), children entered nearest first, the others
//! pushed with their entry distance so that a pop beyond the best hit is skipped
//! without touching the node again.

use super::{EMPTY, LeafTri, Node4, WideBvh};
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
        Slab4 {
            org: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            inv: [Vec4::splat(i.x), Vec4::splat(i.y), Vec4::splat(i.z)],
            near: [row(0, i.x), row(1, i.y), row(2, i.z)],
            t_min: Vec4::splat(ray.t_min),
            parallel: [ray.dir.x == 0.0, ray.dir.y == 0.0, ray.dir.z == 0.0],
            tiny: [0, 1, 2].map(|k| ray.dir[k] != 0.0 && ray.dir[k].abs() < crate::aabb::MIN_DIR),
        }
    }

    /// Entry distances of the four children and the mask of those entered before
    /// `t_max`.
    #[inline(always)]
    fn test(&self, node: &Node4, t_max: f32) -> (Vec4, u32) {
        let b = &node.bounds;
        let mut tn = self.t_min;
        let mut tf = Vec4::splat(f32::INFINITY);
        let mut inside = 0b1111;
        for axis in 0..3 {
            if self.parallel[axis] {
                let (lo, hi) = (Vec4::from_array(b[2 * axis]), Vec4::from_array(b[2 * axis + 1]));
                inside &= (lo.cmple(self.org[axis]) & self.org[axis].cmple(hi)).bitmask();
                continue;
            }
            let near = Vec4::from_array(b[self.near[axis]]);
            let far = Vec4::from_array(b[self.near[axis] ^ 1]);
            let (mut a, mut b) = ((near - self.org[axis]) * self.inv[axis], (far - self.org[axis]) * self.inv[axis]);
            if self.tiny[axis] {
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

/// Stack depth: up to three pushes per level of a tree at most 64 deep.
const STACK: usize = 3 * 64 + 4;

/// The traversal stack, left uninitialised: zeroing 2 KiB per ray cost more than
/// the traversal of a typical primary ray.
struct Stack([core::mem::MaybeUninit<Entry>; STACK]);

impl Stack {
    #[inline(always)]
    fn new() -> Stack {
        Stack([const { core::mem::MaybeUninit::uninit() }; STACK])
    }

    #[inline(always)]
    fn set(&mut self, i: usize, e: Entry) {
        self.0[i] = core::mem::MaybeUninit::new(e);
    }

    /// Reads slot `i`, which must have been `set` since the stack was made.
    #[inline(always)]
    fn get(&self, i: usize) -> Entry {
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
    let mut stack = Stack::new();
    let mut sp = 0;
    let mut node = 0u32;
    loop {
        counters::node_visit();
        let n = &bvh.nodes[node as usize];
        let (tn, mut mask) = slab.test(n, w.t_max);
        let tn = tn.to_array();
        // Hit children sorted by entry distance (insertion sort of ≤ 4); all but the
        // nearest pushed farthest first, so they pop nearest first.
        let mut hits: [Entry; 4] = [(0, 0, 0.0); 4];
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
                    test_leaf(&bvh.tris[child as usize..(child + count) as usize], &mut w, &mut best);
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
    let any = |tris: &[LeafTri]| {
        tris.iter().any(|tri| {
            counters::prim_test();
            let [a, b, c] = tri.v.map(Vec3::from_array);
            w.intersect(a, b, c).is_some()
        })
    };
    if let Some((first, count)) = bvh.root_leaf {
        return any(&bvh.tris[first as usize..(first + count) as usize]);
    }
    if bvh.nodes.is_empty() {
        return false;
    }
    let slab = Slab4::new(ray);
    let mut stack = [0u32; STACK];
    let mut sp = 0;
    let mut node = 0u32;
    loop {
        counters::node_visit();
        let n = &bvh.nodes[node as usize];
        let (_, mut mask) = slab.test(n, ray.t_max);
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            if n.count[lane] == 0 {
                stack[sp] = n.child[lane];
                sp += 1;
            } else if any(&bvh.tris[n.child[lane] as usize..(n.child[lane] + n.count[lane]) as usize]) {
                return true;
            }
        }
        if sp == 0 {
            return false;
        }
        sp -= 1;
        node = stack[sp];
    }
}
