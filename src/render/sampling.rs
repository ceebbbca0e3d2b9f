//! Where samples go: the area-light integration strategies of the lecture (a regular
//! grid of point lights, then Monte Carlo) with stratified jittering between them,
//! the sub-pixel positions, and the maps from the unit square onto a disk and a cone.

use super::Pcg32;
use crate::float::{cos, sin, sqrt};
use core::f32::consts::{FRAC_PI_4, PI, TAU};
use glam::Vec2;

/// Largest n of an n×n strategy, and largest N of plain Monte Carlo (the CLI's and
/// the scene file's guard: 4096 shadow rays per light and shading point).
pub const MAX_AREA_SAMPLES: u32 = 4096;

/// How an area light's integral over its surface is estimated at a shading point.
///
/// Each strategy places its samples in the unit square [0, 1)², which the light maps
/// onto its surface (rectangle: affinely; disk: by Shirley–Chiu's concentric map;
/// sphere: onto the cone of directions it subtends), so that stratification survives
/// the mapping.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AreaSampling {
    /// The lecture's n×n grid of point lights at the cell centres: no noise, but
    /// the penumbra shows n² + 1 discrete bands.
    Grid {
        /// Cells per side.
        n: u32,
    },
    /// One uniformly jittered sample per cell of an n×n grid (stratified sampling):
    /// noise instead of bands, and less of it than plain Monte Carlo.
    Stratified {
        /// Cells per side.
        n: u32,
    },
    /// N independent uniform samples (plain Monte Carlo).
    MonteCarlo {
        /// Number of samples.
        samples: u32,
    },
}

impl Default for AreaSampling {
    /// Stratified 4 × 4.
    fn default() -> Self {
        AreaSampling::Stratified { n: 4 }
    }
}

impl AreaSampling {
    /// A strategy, or `None` if its count is 0 or its sample count exceeds
    /// [`MAX_AREA_SAMPLES`].
    pub fn checked(self) -> Option<AreaSampling> {
        let ok = match self {
            AreaSampling::Grid { n } | AreaSampling::Stratified { n } => n >= 1 && n * n <= MAX_AREA_SAMPLES,
            AreaSampling::MonteCarlo { samples } => (1..=MAX_AREA_SAMPLES).contains(&samples),
        };
        ok.then_some(self)
    }

    /// Shadow rays per light and shading point (n² or N).
    #[inline]
    pub fn count(&self) -> u32 {
        match *self {
            AreaSampling::Grid { n } | AreaSampling::Stratified { n } => n.saturating_mul(n),
            AreaSampling::MonteCarlo { samples } => samples,
        }
    }

    /// The name used by the CLI and the scene file (`grid`, `stratified`,
    /// `monte-carlo`).
    pub fn name(&self) -> &'static str {
        match self {
            AreaSampling::Grid { .. } => "grid",
            AreaSampling::Stratified { .. } => "stratified",
            AreaSampling::MonteCarlo { .. } => "monte-carlo",
        }
    }

    /// Sample `k` (of [`count`](Self::count)) in [0, 1)²; draws from `rng` unless
    /// the strategy is the regular grid.
    #[inline]
    pub fn sample(&self, k: u32, rng: &mut Pcg32) -> Vec2 {
        match *self {
            AreaSampling::Grid { n } => {
                let inv = 1.0 / n as f32;
                Vec2::new(((k % n) as f32 + 0.5) * inv, ((k / n) as f32 + 0.5) * inv)
            }
            AreaSampling::Stratified { n } => {
                let inv = 1.0 / n as f32;
                let (a, b) = (rng.next_f32(), rng.next_f32());
                Vec2::new(below_one(((k % n) as f32 + a) * inv), below_one(((k / n) as f32 + b) * inv))
            }
            AreaSampling::MonteCarlo { .. } => Vec2::new(rng.next_f32(), rng.next_f32()),
        }
    }
}

/// Keeps a value that rounded up to 1 inside [0, 1).
#[inline]
fn below_one(x: f32) -> f32 {
    x.min(1.0 - f32::EPSILON / 2.0)
}

/// Sub-pixel position of sample `k` of `spp` in [0, 1)²: the pixel centre for one
/// sample (the lecture's P(i, j)); a jittered √spp × √spp grid when spp is a perfect
/// square; uniform random positions otherwise. The image is the box-filtered mean.
#[inline]
pub fn pixel_sample(spp: u32, k: u32, rng: &mut Pcg32) -> Vec2 {
    if spp <= 1 {
        return Vec2::splat(0.5);
    }
    let n = isqrt(spp);
    if n * n == spp { AreaSampling::Stratified { n }.sample(k, rng) } else { Vec2::new(rng.next_f32(), rng.next_f32()) }
}

/// ⌊√x⌋ for u32, exact.
pub(crate) fn isqrt(x: u32) -> u32 {
    let x = x as u64;
    let mut r = sqrt(x as f32) as u64;
    while r * r > x {
        r -= 1;
    }
    while (r + 1) * (r + 1) <= x {
        r += 1;
    }
    r as u32
}

/// Shirley & Chiu's concentric map ("A Low Distortion Map Between Disk and Square",
/// JGT 1997) from [0, 1)² onto the unit disk: area-preserving, and squares of the
/// grid become annular sectors, so grids and strata stay grids and strata.
#[inline]
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let o = u * 2.0 - Vec2::ONE;
    if o == Vec2::ZERO {
        return Vec2::ZERO;
    }
    let (r, theta) =
        if o.x.abs() > o.y.abs() { (o.x, FRAC_PI_4 * (o.y / o.x)) } else { (o.y, PI / 2.0 - FRAC_PI_4 * (o.x / o.y)) };
    Vec2::new(r * cos(theta), r * sin(theta))
}

/// A direction in the cone of half-angle θ_max about +z, uniform in solid angle:
/// cos θ = 1 − u·(1 − cos θ_max), φ = 2π v. Returns (cos θ, sin θ, φ).
#[inline]
pub fn uniform_cone(u: Vec2, cos_max: f32) -> (f32, f32, f32) {
    let c = 1.0 - u.x * (1.0 - cos_max);
    let s = sqrt((1.0 - c * c).max(0.0));
    (c, s, TAU * u.y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_samples_are_cell_centres_in_row_order() {
        let g = AreaSampling::Grid { n: 2 };
        let mut rng = Pcg32::new(0, 0);
        let s: alloc::vec::Vec<Vec2> = (0..4).map(|k| g.sample(k, &mut rng)).collect();
        assert_eq!(s, [Vec2::new(0.25, 0.25), Vec2::new(0.75, 0.25), Vec2::new(0.25, 0.75), Vec2::new(0.75, 0.75)]);
        assert_eq!(rng, Pcg32::new(0, 0), "the grid draws nothing");
    }

    #[test]
    fn stratified_samples_fall_in_their_cells() {
        let s = AreaSampling::Stratified { n: 7 };
        let mut rng = Pcg32::new(3, 3);
        for _ in 0..100 {
            for k in 0..49 {
                let p = s.sample(k, &mut rng);
                let (ci, cj) = ((p.x * 7.0) as u32, (p.y * 7.0) as u32);
                assert_eq!((ci, cj), (k % 7, k / 7), "{p}");
                assert!(p.x < 1.0 && p.y < 1.0);
            }
        }
    }

    #[test]
    fn guards() {
        assert!(AreaSampling::Grid { n: 0 }.checked().is_none());
        assert!(AreaSampling::Grid { n: 64 }.checked().is_some());
        assert!(AreaSampling::Stratified { n: 65 }.checked().is_none());
        assert!(AreaSampling::MonteCarlo { samples: 4097 }.checked().is_none());
        assert_eq!(AreaSampling::Stratified { n: 5 }.count(), 25);
    }

    #[test]
    fn concentric_map_preserves_area_and_stays_in_the_disk() {
        // Area preservation: the fraction of grid samples with r < 1/2 is 1/4.
        let n = 200;
        let mut inside_half = 0;
        for j in 0..n {
            for i in 0..n {
                let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let p = concentric_disk(u);
                assert!(p.length() <= 1.0 + 1e-6);
                if p.length() < 0.5 {
                    inside_half += 1;
                }
            }
        }
        let frac = inside_half as f64 / (n * n) as f64;
        assert!((frac - 0.25).abs() < 0.01, "{frac}");
    }

    #[test]
    fn isqrt_is_exact() {
        for x in 0..100_000u32 {
            let r = isqrt(x);
            assert!(r * r <= x && (r + 1) * (r + 1) > x);
        }
        assert_eq!(isqrt(u32::MAX / 2), 46340);
        assert_eq!(isqrt(u32::MAX), 65535);
    }

    #[test]
    fn pixel_samples() {
        let mut rng = Pcg32::new(1, 1);
        assert_eq!(pixel_sample(1, 0, &mut rng), Vec2::splat(0.5));
        for k in 0..4 {
            let p = pixel_sample(4, k, &mut rng);
            assert_eq!(((p.x * 2.0) as u32, (p.y * 2.0) as u32), (k % 2, k / 2));
        }
    }
}
