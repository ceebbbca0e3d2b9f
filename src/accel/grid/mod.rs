//! The uniform grid: the scene box cut into equal cells, each listing the
//! primitives that overlap it, traversed cell by cell along the ray with the 3D-DDA
//! of Amanatides & Woo (1987).
//!
//! - **Resolution**: about λ·N cells by the Cleary–Wyvill rule
//!   ([`GridConfig::density`]), with per-axis and total caps, then lowered until the
//!   primitives' boxes make at most [`GridConfig::max_refs_per_prim`] references
//!   each (so 10⁵ identical triangles, each overlapping every cell, give a coarse
//!   grid rather than 10¹⁰ references).
//! - **Cells**: a compact CSR layout, one offset per cell into one reference array.
//!   A triangle is listed in the cells its clipped box overlaps
//!   ([`Primitives::clipped_bounds`]), not every cell of its box.
//! - **Traversal**: the ray is clipped to the grid box by the conservative slab test;
//!   the DDA computes each plane crossing afresh from the plane itself (no
//!   accumulated increments). A multiply-referenced primitive's hit may lie beyond
//!   the current cell; it is kept as the best so far (shrinking t_max), and the walk
//!   ends only when the next cell starts beyond it. Crossings within rounding of
//!   each other (the ray passes near a cell edge or corner) visit the cells on both
//!   sides, so a cell the exact ray touches is never skipped.
//! - A small per-ray mailbox skips re-testing a primitive met in an earlier cell:
//!   exact, since a primitive's answer can only get worse as t_max shrinks.

mod build;
mod layout;
mod traverse;

use super::prim_info::PrimInfo;
use super::stats::timed;
use super::{Accel, AccelStats, Primitives};
use crate::{Aabb, Hit, Ray};
use alloc::vec::Vec;
use layout::Layout;

/// Uniform-grid build parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridConfig {
    /// λ: cells per primitive that the resolution aims at (Cleary & Wyvill 1988).
    pub density: f32,
    /// Cells per axis at most.
    pub max_resolution: u32,
    /// Total cells at most `max_cells_per_prim · N + 64`, and never above 2²⁶.
    pub max_cells_per_prim: f32,
    /// References at most `max_refs_per_prim · N + 64`, counted by the
    /// primitives' boxes (clipping only removes some): the resolution is halved
    /// until the grid fits.
    pub max_refs_per_prim: f32,
}

impl Default for GridConfig {
    fn default() -> Self {
        GridConfig { density: 4.0, max_resolution: 1024, max_cells_per_prim: 16.0, max_refs_per_prim: 8.0 }
    }
}

/// A uniform grid over any [`Primitives`].
///
/// ```
/// use lancer::accel::{Accel, Grid, GridConfig};
/// use lancer::procedural::icosphere;
/// use lancer::{Ray, glam::Vec3};
/// let mesh = icosphere(Vec3::ZERO, 1.0, 3);
/// let grid = Grid::build(&mesh, &GridConfig::default());
/// let hit = grid.intersect(&mesh, &Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z)).unwrap();
/// assert!((hit.t - 4.0).abs() < 0.05);
/// assert!(Accel::<lancer::TriangleMesh>::stats(&grid).nodes > 1);
/// ```
#[derive(Clone, Debug)]
pub struct Grid {
    layout: Layout,
    /// `offsets[c]..offsets[c + 1]` indexes cell c's references (cells x fastest);
    /// empty when nothing is bounded.
    offsets: Vec<u32>,
    /// Primitive numbers, cell after cell, ascending within a cell.
    refs: Vec<u32>,
    /// Primitives with infinite bounds, tested by every ray.
    unbounded: Vec<u32>,
    stats: AccelStats,
}

impl<P: Primitives + ?Sized> Accel<P> for Grid {
    type Config = GridConfig;

    fn build(prims: &P, config: &GridConfig) -> Grid {
        let (mut grid, secs) = timed(|| {
            let info = PrimInfo::new(prims);
            build::build(prims, &info, config)
        });
        grid.stats.build_seconds = secs;
        grid.stats.primitives = prims.len();
        grid
    }

    fn intersect(&self, prims: &P, ray: &Ray) -> Option<Hit> {
        traverse::intersect(self, prims, ray)
    }

    fn occluded(&self, prims: &P, ray: &Ray) -> bool {
        traverse::occluded(self, prims, ray)
    }

    fn stats(&self) -> AccelStats {
        self.stats
    }
}

impl Grid {
    fn from_parts(layout: Layout, offsets: Vec<u32>, refs: Vec<u32>, unbounded: Vec<u32>) -> Grid {
        let cells = offsets.len().saturating_sub(1);
        let sizes = offsets.windows(2).map(|w| (w[1] - w[0]) as usize);
        let stats = AccelStats {
            name: "grid",
            nodes: cells,
            leaves: sizes.clone().filter(|&s| s > 0).count(),
            // Flat: every cell hangs off the grid box.
            depth: 0,
            references: refs.len() + unbounded.len(),
            primitives: 0,
            max_leaf: sizes.max().unwrap_or(0),
            bytes: (offsets.capacity() + refs.capacity() + unbounded.capacity()) * 4,
            build_seconds: 0.0,
        };
        Grid { layout, offsets, refs, unbounded, stats }
    }

    /// Cells per axis (`[0, 0, 0]` when no primitive is bounded).
    pub fn resolution(&self) -> [u32; 3] {
        if self.offsets.is_empty() { [0; 3] } else { self.layout.res }
    }

    /// The grid box (empty when no primitive is bounded).
    pub fn bounds(&self) -> Aabb {
        if self.offsets.is_empty() { Aabb::EMPTY } else { self.layout.bounds }
    }

    /// The box of cell `c` (`c[a] < resolution()[a]`).
    pub fn cell_bounds(&self, c: [u32; 3]) -> Aabb {
        self.layout.cell_box(c)
    }

    /// The primitives listed in cell `c`, ascending (empty outside the grid).
    pub fn cell(&self, c: [u32; 3]) -> &[u32] {
        if self.offsets.is_empty() || (0..3).any(|a| c[a] >= self.layout.res[a]) {
            return &[];
        }
        self.cell_refs(self.layout.linear(c))
    }

    /// The primitives with infinite bounds, which every ray tests.
    pub fn unbounded(&self) -> &[u32] {
        &self.unbounded
    }

    /// The cells the closest-hit walk visits for `ray` when nothing is hit, in
    /// visiting order: the diagnostic view of the traversal.
    pub fn cells_along(&self, ray: &Ray) -> Vec<[u32; 3]> {
        let mut out = Vec::new();
        if ray.is_valid() {
            traverse::walk(self, ray, ray.t_max, |c, _| {
                out.push(c);
                Some(ray.t_max)
            });
        }
        out
    }

    #[inline(always)]
    fn cell_refs(&self, linear: usize) -> &[u32] {
        &self.refs[self.offsets[linear] as usize..self.offsets[linear + 1] as usize]
    }
}
