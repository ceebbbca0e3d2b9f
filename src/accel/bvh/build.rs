//! Top-down SAH construction of the binary tree.
//!
//! Cost of a split (MacDonald & Booth 1990), with unit primitive-test cost:
//! C = C_t + (A_L·N_L + A_R·N_R) / A, against C_leaf = N, N counted in blocks
//! of primitives tested together (see [`LeafCost`]). A node becomes a
//! leaf when it is small enough (≤ `max_leaf`) and no split is cheaper, or at
//! `max_depth`.
//! A node whose centroids all coincide (many identical primitives) is halved by
//! count, so such input still gives leaves of bounded size and a balanced tree.
//!
//! The binned builder (Wald 2007) makes two passes over a node's primitives: one
//! that bins them on all three axes at once — gathering per bin the primitives'
//! box, their centroids' box and their count — and one that partitions them. The
//! children's boxes and centroid boxes come from the bins, so no pass is spent on
//! bounds. Boxes are SIMD (`Vec3A`) throughout.

use super::{Bvh, BvhConfig, MAX_DEPTH, Node, SahBuilder};
use crate::Aabb;
use crate::accel::prim_info::PrimInfo;
use alloc::vec::Vec;
use glam::{Vec3A, Vec4};

/// The most bins the binned builder uses per axis.
pub const MAX_BINS: usize = 32;

/// A primitive during the build: its box, and its number.
#[derive(Clone, Copy, Debug)]
struct PrimRef {
    min: Vec3A,
    max: Vec3A,
    id: u32,
}

impl PrimRef {
    /// Twice the centroid (the ½ cancels out of every comparison).
    #[inline(always)]
    fn center2(&self) -> Vec3A {
        self.min + self.max
    }
}

/// A SIMD box; `EMPTY` is the identity of `grow`.
#[derive(Clone, Copy, Debug)]
struct Box3 {
    min: Vec3A,
    max: Vec3A,
}

impl Box3 {
    const EMPTY: Box3 = Box3 { min: Vec3A::INFINITY, max: Vec3A::NEG_INFINITY };

    #[inline(always)]
    fn grow(&mut self, min: Vec3A, max: Vec3A) {
        self.min = self.min.min(min);
        self.max = self.max.max(max);
    }

    #[inline(always)]
    fn union(self, o: Box3) -> Box3 {
        Box3 { min: self.min.min(o.min), max: self.max.max(o.max) }
    }

    #[inline(always)]
    fn half_area(&self) -> f32 {
        let e = (self.max - self.min).max(Vec3A::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }

    fn aabb(&self) -> Aabb {
        Aabb { min: self.min.into(), max: self.max.into() }
    }
}

#[derive(Clone, Copy)]
struct Bin {
    bounds: Box3,
    count: u32,
}

const EMPTY_BIN: Bin = Bin { bounds: Box3::EMPTY, count: 0 };

/// The bins of all three axes, kept by the builder and reset per node (only as
/// many as the node uses: most nodes are small).
type Bins = [[Bin; MAX_BINS]; 3];

/// The half areas of three boxes, one per lane (lane 3 unspecified): in each lane
/// [`Box3::half_area`]'s operations in its order, (x·y + y·z) + z·x, so its
/// value bit for bit; three boxes' products in three multiplications, summed
/// after one transposition.
#[inline(always)]
fn half_areas(boxes: &[Box3; 3]) -> Vec4 {
    use glam::Vec3Swizzles;
    let p = boxes.map(|b| {
        let e = (b.max - b.min).max(Vec3A::ZERO);
        e * e.yzx() // x·y, y·z, z·x
    });
    #[cfg(all(target_arch = "x86_64", target_feature = "sse"))]
    {
        use core::arch::x86_64::{_mm_movelh_ps, _mm_setr_ps, _mm_shuffle_ps, _mm_unpackhi_ps, _mm_unpacklo_ps};
        let v = p.map(|q| {
            // SAFETY: the target has SSE (the cfg above; every hosted x86-64
            // target does). (`_mm_setr_ps`, not `__m128::from`: glam may be
            // built without SSE2.)
            unsafe { _mm_setr_ps(q.x, q.y, q.z, 0.0) }
        });
        // SAFETY: as above; plain register shuffles.
        let (x, y, z) = unsafe {
            let lo = _mm_unpacklo_ps(v[0], v[1]); // p0.x p1.x p0.y p1.y
            let hi = _mm_unpackhi_ps(v[0], v[1]); // p0.z p1.z 0 0
            (
                _mm_movelh_ps(lo, v[2]),                   // p0.x p1.x p2.x p2.y
                _mm_shuffle_ps::<0b11_01_11_10>(lo, v[2]), // p0.y p1.y p2.y p2.w
                _mm_shuffle_ps::<0b11_10_01_00>(hi, v[2]), // p0.z p1.z p2.z p2.w
            )
        };
        // SAFETY: __m128 and [f32; 4] have the same size, and any bits are valid.
        let [x, y, z] = [x, y, z]
            .map(|r| Vec4::from_array(unsafe { core::mem::transmute::<core::arch::x86_64::__m128, [f32; 4]>(r) }));
        x + y + z
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse")))]
    {
        let [a, b, c] = p.map(|q| q.x + q.y + q.z);
        Vec4::new(a, b, c, 0.0)
    }
}

pub(super) fn build(info: &PrimInfo, cfg: &BvhConfig) -> Bvh {
    let (nodes, refs) =
        build_binary_refs(info.bounded.iter().map(|&i| (info.bounds[i as usize], i)), cfg, LeafCost::blocks(1));
    Bvh::from_parts(nodes, refs, info.unbounded.clone())
}

/// The binary tree over references `(box, primitive)`, flattened depth-first, and
/// the primitive numbers in leaf order. Several references may name the same
/// primitive, with boxes that together cover it (pre-split triangles).
///
/// A leaf tests its primitives in blocks ([`LeafCost`]): a split that leaves a
/// block half empty gains less.
pub(crate) fn build_binary_refs(
    refs: impl Iterator<Item = (Aabb, u32)>,
    cfg: &BvhConfig,
    leaf: LeafCost,
) -> (Vec<Node>, Vec<u32>) {
    build_refs_split_at(refs, cfg, leaf, PARALLEL_MIN)
}

/// Subtrees of at least this many references are built on rayon's threads (with
/// the `parallel` feature, and more than one thread): a subtree this large takes
/// about a millisecond, far more than a `join`.
const PARALLEL_MIN: usize = 1 << 12;

/// [`build_binary_refs`], with subtrees of at least `parallel_min` references
/// built in parallel (the tests compare it with `usize::MAX`, never).
#[cfg_attr(not(feature = "parallel"), allow(unused_variables))]
fn build_refs_split_at(
    refs: impl Iterator<Item = (Aabb, u32)>,
    cfg: &BvhConfig,
    leaf: LeafCost,
    parallel_min: usize,
) -> (Vec<Node>, Vec<u32>) {
    let mut prims: Vec<PrimRef> = refs.map(|(b, id)| PrimRef { min: b.min.into(), max: b.max.into(), id }).collect();
    let mut nodes = Vec::new();
    if !prims.is_empty() {
        let (mut bounds, mut centers) = (Box3::EMPTY, Box3::EMPTY);
        for p in &prims {
            bounds.grow(p.min, p.max);
            let c = p.center2();
            centers.grow(c, c);
        }
        let max_depth = cfg.max_depth.clamp(1, MAX_DEPTH);
        // One thread: never split the work (the copies of subtrees would be all cost).
        #[cfg(feature = "parallel")]
        let parallel_min =
            if crate::accel::in_order::worth_threads(prims.len(), parallel_min) { parallel_min } else { usize::MAX };
        let mut root = Builder::new(cfg, max_depth, leaf, parallel_min, prims.len());
        root.node(&mut prims, 0, 0, bounds, centers);
        nodes = root.nodes;
    }
    nodes.shrink_to_fit();
    (nodes, prims.iter().map(|p| p.id).collect())
}

struct Builder<'a> {
    cfg: &'a BvhConfig,
    max_depth: usize,
    /// The SAH cost of a leaf's tests.
    leaf: LeafCost,
    /// Subtrees of at least this many references are built in parallel.
    #[cfg(feature = "parallel")]
    parallel_min: usize,
    /// This builder's subtree, depth first, child indices relative to its root.
    nodes: Vec<Node>,
    bins: alloc::boxed::Box<Bins>,
}

/// A chosen split, with the children's boxes when the binned search knows them.
struct Split {
    axis: usize,
    /// Binned: the first bin of the right side. Sweep: the count going left.
    at: usize,
    cost: f32,
    /// The children's boxes (not their centroid boxes), when known.
    children: Option<[Box3; 2]>,
    /// Halve by count in the current order (all centroids coincide).
    median: bool,
}

/// Bins for a node of `n` primitives: fewer than configured for small nodes, where
/// the per-node cost of many empty bins would dominate.
#[inline]
fn bins_for(configured: u32, n: usize) -> usize {
    (configured as usize).clamp(2, MAX_BINS).min(n.max(2))
}

impl Builder<'_> {
    /// Builds the subtree of `prims`, which start at `first` in the final order;
    /// `bounds` is their box and `centers` the box of their (doubled) centroids.
    fn node(&mut self, prims: &mut [PrimRef], first: usize, depth: usize, bounds: Box3, centers: Box3) {
        let idx = self.nodes.len();
        let n = prims.len();
        let aabb = bounds.aabb();
        self.nodes.push(Node { min: aabb.min.into(), offset: first as u32, max: aabb.max.into(), count: n as u32 });
        if n <= 1 || depth + 1 >= self.max_depth {
            return;
        }
        let split = match self.cfg.builder {
            SahBuilder::Binned(bins) => {
                binned_split(prims, &bounds, &centers, bins_for(bins, n), self.cfg, self.leaf, &mut self.bins)
            }
            SahBuilder::Sweep => sweep_split(prims, &bounds, self.cfg, self.leaf),
        };
        let split = match split {
            Some(s) if n > self.cfg.max_leaf || s.cost < self.leaf.of(n as u32) => s,
            None if n > self.cfg.max_leaf => median_split(prims),
            _ => return, // stays a leaf
        };
        let (mid, children) = match self.cfg.builder {
            _ if split.median => (split.at, None),
            SahBuilder::Sweep => {
                sort_axis(prims, split.axis);
                (split.at, None)
            }
            SahBuilder::Binned(bins) => {
                let bins = bins_for(bins, n);
                let (lo, scale) = bin_params(&centers, bins);
                let a = split.axis;
                let (lo, scale, at) = (lo[a], scale[a], split.at as f32);
                let (mid, lc, rc) = partition_centers(prims, |c| left_of(c[a], lo, scale, at));
                (mid, split.children.map(|[lb, rb]| [(lb, lc), (rb, rc)]))
            }
        };
        let (mid, children) = if mid == 0 || mid == n { (n / 2, None) } else { (mid, children) };
        let (left, right) = prims.split_at_mut(mid);
        let [(lb, lc), (rb, rc)] = children.unwrap_or_else(|| [bounds_of(left), bounds_of(right)]);
        let right_idx = self.children([left, right], [first, first + mid], depth + 1, [(lb, lc), (rb, rc)]);
        let node = &mut self.nodes[idx];
        node.offset = right_idx as u32;
        node.count = 0;
    }

    /// The subtrees of the two children (references `prims`, starting at
    /// `first` in the final order, with their boxes and centroid boxes), left
    /// then right after the nodes so far; returns the right one's index.
    fn children(
        &mut self,
        prims: [&mut [PrimRef]; 2],
        first: [usize; 2],
        depth: usize,
        boxes: [(Box3, Box3); 2],
    ) -> usize {
        let [left, right] = prims;
        let [(lb, lc), (rb, rc)] = boxes;
        #[cfg(feature = "parallel")]
        if left.len() + right.len() >= self.parallel_min {
            // Both on rayon's threads, each into a tree of its own, then appended
            // in the sequential build's order, their child indices moved by
            // where they land: the same nodes, bit for bit.
            let this = &*self;
            let (l, r) = rayon::join(
                || this.subtree(left, first[0], depth, lb, lc),
                || this.subtree(right, first[1], depth, rb, rc),
            );
            self.append(&l);
            let right_idx = self.nodes.len();
            self.append(&r);
            return right_idx;
        }
        self.node(left, first[0], depth, lb, lc);
        let right_idx = self.nodes.len();
        self.node(right, first[1], depth, rb, rc);
        right_idx
    }

    /// A builder with room for the tree of `n` references.
    #[cfg_attr(not(feature = "parallel"), allow(unused_variables))]
    fn new<'c>(cfg: &'c BvhConfig, max_depth: usize, leaf: LeafCost, parallel_min: usize, n: usize) -> Builder<'c> {
        Builder {
            cfg,
            max_depth,
            leaf,
            #[cfg(feature = "parallel")]
            parallel_min,
            nodes: Vec::with_capacity(2 * n / cfg.max_leaf.max(1) + 1),
            bins: alloc::boxed::Box::new([[EMPTY_BIN; MAX_BINS]; 3]),
        }
    }

    /// The subtree of `prims` (see [`node`](Self::node)) built by a builder of
    /// its own, child indices relative to its root.
    #[cfg(feature = "parallel")]
    fn subtree(&self, prims: &mut [PrimRef], first: usize, depth: usize, bounds: Box3, centers: Box3) -> Vec<Node> {
        let mut b = Builder::new(self.cfg, self.max_depth, self.leaf, self.parallel_min, prims.len());
        b.node(prims, first, depth, bounds, centers);
        b.nodes
    }

    /// Appends a subtree built on its own, its interior nodes' child indices
    /// moved by where it starts.
    #[cfg(feature = "parallel")]
    fn append(&mut self, sub: &[Node]) {
        let base = self.nodes.len() as u32;
        self.nodes.extend(sub.iter().map(|&n| if n.count == 0 { Node { offset: n.offset + base, ..n } } else { n }));
    }
}

fn bounds_of(prims: &[PrimRef]) -> (Box3, Box3) {
    let (mut b, mut c) = (Box3::EMPTY, Box3::EMPTY);
    for p in prims {
        b.grow(p.min, p.max);
        let x = p.center2();
        c.grow(x, x);
    }
    (b, c)
}

/// Per-axis origin and scale of the bins over a centroid box (scale 0 on a flat
/// axis, which puts everything in bin 0 there).
#[inline]
fn bin_params(centers: &Box3, bins: usize) -> (Vec3A, Vec3A) {
    let ext = centers.max - centers.min;
    let scale = Vec3A::select(ext.cmpgt(Vec3A::ZERO), Vec3A::splat(bins as f32) / ext, Vec3A::ZERO);
    (centers.min, scale)
}

/// The bins of a doubled centroid `c` on the three axes: ⌊(c − lo)·scale⌋, at
/// most `top` (the last bin; a NaN lane goes there too), truncated in SIMD lanes
/// on x86-64: the saturating `f32 as usize` was ~12 instructions per axis, the
/// largest cost of the binning pass (callgrind, bunny). c ≥ lo and scale ≥ 0,
/// so the values truncated lie in [0, top].
#[inline(always)]
fn bins_of(c: Vec3A, lo: Vec3A, scale: Vec3A, top: Vec3A) -> [usize; 3] {
    let k = ((c - lo) * scale).min(top);
    #[cfg(target_arch = "x86_64")]
    {
        use core::arch::x86_64::{__m128i, _mm_cvttps_epi32, _mm_setr_ps};
        // SAFETY: SSE2 is part of every x86-64 CPU (the target's baseline).
        // (`_mm_setr_ps`, not `__m128::from`: glam may be built without SSE2.)
        let i = unsafe { _mm_cvttps_epi32(_mm_setr_ps(k.x, k.y, k.z, 0.0)) };
        // SAFETY: __m128i and [i32; 4] have the same size, and any bits are valid.
        let i = unsafe { core::mem::transmute::<__m128i, [i32; 4]>(i) };
        // `& (MAX_BINS - 1)` changes nothing (the values are below it) and spares
        // the bounds checks where they index the bins.
        [i[0], i[1], i[2]].map(|b| b as usize & (MAX_BINS - 1))
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        [k.x as usize, k.y as usize, k.z as usize]
    }
}

/// Whether the doubled centroid coordinate `c` (of one axis, whose bins start
/// at `lo` and have `scale`) is in a bin below `at` (a bin boundary): the
/// partition's test, in one lane rather than [`bins_of`]'s three. Its bin is
/// below `at` exactly when its value before the clamp to the last bin and the
/// truncation is: `at` is an integer at most the last bin, the value is ≥ 0
/// (c ≥ lo, scale ≥ 0), and a NaN fails both. −7.8% of the build's
/// instructions on `spot`, −9.4% on the bunny (callgrind, one thread).
#[inline(always)]
fn left_of(c: f32, lo: f32, scale: f32, at: f32) -> bool {
    (c - lo) * scale < at
}

/// The SAH cost of a leaf's primitive tests, in tests of one block: the
/// primitives are tested in blocks of a power of two (1; 4 for the SIMD leaves
/// of the wide BVH), so a leaf of n costs ⌈n / block⌉ (Embree's
/// `sahBlockSize`). Where blocks are tested two at a time (two blocks of four
/// in eight AVX lanes), the second of a pair costs `pair` (0..1) of a block.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LeafCost {
    /// log₂ of the block size.
    shift: u32,
    pair: f32,
}

impl LeafCost {
    /// Blocks of `block` (a power of two), tested one at a time.
    pub(crate) fn blocks(block: u32) -> LeafCost {
        LeafCost::pairs(block, 1.0)
    }

    /// Blocks of `block` (a power of two), tested two at a time, the second of a
    /// pair at `pair` of the first's cost.
    pub(crate) fn pairs(block: u32, pair: f32) -> LeafCost {
        debug_assert!(block.is_power_of_two());
        LeafCost { shift: block.max(1).trailing_zeros(), pair }
    }

    /// The cost of a leaf of `n`: ⌈n / block⌉ blocks of which ⌈n / 2·block⌉
    /// lead a pair (shifts, not divisions: two integer divisions per bin
    /// boundary cost more than the rest of the SAH sweep). Summed in f64 and
    /// rounded once, so that with `pair` = 1 it is ⌈n / block⌉ rounded to f32
    /// for every n (in f32 the two parts' roundings differ from 2²⁵ on: found
    /// in review).
    #[inline(always)]
    fn of(self, n: u32) -> f32 {
        let blocks = (n + (1 << self.shift) - 1) >> self.shift;
        let pairs = (blocks + 1) >> 1;
        (pairs as f64 + self.pair as f64 * (blocks - pairs) as f64) as f32
    }
}

/// Wald 2007: centroids in `bins` equal bins per axis, all three axes in one pass;
/// the best of the bins − 1 boundaries by SAH. `None` when the centroids coincide.
fn binned_split(
    prims: &[PrimRef],
    bounds: &Box3,
    centers: &Box3,
    bins: usize,
    cfg: &BvhConfig,
    leaf: LeafCost,
    bin: &mut Bins,
) -> Option<Split> {
    let (lo, scale) = bin_params(centers, bins);
    if scale == Vec3A::ZERO {
        return None;
    }
    for axis in bin.iter_mut() {
        axis[..bins].fill(EMPTY_BIN);
    }
    let top = Vec3A::splat((bins - 1) as f32);
    for p in prims {
        let k = bins_of(p.center2(), lo, scale, top);
        for (axis, bins_a) in bin.iter_mut().enumerate() {
            let b = &mut bins_a[k[axis]];
            b.bounds.grow(p.min, p.max);
            b.count += 1;
        }
    }
    // The best (A_L·N_L + A_R·N_R, axis, first bin of the right side): the
    // cost's order without a division per boundary (C_t + x / A is monotone in
    // x); the cost itself is formed once, for the winner. Where two costs round
    // equal but their numerators differ, this takes the smaller numerator, not
    // the first (+7% of the build's instructions to keep the old choice; found
    // in review, on a grid mesh).
    //
    // The three axes are swept at once, one SIMD lane each (as Embree's binned
    // SAH does): per boundary the three areas in one set of products after one
    // transposition, the three costs and comparisons in one each. Lane by lane
    // these are the axis-by-axis operations on the same values in the same
    // order, so the sums are those of a sweep axis by axis, bit for bit, and
    // the winner is the first of the least in (axis, boundary) order, as it was
    // (tested against that sweep; only a NaN sum, from boxes of infinite
    // extent, could order differently). Bunny build −9.9% instructions,
    // `thin_triangles` −4.0% (callgrind, one thread).
    let best = sweep(bin, bins, scale, leaf);
    let (weighted, axis, at) = best?;
    let parent = bounds.half_area().max(f32::MIN_POSITIVE);
    let cost = cfg.traversal_cost + weighted / parent;
    // The children's boxes from the winning axis's bins.
    let side = |r: core::ops::Range<usize>| bin[axis][r].iter().fold(Box3::EMPTY, |b, x| b.union(x.bounds));
    let children = Some([side(0..at), side(at..bins)]);
    Some(Split { axis, at, cost, children, median: false })
}

/// The first least A_L·C_L + A_R·C_R over the boundaries of the bins, all three
/// axes at once, axes of `scale` 0 left out: (that sum, axis, first bin of the
/// right side).
#[inline(always)]
fn sweep(bin: &Bins, bins: usize, scale: Vec3A, leaf: LeafCost) -> Option<(f32, usize, usize)> {
    // Each axis's leaf cost, one per lane (lane 3: 0).
    let cost = |c: [u32; 3]| Vec4::new(leaf.of(c[0]), leaf.of(c[1]), leaf.of(c[2]), 0.0);
    // Right-to-left: area and cost of bins k.. for every k, per axis.
    let mut right_area = [Vec4::ZERO; MAX_BINS];
    let mut right_cost = [Vec4::ZERO; MAX_BINS];
    let (mut acc, mut count) = ([Box3::EMPTY; 3], [0u32; 3]);
    for k in (1..bins).rev() {
        for a in 0..3 {
            acc[a] = acc[a].union(bin[a][k].bounds);
            count[a] += bin[a][k].count;
        }
        right_area[k] = half_areas(&acc);
        right_cost[k] = cost(count);
    }
    // Left-to-right: per axis, the first least cost. An axis of scale 0 has
    // no candidate, as the sweep axis by axis skipped it: flat centroids, or
    // an extent that overflowed to ∞ (centroids near f32::MAX, whose NaN bins
    // went to the last one: found in review). A side without references
    // costs 0 and is no candidate either (lane 3 never has any).
    let live = Vec4::new(scale.x, scale.y, scale.z, 0.0).cmpne(Vec4::ZERO);
    let (mut acc, mut count) = ([Box3::EMPTY; 3], [0u32; 3]);
    let (mut least, mut at_least) = (Vec4::ZERO, Vec4::ZERO);
    let mut found = glam::BVec4A::splat(false);
    for k in 1..bins {
        for a in 0..3 {
            acc[a] = acc[a].union(bin[a][k - 1].bounds);
            count[a] += bin[a][k - 1].count;
        }
        let left_cost = cost(count);
        let weighted = half_areas(&acc) * left_cost + right_area[k] * right_cost[k];
        let both = live & left_cost.cmpne(Vec4::ZERO) & right_cost[k].cmpne(Vec4::ZERO);
        let take = both & (!found | weighted.cmplt(least));
        least = Vec4::select(take, weighted, least);
        at_least = Vec4::select(take, Vec4::splat(k as f32), at_least);
        found |= take;
    }
    let mut best: Option<(f32, usize, usize)> = None;
    for axis in 0..3 {
        if found.test(axis) && best.is_none_or(|b| least[axis] < b.0) {
            best = Some((least[axis], axis, at_least[axis] as usize));
        }
    }
    best
}

/// The exact SAH minimum: centroids sorted on each axis, every split evaluated.
fn sweep_split(prims: &mut [PrimRef], bounds: &Box3, cfg: &BvhConfig, leaf: LeafCost) -> Option<Split> {
    let parent = bounds.half_area().max(f32::MIN_POSITIVE);
    let n = prims.len();
    let mut right_area = alloc::vec![0.0f32; n];
    let mut best: Option<Split> = None;
    for axis in 0..3 {
        sort_axis(prims, axis);
        let c = |i: usize| prims[i].center2()[axis];
        if c(0) == c(n - 1) {
            continue;
        }
        let mut acc = Box3::EMPTY;
        for k in (1..n).rev() {
            acc.grow(prims[k].min, prims[k].max);
            right_area[k] = acc.half_area();
        }
        let mut acc = Box3::EMPTY;
        for k in 1..n {
            acc.grow(prims[k - 1].min, prims[k - 1].max);
            // Only between distinct centroids, so the partition is well defined.
            if c(k - 1) == c(k) {
                continue;
            }
            let (l, r) = (leaf.of(k as u32), leaf.of((n - k) as u32));
            let cost = cfg.traversal_cost + (acc.half_area() * l + right_area[k] * r) / parent;
            if best.as_ref().is_none_or(|s| cost < s.cost) {
                best = Some(Split { axis, at: k, cost, children: None, median: false });
            }
        }
    }
    best
}

/// All centroids equal: halve by count, in any order (the children's boxes are then
/// computed).
fn median_split(prims: &[PrimRef]) -> Split {
    Split { axis: 0, at: prims.len() / 2, cost: 0.0, children: None, median: true }
}

fn sort_axis(prims: &mut [PrimRef], axis: usize) {
    prims.sort_unstable_by(|a, b| {
        (a.center2()[axis], a.id).partial_cmp(&(b.center2()[axis], b.id)).unwrap_or(core::cmp::Ordering::Equal)
    });
}

/// Moves the elements whose doubled centroid satisfies `pred` to the front; returns
/// how many, and the centroid boxes of both sides (gathered on the way, so the
/// children need no pass of their own).
fn partition_centers(v: &mut [PrimRef], pred: impl Fn(Vec3A) -> bool) -> (usize, Box3, Box3) {
    let (mut lc, mut rc) = (Box3::EMPTY, Box3::EMPTY);
    let (mut i, mut j) = (0, v.len());
    loop {
        while i < j {
            let c = v[i].center2();
            if !pred(c) {
                break;
            }
            lc.grow(c, c);
            i += 1;
        }
        while i < j {
            let c = v[j - 1].center2();
            if pred(c) {
                break;
            }
            rc.grow(c, c);
            j -= 1;
        }
        if i >= j {
            return (i, lc, rc);
        }
        v.swap(i, j - 1);
    }
}

#[cfg(test)]
mod sweep_tests {
    use super::*;
    use crate::accel::test_rng::Rng;

    /// The sweep axis by axis that the three-lane [`sweep`] replaced: the
    /// reference it must equal.
    fn sweep_by_axis(bin: &Bins, bins: usize, scale: Vec3A, leaf: LeafCost) -> Option<(f32, usize, usize)> {
        let mut best: Option<(f32, usize, usize)> = None;
        for (axis, bins_a) in bin.iter().enumerate() {
            if scale[axis] == 0.0 {
                continue;
            }
            let bins_a = &bins_a[..bins];
            let mut right_area = [0.0f32; MAX_BINS];
            let mut right_blocks = [0.0f32; MAX_BINS];
            let (mut acc, mut cnt) = (Box3::EMPTY, 0);
            for k in (1..bins).rev() {
                acc = acc.union(bins_a[k].bounds);
                cnt += bins_a[k].count;
                right_area[k] = acc.half_area();
                right_blocks[k] = leaf.of(cnt);
            }
            let (mut acc, mut cnt) = (Box3::EMPTY, 0);
            for k in 1..bins {
                acc = acc.union(bins_a[k - 1].bounds);
                cnt += bins_a[k - 1].count;
                if cnt == 0 || right_blocks[k] == 0.0 {
                    continue;
                }
                let weighted = acc.half_area() * leaf.of(cnt) + right_area[k] * right_blocks[k];
                if best.is_none_or(|b| weighted < b.0) {
                    best = Some((weighted, axis, k));
                }
            }
        }
        best
    }

    /// Random bins (some empty, some axes flat: all in bin 0, some of scale 0,
    /// some costs tied by repeated boxes) swept three lanes at once give the
    /// axis-by-axis answer:
    /// the same least sum bit for bit, the same axis and boundary.
    #[test]
    fn the_three_lane_sweep_is_the_sweep_by_axis() {
        let mut rng = Rng(3);
        for case in 0..20_000 {
            let bins = 2 + rng.below(MAX_BINS - 1);
            let mut bin: Bins = [[EMPTY_BIN; MAX_BINS]; 3];
            let shared = rng.in_cube(4.0);
            // Scale 0 on some axes: flat ones (all in bin 0), and overflowed
            // ones, whose references are spread over the bins.
            let scale = Vec3A::from([0, 1, 2].map(|_| if rng.below(5) == 0 { 0.0 } else { 1.0 }));
            for bins_a in bin.iter_mut() {
                let flat = rng.below(6) == 0;
                for (k, b) in bins_a[..bins].iter_mut().enumerate() {
                    if rng.below(4) == 0 || (flat && k > 0) {
                        continue;
                    }
                    let most = if rng.below(8) == 0 { 100_000 } else { 9 };
                    let count = 1 + rng.below(most) as u32;
                    let (p, q) =
                        if rng.below(5) == 0 { (shared, shared) } else { (rng.in_cube(4.0), rng.in_cube(4.0)) };
                    b.bounds = Box3 { min: p.min(q).into(), max: p.max(q).into() };
                    b.count = count;
                }
            }
            for leaf in [LeafCost::blocks(1), LeafCost::blocks(4), LeafCost::pairs(4, 0.25), LeafCost::pairs(4, 0.3)] {
                let want = sweep_by_axis(&bin, bins, scale, leaf);
                let got = sweep(&bin, bins, scale, leaf);
                assert_eq!(
                    got.map(|(w, a, k)| (w.to_bits(), a, k)),
                    want.map(|(w, a, k)| (w.to_bits(), a, k)),
                    "case {case}, {bins} bins"
                );
            }
        }
    }

    /// The partition's one-lane test is [`bins_of`]'s bin compared with the split
    /// bin, for centroids anywhere in the box, on bin boundaries and at its ends.
    #[test]
    fn the_partition_test_is_the_bin_comparison() {
        let mut rng = Rng(9);
        for _ in 0..200_000 {
            let bins = 2 + rng.below(MAX_BINS - 1);
            let lo = Vec3A::from(rng.in_cube(100.0));
            let ext = Vec3A::from(rng.in_cube(50.0).abs()) * if rng.below(8) == 0 { 1e-30 } else { 1.0 };
            let centers = Box3 { min: lo, max: lo + ext };
            let (lo, scale) = bin_params(&centers, bins);
            let top = Vec3A::splat((bins - 1) as f32);
            let axis = rng.below(3);
            let at = 1 + rng.below(bins - 1);
            let mut c = centers.min + ext * Vec3A::from(rng.in_cube(0.5).abs() * 2.0);
            if rng.below(3) == 0 {
                // On a boundary, or at an end of the box.
                let k = rng.below(bins + 1) as f32;
                c[axis] = if scale[axis] > 0.0 { lo[axis] + k / scale[axis] } else { lo[axis] };
                c[axis] = c[axis].clamp(centers.min[axis], centers.max[axis]);
            }
            let want = bins_of(c, lo, scale, top)[axis] < at;
            let got = left_of(c[axis], lo[axis], scale[axis], at as f32);
            assert_eq!(got, want, "{c} {lo} {scale} {bins} bins, axis {axis}, at {at}");
        }
    }
}

#[cfg(all(test, feature = "parallel"))]
mod tests {
    use super::*;
    use crate::accel::test_rng::Rng;
    use glam::Vec3;

    /// Subtrees built on rayon's threads and appended (each moved by where it
    /// lands) give the sequential build's tree node for node, and its order of
    /// references; with subtrees of 64 and up in parallel, most of the tree is
    /// built that way.
    #[test]
    fn the_parallel_build_is_the_sequential_build() {
        let mut rng = Rng(11);
        let centres: Vec<Vec3> = (0..12).map(|_| rng.in_cube(10.0)).collect();
        let refs: Vec<(Aabb, u32)> = (0..6000)
            .map(|i| {
                let p = centres[rng.below(centres.len())] + rng.in_cube(1.0);
                let e = rng.in_cube(0.2).abs();
                (Aabb { min: p - e, max: p + e }, i)
            })
            .collect();
        let flat = |(nodes, order): (Vec<Node>, Vec<u32>)| {
            (nodes.iter().map(|n| (n.min, n.offset, n.max, n.count)).collect::<Vec<_>>(), order)
        };
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        for (cfg, leaf) in [
            (BvhConfig::default(), LeafCost::blocks(1)),
            (BvhConfig { max_leaf: 8, ..BvhConfig::default() }, LeafCost::pairs(4, 0.25)),
        ] {
            let parallel = pool.install(|| build_refs_split_at(refs.iter().copied(), &cfg, leaf, 64));
            let sequential = build_refs_split_at(refs.iter().copied(), &cfg, leaf, usize::MAX);
            assert!(parallel.0.len() > 1000);
            assert_eq!(flat(parallel), flat(sequential));
        }
    }
}
