//! The 3D-DDA walk (Amanatides & Woo 1987), made safe against rounding.
//!
//! Per axis the walk keeps the cell index and the t at which the ray crosses the
//! next plane, computed as `(plane − o) / d`: two roundings, so the computed
//! crossing is within γ(2)·|t| of the exact one. Three rules follow from that bound
//! (all with the margin [`SLACK`]):
//! - **start**: the start cell is taken from the rounded point at the entry t, then
//!   moved back along each axis while the ray may not yet have crossed the plane
//!   behind it (starting early only costs a step);
//! - **near-ties**: when another axis crosses within the margin of the one being
//!   stepped, the ray passes near a cell edge or corner and the exact order is
//!   unknown, so the cells on the other side are visited too (at most 3 extra);
//! - **stop**: the walk ends when the next cell surely starts at or beyond t_max
//!   (the best hit so far): its computed entry, lowered by the margin, is ≥ t_max.
//!   A primitive's hit found in a cell may lie beyond that cell (the primitive spans
//!   several): it is kept, and only the stop rule decides that nothing closer is
//!   left, so a hit exactly on a cell boundary, or found early from a neighbouring
//!   cell, is never lost or wrongly preferred.

use super::Grid;
use crate::accel::mailbox::Mailbox;
use crate::accel::{Primitives, counters};
use crate::numeric::gamma;
use crate::{Hit, Ray, SlabRay};

/// Relative margin on computed plane crossings: 2γ(2) for the two crossings being
/// compared (or the crossing and t_max, whose own rounding the primitive test
/// bounds), doubled for the primitive test's t, as Ize's 2γ(3) widens a box.
#[inline(always)]
fn slack() -> f32 {
    4.0 * gamma(3)
}

#[inline(always)]
fn lower(t: f32) -> f32 {
    t - t.abs() * slack()
}

#[inline(always)]
fn upper(t: f32) -> f32 {
    t + t.abs() * slack()
}

pub(super) fn intersect<P: Primitives + ?Sized>(grid: &Grid, prims: &P, ray: &Ray) -> Option<Hit> {
    let prepared = prims.prepare(ray)?;
    let mut t_max = ray.t_max;
    let mut best: Option<Hit> = None;
    for &i in &grid.unbounded {
        counters::prim_test();
        if let Some(h) = prims.prim_intersect(i as usize, &prepared, t_max) {
            t_max = h.t;
            best = Some(h);
        }
    }
    let mut mailbox = Mailbox::new();
    walk(grid, ray, t_max, |_, refs| {
        for &r in refs {
            if mailbox.seen(r) {
                continue;
            }
            counters::prim_test();
            if let Some(h) = prims.prim_intersect(r as usize, &prepared, t_max) {
                t_max = h.t;
                best = Some(h);
            }
        }
        Some(t_max)
    });
    best.map(|h| prims.finish(ray, h))
}

pub(super) fn occluded<P: Primitives + ?Sized>(grid: &Grid, prims: &P, ray: &Ray) -> bool {
    let Some(prepared) = prims.prepare(ray) else { return false };
    let t_max = ray.t_max;
    if grid.unbounded.iter().any(|&i| {
        counters::prim_test();
        prims.prim_occluded(i as usize, &prepared, t_max)
    }) {
        return true;
    }
    let mut mailbox = Mailbox::new();
    let mut hit = false;
    walk(grid, ray, t_max, |_, refs| {
        for &r in refs {
            if mailbox.seen(r) {
                continue;
            }
            counters::prim_test();
            if prims.prim_occluded(r as usize, &prepared, t_max) {
                hit = true;
                return None;
            }
        }
        Some(t_max)
    });
    hit
}

/// Walks the cells of a valid `ray` front to back from its entry into the grid,
/// calling `visit(cell, refs)`, which returns the current t_max (it may shrink) or
/// `None` to stop.
pub(super) fn walk(grid: &Grid, ray: &Ray, mut t_max: f32, mut visit: impl FnMut([u32; 3], &[u32]) -> Option<f32>) {
    if grid.offsets.is_empty() {
        return;
    }
    let l = &grid.layout;
    let Some((t_start, _)) = SlabRay::new(ray).intersect(&l.bounds, ray.t_min, t_max) else { return };
    // The conservative slab test gives −∞ for a line that (with t_min = −∞)
    // enters the box beyond the f32 range, e.g. along directions below 10⁻³⁰
    // (`SlabRay`); no hit lies there, and the start cell must come from a finite
    // point. (At −∞ the point was NaN and the walk began in the wrong cell:
    // found by the `watertight` target, a leak through the grid only.)
    let t_start = t_start.max(-f32::MAX);
    let crossing = |a: usize, i: u32| (l.plane(a, i) - ray.origin[a]) / ray.dir[a];
    let p = ray.at(t_start);
    let mut cell = [0u32; 3];
    let mut step = [0i32; 3];
    let mut t_next = [f32::INFINITY; 3];
    for a in 0..3 {
        let n = l.res[a];
        let mut i = l.index(a, p[a]);
        let d = ray.dir[a];
        if d > 0.0 {
            while i > 0 && upper(crossing(a, i)) >= t_start {
                i -= 1;
            }
            step[a] = 1;
            t_next[a] = crossing(a, i + 1);
        } else if d < 0.0 {
            while i + 1 < n && upper(crossing(a, i + 1)) >= t_start {
                i += 1;
            }
            step[a] = -1;
            t_next[a] = crossing(a, i);
        }
        cell[a] = i;
    }
    let in_grid = |c: [i64; 3]| (0..3).all(|a| c[a] >= 0 && c[a] < l.res[a] as i64);
    // Once the ray has left the grid along one axis, the upper bound of that
    // crossing: the walk goes on only through crossings of other axes tied with it.
    let mut t_out = f32::INFINITY;
    // Whether `cell` is new (not after an axis left the grid).
    let mut moved = true;
    loop {
        if moved {
            counters::node_visit();
            let Some(t) = visit(cell, grid.cell_refs(l.linear(cell))) else { return };
            t_max = t;
        }
        // The axis crossed first (the lowest on ties).
        let a = if t_next[0] <= t_next[1] && t_next[0] <= t_next[2] {
            0
        } else if t_next[1] <= t_next[2] {
            1
        } else {
            2
        };
        let t_exit = t_next[a];
        // NaN-safe: an infinite exit (lower = NaN) also ends the walk.
        if !(lower(t_exit) < t_max) || t_exit > t_out {
            return;
        }
        let tie = upper(t_exit);
        let tied = [0, 1, 2].map(|b| b != a && step[b] != 0 && t_next[b] <= tie);
        let next = cell[a] as i64 + step[a] as i64;
        if next < 0 || next >= l.res[a] as i64 {
            // Leaving the grid along a. Another axis whose crossing is tied with
            // this one may still cross several planes before the exact exit: from
            // an origin far from the grid every plane of an axis can round to the
            // same crossing (fuzzed: all z planes at one t from 6.6·10²⁸ away, tied
            // with the exit through the y floor, the hit in a z cell further on).
            // Those cells are walked too, the other axes' order kept (their own
            // near-ties cover the cells this step's would have).
            if !tied.iter().any(|&x| x) {
                return;
            }
            t_out = t_out.min(tie);
            t_next[a] = f32::INFINITY;
            moved = false;
            continue;
        }
        // Near-ties: visit every cell reached by also stepping a subset of the tied axes.
        if tied.iter().any(|&x| x) {
            for mask in 1u32..8 {
                if (0..3).any(|b| mask & (1 << b) != 0 && !tied[b]) {
                    continue;
                }
                let c = [0, 1, 2].map(|b| cell[b] as i64 + if mask & (1 << b) != 0 { step[b] as i64 } else { 0 });
                if in_grid(c) {
                    let c = c.map(|x| x as u32);
                    counters::node_visit();
                    // (The next cell's visit returns the t_max the stop rule reads.)
                    if visit(c, grid.cell_refs(l.linear(c))).is_none() {
                        return;
                    }
                }
            }
        }
        moved = true;
        cell[a] = next as u32;
        t_next[a] = if step[a] > 0 { crossing(a, cell[a] + 1) } else { crossing(a, cell[a]) };
    }
}
