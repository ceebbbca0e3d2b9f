//! Top-down SAH construction.
//!
//! Cost of a split (MacDonald & Booth 1990), with unit primitive-test cost:
//! C = C_t + (A_L·N_L + A_R·N_R) / A, against C_leaf = N. A node becomes a leaf when
//! it is small enough (≤ `max_leaf`) and no split is cheaper, or at `max_depth`.
//! A node whose centroids all coincide (many identical primitives) is halved by
//! count, so such input still gives leaves of bounded size and a balanced tree.

use super::{Bvh, BvhConfig, Node, SahBuilder};
use crate::Aabb;
use crate::accel::prim_info::PrimInfo;
use alloc::vec;
use alloc::vec::Vec;
use glam::Vec3;

pub(super) fn build(info: &PrimInfo, cfg: &BvhConfig) -> Bvh {
    let mut refs = info.bounded.clone();
    let mut nodes = Vec::with_capacity(2 * refs.len() / cfg.max_leaf.max(1) + 1);
    if !refs.is_empty() {
        let mut b = Builder { info, cfg, nodes: &mut nodes };
        b.node(&mut refs, 0, 0);
    }
    nodes.shrink_to_fit();
    Bvh::from_parts(nodes, refs, info.unbounded.clone())
}

struct Builder<'a> {
    info: &'a PrimInfo,
    cfg: &'a BvhConfig,
    nodes: &'a mut Vec<Node>,
}

/// A chosen split: the primitives going left come first after partitioning.
struct Split {
    axis: usize,
    /// Binned: the first bin of the right side. Sweep: the count going left.
    at: usize,
    cost: f32,
}

impl Builder<'_> {
    /// Builds the subtree of `refs` (which start at `first` in the final array).
    fn node(&mut self, refs: &mut [u32], first: usize, depth: usize) {
        let idx = self.nodes.len();
        self.nodes.push(Node::default());
        let bounds = refs.iter().fold(Aabb::EMPTY, |b, &r| b.union(self.info.bounds[r as usize]));
        let n = refs.len();
        let leaf = |nodes: &mut Vec<Node>| {
            nodes[idx] = Node { min: bounds.min.into(), offset: first as u32, max: bounds.max.into(), count: n as u32 }
        };
        if n <= 1 || depth + 1 >= self.cfg.max_depth.min(super::MAX_DEPTH) {
            return leaf(self.nodes);
        }
        let cb = refs.iter().fold(Aabb::EMPTY, |b, &r| b.grow(self.info.centroids[r as usize]));
        let split = match self.cfg.builder {
            SahBuilder::Binned(bins) => self.binned_split(refs, &cb, &bounds, bins.clamp(2, 256) as usize),
            SahBuilder::Sweep => self.sweep_split(refs, &bounds),
        };
        let leaf_cost = n as f32;
        let mid = match split {
            Some(s) if n > self.cfg.max_leaf || s.cost < leaf_cost => self.partition(refs, &cb, &s),
            Some(_) => return leaf(self.nodes),
            None if n <= self.cfg.max_leaf => return leaf(self.nodes),
            None => n / 2, // all centroids equal: halve by count
        };
        let mid = if mid == 0 || mid == n { n / 2 } else { mid };
        let (left, right) = refs.split_at_mut(mid);
        self.node(left, first, depth + 1);
        let right_idx = self.nodes.len();
        self.node(right, first + mid, depth + 1);
        self.nodes[idx] = Node { min: bounds.min.into(), offset: right_idx as u32, max: bounds.max.into(), count: 0 };
    }

    fn bin_of(c: f32, lo: f32, scale: f32, bins: usize) -> usize {
        (((c - lo) * scale) as usize).min(bins - 1)
    }

    /// Wald 2007: centroids in `bins` equal bins per axis; the best of the bins−1
    /// boundaries by SAH. `None` when the centroids coincide.
    fn binned_split(&self, refs: &[u32], cb: &Aabb, bounds: &Aabb, bins: usize) -> Option<Split> {
        let ext = cb.extent();
        let parent_area = bounds.surface_area().max(f32::MIN_POSITIVE);
        let mut best: Option<Split> = None;
        let mut count = vec![0u32; bins];
        let mut boxes = vec![Aabb::EMPTY; bins];
        let mut right_area = vec![0.0f32; bins];
        let mut right_count = vec![0u32; bins];
        for axis in 0..3 {
            if !(ext[axis] > 0.0) {
                continue;
            }
            count.fill(0);
            boxes.fill(Aabb::EMPTY);
            let scale = bins as f32 / ext[axis];
            for &r in refs {
                let b = Self::bin_of(self.info.centroids[r as usize][axis], cb.min[axis], scale, bins);
                count[b] += 1;
                boxes[b] = boxes[b].union(self.info.bounds[r as usize]);
            }
            // Right-to-left sweep: area and count of bins k.. for every k.
            let (mut acc, mut cnt) = (Aabb::EMPTY, 0);
            for k in (1..bins).rev() {
                acc = acc.union(boxes[k]);
                cnt += count[k];
                right_area[k] = acc.surface_area();
                right_count[k] = cnt;
            }
            let (mut acc, mut cnt) = (Aabb::EMPTY, 0);
            for k in 1..bins {
                acc = acc.union(boxes[k - 1]);
                cnt += count[k - 1];
                if cnt == 0 || right_count[k] == 0 {
                    continue;
                }
                let cost = self.cfg.traversal_cost
                    + (acc.surface_area() * cnt as f32 + right_area[k] * right_count[k] as f32) / parent_area;
                if best.as_ref().is_none_or(|s| cost < s.cost) {
                    best = Some(Split { axis, at: k, cost });
                }
            }
        }
        best
    }

    /// The exact SAH minimum: centroids sorted on each axis, every split evaluated.
    fn sweep_split(&self, refs: &[u32], bounds: &Aabb) -> Option<Split> {
        let parent_area = bounds.surface_area().max(f32::MIN_POSITIVE);
        let n = refs.len();
        let mut sorted = refs.to_vec();
        let mut right_area = vec![0.0f32; n];
        let mut best: Option<Split> = None;
        for axis in 0..3 {
            self.sort_axis(&mut sorted, axis);
            let c = |i: usize| self.info.centroids[sorted[i] as usize][axis];
            if c(0) == c(n - 1) {
                continue;
            }
            let mut acc = Aabb::EMPTY;
            for k in (1..n).rev() {
                acc = acc.union(self.info.bounds[sorted[k] as usize]);
                right_area[k] = acc.surface_area();
            }
            let mut acc = Aabb::EMPTY;
            for k in 1..n {
                acc = acc.union(self.info.bounds[sorted[k - 1] as usize]);
                // Only between distinct centroids, so the partition is well defined.
                if c(k - 1) == c(k) {
                    continue;
                }
                let cost = self.cfg.traversal_cost
                    + (acc.surface_area() * k as f32 + right_area[k] * (n - k) as f32) / parent_area;
                if best.as_ref().is_none_or(|s| cost < s.cost) {
                    best = Some(Split { axis, at: k, cost });
                }
            }
        }
        best
    }

    fn sort_axis(&self, refs: &mut [u32], axis: usize) {
        let key = |r: &u32| (self.info.centroids[*r as usize][axis], *r);
        refs.sort_unstable_by(|a, b| key(a).partial_cmp(&key(b)).unwrap_or(core::cmp::Ordering::Equal));
    }

    /// Reorders `refs` so the left side comes first; returns its size.
    fn partition(&self, refs: &mut [u32], cb: &Aabb, s: &Split) -> usize {
        match self.cfg.builder {
            SahBuilder::Sweep => {
                self.sort_axis(refs, s.axis);
                s.at
            }
            SahBuilder::Binned(bins) => {
                let bins = bins.clamp(2, 256) as usize;
                let scale = bins as f32 / cb.extent()[s.axis];
                let goes_left = |r: u32| {
                    let c: Vec3 = self.info.centroids[r as usize];
                    Self::bin_of(c[s.axis], cb.min[s.axis], scale, bins) < s.at
                };
                partition_in_place(refs, goes_left)
            }
        }
    }
}

/// Moves the elements satisfying `pred` to the front; returns how many.
fn partition_in_place(v: &mut [u32], pred: impl Fn(u32) -> bool) -> usize {
    let mut i = 0;
    for j in 0..v.len() {
        if pred(v[j]) {
            v.swap(i, j);
            i += 1;
        }
    }
    i
}
