//! The triangle rows: [`TriangleVariant`]s against [`reference::triangle`] (one
//! triangle) and [`reference::triangle_patch`] (the edge pair and vertex fan,
//! where a false miss is a *leak*: the ray crosses the union and no triangle
//! reports it).
//!
//! Geometry (f64, rounded once to f32): a triangle (0,0), (1,0), (a, b) with
//! a ∈ [−0.3, 1.3], b log-uniform in [0.1, 1] (aspect up to 10), scaled by L,
//! rotated at random and placed 10^U(−1, 1)·L from the world origin (scales:
//! L = 10^U(−4, 4), 10^U(−1, 3)·L away). The ray aims at a point uniform in the
//! triangle grown by 1.3 about its centroid (~59% inside), from ρ·L away at
//! angle θ to the normal, either face: cos θ ∈ [0.1, 1] (grazing: log-uniform in
//! 10⁻³..10⁻¹). The edge pair shares (0,0)–(1,0) with a fold of up to ±57° and
//! is hit within 37° of its mean normal; the fan has 5–8 triangles around an
//! apex, rim radii 0.7–1.3, heights ±0.2, hit within 32° of its axis.

use super::dist::Dist;
use super::metrics::{Tally, U};
use super::rng::Rng;
use super::timing::median_ns;
use super::{Routine, VariantRun};
use lancer::glam::{DQuat, DVec3, Vec3};
use lancer::reference::{self, Reference};
use lancer::variants::TriangleVariant;
use lancer::variants::triangle::{EdgeRule, moller_trumbore, moller_trumbore_fma};
use lancer::{Ray, WatertightRay};

/// One scored case: a patch of one or more triangles and a ray.
pub struct TriangleCase {
    /// The triangles (f32).
    pub tris: Vec<[Vec3; 3]>,
    /// The ray (f32).
    pub ray: Ray,
    /// The reference (of the union for several triangles).
    pub reference: Reference,
    /// |d| / (u·S), S = |o − target| + L.
    pub point_per_t: f64,
    /// Beyond the kernel's stated margin from every edge: for one triangle, every
    /// barycentric above m (a hit) or one below −m (a miss), with m = 2·S_b,
    /// S_b = u·(M·L/(A·cos θ) + M/L) the barycentric error scale of
    /// `tests/triangle.rs` (tolerance 2, measured 1.17); for a patch always (its
    /// reference is certain, and the watertight test promises no leak at all).
    pub clear: bool,
}

/// The distributions of the triangle rows.
pub fn dists() -> Vec<Dist> {
    let mut v = super::dist::DISTANCES.to_vec();
    v.extend([Dist::Grazing, Dist::Scales, Dist::Edges, Dist::Vertices]);
    v
}

fn rotation(rng: &mut Rng) -> DQuat {
    DQuat::from_axis_angle(rng.unit_vector(), rng.range(0.0, std::f64::consts::TAU))
}

/// A direction at angle θ (cos θ = `cos`) to the unit `axis`, either side.
fn tilted(rng: &mut Rng, axis: DVec3, cos: f64) -> DVec3 {
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    axis * (cos * rng.sign()) + rng.perpendicular(axis) * sin
}

/// The ray from `target + back·dist` towards `target`, direction length `len`.
fn ray_at(target: DVec3, back: DVec3, dist: f64, len: f64) -> Ray {
    let o = (target + back * dist).as_vec3();
    let d = (target - o.as_dvec3()).normalize() * len;
    Ray::new(o, d.as_vec3())
}

/// One drawn case before its reference.
struct Drawn {
    tris: Vec<[Vec3; 3]>,
    /// Per triangle, which edges (opposite vertex k) are shared within the patch.
    interior: Vec<[bool; 3]>,
    ray: Ray,
    /// The aim point (f64, before rounding).
    target: DVec3,
    /// The size L.
    size: f64,
}

/// Draws one case's triangles, interior-edge flags, ray, target and size.
fn draw(dist: Dist, rng: &mut Rng) -> Option<Drawn> {
    let scales = dist == Dist::Scales;
    let l = if scales { rng.log_uniform(-4.0, 4.0) } else { 1.0 };
    let offset = if scales { rng.log_uniform(-1.0, 3.0) } else { rng.log_uniform(-1.0, 1.0) };
    let len = if scales { rng.log_uniform(-3.0, 3.0) } else { rng.log_uniform(-1.0, 1.0) };
    let rot = rotation(rng);
    let origin = rng.unit_vector() * l * offset;
    let place = move |p: DVec3| (origin + rot * (p * l)).as_vec3();
    match dist {
        Dist::Distance(_) | Dist::Grazing | Dist::Scales => {
            let local = [DVec3::ZERO, DVec3::X, DVec3::new(rng.range(-0.3, 1.3), rng.log_uniform(-1.0, 0.0), 0.0)];
            let v = local.map(place);
            let p = v.map(|q| q.as_dvec3());
            let (mut b1, mut b2) = (rng.unit_f64(), rng.unit_f64());
            if b1 + b2 > 1.0 {
                (b1, b2) = (1.0 - b1, 1.0 - b2);
            }
            let centroid = (p[0] + p[1] + p[2]) / 3.0;
            let inside = p[0] * (1.0 - b1 - b2) + p[1] * b1 + p[2] * b2;
            let target = centroid + (inside - centroid) * 1.3;
            let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
            let cos = if dist == Dist::Grazing { rng.log_uniform(-3.0, -1.0) } else { rng.range(0.1, 1.0) };
            let rho = match dist {
                Dist::Distance(e) => 10f64.powi(e) * rng.log_uniform(0.0, 0.1),
                _ => rng.log_uniform(0.0, 3.0),
            };
            let size = (p[1] - p[0]).length().max((p[2] - p[1]).length()).max((p[0] - p[2]).length());
            let ray = ray_at(target, tilted(rng, n, cos), rho * size, len);
            Some(Drawn { tris: vec![v], interior: vec![[false; 3]], ray, target, size })
        }
        Dist::Edges => {
            let phi = rng.range(-1.0, 1.0);
            let (s0, h0) = (rng.range(0.2, 0.8), rng.range(0.5, 1.0));
            let (s3, h3) = (rng.range(0.2, 0.8), rng.range(0.5, 1.0));
            let local =
                [DVec3::new(s0, -h0, 0.0), DVec3::ZERO, DVec3::X, DVec3::new(s3, h3 * phi.cos(), h3 * phi.sin())];
            let v = local.map(place);
            let tris = vec![[v[0], v[1], v[2]], [v[2], v[1], v[3]]];
            let interior = vec![[true, false, false], [false, false, true]];
            let s = rng.range(0.1, 0.9);
            let delta = if rng.chance(0.25) { 0.0 } else { rng.sign() * rng.log_uniform(-9.0, -3.0) };
            let across = if delta < 0.0 { DVec3::new(0.0, 1.0, 0.0) } else { DVec3::new(0.0, phi.cos(), phi.sin()) };
            let target = origin + rot * ((DVec3::X * s + across * delta) * l);
            let mean = rot * (DVec3::new(0.0, phi.sin(), -phi.cos()) - DVec3::Z).normalize();
            let cos = rng.range(0.8, 1.0);
            let back = tilted(rng, mean, cos);
            let ray = ray_at(target, back, rng.log_uniform(0.0, 3.0) * l, len);
            Some(Drawn { tris, interior, ray, target, size: l })
        }
        Dist::Vertices => {
            let n = rng.int(5, 8);
            let apex = DVec3::new(0.0, 0.0, rng.range(-0.2, 0.2));
            let rim: Vec<DVec3> = (0..n)
                .map(|k| {
                    let step = std::f64::consts::TAU / n as f64;
                    let a = step * (k as f64 + rng.range(-0.3, 0.3));
                    let r = rng.range(0.7, 1.3);
                    DVec3::new(r * a.cos(), r * a.sin(), rng.range(-0.2, 0.2))
                })
                .collect();
            let apex32 = place(apex);
            let rim32: Vec<Vec3> = rim.iter().map(|&p| place(p)).collect();
            let tris = (0..n).map(|k| [apex32, rim32[k], rim32[(k + 1) % n]]).collect();
            let interior = vec![[false, true, true]; n];
            let delta = if rng.chance(0.25) { 0.0 } else { rng.log_uniform(-9.0, -3.0) };
            let a = rng.range(0.0, std::f64::consts::TAU);
            let target = origin + rot * ((apex + DVec3::new(a.cos(), a.sin(), 0.0) * delta) * l);
            let cos = rng.range(0.85, 1.0);
            let back = tilted(rng, rot * DVec3::Z, cos);
            let ray = ray_at(target, back, rng.log_uniform(0.0, 3.0) * l, len);
            Some(Drawn { tris, interior, ray, target, size: l })
        }
        _ => None,
    }
}

/// `n` cases of `dist` with their references.
pub fn cases(dist: Dist, n: usize, rng: &mut Rng) -> Vec<TriangleCase> {
    (0..n)
        .filter_map(|_| {
            let Drawn { tris, interior, ray, target, size } = draw(dist, rng)?;
            let (reference, clear) = if tris.len() == 1 {
                let [a, b, c] = tris[0];
                let r = reference::triangle(a, b, c, &ray);
                (r.reference, beyond_kernel_margin(&tris[0], &ray, &r))
            } else {
                (reference::triangle_patch(&tris, &interior, &ray), true)
            };
            let scale = (ray.origin.as_dvec3() - target).length() + size;
            Some(TriangleCase { tris, ray, reference, point_per_t: ray.dir.as_dvec3().length() / (U * scale), clear })
        })
        .collect()
}

/// Whether the line is farther than the kernel's stated margin from the
/// triangle's boundary (see [`TriangleCase::clear`]).
fn beyond_kernel_margin(tri: &[Vec3; 3], ray: &Ray, r: &reference::TriangleReference) -> bool {
    let p = tri.map(|v| v.as_dvec3());
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let n = (p[1] - p[0]).cross(p[2] - p[0]);
    let area = n.length() / 2.0;
    let cos = (n.dot(d) / (n.length() * d.length())).abs();
    let l = (p[1] - p[0]).length().max((p[2] - p[1]).length()).max((p[0] - p[2]).length());
    let m = p.iter().map(|v| (*v - o).length()).fold(0.0, f64::max);
    let margin = 2.0 * U * (m * l / (area * cos) + m / l);
    let sum = r.w[0] + r.w[1] + r.w[2];
    let b = r.w.map(|w| w / sum);
    b.iter().all(|&x| x > margin) || b.iter().any(|&x| x < -margin)
}

/// Scores `hit_t` (one triangle's t in the interval, or `None`) on `cases`: the
/// closest over each case's triangles.
pub fn score(cases: &[TriangleCase], hit_t: impl Fn(&[Vec3; 3], &Ray) -> Option<f32>) -> Tally {
    let mut tally = Tally::default();
    for c in cases {
        let t = c.tris.iter().filter_map(|tri| hit_t(tri, &c.ray)).min_by(f32::total_cmp);
        tally.record(&c.reference, t, c.point_per_t, c.clear);
    }
    tally
}

/// The triangle routine.
pub struct TriangleRoutine;

impl Routine for TriangleRoutine {
    fn name(&self) -> &'static str {
        "triangle"
    }

    fn dists(&self) -> Vec<Dist> {
        dists()
    }

    fn variants(&self) -> Vec<&'static str> {
        TriangleVariant::ALL.iter().map(|v| v.name()).collect()
    }

    fn run(&self, dist: Dist, samples: usize, rng: &mut Rng, batches: usize) -> Vec<VariantRun> {
        let cases = cases(dist, samples, rng);
        // Timing: one call per (triangle, ray), the watertight set-up included.
        let inputs: Vec<([Vec3; 3], Ray)> = cases.iter().flat_map(|c| c.tris.iter().map(|&t| (t, c.ray))).collect();
        TriangleVariant::ALL
            .iter()
            .map(|&v| {
                let tally = score(&cases, |[a, b, c], r| v.intersect(*a, *b, *c, r).map(|h| h.0));
                let ns = match v {
                    TriangleVariant::MtExclusive => median_ns(&inputs, batches, |([a, b, c], r)| {
                        moller_trumbore(*a, *b, *c, r, EdgeRule::Exclusive)
                    }),
                    TriangleVariant::MtInclusive => median_ns(&inputs, batches, |([a, b, c], r)| {
                        moller_trumbore(*a, *b, *c, r, EdgeRule::Inclusive)
                    }),
                    TriangleVariant::MtFma => {
                        median_ns(&inputs, batches, |([a, b, c], r)| moller_trumbore_fma(*a, *b, *c, r))
                    }
                    TriangleVariant::Watertight => {
                        median_ns(&inputs, batches, |([a, b, c], r)| WatertightRay::new(r)?.intersect(*a, *b, *c))
                    }
                };
                VariantRun { variant: v.name(), kernel: v == TriangleVariant::Watertight, tally, ns }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lancer::reference::Verdict;

    fn run(v: TriangleVariant, dist: Dist, n: usize) -> super::super::metrics::Summary {
        let cs = cases(dist, n, &mut Rng::new(11, "test"));
        score(&cs, |[a, b, c], r| v.intersect(*a, *b, *c, r).map(|h| h.0)).summary()
    }

    #[test]
    fn references_of_the_patches_are_nearly_all_certain_hits() {
        for dist in [Dist::Edges, Dist::Vertices] {
            let cs = cases(dist, 2000, &mut Rng::new(12, "test"));
            let hits = cs.iter().filter(|c| c.reference.verdict == Verdict::Hit).count();
            assert!(hits >= 1990, "{dist}: {hits} of 2000");
        }
    }

    #[test]
    fn moller_trumbore_leaks_through_shared_edges_and_watertight_does_not() {
        for dist in [Dist::Edges, Dist::Vertices] {
            let mt = run(TriangleVariant::MtExclusive, dist, 20_000);
            let wt = run(TriangleVariant::Watertight, dist, 20_000);
            assert!(mt.false_misses > 0, "{dist}: no leak found in Möller–Trumbore: {mt:?}");
            assert_eq!(wt.false_misses, 0, "{dist}: watertight leaked: {wt:?}");
        }
    }

    #[test]
    fn single_triangles_are_scored_with_small_errors_and_no_error_beyond_the_margin() {
        for dist in [Dist::Distance(1), Dist::Distance(5), Dist::Grazing, Dist::Scales] {
            let s = run(TriangleVariant::Watertight, dist, 5000);
            assert!(s.ref_hits > 2000 && s.ref_misses > 1000, "{dist}: {s:?}");
            assert_eq!((s.clear_false_misses, s.clear_false_hits), (0, 0), "{dist}: {s:?}");
        }
        assert!(run(TriangleVariant::Watertight, Dist::Distance(1), 5000).t_p99 < 16.0);
    }
}
