//! The grid's geometry: how many cells per axis (the Cleary–Wyvill rule with its
//! caps), where the cell planes lie, and which cells a box or a point falls in.
//!
//! Every plane is one f32 value computed by one function ([`Layout::plane`]), used
//! alike by the builder (which cells a primitive overlaps) and by the traversal
//! (where the ray crosses into the next cell), so the two can never disagree about
//! a cell boundary. Overlap is closed: a box touching a plane overlaps the cells on
//! both sides.

use super::GridConfig;
use crate::Aabb;
use crate::float;
use glam::Vec3;

/// Total cells never exceed this (256 MiB of offsets), whatever the configuration.
pub(crate) const MAX_CELLS: u64 = 1 << 26;

/// Cells allowed on top of `max_cells_per_prim · N` (so tiny sets still get a
/// useful grid).
pub(crate) const EXTRA_CELLS: u64 = 64;

/// A cell is at least this many ulps of its coordinates wide: finer cells at a
/// large offset would have coincident planes (zero-width cells).
pub(crate) const MIN_CELL_ULPS: f32 = 16.0;

/// The cells of the grid box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Layout {
    /// The grid box: the union of the bounded primitives' boxes.
    pub bounds: Aabb,
    /// Cells per axis (each ≥ 1).
    pub res: [u32; 3],
    /// Cell width per axis (0 on a flat axis).
    width: Vec3,
    /// 1 / width (0 on a flat axis): only for the first guess of an index.
    inv_width: Vec3,
}

impl Layout {
    pub fn new(bounds: Aabb, res: [u32; 3]) -> Layout {
        let res = res.map(|r| r.max(1));
        let width = bounds.extent() / Vec3::new(res[0] as f32, res[1] as f32, res[2] as f32);
        let inv_width = Vec3::select(width.cmpgt(Vec3::ZERO), width.recip(), Vec3::ZERO);
        Layout { bounds, res, width, inv_width }
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.res.iter().map(|&r| r as usize).product()
    }

    /// The `i`-th plane of axis `a` (0 ≤ i ≤ res): the min side of cell `i`.
    /// Monotone in `i` (rounding is monotone), the first is the box's min and the
    /// last its max.
    #[inline(always)]
    pub fn plane(&self, a: usize, i: u32) -> f32 {
        if i >= self.res[a] {
            self.bounds.max[a]
        } else {
            (self.bounds.min[a] + i as f32 * self.width[a]).min(self.bounds.max[a])
        }
    }

    /// The cell of coordinate `x` on axis `a`: the largest `i < res` with
    /// `plane(i) ≤ x` (0 below the box). Decided by comparing with the planes
    /// themselves, so the rounding of the first guess does not matter.
    #[inline]
    pub fn index(&self, a: usize, x: f32) -> u32 {
        let n = self.res[a];
        let guess = (x - self.bounds.min[a]) * self.inv_width[a];
        // `as` saturates and maps NaN to 0.
        let mut i = if guess > 0.0 { (guess as u32).min(n - 1) } else { 0 };
        while i > 0 && self.plane(a, i) > x {
            i -= 1;
        }
        while i + 1 < n && self.plane(a, i + 1) <= x {
            i += 1;
        }
        i
    }

    /// The cells `[lo, hi]` (inclusive) that the closed interval `[min, max]` of axis
    /// `a` overlaps, cells it only touches included.
    #[inline]
    pub fn span(&self, a: usize, min: f32, max: f32) -> (u32, u32) {
        let mut lo = self.index(a, min);
        // Cell lo−1 = [plane(lo−1), plane(lo)] touches min when plane(lo) = min.
        while lo > 0 && self.plane(a, lo) >= min {
            lo -= 1;
        }
        (lo, self.index(a, max))
    }

    /// The cells a box overlaps, per axis.
    pub fn box_span(&self, b: &Aabb) -> [(u32, u32); 3] {
        [0, 1, 2].map(|a| self.span(a, b.min[a], b.max[a]))
    }

    /// The box of cell `c`.
    pub fn cell_box(&self, c: [u32; 3]) -> Aabb {
        let p = |k: u32| Vec3::new(self.plane(0, c[0] + k), self.plane(1, c[1] + k), self.plane(2, c[2] + k));
        Aabb { min: p(0), max: p(1) }
    }

    /// The linear index of cell `c` (x fastest).
    #[inline(always)]
    pub fn linear(&self, c: [u32; 3]) -> usize {
        c[0] as usize + self.res[0] as usize * (c[1] as usize + self.res[1] as usize * c[2] as usize)
    }
}

/// Cells per axis for `n` primitives in `bounds`, aiming at `target` cells in all.
///
/// Cleary & Wyvill (1988) show the traversal cost is least for a cell count
/// proportional to the primitive count; with `target = λ·N` cells of equal volume
/// V/(λN), axis `a` gets `e_a · (λN / V)^{1/3}` cells (the rule of Ize et al.
/// 2006 and pbrt-v1). Axes whose share would be under one cell get one and drop
/// out of the product, the rule then applied in 2D or 1D: an all-coplanar set is
/// gridded over its plane, not squashed into a few columns. Each axis is then
/// clamped to `[1, cap]`, the cap being `max_resolution` and the
/// `MIN_CELL_ULPS` width limit; the total to `max_cells_per_prim · N +
/// EXTRA_CELLS` (and `MAX_CELLS`).
pub(crate) fn resolution(bounds: &Aabb, n: usize, target: f64, cfg: &GridConfig) -> [u32; 3] {
    if n == 0 || bounds.is_empty() || !bounds.is_finite() {
        return [1; 3];
    }
    let max_cells = max_cells(n, cfg);
    let target = target.max(1.0).min(max_cells as f64);
    let e = bounds.extent();
    let cap_res = cfg.max_resolution.max(1);
    let cap: [u32; 3] = [0, 1, 2].map(|a| {
        let mag = bounds.min[a].abs().max(bounds.max[a].abs());
        let min_width = mag * f32::EPSILON * MIN_CELL_ULPS;
        if !(e[a] > 0.0) {
            1
        } else if min_width > 0.0 {
            let by_ulps = e[a] / min_width;
            if by_ulps >= cap_res as f32 { cap_res } else { (by_ulps as u32).max(1) }
        } else {
            cap_res
        }
    });
    let mut active = cap.map(|c| c > 1);
    let mut res = [1u32; 3];
    // In logs: the volume of a thin box underflows, λN/V overflows.
    let ln_target = float::ln(target as f32);
    loop {
        let k = active.iter().filter(|&&x| x).count();
        if k == 0 {
            break;
        }
        let ln_vol: f32 = (0..3).filter(|&a| active[a]).map(|a| float::ln(e[a])).sum();
        let s = float::exp((ln_target - ln_vol) / k as f32);
        let mut dropped = false;
        for a in 0..3 {
            if active[a] && e[a] * s < 1.0 {
                active[a] = false;
                dropped = true;
            }
        }
        if !dropped {
            for a in 0..3 {
                if active[a] {
                    let r = float::round(e[a] * s);
                    res[a] = if r >= cap[a] as f32 { cap[a] } else { (r as u32).clamp(1, cap[a]) };
                }
            }
            break;
        }
    }
    // The per-axis rounding and the 2D/1D redistribution can overshoot the total:
    // trim the finest axis until it fits.
    while res.iter().map(|&r| r as u64).product::<u64>() > max_cells {
        let a = (0..3).max_by_key(|&a| res[a]).unwrap_or(0);
        res[a] = (res[a] - res[a] / 8).min(res[a] - 1).max(1);
    }
    res
}

/// The total cell cap for `n` primitives.
pub(crate) fn max_cells(n: usize, cfg: &GridConfig) -> u64 {
    let per = if cfg.max_cells_per_prim >= 1.0 { cfg.max_cells_per_prim as f64 } else { 1.0 };
    ((per * n as f64) as u64).saturating_add(EXTRA_CELLS).min(MAX_CELLS)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(e: Vec3) -> Aabb {
        Aabb { min: Vec3::ZERO, max: e }
    }

    #[test]
    fn cube_gets_the_cube_root_rule() {
        let cfg = GridConfig::default();
        // λN = 4·2000 = 8000 cells in a cube: 20 per axis.
        assert_eq!(resolution(&cube(Vec3::ONE), 2000, 8000.0, &cfg), [20; 3]);
        // Cells per axis ∝ extent: a 4×2×1 box with 8000 cells: s = (8000/8)^(1/3) = 10.
        assert_eq!(resolution(&cube(Vec3::new(4.0, 2.0, 1.0)), 2000, 8000.0, &cfg), [40, 20, 10]);
    }

    #[test]
    fn flat_and_thin_axes_redistribute() {
        let cfg = GridConfig::default();
        // Zero z extent: 2D rule, √8000 ≈ 89 per axis.
        let r = resolution(&cube(Vec3::new(1.0, 1.0, 0.0)), 2000, 8000.0, &cfg);
        assert_eq!(r, [89, 89, 1]);
        // A z extent too thin for one cell under the 3D rule: dropped, the same 2D grid.
        let r = resolution(&cube(Vec3::new(1.0, 1.0, 1e-6)), 2000, 8000.0, &cfg);
        assert_eq!(r, [89, 89, 1]);
        // A line: 1D.
        let r = resolution(&cube(Vec3::new(1.0, 0.0, 0.0)), 2000, 8000.0, &cfg);
        assert_eq!(r, [cfg.max_resolution.min(8000), 1, 1]);
        // A point: one cell.
        assert_eq!(resolution(&Aabb::new(Vec3::ONE, Vec3::ONE), 2000, 8000.0, &cfg), [1; 3]);
    }

    #[test]
    fn caps_hold() {
        let cfg = GridConfig { max_resolution: 50, ..GridConfig::default() };
        // The per-axis cap.
        let r = resolution(&cube(Vec3::new(100.0, 1.0, 1.0)), 10_000, 40_000.0, &cfg);
        assert!(r[0] == 50 && r.iter().all(|&x| (1..=50).contains(&x)), "{r:?}");
        // The total cap: a huge density is clamped to max_cells_per_prim·N + EXTRA.
        let cfg = GridConfig::default();
        for n in [1usize, 10, 1000, 100_000] {
            let r = resolution(&cube(Vec3::new(3.0, 1.0, 0.5)), n, 1e12, &cfg);
            let total: u64 = r.iter().map(|&x| x as u64).product();
            assert!(total <= max_cells(n, &cfg), "n = {n}: {r:?}");
            assert!(total * 2 > max_cells(n, &cfg).min(cfg.max_resolution.pow(3) as u64) / 4, "n = {n}: {r:?}");
        }
        // Ulp limit: a box 2 ulps wide at 1e5 gets one cell on that axis.
        let x = 1e5f32;
        let b = Aabb::new(Vec3::splat(x), Vec3::new(x.next_up().next_up(), x + 100.0, x + 100.0));
        let r = resolution(&b, 1000, 4000.0, &cfg);
        assert_eq!(r[0], 1, "{r:?}");
        // Non-finite or empty boxes, no primitives: one cell.
        assert_eq!(resolution(&Aabb::EMPTY, 10, 40.0, &cfg), [1; 3]);
        assert_eq!(resolution(&Aabb::INFINITE, 10, 40.0, &cfg), [1; 3]);
        assert_eq!(resolution(&cube(Vec3::ONE), 0, 40.0, &cfg), [1; 3]);
    }

    #[test]
    fn planes_are_monotone_and_index_inverts_them() {
        let l = Layout::new(Aabb::new(Vec3::new(-1.0, 1e5, 0.0), Vec3::new(2.0, 1e5 + 1.0, 0.0)), [7, 13, 1]);
        for a in 0..3 {
            assert_eq!(l.plane(a, 0), l.bounds.min[a]);
            assert_eq!(l.plane(a, l.res[a]), l.bounds.max[a]);
            for i in 0..l.res[a] {
                assert!(l.plane(a, i) <= l.plane(a, i + 1));
                let p = l.plane(a, i);
                assert_eq!(l.index(a, p), if l.plane(a, i + 1) == p { l.res[a] - 1 } else { i });
                assert_eq!(l.index(a, p.next_down().max(l.bounds.min[a])), i.saturating_sub(1).min(i));
            }
            assert_eq!(l.index(a, f32::NEG_INFINITY), 0);
            assert_eq!(l.index(a, f32::INFINITY), l.res[a] - 1);
            assert_eq!(l.index(a, f32::NAN), 0);
        }
        // A box touching plane 3 of x from above also overlaps cell 2.
        let p3 = l.plane(0, 3);
        assert_eq!(l.span(0, p3, p3), (2, 3));
        assert_eq!(l.span(0, p3.next_up(), p3.next_up()), (3, 3));
    }
}
