//! The torus against an independent f64 reference, for cameras at 3R and 100R.
//!
//! The reference never forms the quartic: along the exact line o + t·d (f64,
//! from the f32 ray) it samples the factored, well-conditioned form
//! g(p) = (ρ − R)² + y² − r² (the torus's F divided by a positive factor), on
//! the chord of the bounding sphere, refines every grid minimum by ternary
//! search (so that a near-tangent pair of roots between two samples is not
//! lost), and bisects every sign change to full f64 precision. The depth of
//! each crossing — how far the line dips into the tube, max(r − D) with D the
//! distance to the core circle — says how clearly it hits.
//!
//! Notation: u = 2⁻²⁴, E = u·(R + r) (the kernel advances the ray origin to the
//! bounding sphere by a fused multiply-add, so its rounding is of the torus's
//! size, not of the camera distance). Asserted for the kernel's solver
//! (`BracketedFactoredF64`) and its f32 form (`BracketedFactored`), with the
//! bound `Torus` documents (stated for the f32 form; the f64 one is well inside):
//!
//! - no false misses where the line dips deeper than `MARGIN`·E into the
//!   tube, and no false hits where it stays that far out, counted over every
//!   ray: the rate is printed against the goal of 1e-5;
//! - the exact point o + t̂·d at the returned t̂ lies within
//!   `MARGIN`·E + u·|t̂|·|d| of the surface (|D − r|; the second term is the
//!   rounding of t̂ itself, ~100E for the camera at 100R): the table prints the
//!   largest |D − r| / (E + u·|t̂|·|d|);
//! - t within `T_ULPS_P99` ulps at the 99th percentile (goal 32), per camera;
//! - gradient normals are unit and equal the analytic normal (f64, at the
//!   exact point) within `normal_tol`;
//! - the two weaker solvers' false misses, false hits and errors (Ferrari's
//!   closed form, and the bracketed solver on the expanded quartic alone) are
//!   printed, not asserted: they are the comparison.
//!
//! `cargo test --release --test torus -- --ignored --nocapture` runs 10⁶ rays per
//! camera distance and prints the table.

mod common;

use common::Rng;
use glam::{DVec3, Vec3};
use lancer::{Implicit, QuarticSolver, Ray, Shape, Torus};
use proptest::prelude::*;

const U: f64 = 1.0 / (1u64 << 24) as f64;

/// The documented bound (`Torus`, in E): the hit point's distance from the
/// surface beyond the rounding of t, and the depth beyond which kernel and
/// reference must agree on hit or miss.
const MARGIN: f64 = 24.0;

/// Asserted p99 of the t error, in ulps of t.
const T_ULPS_P99: f64 = 32.0;

/// Gradient vs analytic normal: the kernel's normal is the gradient at its own
/// point (within MARGIN·E of the surface), the reference the analytic normal
/// at the exact point of the line at t̂, up to δ = MARGIN·E + u·|t̂|·|d| away;
/// normals turn by at most δ/ρ_min over a distance δ, ρ_min the smallest
/// principal radius of curvature anywhere on the torus: min(r, R − r) (the
/// tube's r, and along the ring ρ/|cos ψ| ≥ R − r, which is below r for a fat
/// torus, R < 2r, at its inner equator — a proptest found a hit there
/// exceeding a tolerance built on r alone), doubled for the other point's
/// offset, plus the normalisation's rounding.
fn normal_tol(big: f64, small: f64, delta: f64) -> f64 {
    16.0 * U + 2.0 * delta / small.min(big - small)
}

// ---------------------------------------------------------------------------
// Reference

#[derive(Clone, Copy, Debug)]
struct Crossing {
    t: f64,
    /// How deep the line goes into the tube around this crossing (the inside
    /// segment it bounds): max(r − D) there.
    depth: f64,
}

#[derive(Debug)]
struct Reference {
    crossings: Vec<Crossing>,
    /// The least D − r over the chord (how close the line comes, from outside).
    clearance: f64,
}

fn g(big: f64, small: f64, p: DVec3) -> f64 {
    let rho = (p.x * p.x + p.z * p.z).sqrt();
    (rho - big).powi(2) + p.y * p.y - small * small
}

/// The analytic normal in f64: from the nearest point of the core circle.
fn analytic_normal(big: f64, p: DVec3) -> DVec3 {
    let rho = (p.x * p.x + p.z * p.z).sqrt();
    (p - DVec3::new(p.x, 0.0, p.z) * (big / rho)).normalize()
}

/// D − r.
fn dist(big: f64, small: f64, p: DVec3) -> f64 {
    let rho = (p.x * p.x + p.z * p.z).sqrt();
    let d = ((rho - big).powi(2) + p.y * p.y).sqrt();
    d - small
}

fn reference(big: f64, small: f64, ray: &Ray) -> Reference {
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let a = d.length_squared();
    let h = o.dot(d);
    let rb = big + small;
    let l = o - d * (h / a);
    let disc = a * (rb * rb - l.length_squared());
    if disc <= 0.0 {
        return Reference { crossings: vec![], clearance: l.length() - rb };
    }
    let q = -(h + disc.sqrt().copysign(h));
    let (mut t0, mut t1) = ((o.length_squared() - rb * rb) / q, q / a);
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    let t0 = t0.max(ray.t_min as f64);
    let t1 = t1.min(ray.t_max as f64);
    if t0 >= t1 {
        return Reference { crossings: vec![], clearance: f64::INFINITY };
    }
    let at = |t: f64| o + d * t;
    let n = 256;
    let ts: Vec<f64> = (0..=n).map(|i| t0 + (t1 - t0) * i as f64 / n as f64).collect();
    let gs: Vec<f64> = ts.iter().map(|&t| g(big, small, at(t))).collect();
    // Candidate brackets: sign changes of the grid, and grid minima refined.
    let mut brackets: Vec<(f64, f64)> = Vec::new();
    let mut extrema: Vec<(f64, f64)> = Vec::new(); // (t, g) of refined minima
    for i in 0..n {
        if (gs[i] < 0.0) != (gs[i + 1] < 0.0) {
            brackets.push((ts[i], ts[i + 1]));
        }
    }
    for i in 0..=n {
        let left = if i > 0 { gs[i - 1] } else { f64::INFINITY };
        let right = if i < n { gs[i + 1] } else { f64::INFINITY };
        if gs[i] <= left && gs[i] <= right {
            let (mut lo, mut hi) = (ts[i.saturating_sub(1)], ts[(i + 1).min(n)]);
            for _ in 0..100 {
                let m1 = lo + (hi - lo) / 3.0;
                let m2 = hi - (hi - lo) / 3.0;
                if g(big, small, at(m1)) < g(big, small, at(m2)) {
                    hi = m2;
                } else {
                    lo = m1;
                }
            }
            let tm = 0.5 * (lo + hi);
            let gm = g(big, small, at(tm));
            extrema.push((tm, gm));
            // A dip below zero between two positive samples: two crossings.
            if gm < 0.0 && gs[i] > 0.0 {
                let (a0, a1) = (ts[i.saturating_sub(1)], ts[(i + 1).min(n)]);
                if g(big, small, at(a0)) > 0.0 {
                    brackets.push((a0, tm));
                }
                if g(big, small, at(a1)) > 0.0 {
                    brackets.push((tm, a1));
                }
            }
        }
    }
    let mut crossings: Vec<Crossing> = brackets
        .iter()
        .map(|&(mut lo, mut hi)| {
            let neg_lo = g(big, small, at(lo)) < 0.0;
            for _ in 0..200 {
                let m = 0.5 * (lo + hi);
                if m <= lo || m >= hi {
                    break;
                }
                if (g(big, small, at(m)) < 0.0) == neg_lo {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            Crossing { t: 0.5 * (lo + hi), depth: 0.0 }
        })
        .collect();
    crossings.sort_by(|a, b| a.t.total_cmp(&b.t));
    crossings.dedup_by(|a, b| (a.t - b.t).abs() <= 1e-12 * a.t.abs().max(1e-300));
    // Depth of each inside segment [c_k, c_k+1] (where g < 0): the deepest
    // grid point or refined minimum in it.
    let mut clearance = f64::INFINITY;
    let mut points: Vec<(f64, f64)> = ts.iter().zip(&gs).map(|(&t, &gv)| (t, gv)).collect();
    points.extend(extrema.iter().copied());
    for &(t, _) in &points {
        clearance = clearance.min(dist(big, small, at(t)));
    }
    for k in 0..crossings.len() {
        let (ta, tb) = if crossings.len() == 1 {
            // One crossing: the ray starts or ends inside.
            (f64::NEG_INFINITY, f64::INFINITY)
        } else if k % 2 == 0 {
            (crossings[k].t, crossings.get(k + 1).map_or(f64::INFINITY, |c| c.t))
        } else {
            (crossings[k - 1].t, crossings[k].t)
        };
        let depth = points
            .iter()
            .filter(|&&(t, _)| t > ta && t < tb)
            .map(|&(t, _)| -dist(big, small, at(t)))
            .fold(0.0f64, f64::max);
        crossings[k].depth = depth;
    }
    Reference { crossings, clearance }
}

// ---------------------------------------------------------------------------
// Cameras

struct Sample {
    torus: Torus,
    big: f64,
    small: f64,
    ray: Ray,
}

/// A torus of random size (R log-uniform in [1e-2, 1e3], r/R in [0.05, 0.9]) and
/// a camera ray from distance `distance`·R toward a random point of its box.
fn sample(rng: &mut Rng, distance: f64) -> Sample {
    let big = rng.log_uniform(1e-2, 1e3) as f32;
    let small = big * rng.f32(0.05, 0.9);
    let torus = Torus::new(big, small).unwrap();
    let (b, s) = (big as f64, small as f64);
    let c = (rng.unit().as_dvec3() * distance * b).as_vec3();
    let target = DVec3::new(rng.range(-1.0, 1.0) * (b + s), rng.range(-1.0, 1.0) * s, rng.range(-1.0, 1.0) * (b + s));
    let dir = (target - c.as_dvec3()).as_vec3();
    Sample { torus, big: b, small: s, ray: Ray::new(c, dir) }
}

#[derive(Default)]
struct Tally {
    rays: usize,
    hits: usize,
    clear_hits: usize,
    false_misses: usize,
    false_hits: usize,
    ulps: Vec<f64>,
    surface: Vec<f64>,
    normal: f64,
    first_failure: Option<String>,
}

fn ulp(t: f64) -> f64 {
    let t = t.abs() as f32;
    (t.next_up() - t) as f64
}

fn tally(s: &Sample, solver: QuarticSolver, tl: &mut Tally, check_normals: bool) {
    let r = reference(s.big, s.small, &s.ray);
    let e = U * (s.big + s.small);
    let margin = MARGIN * e;
    tl.rays += 1;
    let hit = s.torus.intersect_with(&s.ray, solver);
    let first = r.crossings.first();
    let clear = first.is_some_and(|c| c.depth > margin);
    tl.clear_hits += clear as usize;
    let Some(h) = hit else {
        if clear {
            tl.false_misses += 1;
            tl.first_failure.get_or_insert(format!("false miss {:?}: {:?} {r:?}", s.torus, s.ray));
        }
        return;
    };
    tl.hits += 1;
    if first.is_none() && r.clearance > margin {
        tl.false_hits += 1;
        tl.first_failure.get_or_insert(format!("false hit {h:?}: {:?} {:?} {r:?}", s.torus, s.ray));
        return;
    }
    if let Some(c) = first {
        // The error of t against the first crossing; a clear first crossing
        // passed over for a later one counts as the error it is.
        tl.ulps.push((h.t as f64 - c.t).abs() / ulp(c.t));
    }
    let (o, d) = (s.ray.origin.as_dvec3(), s.ray.dir.as_dvec3());
    let p = o + d * h.t as f64;
    let t_rounding = U * (h.t as f64).abs() * d.length();
    tl.surface.push(dist(s.big, s.small, p).abs() / (e + t_rounding));
    if check_normals {
        let n = h.normal.as_dvec3();
        assert!((n.length() - 1.0).abs() <= 4.0 * U, "|n| = {}", n.length());
        let delta = MARGIN * e + t_rounding;
        let a = analytic_normal(s.big, p);
        tl.normal = tl.normal.max((n - a).length() / normal_tol(s.big, s.small, delta));
    }
}

fn q(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p) as usize]
}

/// The solvers the stated bound is asserted for: the kernel's and its f32 form.
fn asserted(solver: QuarticSolver) -> bool {
    matches!(solver, QuarticSolver::BracketedFactored | QuarticSolver::BracketedFactoredF64)
}

fn measure(n: usize) {
    println!(
        "| camera | solver | rays | hits | clear hits | false misses (rate) | false hits | t error p50 / p99 / max (ulp) | max D-r / (E + u t d) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for distance in [3.0, 100.0] {
        for solver in QuarticSolver::ALL {
            let mut rng = Rng(0x7035 + distance as u64);
            let mut tl = Tally::default();
            for _ in 0..n {
                let s = sample(&mut rng, distance);
                tally(&s, solver, &mut tl, asserted(solver));
            }
            let (p50, p99, mx) = (q(&mut tl.ulps, 0.5), q(&mut tl.ulps, 0.99), q(&mut tl.ulps, 1.0));
            let smax = q(&mut tl.surface, 1.0);
            println!(
                "| {distance}R | {} | {} | {} | {} | {} ({:.1e}) | {} | {p50:.1} / {p99:.1} / {mx:.1e} | {smax:.2} |",
                solver.name(),
                tl.rays,
                tl.hits,
                tl.clear_hits,
                tl.false_misses,
                tl.false_misses as f64 / tl.rays as f64,
                tl.false_hits
            );
            if asserted(solver) {
                assert!(tl.first_failure.is_none(), "{distance}R: {}", tl.first_failure.unwrap());
                assert!(p99 <= T_ULPS_P99, "{distance}R: p99 {p99:.1} ulp > {T_ULPS_P99}");
                assert!(smax <= MARGIN, "{distance}R: hit point {smax:.2} (E + u|t||d|) from the surface > {MARGIN}");
                assert!(tl.normal <= 1.0, "{distance}R: normals differ by {:.2} of the tolerance", tl.normal);
                assert!(tl.hits > n / 4, "{distance}R: only {} hits", tl.hits);
            }
        }
    }
}

#[test]
fn cameras_at_3r_and_100r() {
    measure(6_000);
}

#[test]
#[ignore = "10^6 rays per camera: run in release with --ignored --nocapture"]
fn cameras_at_3r_and_100r_large() {
    measure(1_000_000);
}

// ---------------------------------------------------------------------------
// Details

#[test]
fn the_f64_path_agrees_with_the_reference() {
    let mut rng = Rng(11);
    for _ in 0..5_000 {
        let distance = rng.range(1.5, 1000.0);
        let s = sample(&mut rng, distance);
        let r = reference(s.big, s.small, &s.ray);
        let roots = s.torus.roots_f64(&s.ray);
        let e = 1e-9 * (s.big + s.small);
        for c in r.crossings.iter().filter(|c| c.depth > e) {
            let near = roots.as_slice().iter().any(|&t| (t - c.t).abs() * s.ray.dir.as_dvec3().length() < e);
            assert!(near, "{:?} {:?}: {c:?} not among {roots:?}", s.torus, s.ray);
        }
    }
}

#[test]
fn quick_reject_is_conservative() {
    let mut rng = Rng(12);
    let mut rejected = 0;
    for _ in 0..20_000 {
        let distance = rng.range(1.1, 1e4);
        let mut s = sample(&mut rng, distance);
        // Half the rays aimed anywhere within 3 sizes: many miss the sphere.
        if rng.below(2) == 0 {
            let target = rng.unit().as_dvec3() * (s.big + s.small) * rng.range(0.0, 3.0);
            s.ray.dir = (target - s.ray.origin.as_dvec3()).as_vec3();
        }
        let r = reference(s.big, s.small, &s.ray);
        let may = s.torus.may_hit(&s.ray);
        assert!(may || r.crossings.is_empty(), "{:?} {:?} rejected, {r:?}", s.torus, s.ray);
        assert!(may || s.torus.intersect(&s.ray).is_none());
        rejected += !may as usize;
    }
    assert!(rejected > 2_000, "the reject never fired ({rejected})");
}

#[test]
fn documented_cases() {
    let t = Torus::new(2.0, 0.5).unwrap();
    // Through the tube along x, from outside, inside the tube, and the hole.
    let h = t.intersect(&Ray::new(Vec3::new(-5.0, 0.0, 0.0), Vec3::X)).unwrap();
    assert!((h.t - 2.5).abs() < 1e-6, "{h:?}");
    let h = t.intersect(&Ray::new(Vec3::new(2.0, 0.0, 0.0), Vec3::X * 4.0)).unwrap();
    assert!((h.t - 0.125).abs() < 1e-7, "{h:?}");
    assert!((h.normal - Vec3::X).length() < 1e-6);
    let h = t.intersect(&Ray::new(Vec3::new(0.0, 0.0, 0.0), Vec3::Z)).unwrap();
    assert!((h.t - 1.5).abs() < 1e-6 && (h.normal - -Vec3::Z).length() < 1e-6, "{h:?}");
    // Top of the tube: v = 1/4, normal +y.
    let h = t.intersect(&Ray::new(Vec3::new(2.0, 3.0, 0.0), -Vec3::Y)).unwrap();
    assert!((h.t - 2.5).abs() < 1e-6 && (h.v - 0.25).abs() < 1e-6 && (h.normal - Vec3::Y).length() < 1e-6);
    assert!(t.intersect(&Ray::new(Vec3::new(0.0, 3.0, 0.0), -Vec3::Y)).is_none());
    // A near-horn torus (r = R(1 − 10⁻⁶)) and a line parallel to its axis,
    // inside the tube by 6× the f32 bound over t in ±8.26·10⁵ (f64 reference
    // of the factored form): the f32 quartic formed at the bounding sphere's
    // entry (t_min = −∞) lost both roots (`torus` fuzz target); the kernel's
    // f64 one keeps them, from either start.
    let horn = Torus::new(1.0241393e-18, 1.0241383e-18).unwrap();
    for (t_min, want) in [(f32::NEG_INFINITY, -826_236.0), (0.0, 826_228.0)] {
        let o = Vec3::new(1.9409178e-23, 2.9916028e-26, 0.0);
        let ray = Ray::with_interval(o, Vec3::new(0.0, 7.42517e-27, 0.0), t_min, f32::INFINITY);
        let h = horn.intersect(&ray).expect("the near-horn tube");
        assert!((h.t as f64 / want - 1.0).abs() < 1e-5, "{t_min}: {h:?}");
        assert!(horn.occluded(&ray));
    }
    assert!(Torus::new(1.0, 1.0).is_none() && Torus::new(1.0, 0.0).is_none() && Torus::new(f32::NAN, 0.1).is_none());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1_500))]

    /// Ray by ray, for the kernel's solver: no false miss or false hit beyond
    /// `MARGIN`·E, the hit point within `MARGIN`·E + u·|t̂|·|d| of the surface,
    /// the gradient normal unit and equal to the analytic one (`normal_tol`),
    /// and the roots agree with the reference's: every crossing that bounds a
    /// segment deeper than `MARGIN`·E is among the kernel's roots
    /// (`Torus::roots_with`), within its distance bound carried along the ray,
    /// (`MARGIN`·E + u·|t|·|d|)/(|d|·sin α) + one ulp of t, α the angle between
    /// the ray and the surface there — asserted where sin α ≥ 10⁻² (the
    /// first-order form; closer to tangency the hit/miss decision is what the
    /// first property holds).
    #[test]
    fn every_ray_agrees_with_the_reference(seed in any::<u64>(), distance in 2.0f64..1e3) {
        let s = sample(&mut Rng(seed), distance);
        let mut tl = Tally::default();
        tally(&s, QuarticSolver::default(), &mut tl, true);
        prop_assert!(tl.first_failure.is_none(), "{}", tl.first_failure.unwrap());
        prop_assert!(tl.surface.iter().all(|&x| x <= MARGIN), "hit point {:?} (E + u|t||d|) off", tl.surface);
        prop_assert!(tl.normal <= 1.0, "normals differ by {:.2} of the tolerance", tl.normal);
        let r = reference(s.big, s.small, &s.ray);
        let roots = s.torus.roots_with(&s.ray, QuarticSolver::default());
        let (o, d) = (s.ray.origin.as_dvec3(), s.ray.dir.as_dvec3());
        let e = U * (s.big + s.small);
        for c in r.crossings.iter().filter(|c| c.depth > MARGIN * e) {
            let n = analytic_normal(s.big, o + d * c.t);
            let sin = n.dot(d.normalize()).abs();
            if sin < 1e-2 {
                continue;
            }
            let tol = (MARGIN * e + U * c.t.abs() * d.length()) / (d.length() * sin) + ulp(c.t);
            prop_assert!(
                roots.as_slice().iter().any(|&t| (t as f64 - c.t).abs() <= tol),
                "{:?} {:?}: crossing {c:?} (sin α {sin:.3}) not among {roots:?} within {tol:e}", s.torus, s.ray
            );
        }
    }

    /// Wild rays (any f32 fields): no panic, a miss or a finite t in the interval
    /// with a unit normal, occluded = intersect, for both solvers.
    #[test]
    fn wild_rays(fields in proptest::array::uniform8(proptest::num::f32::ANY), big in 1e-3f32..1e3, k in 0.05f32..0.95) {
        let t = Torus::new(big, big * k).unwrap();
        let ray = Ray::with_interval(
            Vec3::new(fields[0], fields[1], fields[2]), Vec3::new(fields[4], fields[5], fields[6]), fields[3], fields[7]);
        for solver in QuarticSolver::ALL {
            if let Some(h) = t.intersect_with(&ray, solver) {
                prop_assert!(h.t.is_finite() && ray.contains(h.t));
                prop_assert!((h.normal.length() - 1.0).abs() < 1e-5);
            }
        }
        prop_assert_eq!(t.intersect(&ray).is_some(), t.occluded(&ray));
        let _ = t.value(ray.origin);
    }
}
