//! The torus rows: the three quartic solvers of [`QuarticSolver`] (Ferrari's
//! closed form, the bracketed solver on the expanded quartic, and the kernel's
//! bracketed solver with signs from the factored F) through
//! [`Torus::intersect_with`], scored by [`reference::torus`] (the signed
//! distance to the tube along the line, never the quartic).
//!
//! Geometry: R = 10^U(−1, 1) (scales: 10^U(−4, 4)), r/R uniform in 0.05..0.9;
//! the camera on a sphere of radius k·R about the centre, uniformly (cameras:
//! k = 3 and 100; distances: k = ρ·(R + r)/R, ρ as for the sphere), aimed at a
//! point uniform in the torus's box; |d| = 10^U(−1, 1) (scales: 10^U(−3, 3)).
//! In every row but `scales` the torus sits at the world origin (the solver in
//! its own frame: the issue's cameras at 3R and 100R); in `scales` it is
//! translated 10^U(−1, 3)·R away and the ray is taken to its frame as an
//! [`Instance`](lancer::Instance) does (o − c in f32), which the margin below
//! accounts for.

use super::dist::Dist;
use super::metrics::{Tally, U};
use super::rng::Rng;
use super::timing::median_ns;
use super::{Routine, VariantRun};
use lancer::glam::{DVec3, Vec3};
use lancer::reference::{self, Reference};
use lancer::{QuarticSolver, Ray, Torus};

/// One scored case.
pub struct TorusCase {
    /// The torus (object frame).
    pub torus: Torus,
    /// The ray in the torus's frame (the world ray's o − c rounded to f32 once,
    /// c its centre: zero but for `scales`).
    pub local: Ray,
    /// The reference.
    pub reference: Reference,
    /// |d| / (u·S), S = |o − c| + R + r.
    pub point_per_t: f64,
    /// The line dips deeper into the tube than the kernel's stated margin, or
    /// stays that far outside: `Torus`'s bound 24E + u·|t|·|d|, E = u·(R + r),
    /// plus 2u·|o − c| for the translation's rounding.
    pub clear: bool,
}

/// The kernel's stated margin in units of E = u·(R + r) (`Torus`'s
/// documentation: |D − r| ≤ 24E + u·|t|·|d|).
pub const KERNEL_MARGIN_E: f64 = 24.0;

/// The distributions of the torus rows.
pub fn dists() -> Vec<Dist> {
    let mut v = vec![Dist::Camera(3), Dist::Camera(100)];
    v.extend(super::dist::DISTANCES);
    v.push(Dist::Scales);
    v
}

/// g = D − r at `p` (f64), D the distance to the core circle.
fn phi(big: f64, small: f64, p: DVec3) -> f64 {
    let rho = (p.x * p.x + p.z * p.z).sqrt();
    ((rho - big).powi(2) + p.y * p.y).sqrt() - small
}

/// The least D − r along the line on [lo, hi] (f64): 512 samples, the three
/// deepest local minima refined by golden-section search. Only for deciding
/// whether a case is beyond the kernel's margin (the reference's verdict does
/// not use it).
fn min_phi(big: f64, small: f64, o: DVec3, d: DVec3, lo: f64, hi: f64) -> f64 {
    const N: usize = 512;
    let at = |t: f64| phi(big, small, o + d * t);
    let ts: Vec<f64> = (0..=N).map(|i| lo + (hi - lo) * i as f64 / N as f64).collect();
    let vs: Vec<f64> = ts.iter().map(|&t| at(t)).collect();
    let mut minima: Vec<usize> =
        (0..=N).filter(|&i| (i == 0 || vs[i] <= vs[i - 1]) && (i == N || vs[i] <= vs[i + 1])).collect();
    minima.sort_by(|&a, &b| vs[a].total_cmp(&vs[b]));
    let mut best = vs.iter().cloned().fold(f64::INFINITY, f64::min);
    for &i in minima.iter().take(3) {
        let (mut a, mut b) = (ts[i.saturating_sub(1)], ts[(i + 1).min(N)]);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..80 {
            let (x1, x2) = (b - g * (b - a), a + g * (b - a));
            if at(x1) < at(x2) {
                b = x2;
            } else {
                a = x1;
            }
        }
        best = best.min(at(0.5 * (a + b)));
    }
    best
}

fn draw(dist: Dist, rng: &mut Rng) -> Option<TorusCase> {
    let scales = dist == Dist::Scales;
    let big = if scales { rng.log_uniform(-4.0, 4.0) } else { rng.log_uniform(-1.0, 1.0) } as f32;
    let small = big * rng.range(0.05, 0.9) as f32;
    let torus = Torus::new(big, small)?;
    let (b, s) = (big as f64, small as f64);
    let k = match dist {
        Dist::Camera(k) => k as f64,
        Dist::Distance(e) => 10f64.powi(e).max(1.1) * rng.log_uniform(0.0, 0.1) * (b + s) / b,
        Dist::Scales => rng.log_uniform(0.5, 3.0),
        _ => return None,
    };
    let len = if scales { rng.log_uniform(-3.0, 3.0) } else { rng.log_uniform(-1.0, 1.0) };
    let center = if scales { (rng.unit_vector() * b * rng.log_uniform(-1.0, 3.0)).as_vec3() } else { Vec3::ZERO };
    let c = center.as_dvec3();
    let o = (c + rng.unit_vector() * k * b).as_vec3();
    let target =
        c + DVec3::new(rng.range(-1.0, 1.0) * (b + s), rng.range(-1.0, 1.0) * s, rng.range(-1.0, 1.0) * (b + s));
    let d = ((target - o.as_dvec3()).normalize() * len).as_vec3();
    let ray = Ray::new(o, d);
    let local = Ray { origin: ray.origin - center, ..ray };
    // The intended torus about the f32 centre: the reference sees o − c exactly.
    let reference = reference::torus(center, big, small, &ray);
    let f = ray.origin.as_dvec3() - c;
    let dd = ray.dir.as_dvec3();
    let (lo, hi) = chord(b + s, f, dd, ray.t_min as f64, ray.t_max as f64);
    let scale = f.length() + b + s;
    let margin = |t: f64| U * (KERNEL_MARGIN_E * (b + s) + t.abs() * dd.length() + 2.0 * f.length());
    let clear = if lo < hi {
        let m = min_phi(b, s, f, dd, lo, hi);
        m.abs() > margin(if reference.t.is_finite() { reference.t } else { hi })
    } else {
        true
    };
    Some(TorusCase { torus, local, reference, point_per_t: dd.length() / (U * scale), clear })
}

/// The bounding sphere's chord [lo, hi] of the line f + t·d (radius `rb`),
/// clipped to (t_min, t_max); lo ≥ hi when empty.
fn chord(rb: f64, f: DVec3, d: DVec3, t_min: f64, t_max: f64) -> (f64, f64) {
    let a = d.length_squared();
    let h = f.dot(d);
    let l = f - d * (h / a);
    let disc = rb * rb - l.length_squared();
    if disc.is_nan() || disc <= 0.0 {
        return (0.0, 0.0);
    }
    let half = disc.sqrt() / a.sqrt();
    ((-h / a - half).max(t_min), (-h / a + half).min(t_max))
}

/// `n` cases of `dist`.
pub fn cases(dist: Dist, n: usize, rng: &mut Rng) -> Vec<TorusCase> {
    (0..n).filter_map(|_| draw(dist, rng)).collect()
}

/// Scores `solver` on `cases`.
pub fn score(cases: &[TorusCase], solver: QuarticSolver) -> Tally {
    let mut tally = Tally::default();
    for c in cases {
        let t = c.torus.intersect_with(&c.local, solver).map(|h| h.t);
        tally.record(&c.reference, t, c.point_per_t, c.clear);
    }
    tally
}

/// The torus routine.
pub struct TorusRoutine;

impl Routine for TorusRoutine {
    fn name(&self) -> &'static str {
        "torus"
    }

    fn dists(&self) -> Vec<Dist> {
        dists()
    }

    fn variants(&self) -> Vec<&'static str> {
        QuarticSolver::ALL.iter().map(|s| s.name()).collect()
    }

    fn run(&self, dist: Dist, samples: usize, rng: &mut Rng, batches: usize) -> Vec<VariantRun> {
        let cases = cases(dist, samples, rng);
        QuarticSolver::ALL
            .iter()
            .map(|&solver| {
                let tally = score(&cases, solver);
                // The closest hit with its normal and (u, v), as the Shape path.
                let ns = median_ns(&cases, batches, |c| c.torus.intersect_with(&c.local, solver));
                VariantRun { variant: solver.name(), kernel: solver == QuarticSolver::default(), tally, ns }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kernel_meets_the_issue_goals_at_3r_and_100r() {
        // The issue's goals: false-miss rate ≤ 1e-5 (here: none beyond the
        // kernel's margin, and at most 1 in 4000 within it) and p99 t error ≤ 32
        // ulps, for cameras at 3R and at 100R.
        for k in [3, 100] {
            let cs = cases(Dist::Camera(k), 4000, &mut Rng::new(31, "test"));
            let s = score(&cs, QuarticSolver::default()).summary();
            assert!(s.ref_hits > 1000, "{k}R: {s:?}");
            assert_eq!((s.clear_false_misses, s.clear_false_hits), (0, 0), "{k}R: {s:?}");
            assert!(s.false_misses <= 1, "{k}R: {s:?}");
            assert!(s.t_p99 <= 32.0, "{k}R: {s:?}");
        }
    }

    #[test]
    fn ferrari_errs_where_the_kernel_does_not() {
        // From 1e3 (R + r) the expanded quartic's coefficients cancel: the
        // closed form's t error or decisions degrade, the kernel's do not.
        let cs = cases(Dist::Distance(3), 4000, &mut Rng::new(32, "test"));
        let ferrari = score(&cs, QuarticSolver::Ferrari).summary();
        let kernel = score(&cs, QuarticSolver::default()).summary();
        assert_eq!((kernel.clear_false_misses, kernel.clear_false_hits), (0, 0), "{kernel:?}");
        assert!(
            ferrari.clear_false_misses + ferrari.clear_false_hits > 0 || ferrari.t_p99 > 10.0 * kernel.t_p99,
            "ferrari {ferrari:?} kernel {kernel:?}"
        );
    }
}
