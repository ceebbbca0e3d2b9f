//! SAH construction in O(N log N) (Wald & Havran 2006, §4.3–4.4).
//!
//! Every node keeps, per axis, one list of *events* sorted by position: each
//! primitive's (clipped) box contributes a start and an end event, or one planar
//! event when it is flat in that axis. At a tie the order is end < planar < start.
//! - **Split search**: one sweep per axis visits every distinct event position p with
//!   the counts N_L (boxes starting before p, planar before p), N_P (planar at p) and
//!   N_R (boxes ending after p, planar after p) known incrementally, and evaluates
//!   the SAH twice, with the planar primitives on either side; the cheaper side
//!   wins (W&H Algorithm 4). Only planes strictly inside the voxel are candidates
//!   (a plane on its boundary cuts off nothing), and only splits whose references
//!   fit the node's duplication budget.
//! - **Termination**: a leaf when the best split costs no less than K_I·N, at the
//!   depth cap, or at `leaf_size` primitives.
//! - **Split**: primitives are classified left-only, right-only or both from the
//!   chosen axis's events alone (W&H Algorithm 5); the one-sided ones' events are
//!   filtered into the children in order (linear, no re-sort); each straddler is
//!   clipped to each child voxel ([`Primitives::clipped_bounds`]: perfect splits,
//!   so a child may lose it altogether), its new events sorted (few: O(√N) in
//!   W&H's analysis) and merged in. Sorting happens once, at the root: O(N log N)
//!   in all.

use super::{KdTree, KdTreeConfig, MAX_INDEX, Node};
use crate::Aabb;
use crate::accel::Primitives;
use crate::accel::prim_info::PrimInfo;
use alloc::vec::Vec;

/// Event kinds, in their order at equal positions.
const END: u32 = 0;
const PLANAR: u32 = 1;
const START: u32 = 2;

/// One event: a position and the primitive, with the kind in the low 2 bits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Event {
    pub pos: f32,
    key: u32,
}

impl Event {
    fn new(pos: f32, prim: u32, kind: u32) -> Event {
        // +0.0 normalises −0.0, so positions that compare equal sort together.
        Event { pos: pos + 0.0, key: prim << 2 | kind }
    }

    #[inline(always)]
    pub fn prim(self) -> usize {
        (self.key >> 2) as usize
    }

    #[inline(always)]
    pub fn kind(self) -> u32 {
        self.key & 3
    }

    /// The total order (position, kind, primitive) as one integer: the position's
    /// bits made monotonic (finite, no −0.0), then the kind, then the primitive.
    #[inline(always)]
    fn order(self) -> u64 {
        let b = self.pos.to_bits();
        let monotonic = if b >> 31 == 1 { !b } else { b | 1 << 31 };
        (monotonic as u64) << 32 | ((self.key & 3) << 30 | self.key >> 2) as u64
    }
}

/// The events of one node: one sorted list per axis.
pub(super) type Events = [Vec<Event>; 3];

/// Appends the events of `b` (primitive `prim`) to `ev`, unsorted.
fn push_events(ev: &mut Events, b: &Aabb, prim: u32) {
    for (k, list) in ev.iter_mut().enumerate() {
        if b.min[k] == b.max[k] {
            list.push(Event::new(b.min[k], prim, PLANAR));
        } else {
            list.push(Event::new(b.min[k], prim, START));
            list.push(Event::new(b.max[k], prim, END));
        }
    }
}

fn sort_events(list: &mut [Event]) {
    list.sort_unstable_by_key(|e| e.order());
}

/// Merges two sorted lists.
fn merge(a: Vec<Event>, b: Vec<Event>) -> Vec<Event> {
    if b.is_empty() {
        return a;
    }
    if a.is_empty() {
        return b;
    }
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if a[i].order() <= b[j].order() {
            out.push(a[i]);
            i += 1;
        } else {
            out.push(b[j]);
            j += 1;
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

/// The chosen plane of a node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Split {
    pub axis: usize,
    pub pos: f32,
    /// Where the primitives lying in the plane go.
    pub planar_left: bool,
    /// Its SAH cost.
    pub cost: f32,
}

/// The SAH with the configuration's constants.
#[derive(Clone, Copy, Debug)]
pub(super) struct Sah {
    pub kt: f32,
    pub ki: f32,
    /// 1 − empty bonus.
    pub lambda: f32,
}

impl Sah {
    pub fn new(cfg: &KdTreeConfig) -> Sah {
        Sah { kt: cfg.traversal_cost, ki: cfg.intersection_cost, lambda: 1.0 - cfg.empty_bonus }
    }

    /// C = λ(K_T + K_I(P_L·N_L + P_R·N_R)), λ < 1 when a side is empty.
    #[inline(always)]
    pub fn cost(&self, pl: f32, pr: f32, nl: usize, nr: usize) -> f32 {
        let c = self.kt + self.ki * (pl * nl as f32 + pr * nr as f32);
        if nl == 0 || nr == 0 { c * self.lambda } else { c }
    }

    /// The cost with the `np` planar primitives on the cheaper side, and whether
    /// that side is the left (on a tie it is).
    #[inline(always)]
    pub fn planar(&self, pl: f32, pr: f32, nl: usize, nr: usize, np: usize) -> (f32, bool) {
        let left = self.cost(pl, pr, nl + np, nr);
        let right = self.cost(pl, pr, nl, nr + np);
        if left <= right { (left, true) } else { (right, false) }
    }

    pub fn leaf(&self, n: usize) -> f32 {
        self.ki * n as f32
    }
}

/// P_L, P_R: the surface areas of the two halves of `v` split at `p` on axis `k`,
/// relative to the area of `v` (`inv_half_area` = 1 / (SA(v)/2)).
#[inline(always)]
pub(super) fn split_probabilities(v: &Aabb, k: usize, p: f32, inv_half_area: f32) -> (f32, f32) {
    let e = v.max - v.min;
    let (a, b) = (e[(k + 1) % 3], e[(k + 2) % 3]);
    let (cross, perimeter) = (a * b, a + b);
    let left = cross + (p - v.min[k]) * perimeter;
    let right = cross + (v.max[k] - p) * perimeter;
    (left * inv_half_area, right * inv_half_area)
}

/// The best split of a node by the event sweep, among the planes strictly inside
/// `v` whose references (N_L + N_P + N_R) fit `budget`. `None` if there is none or
/// the voxel has no area.
pub(super) fn find_split(sah: &Sah, v: &Aabb, ev: &Events, n: usize, budget: usize) -> Option<Split> {
    let half_area = v.surface_area() * 0.5;
    if !(half_area > 0.0 && half_area.is_finite()) {
        return None;
    }
    let inv_half_area = 1.0 / half_area;
    let mut best: Option<Split> = None;
    for (k, list) in ev.iter().enumerate() {
        let (lo, hi) = (v.min[k], v.max[k]);
        if !(lo < hi) {
            continue;
        }
        let (mut nl, mut nr) = (0usize, n);
        let mut i = 0;
        while i < list.len() {
            let p = list[i].pos;
            let mut count = [0usize; 3];
            while i < list.len() && list[i].pos == p {
                count[list[i].kind() as usize] += 1;
                i += 1;
            }
            let (ends, planars, starts) = (count[END as usize], count[PLANAR as usize], count[START as usize]);
            nr -= planars + ends;
            if lo < p && p < hi && nl + planars + nr <= budget {
                let (pl, pr) = split_probabilities(v, k, p, inv_half_area);
                let (cost, planar_left) = sah.planar(pl, pr, nl, nr, planars);
                if best.is_none_or(|b| cost < b.cost) {
                    best = Some(Split { axis: k, pos: p, planar_left, cost });
                }
            }
            nl += starts + planars;
        }
    }
    best
}

/// Which children a primitive goes to.
const LEFT: u8 = 1;
const RIGHT: u8 = 2;
const BOTH: u8 = 3;

/// What the tests can see of every node the builder visited.
#[cfg(test)]
#[derive(Clone, Debug)]
pub(super) struct Audit {
    pub voxel: Aabb,
    pub depth: usize,
    pub budget: usize,
    /// The primitives with their boxes in this node (from the events).
    pub boxes: Vec<(u32, Aabb)>,
    /// Whether the split search ran (not at the depth cap or `leaf_size`).
    pub searched: bool,
    /// What the sweep found (before the leaf test).
    pub best: Option<Split>,
    /// Whether the node was split.
    pub split: bool,
    /// The straddlers of the split, with their boxes in the two children.
    pub clipped: Vec<(u32, Aabb, Aabb)>,
}

struct Builder<'a, P: ?Sized> {
    prims: &'a P,
    sah: Sah,
    leaf_size: usize,
    max_depth: usize,
    nodes: Vec<Node>,
    refs: Vec<u32>,
    /// Per-primitive scratch for the classification.
    side: Vec<u8>,
    #[cfg(test)]
    audit: Vec<Audit>,
}

pub(super) fn build<P: Primitives + ?Sized>(prims: &P, cfg: &KdTreeConfig) -> KdTree {
    build_audited(prims, cfg).0
}

/// The build, and (in unit tests) the record of every node.
pub(super) fn build_audited<P: Primitives + ?Sized>(prims: &P, cfg: &KdTreeConfig) -> (KdTree, BuildAudit) {
    let info = PrimInfo::new(prims);
    let mut unbounded = info.unbounded.clone();
    let n = info.bounded.len();
    let mut b = Builder {
        prims,
        sah: Sah::new(cfg),
        leaf_size: cfg.leaf_size,
        max_depth: cfg.depth_cap(n),
        nodes: Vec::new(),
        refs: Vec::new(),
        side: Vec::new(),
        #[cfg(test)]
        audit: Vec::new(),
    };
    if n > MAX_INDEX {
        // Beyond the 30-bit fields of the events and nodes (≥ 10⁹ primitives): test
        // them all, which is slow but right.
        unbounded.extend_from_slice(&info.bounded);
    } else if n > 0 {
        b.side = alloc::vec![0; prims.len()];
        let mut ev: Events = [Vec::with_capacity(2 * n), Vec::with_capacity(2 * n), Vec::with_capacity(2 * n)];
        for &i in &info.bounded {
            push_events(&mut ev, &info.bounds[i as usize], i);
        }
        for list in &mut ev {
            sort_events(list);
        }
        let cap = cfg.max_refs_per_prim;
        let budget = if cap >= 1.0 { (cap as f64 * n as f64).min(usize::MAX as f64 / 2.0) as usize } else { n };
        b.nodes.reserve(2 * n);
        b.node(info.scene, ev, n, budget.max(n), 0);
    }
    let mut nodes = b.nodes;
    let mut refs = b.refs;
    nodes.shrink_to_fit();
    refs.shrink_to_fit();
    unbounded.shrink_to_fit();
    #[cfg(test)]
    let audit = b.audit;
    #[cfg(not(test))]
    let audit = ();
    (KdTree::from_parts(nodes, refs, unbounded, info.scene, prims.len()), audit)
}

#[cfg(test)]
pub(super) type BuildAudit = Vec<Audit>;
#[cfg(not(test))]
pub(super) type BuildAudit = ();

impl<P: Primitives + ?Sized> Builder<'_, P> {
    /// Builds the subtree of voxel `v` holding `n` primitives described by `ev`,
    /// with at most `budget` references in its leaves.
    fn node(&mut self, v: Aabb, ev: Events, n: usize, budget: usize, depth: usize) {
        let idx = self.nodes.len();
        self.nodes.push(Node::leaf(0, 0));
        let search = !(n <= self.leaf_size || depth >= self.max_depth || idx + 2 >= MAX_INDEX);
        let best = if search { find_split(&self.sah, &v, &ev, n, budget) } else { None };
        let split = best.filter(|s| s.cost < self.sah.leaf(n));
        #[cfg(test)]
        self.audit.push(Audit {
            voxel: v,
            depth,
            budget,
            boxes: boxes_of(&ev),
            searched: search,
            best,
            split: split.is_some(),
            clipped: Vec::new(),
        });
        let Some(s) = split else {
            return self.leaf(idx, &ev[0]);
        };
        let (mut vl, mut vr) = (v, v);
        vl.max[s.axis] = s.pos;
        vr.min[s.axis] = s.pos;
        let (left, nl, right, nr) = self.partition(ev, &s, &vl, &vr);
        // Children share the budget in proportion to their references: each gets at
        // least its own count (budget ≥ nl + nr), and the two never exceed it.
        let share = |c: usize| (budget as u128 * c as u128 / (nl + nr) as u128) as usize;
        let (bl, br) = (share(nl), share(nr));
        self.node(vl, left, nl, bl, depth + 1);
        let above = self.nodes.len();
        self.node(vr, right, nr, br, depth + 1);
        self.nodes[idx] = Node::interior(s.axis, s.pos, above);
    }

    /// A leaf of the primitives of `list` (each has exactly one start or planar
    /// event in any axis).
    fn leaf(&mut self, idx: usize, list: &[Event]) {
        let mut prims = list.iter().filter(|e| e.kind() != END).map(|e| e.prim() as u32);
        let count = list.iter().filter(|e| e.kind() != END).count();
        self.nodes[idx] = match count {
            0 => Node::leaf(0, 0),
            1 => Node::leaf(prims.next().unwrap_or(0), 1),
            _ => {
                let first = self.refs.len() as u32;
                self.refs.extend(prims);
                Node::leaf(first, count)
            }
        };
    }

    /// Splits the events of a node between its children (W&H Algorithm 5 and §4.4);
    /// returns the children's events and primitive counts.
    fn partition(&mut self, ev: Events, s: &Split, vl: &Aabb, vr: &Aabb) -> (Events, usize, Events, usize) {
        let (k, p) = (s.axis, s.pos);
        // Classify from the split axis's events alone.
        for e in &ev[k] {
            if e.kind() != END {
                self.side[e.prim()] = BOTH;
            }
        }
        for e in &ev[k] {
            match e.kind() {
                END if e.pos <= p => self.side[e.prim()] = LEFT,
                START if e.pos >= p => self.side[e.prim()] = RIGHT,
                PLANAR => self.side[e.prim()] = if e.pos < p || (e.pos == p && s.planar_left) { LEFT } else { RIGHT },
                _ => {}
            }
        }
        // Straddlers: clipped to each child (perfect splits).
        let mut new_l: Events = Default::default();
        let mut new_r: Events = Default::default();
        let (mut nl, mut nr) = (0usize, 0usize);
        for e in &ev[k] {
            if e.kind() == END {
                continue;
            }
            let i = e.prim();
            match self.side[i] {
                LEFT => nl += 1,
                RIGHT => nr += 1,
                _ => {
                    let mut bl = self.prims.clipped_bounds(i, vl);
                    let mut br = self.prims.clipped_bounds(i, vr);
                    if bl.is_empty() && br.is_empty() {
                        // Rounding cannot make a primitive vanish: fall back to the
                        // unclipped boxes, on both sides.
                        let b = self.prims.prim_bounds(i);
                        (bl, br) = (b.intersection(*vl), b.intersection(*vr));
                    }
                    #[cfg(test)]
                    if let Some(a) = self.audit.last_mut() {
                        a.clipped.push((i as u32, bl, br));
                    }
                    if !bl.is_empty() {
                        push_events(&mut new_l, &bl, i as u32);
                        nl += 1;
                    }
                    if !br.is_empty() {
                        push_events(&mut new_r, &br, i as u32);
                        nr += 1;
                    }
                }
            }
        }
        // The one-sided primitives' events, filtered in order; the clipped ones
        // sorted and merged in.
        let mut left: Events = Default::default();
        let mut right: Events = Default::default();
        for (j, list) in ev.into_iter().enumerate() {
            let (mut l, mut r) = (Vec::with_capacity(2 * nl), Vec::with_capacity(2 * nr));
            for e in list {
                match self.side[e.prim()] {
                    LEFT => l.push(e),
                    RIGHT => r.push(e),
                    _ => {}
                }
            }
            let (mut a, mut b) = (core::mem::take(&mut new_l[j]), core::mem::take(&mut new_r[j]));
            sort_events(&mut a);
            sort_events(&mut b);
            left[j] = merge(l, a);
            right[j] = merge(r, b);
        }
        (left, nl, right, nr)
    }
}

/// The sorted events of a list of boxes (for the tests).
#[cfg(test)]
pub(super) fn events_of_boxes(boxes: &[(u32, Aabb)]) -> Events {
    let mut ev = Events::default();
    for (i, b) in boxes {
        push_events(&mut ev, b, *i);
    }
    for list in &mut ev {
        sort_events(list);
    }
    ev
}

/// Each primitive's box in a node, rebuilt from its events (for the tests).
#[cfg(test)]
pub(super) fn boxes_of(ev: &Events) -> Vec<(u32, Aabb)> {
    use alloc::collections::BTreeMap;
    let mut m: BTreeMap<u32, Aabb> = BTreeMap::new();
    for (k, list) in ev.iter().enumerate() {
        for e in list {
            let b = m.entry(e.prim() as u32).or_insert(Aabb::EMPTY);
            match e.kind() {
                START => b.min[k] = e.pos,
                END => b.max[k] = e.pos,
                _ => {
                    b.min[k] = e.pos;
                    b.max[k] = e.pos;
                }
            }
        }
    }
    m.into_iter().collect()
}
