//! Single-ray traversal of the wide BVH: four slab tests at once (glam's `Vec4`
//! lanes: SSE2 on x86-64, NEON on aarch64, else scalar; an 8-wide node is two
//! such groups, or one AVX test), children
//! entered nearest first, the others pushed with their entry distance so that a
//! pop beyond the best hit is skipped without touching the node again.

use super::{EMPTY, Node, Nodes, Tri4, WideBvh};
use crate::accel::counters;
use crate::numeric::gamma;
use crate::shape::{Edges, WatertightRay};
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
    /// Any axis parallel or tiny, or t_min < 0: the traversal's `SPECIAL` copy,
    /// which tests for them (the common copy has no per-axis branches, and pads
    /// every far distance by `FAR_PAD`; see [`Slab4::test4`]).
    special: bool,
}

/// Ize 2013: the far distances padded by 1 + 2γ(3) make the test conservative.
const FAR_PAD: f32 = 1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

impl Slab4 {
    #[inline(always)]
    fn new(ray: &Ray) -> Slab4 {
        debug_assert!((FAR_PAD - (1.0 + 2.0 * gamma(3))).abs() <= f32::EPSILON);
        // `SlabRay`'s safe reciprocal and its parallel / tiny axes, formed in
        // four lanes at once (the per-axis form was ~40 instructions of flag
        // logic per ray, measured on rays that miss at the root).
        let (o, d) = (ray.origin, Vec4::new(ray.dir.x, ray.dir.y, ray.dir.z, 1.0));
        let min_dir = Vec4::splat(crate::aabb::MIN_DIR);
        let small = d.abs().cmplt(min_dir);
        let i = Vec4::ONE / Vec4::select(small, min_dir.copysign(d), d);
        let (small, zero) = (small.bitmask(), d.cmpeq(Vec4::ZERO).bitmask());
        let bits = |m: u32| [m & 1 != 0, m & 2 != 0, m & 4 != 0];
        let row = |axis: usize, inv: f32| 2 * axis + usize::from(inv < 0.0);
        // (Invalid rays reach here too, refused at the first leaf: NaN ≠ NaN.)
        debug_assert!(
            !ray.is_valid() || {
                let s = SlabRay::new(ray);
                Vec3::new(i.x, i.y, i.z) == s.inv_dir
                    && bits(zero) == <[bool; 3]>::from(s.parallel)
                    && bits(small & !zero) == <[bool; 3]>::from(s.tiny)
            }
        );
        Slab4 {
            org: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            inv: [Vec4::splat(i.x), Vec4::splat(i.y), Vec4::splat(i.z)],
            near: [row(0, i.x), row(1, i.y), row(2, i.z)],
            t_min: Vec4::splat(ray.t_min),
            parallel: bits(zero),
            tiny: bits(small & !zero),
            special: small & 0b111 != 0 || !(ray.t_min >= 0.0),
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
            // min(+∞, b) is b, NaN too (glam's min is `self < rhs ? self : rhs`
            // on every backend): the first axis's far distances are tf themselves.
            tf = if axis == 0 { b } else { tf.min(b) };
        }
        // Negative far distances (t_min < 0) are padded toward +∞ (see `SlabRay`).
        // Where t_min ≥ 0 (the common copy), a lane with tf < 0 is refused
        // whichever factor pads it (near 1, neither rounds tf to 0; tn ≥ 0):
        // the same mask without the select.
        let pad = if SPECIAL {
            Vec4::select(tf.cmplt(Vec4::ZERO), Vec4::splat(crate::aabb::FAR_PAD_NEG), Vec4::splat(FAR_PAD))
        } else {
            Vec4::splat(FAR_PAD)
        };
        let tf = (tf * pad).min(Vec4::splat(t_max));
        (tn, tn.cmple(tf).bitmask() & inside)
    }
}

/// A node's box test for a ray: entry distances of its `W` children and the mask
/// of those entered before `t_max`.
trait Lanes<const W: usize> {
    /// The entry distances, as the test leaves them (in a register for AVX):
    /// read as an array only where two or more children are hit, so the AVX
    /// single-child descent stores none (the SSE test writes its array).
    type Dist: Copy + Into<[f32; W]>;
    fn test(&self, node: &Node<W>, t_max: f32) -> (Self::Dist, u32);
}

/// The SSE test ([`Slab4::test`]), `SPECIAL` for rays with parallel or tiny
/// axes or t_min < 0 ([`Slab4::special`]).
struct Sse<'a, const SPECIAL: bool>(&'a Slab4);

impl<const W: usize, const SPECIAL: bool> Lanes<W> for Sse<'_, SPECIAL> {
    type Dist = [f32; W];
    #[inline(always)]
    fn test(&self, node: &Node<W>, t_max: f32) -> ([f32; W], u32) {
        self.0.test::<W, SPECIAL>(node, t_max)
    }
}

/// The AVX test of 8-wide nodes: [`Slab4::test4`]'s arithmetic on 8 lanes at once,
/// operation for operation, so the masks and distances are the SSE path's.
#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{FAR_PAD, Lanes, Node, Slab4};
    use core::arch::x86_64::*;

    pub(super) struct Avx<const SPECIAL: bool> {
        org: [__m256; 3],
        inv: [__m256; 3],
        /// Byte offsets of the near and far rows per axis in `Node::bounds`:
        /// as row numbers they were shifted again at every node (measured).
        near: [usize; 3],
        far: [usize; 3],
        t_min: __m256,
        parallel: [bool; 3],
        tiny: [bool; 3],
    }

    /// Bytes per row of `Node::<8>::bounds`.
    const ROW: usize = core::mem::size_of::<[f32; 8]>();

    impl<const SPECIAL: bool> Avx<SPECIAL> {
        #[target_feature(enable = "avx")]
        pub(super) fn new(s: &Slab4) -> Avx<SPECIAL> {
            let splat = |v: glam::Vec4| _mm256_set1_ps(v.x);
            Avx {
                org: s.org.map(splat),
                inv: s.inv.map(splat),
                near: s.near.map(|r| r * ROW),
                far: s.near.map(|r| (r ^ 1) * ROW),
                t_min: splat(s.t_min),
                parallel: s.parallel,
                tiny: s.tiny,
            }
        }

        #[target_feature(enable = "avx")]
        #[inline]
        fn test8(&self, node: &Node<8>, t_max: f32) -> (Dist8, u32) {
            // SAFETY: [f32; 8] and __m256 have the same size and any bits are valid.
            let row = |r: usize| unsafe { core::mem::transmute::<[f32; 8], __m256>(node.bounds[r]) };
            // SAFETY: `near` and `far` are offsets of whole rows (below 6·ROW) of
            // the 32-byte aligned `bounds` (`Node` is `align(32)`, `bounds` first).
            let at = |off: usize| unsafe { _mm256_load_ps(node.bounds.as_ptr().cast::<u8>().add(off).cast::<f32>()) };
            let mut tn = self.t_min;
            let mut tf = _mm256_set1_ps(f32::INFINITY);
            let mut inside = 0xff;
            for axis in 0..3 {
                let o = self.org[axis];
                if SPECIAL && self.parallel[axis] {
                    let (lo, hi) = (row(2 * axis), row(2 * axis + 1));
                    let m = _mm256_and_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(lo, o), _mm256_cmp_ps::<_CMP_LE_OQ>(o, hi));
                    inside &= _mm256_movemask_ps(m) as u32;
                    continue;
                }
                let near = at(self.near[axis]);
                let far = at(self.far[axis]);
                let mut a = _mm256_mul_ps(_mm256_sub_ps(near, o), self.inv[axis]);
                let mut b = _mm256_mul_ps(_mm256_sub_ps(far, o), self.inv[axis]);
                if SPECIAL && self.tiny[axis] {
                    let zero = _mm256_setzero_ps();
                    a = _mm256_blendv_ps(_mm256_set1_ps(f32::NEG_INFINITY), a, _mm256_cmp_ps::<_CMP_GT_OQ>(a, zero));
                    b = _mm256_blendv_ps(_mm256_set1_ps(f32::INFINITY), b, _mm256_cmp_ps::<_CMP_LT_OQ>(b, zero));
                }
                // glam's max/min are minps/maxps with the same operand order.
                // The first axis's far distance is tf itself: min(+∞, b) is b,
                // NaN too (minps is `a < b ? a : b`).
                tn = _mm256_max_ps(tn, a);
                tf = if axis == 0 { b } else { _mm256_min_ps(tf, b) };
            }
            let pad = if SPECIAL {
                let neg = _mm256_cmp_ps::<_CMP_LT_OQ>(tf, _mm256_setzero_ps());
                _mm256_blendv_ps(_mm256_set1_ps(FAR_PAD), _mm256_set1_ps(crate::aabb::FAR_PAD_NEG), neg)
            } else {
                _mm256_set1_ps(FAR_PAD)
            };
            let tf = _mm256_min_ps(_mm256_mul_ps(tf, pad), _mm256_set1_ps(t_max));
            let hit = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(tn, tf)) as u32 & inside;
            (Dist8(tn), hit)
        }
    }

    /// Eight entry distances in an AVX register.
    #[derive(Clone, Copy)]
    pub(super) struct Dist8(__m256);

    impl From<Dist8> for [f32; 8] {
        #[inline(always)]
        fn from(d: Dist8) -> [f32; 8] {
            // SAFETY: [f32; 8] and __m256 have the same size and any bits are valid.
            unsafe { core::mem::transmute::<__m256, [f32; 8]>(d.0) }
        }
    }

    impl<const SPECIAL: bool> Lanes<8> for Avx<SPECIAL> {
        type Dist = Dist8;
        #[inline(always)]
        fn test(&self, node: &Node<8>, t_max: f32) -> (Dist8, u32) {
            // SAFETY: an `Avx` is made only by `new`, itself only called where AVX
            // was detected (see `intersect_avx`, `occluded_avx`), so the CPU has AVX.
            unsafe { self.test8(node, t_max) }
        }
    }
}

/// The blocks of the leaf of `count` triangles from block `first`.
#[inline(always)]
fn leaf_blocks(blocks: &[Tri4], first: u32, count: u32) -> &[Tri4] {
    &blocks[first as usize..(first + Tri4::blocks_of(count)) as usize]
}

/// The lanes of a leaf's `N` (4, or 8 for two blocks) next lanes that hold
/// triangles, `left` (≥ 1) of the leaf's triangles being in them and after.
#[inline(always)]
fn live_lanes<const N: u32>(left: u32) -> u32 {
    ((1 << N) - 1) >> (N - left.min(N))
}

/// The kept lanes of `mask` decided in lane order, `block(lane)` the block of a
/// lane (its triangle at `lane % 4` there), `found` told of each hit: whether it
/// said to stop (see [`leaf_hits`]).
#[inline(always)]
fn kept_hits<'b, const ANY_HIT: bool, const N: usize>(
    w: &mut WatertightRay,
    mut mask: u32,
    edges: &Edges<N>,
    block: impl Fn(usize) -> &'b Tri4,
    found: &mut impl FnMut(&mut WatertightRay, u32, (f32, f32, f32)) -> bool,
) -> bool {
    while mask != 0 {
        let lane = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        let b = block(lane);
        if let Some(hit) = w.decide_lane::<ANY_HIT, N>(&b.v, edges, lane)
            && found(w, b.prim[lane % 4], hit)
        {
            return true;
        }
    }
    false
}

/// The hits among a leaf's triangles, four at a time: the lanes the four-lane
/// edge test keeps are decided in lane order by the scalar test's remainder,
/// as the scalar test would one by one, with the ray as `found` leaves it.
/// `found(w, prim, (t, u, v))` is told of each hit and says whether to stop;
/// the answer is whether it did. The one walk of [`test_leaf`] and [`any_hit`].
/// `EIGHT`: two blocks at a time in eight AVX lanes (`edges8`), decided in the
/// same lane order; set only by the AVX traversal ([`intersect_avx`],
/// [`occluded_avx`]), so only where the CPU has AVX.
#[inline(always)]
fn leaf_hits<const ANY_HIT: bool, const EIGHT: bool>(
    blocks: &[Tri4],
    first: u32,
    count: u32,
    w: &mut WatertightRay,
    mut found: impl FnMut(&mut WatertightRay, u32, (f32, f32, f32)) -> bool,
) -> bool {
    let mut left = count;
    #[cfg_attr(not(target_arch = "x86_64"), allow(unused_mut))]
    let mut bl = leaf_blocks(blocks, first, count);
    #[cfg(target_arch = "x86_64")]
    if EIGHT {
        while let [lo, hi, rest @ ..] = bl {
            let live = live_lanes::<8>(left);
            left = left.saturating_sub(8);
            bl = rest;
            counters::prim_tests(live.count_ones());
            // SAFETY: EIGHT is set only by the AVX traversal (`intersect_avx`,
            // `occluded_avx`), called only where the CPU has AVX.
            let (mask, edges) = unsafe { w.edges8(&lo.v, &hi.v) };
            let mut kept = mask & live;
            if kept != 0 && w.refuses_behind() {
                // SAFETY: as above.
                kept = unsafe { w.refuse_behind8(kept, &edges) };
            }
            if kept_hits::<ANY_HIT, 8>(w, kept, &edges, |lane| if lane < 4 { lo } else { hi }, &mut found) {
                return true;
            }
        }
    }
    for block in bl {
        let live = live_lanes::<4>(left);
        left = left.saturating_sub(4);
        counters::prim_tests(live.count_ones());
        let (mask, edges) = w.edges4(&block.v);
        let mut kept = mask & live;
        if kept != 0 && w.refuses_behind() {
            kept = w.refuse_behind4(kept, &edges);
        }
        if kept_hits::<ANY_HIT, 4>(w, kept, &edges, |_| block, &mut found) {
            return true;
        }
    }
    false
}

/// The closest hit of a leaf's triangles, `w.t_max` lowered to it.
#[inline(always)]
fn test_leaf<const EIGHT: bool>(
    blocks: &[Tri4],
    first: u32,
    count: u32,
    w: &mut WatertightRay,
    best: &mut Option<RawHit>,
) {
    leaf_hits::<false, EIGHT>(blocks, first, count, w, |w, prim, (t, u, v)| {
        w.t_max = t;
        *best = Some(RawHit { t, u, v, prim });
        false
    });
}

/// Node `i`, an inner child of a node of `nodes` (or the root of a tree that
/// has nodes), without the bounds check.
#[inline(always)]
fn node<const W: usize>(nodes: &[Node<W>], i: u32) -> &Node<W> {
    debug_assert!((i as usize) < nodes.len());
    // SAFETY: `i` is 0 (the traversals return first where `nodes` is empty) or
    // an inner child's index, each below `nodes.len()`: the collapse makes them
    // so and asserts it at every build (`Collapser::run`).
    unsafe { nodes.get_unchecked(i as usize) }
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
    #[cfg(target_arch = "x86_64")]
    if bvh.avx
        && bvh.root_leaf.is_none()
        && let Nodes::W8(nodes) = &bvh.nodes
    {
        // SAFETY: `bvh.avx` is set only where the CPU has AVX and POPCNT (`super::has_avx`).
        return unsafe { intersect_avx(nodes, &bvh.blocks, ray) };
    }
    intersect_portable(bvh, ray)
}

/// [`intersect`] without the AVX copy (a single-leaf root, 4-wide nodes, or a
/// CPU without AVX): out of line, so that the AVX path's caller keeps no stack
/// frame for these copies' locals (20–25 instructions per ray, measured).
#[inline(never)]
fn intersect_portable(bvh: &WideBvh, ray: &Ray) -> Option<RawHit> {
    if let Some((first, count)) = bvh.root_leaf {
        let mut w = WatertightRay::new(ray)?;
        let mut best = None;
        test_leaf::<false>(&bvh.blocks, first, count, &mut w, &mut best);
        return best;
    }
    if bvh.nodes.is_empty() {
        return None;
    }
    let slab = Slab4::new(ray);
    let blocks = &bvh.blocks;
    match (&bvh.nodes, slab.special) {
        (Nodes::W4(nodes), false) => closest::<_, false>(nodes, blocks, &Sse::<false>(&slab), ray),
        (Nodes::W4(nodes), true) => closest::<_, false>(nodes, blocks, &Sse::<true>(&slab), ray),
        (Nodes::W8(nodes), false) => closest::<_, false>(nodes, blocks, &Sse::<false>(&slab), ray),
        (Nodes::W8(nodes), true) => closest::<_, false>(nodes, blocks, &Sse::<true>(&slab), ray),
    }
}

/// [`intersect`] over 8-wide nodes with the AVX box test, the per-ray setup
/// included: compiled for AVX as a whole, it takes a third of the instructions
/// it took in the SSE caller (measured on rays that miss at the root). With
/// POPCNT too (every AVX CPU has it): the child ranks' `count_ones` is one
/// instruction, not baseline x86-64's bit-twiddling sequence (measured: 7% of
/// `thin_triangles`' bounce-ray instructions).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,popcnt")]
fn intersect_avx(nodes: &[Node<8>], blocks: &[Tri4], ray: &Ray) -> Option<RawHit> {
    if nodes.is_empty() {
        return None;
    }
    let slab = Slab4::new(ray);
    if slab.special {
        closest::<8, true>(nodes, blocks, &avx::Avx::<true>::new(&slab), ray)
    } else {
        closest::<8, true>(nodes, blocks, &avx::Avx::<false>::new(&slab), ray)
    }
}

/// [`occluded`] over 8-wide nodes with the AVX box test, the per-ray setup
/// included (see [`intersect_avx`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,popcnt")]
fn occluded_avx(nodes: &[Node<8>], blocks: &[Tri4], ray: &Ray) -> bool {
    if nodes.is_empty() {
        return false;
    }
    let slab = Slab4::new(ray);
    if slab.special {
        any_below::<8, true>(nodes, blocks, &avx::Avx::<true>::new(&slab), ray)
    } else {
        any_below::<8, true>(nodes, blocks, &avx::Avx::<false>::new(&slab), ray)
    }
}

/// The closest hit below the root `nodes[0]` (`nodes` not empty: the root is
/// read unchecked, as every inner child, see [`node`]).
///
/// Children are entered nearest first, ties in lane order; a node with one child
/// hit goes straight down, with two pushes the farther, with more puts each at
/// its place by rank (the nearest on top) — the common cases without a sort
/// (Wald et al. 2014, Embree's BVH8 traversal).
///
/// The watertight ray is formed at the first leaf, in a second copy of the
/// loop: a ray that reaches none (beside the mesh, or leaving it) is answered
/// without its permutation, shear and divisions, and no `Option` is checked per
/// leaf (that form cost 6–9% on the bunny).
#[inline(always)]
fn closest<const W: usize, const EIGHT: bool>(
    nodes: &[Node<W>],
    blocks: &[Tri4],
    lanes: &impl Lanes<W>,
    ray: &Ray,
) -> Option<RawHit> {
    let mut stack = Stack::<Entry>::new();
    let mut sp = 0;
    // The subtree being entered: (child, count), count 0 for an inner node.
    let (mut child, mut count) = (0u32, 0u32);
    // Down to the first leaf without the watertight ray; t_max is the ray's.
    while count == 0 {
        counters::node_visit();
        let n = node(nodes, child);
        let (tn, mask) = lanes.test(n, ray.t_max);
        (child, count) =
            if mask != 0 { enter(n, tn, mask, &mut stack, &mut sp) } else { pop(&stack, &mut sp, ray.t_max)? };
    }
    // `new` also rejects an invalid ray, which the box tests may have let in
    // (a zero direction lies in every slab that holds its origin).
    let mut w = WatertightRay::new(ray)?;
    let mut best = None;
    loop {
        if count == 0 {
            counters::node_visit();
            let n = node(nodes, child);
            let (tn, mask) = lanes.test(n, w.t_max);
            if mask != 0 {
                (child, count) = enter(n, tn, mask, &mut stack, &mut sp);
                continue;
            }
        } else {
            debug_assert!(count != EMPTY);
            test_leaf::<EIGHT>(blocks, child, count, &mut w, &mut best);
        }
        let Some(next) = pop(&stack, &mut sp, w.t_max) else { return best };
        (child, count) = next;
    }
}

/// The next pushed subtree whose entry distance is within `t_max`, `None` when
/// none is left.
#[inline(always)]
fn pop(stack: &Stack<Entry>, sp: &mut usize, t_max: f32) -> Option<(u32, u32)> {
    while *sp != 0 {
        *sp -= 1;
        let e = stack.get(*sp);
        if e.2 <= t_max {
            return Some((e.0, e.1));
        }
    }
    None
}

/// The subtree to enter next among the children of `n` in `mask` (not empty),
/// entry distances `tn`; the others pushed, the nearest on top.
#[inline(always)]
fn enter<const W: usize>(
    n: &Node<W>,
    tn: impl Into<[f32; W]>,
    mut mask: u32,
    stack: &mut Stack<Entry>,
    sp: &mut usize,
) -> (u32, u32) {
    debug_assert!(mask != 0);
    let all = mask;
    let a = mask.trailing_zeros() as usize;
    mask &= mask - 1;
    if mask == 0 {
        return (n.child[a], n.count[a]);
    }
    let tn: [f32; W] = tn.into();
    let b = mask.trailing_zeros() as usize;
    mask &= mask - 1;
    let (ea, eb) = ((n.child[a], n.count[a], tn[a]), (n.child[b], n.count[b], tn[b]));
    if mask == 0 {
        // Indexed, not branched on (the order is a coin toss per node).
        let pair = [ea, eb];
        let swap = usize::from(eb.2 < ea.2);
        let (near, far) = (pair[swap], pair[swap ^ 1]);
        stack.set(*sp, far);
        *sp += 1;
        return (near.0, near.1);
    }
    // Three or more: each goes straight to its place in the run, farthest at the
    // bottom, by its rank in (distance, lane) order, counted in SIMD lanes
    // (the insertion sort this replaces mispredicted ~100 times per bounce ray
    // on `thin_triangles`, where most nodes have several children hit). A later
    // lane goes below an equally near earlier one, so that it pops after it.
    let top = *sp + all.count_ones() as usize - 1;
    let groups: [Vec4; 2] =
        core::array::from_fn(|g| if 4 * g < W { Vec4::from_slice(&tn[4 * g..]) } else { Vec4::ZERO });
    let mut left = all;
    while left != 0 {
        let i = left.trailing_zeros() as usize;
        left &= left - 1;
        let ti = Vec4::splat(tn[i]);
        let (mut nearer, mut tied) = (0, 0);
        for (g, t) in groups.iter().enumerate().take(W / 4) {
            nearer |= t.cmplt(ti).bitmask() << (4 * g);
            tied |= t.cmpeq(ti).bitmask() << (4 * g);
        }
        let rank = (nearer & all).count_ones() + (tied & all & ((1 << i) - 1)).count_ones();
        // The ranks of the k lanes are distinct, so every slot of the run is
        // written (`Stack::get` reads only written slots): (distance, lane) is a
        // strict order, as no hit lane's distance is NaN (tn ≤ tf fails for NaN).
        debug_assert!(!tn[i].is_nan());
        stack.set(top - rank as usize, (n.child[i], n.count[i], tn[i]));
    }
    *sp = top;
    let e = stack.get(top);
    (e.0, e.1)
}

pub(super) fn occluded(bvh: &WideBvh, ray: &Ray) -> bool {
    #[cfg(target_arch = "x86_64")]
    if bvh.avx
        && bvh.root_leaf.is_none()
        && let Nodes::W8(nodes) = &bvh.nodes
    {
        // SAFETY: `bvh.avx` is set only where the CPU has AVX and POPCNT (`super::has_avx`).
        return unsafe { occluded_avx(nodes, &bvh.blocks, ray) };
    }
    occluded_portable(bvh, ray)
}

/// [`occluded`] without the AVX copy, out of line as [`intersect_portable`].
#[inline(never)]
fn occluded_portable(bvh: &WideBvh, ray: &Ray) -> bool {
    if let Some((first, count)) = bvh.root_leaf {
        let Some(mut w) = WatertightRay::new(ray) else { return false };
        return any_hit::<false>(&bvh.blocks, first, count, &mut w);
    }
    if bvh.nodes.is_empty() {
        return false;
    }
    let slab = Slab4::new(ray);
    let blocks = &bvh.blocks;
    match (&bvh.nodes, slab.special) {
        (Nodes::W4(nodes), false) => any_below::<_, false>(nodes, blocks, &Sse::<false>(&slab), ray),
        (Nodes::W4(nodes), true) => any_below::<_, false>(nodes, blocks, &Sse::<true>(&slab), ray),
        (Nodes::W8(nodes), false) => any_below::<_, false>(nodes, blocks, &Sse::<false>(&slab), ray),
        (Nodes::W8(nodes), true) => any_below::<_, false>(nodes, blocks, &Sse::<true>(&slab), ray),
    }
}

/// Whether any of a leaf's triangles is hit (`w` is not changed: `&mut` only
/// for the walk it shares with [`test_leaf`]).
#[inline(always)]
fn any_hit<const EIGHT: bool>(blocks: &[Tri4], first: u32, count: u32, w: &mut WatertightRay) -> bool {
    leaf_hits::<true, EIGHT>(blocks, first, count, w, |_, _, _| true)
}

/// Asks for node `i`, just pushed by the occlusion query, to be brought into
/// the cache, all four lines of it at 8 wide. The stack is last in, first out:
/// the last child pushed is popped once its parent's remaining lanes (leaves
/// among them) are done, the others after that child's subtree, which an
/// occlusion query, in lane order and without sorting, often leaves early.
/// Measured, the same binary switching it per pass (20 passes alternated,
/// median ratio of speed): bunny shadow rays 1.05–1.06× (69 451 triangles,
/// 4.8 MiB of tree: most node loads miss the cache), the small meshes ±2%
/// (teapot, spot, `cornell_box`). Not kept: skipping the child popped next
/// (1–3.5% slower: its load starts earlier so); the same prefetch in the
/// closest-hit query (bunny bounce rays +1%, the small meshes' −2 to −3%), or
/// of the entry below the one popped (0 to −2.6%).
#[inline(always)]
fn prefetch_node<const W: usize>(nodes: &[Node<W>], i: u32) {
    #[cfg(target_arch = "x86_64")]
    {
        use core::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let node = nodes.as_ptr().wrapping_add(i as usize).cast::<i8>();
        for line in 0..core::mem::size_of::<Node<W>>().div_ceil(64) {
            // SAFETY: a prefetch never faults, whatever the address (this one is
            // in the slice: `i` is a pushed child).
            unsafe { _mm_prefetch::<_MM_HINT_T0>(node.wrapping_add(64 * line)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (nodes, i);
}

/// Whether any triangle below the root `nodes[0]` is hit (children in lane order:
/// the first hit ends the query, so ordering would cost without paying). As in
/// [`closest`], the watertight ray is formed at the first leaf.
#[inline(always)]
fn any_below<const W: usize, const EIGHT: bool>(
    nodes: &[Node<W>],
    blocks: &[Tri4],
    lanes: &impl Lanes<W>,
    ray: &Ray,
) -> bool {
    let mut stack = Stack::<u32>::new();
    let mut sp = 0;
    counters::node_visit();
    let mut n = &nodes[0];
    let mut mask = lanes.test(n, ray.t_max).1;
    // Down to the first leaf hit without the watertight ray (as in `closest`):
    // inner children are pushed until a leaf's lane comes up, left in `mask`.
    'descend: loop {
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            if n.count[lane] != 0 {
                break 'descend;
            }
            mask &= mask - 1;
            stack.set(sp, n.child[lane]);
            prefetch_node(nodes, n.child[lane]);
            sp += 1;
        }
        if sp == 0 {
            return false;
        }
        sp -= 1;
        counters::node_visit();
        n = node(nodes, stack.get(sp));
        mask = lanes.test(n, ray.t_max).1;
    }
    let Some(mut w) = WatertightRay::new(ray) else { return false };
    loop {
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            if n.count[lane] == 0 {
                stack.set(sp, n.child[lane]);
                prefetch_node(nodes, n.child[lane]);
                sp += 1;
            } else if any_hit::<EIGHT>(blocks, n.child[lane], n.count[lane], &mut w) {
                return true;
            }
        }
        if sp == 0 {
            return false;
        }
        sp -= 1;
        counters::node_visit();
        n = node(nodes, stack.get(sp));
        mask = lanes.test(n, ray.t_max).1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Aabb;
    use crate::accel::test_rng::Rng;
    use crate::accel::{Accel, BvhConfig};
    use crate::procedural;

    /// Mostly ordinary values, sometimes 0, −0, tiny, huge or infinite.
    fn component(rng: &mut Rng) -> f32 {
        match rng.next() % 16 {
            0 => 0.0,
            1 => -0.0,
            2 => rng.f32(-1.0, 1.0) * 1e-35,
            3 => rng.f32(-1.0, 1.0) * 1e30,
            4 => f32::INFINITY,
            _ => rng.f32(-2.0, 2.0),
        }
    }

    fn random_node(rng: &mut Rng) -> Node<8> {
        let mut n = Node { bounds: [[0.0; 8]; 6], child: [0; 8], count: [1; 8] };
        for lane in 0..8 {
            for axis in 0..3 {
                let (a, b) = (rng.f32(-2.0, 2.0), rng.f32(-2.0, 2.0));
                let (lo, hi) = if rng.next().is_multiple_of(8) {
                    (f32::INFINITY, f32::NEG_INFINITY)
                } else {
                    (a.min(b), a.max(b))
                };
                n.bounds[2 * axis][lane] = lo;
                n.bounds[2 * axis + 1][lane] = hi;
            }
        }
        n
    }

    /// A ray from a point of [−3, 3]³ along `dir(rng)`, its t_min one of
    /// `t_mins`, its t_max +∞ or in [0, 5) (drawn in that order).
    fn random_ray(rng: &mut Rng, dir: impl FnOnce(&mut Rng) -> Vec3, t_mins: &[f32]) -> Ray {
        let o = Vec3::new(rng.f32(-3.0, 3.0), rng.f32(-3.0, 3.0), rng.f32(-3.0, 3.0));
        let d = dir(rng);
        let t_min = t_mins[(rng.next() % t_mins.len() as u64) as usize];
        let t_max = if rng.next().is_multiple_of(2) { f32::INFINITY } else { rng.f32(0.0, 5.0) };
        Ray::with_interval(o, d, t_min, t_max)
    }

    /// Both copies of the SIMD box test agree with the scalar conservative slab
    /// test (`SlabRay::intersect`, the binary BVH's) lane by lane: the same mask
    /// and, where a box is entered, the same entry distance, for rays with zero,
    /// tiny and huge direction components and t_min < 0, 0 or > 0. (A test of
    /// each copy against the other would miss a change made to both.)
    #[test]
    fn the_box_test_is_the_slab_test() {
        let mut rng = Rng(11);
        let (mut checked, mut entered) = (0, 0);
        for _ in 0..100_000 {
            let node = random_node(&mut rng);
            let t_mins = [0.0, -0.0, 1e-4, 0.5, -1e-4, -2.0, f32::NEG_INFINITY];
            let ray = random_ray(&mut rng, |r| Vec3::new(component(r), component(r), component(r)), &t_mins);
            let (t_min, t_max) = (ray.t_min, ray.t_max);
            if !ray.is_valid() {
                continue;
            }
            let slab = Slab4::new(&ray);
            let (tn, mask) = if slab.special {
                Sse::<true>(&slab).test(&node, t_max)
            } else {
                Sse::<false>(&slab).test(&node, t_max)
            };
            let reference = SlabRay::new(&ray);
            for (lane, &t) in tn.iter().enumerate() {
                let b = Aabb {
                    min: Vec3::new(node.bounds[0][lane], node.bounds[2][lane], node.bounds[4][lane]),
                    max: Vec3::new(node.bounds[1][lane], node.bounds[3][lane], node.bounds[5][lane]),
                };
                if b.is_empty() {
                    assert_eq!(mask & (1 << lane), 0, "an empty box entered: {ray:?} {b:?}");
                    continue;
                }
                checked += 1;
                let want = reference.intersect(&b, t_min, t_max);
                assert_eq!(mask & (1 << lane) != 0, want.is_some(), "lane {lane}: {ray:?} {b:?}");
                if let Some((enter, _)) = want {
                    assert_eq!(t, enter, "lane {lane}: {ray:?} {b:?}");
                    entered += 1;
                }
            }
        }
        assert!(checked > 300_000 && entered > 15_000, "{checked} boxes, {entered} entered");
    }

    /// The AVX test of an 8-wide node gives the SSE test's mask and, in the lanes it
    /// enters, its distances bit for bit, for ordinary and special rays.
    #[test]
    fn avx_box_test_is_the_sse_test() {
        if !super::super::has_avx() {
            return;
        }
        let mut rng = Rng(8);
        let mut entered = 0;
        for _ in 0..200_000 {
            let node = random_node(&mut rng);
            let t_mins = [f32::NEG_INFINITY, 0.0, 0.0, 0.0];
            let ray = random_ray(&mut rng, |r| Vec3::new(component(r), component(r), component(r)), &t_mins);
            let t_max = ray.t_max;
            if !ray.is_valid() {
                continue;
            }
            let slab = Slab4::new(&ray);
            let (want, got) = if slab.special {
                // SAFETY: AVX was detected above.
                (Sse::<true>(&slab).test(&node, t_max), unsafe { avx::Avx::<true>::new(&slab) }.test(&node, t_max))
            } else {
                (Sse::<false>(&slab).test(&node, t_max), unsafe { avx::Avx::<false>::new(&slab) }.test(&node, t_max))
            };
            assert_eq!(want.1, got.1, "mask: {ray:?} {node:?}");
            let got_t: [f32; 8] = got.0.into();
            for (lane, (w, g)) in want.0.iter().zip(got_t).enumerate() {
                if want.1 & (1 << lane) != 0 {
                    assert_eq!(w.to_bits(), g.to_bits(), "lane {lane}: {ray:?} {node:?}");
                }
            }
            entered += want.1.count_ones();
        }
        assert!(entered > 20_000, "the cases must enter boxes: {entered}");
    }

    /// For rays with t_min ≥ 0 and no parallel or tiny axis, the common copy of
    /// the box test (no select of the far padding) gives the `SPECIAL` copy's
    /// mask and distances: on boxes behind the origin, beside it and around it.
    #[test]
    fn the_common_box_test_is_the_special_one() {
        let mut rng = Rng(10);
        let (mut entered, mut behind) = (0, 0);
        for _ in 0..200_000 {
            let node = random_node(&mut rng);
            let t_mins = [0.0, -0.0, 1e-4, 1e-40, -1e-4, -1e-40, f32::NEG_INFINITY];
            let ray =
                random_ray(&mut rng, |r| Vec3::new(r.f32(-2.0, 2.0), r.f32(-2.0, 2.0), r.f32(-2.0, 2.0)), &t_mins);
            let (o, d, t_min, t_max) = (ray.origin, ray.dir, ray.t_min, ray.t_max);
            let slab = Slab4::new(&ray);
            // t_min < 0 takes the special copy (its negative far distances are padded
            // the other way).
            assert!(t_min >= 0.0 || slab.special, "{ray:?}");
            if !ray.is_valid() || slab.special {
                continue;
            }
            let (want, got) = (Sse::<true>(&slab).test(&node, t_max), Sse::<false>(&slab).test(&node, t_max));
            assert_eq!(want.1, got.1, "mask: {ray:?} {node:?}");
            for lane in 0..8 {
                if want.1 & (1 << lane) != 0 {
                    assert_eq!(want.0[lane].to_bits(), got.0[lane].to_bits(), "lane {lane}: {ray:?} {node:?}");
                }
                // A box wholly behind the origin: its far distance is negative.
                let far = |axis: usize| {
                    let (lo, hi) = (node.bounds[2 * axis][lane], node.bounds[2 * axis + 1][lane]);
                    ((lo - o[axis]) / d[axis]).max((hi - o[axis]) / d[axis])
                };
                behind += usize::from(far(0).min(far(1)).min(far(2)) < 0.0);
            }
            entered += want.1.count_ones();
        }
        assert!(
            entered > 20_000 && behind > 100_000,
            "the cases must enter boxes and pass behind them: {entered}, {behind}"
        );
    }

    /// The 8-wide tree answers the same with the AVX box and leaf tests (leaves
    /// of up to two blocks tested in eight lanes) and the SSE ones: (prim, t, u,
    /// v) bit for bit, and the occlusion bit.
    #[test]
    fn avx_and_sse_traversals_agree() {
        let mesh = procedural::icosphere(Vec3::ZERO, 1.0, 3);
        let mut bvh = WideBvh::build(&mesh, &BvhConfig::default());
        assert!(matches!(bvh.nodes, Nodes::W8(_)));
        if super::super::has_avx() {
            assert!(bvh.stats.max_leaf > 4, "the AVX tree must have leaves of two blocks");
        }
        let mut rng = Rng(9);
        let rays: alloc::vec::Vec<Ray> = (0..20_000)
            .map(|_| {
                let o = Vec3::new(rng.f32(-2.0, 2.0), rng.f32(-2.0, 2.0), rng.f32(-2.0, 2.0));
                Ray::new(o, Vec3::new(component(&mut rng), component(&mut rng), component(&mut rng)))
            })
            .collect();
        type Answer = (Option<(u32, [u32; 3])>, bool);
        let answer = |bvh: &WideBvh| -> alloc::vec::Vec<Answer> {
            rays.iter()
                .map(|r| {
                    let hit = bvh.intersect(&mesh, r).map(|h| (h.prim, [h.t, h.u, h.v].map(f32::to_bits)));
                    (hit, bvh.occluded(&mesh, r))
                })
                .collect()
        };
        let with = answer(&bvh);
        bvh.avx = false;
        let without = answer(&bvh);
        assert_eq!(with, without);
        assert!(with.iter().filter(|a| a.0.is_some()).count() > 1000);
    }
}
