//! Grid construction: choose the resolution, list each primitive in the cells it
//! overlaps, pack the lists into CSR (a counting sort by cell).

use super::layout::{EXTRA_CELLS, Layout, resolution};
use super::{Grid, GridConfig};
use crate::Aabb;
use crate::accel::Primitives;
use crate::accel::prim_info::PrimInfo;
use alloc::vec;
use alloc::vec::Vec;

/// Cells are filled against their box grown by this many ulps of its coordinates:
/// the stage-by-stage rounding of triangle clipping can drop a sliver that touches
/// a cell by less than that, which must not decide that a ray crossing the sliver
/// never meets the triangle.
const CLIP_PAD_ULPS: f32 = 4.0;

pub(super) fn build<P: Primitives + ?Sized>(prims: &P, info: &PrimInfo, cfg: &GridConfig) -> Grid {
    let n = info.bounded.len();
    if n == 0 {
        return Grid::from_parts(Layout::new(Aabb::EMPTY, [1; 3]), Vec::new(), Vec::new(), info.unbounded.clone());
    }
    let layout = choose_layout(info, cfg);
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    for &p in &info.bounded {
        let span = layout.box_span(&info.bounds[p as usize]);
        if span.iter().all(|&(lo, hi)| lo == hi) {
            pairs.push((layout.linear([span[0].0, span[1].0, span[2].0]) as u32, p));
            continue;
        }
        for z in span[2].0..=span[2].1 {
            for y in span[1].0..=span[1].1 {
                for x in span[0].0..=span[0].1 {
                    let cell = pad(layout.cell_box([x, y, z]));
                    if !prims.clipped_bounds(p as usize, &cell).is_empty() {
                        pairs.push((layout.linear([x, y, z]) as u32, p));
                    }
                }
            }
        }
    }
    // Counting sort by cell; primitives stay ascending within a cell.
    let cells = layout.cells();
    let mut offsets = vec![0u32; cells + 1];
    for &(c, _) in &pairs {
        offsets[c as usize + 1] += 1;
    }
    for c in 0..cells {
        offsets[c + 1] += offsets[c];
    }
    let mut refs = vec![0u32; pairs.len()];
    let mut cursor = offsets[..cells].to_vec();
    for &(c, p) in &pairs {
        refs[cursor[c as usize] as usize] = p;
        cursor[c as usize] += 1;
    }
    Grid::from_parts(layout, offsets, refs, info.unbounded.clone())
}

/// The Cleary–Wyvill resolution, halved (in total cells) until the primitives'
/// boxes span at most the reference budget.
fn choose_layout(info: &PrimInfo, cfg: &GridConfig) -> Layout {
    let n = info.bounded.len();
    let per = if cfg.max_refs_per_prim >= 1.0 { cfg.max_refs_per_prim as f64 } else { 1.0 };
    let budget = ((per * n as f64) as u64).saturating_add(EXTRA_CELLS);
    let mut target = if cfg.density > 0.0 { cfg.density as f64 * n as f64 } else { 1.0 };
    let mut last_cells = u64::MAX;
    loop {
        let res = resolution(&info.scene, n, target, cfg);
        let layout = Layout::new(info.scene, res);
        if res == [1; 3] || box_refs(info, &layout, budget) <= budget {
            return layout;
        }
        // Halving the target no longer shrinks the grid (a resolution floor on some
        // axis): one cell, which is always within the budget. Without this the loop
        // never ended (found hung in accel_differential's instanced scenes).
        let cells: u64 = res.iter().map(|&r| r as u64).product();
        if cells >= last_cells {
            return Layout::new(info.scene, [1; 3]);
        }
        last_cells = cells;
        target = (cells as f64 * 0.5).max(1.0);
    }
}

/// The references the primitives' boxes make (stops counting past `limit`).
fn box_refs(info: &PrimInfo, layout: &Layout, limit: u64) -> u64 {
    let mut total = 0u64;
    for &p in &info.bounded {
        let span = layout.box_span(&info.bounds[p as usize]);
        total += span.iter().map(|&(lo, hi)| (hi - lo + 1) as u64).product::<u64>();
        if total > limit {
            break;
        }
    }
    total
}

/// `b` grown by [`CLIP_PAD_ULPS`] ulps of its coordinates.
fn pad(b: Aabb) -> Aabb {
    let pad = b.min.abs().max(b.max.abs()) * (f32::EPSILON * CLIP_PAD_ULPS);
    Aabb { min: b.min - pad, max: b.max + pad }
}
