//! Watertightness of the ray/triangle test on closed meshes: rays aimed exactly at
//! shared edges and at vertices of closed icospheres must never slip through.
//!
//! Targets are points `lerp(a, b, s)` of a shared edge, computed in f32 (so they lie
//! within an ulp of the edge, on either side of it), and the vertices themselves.
//! Rays come from outside (random directions that cross the surface at the target
//! transversally, at distances from 10⁻² to 10³ radii, but never closer than twice
//! the rounding uncertainty of the crossing, see `shoot`) and from inside (random
//! origins in the inner half-radius ball). Each ray's direction is also scaled by a
//! random factor in [0.1, 10], so t at the target varies. Two icospheres: one near the origin, one
//! offset to ≈1.5·10⁵, where the f32 grid is 1/64 and a small radius makes every
//! rounding count.
//!
//! A *leak* is a ray whose line crosses the closed surface at the target and that
//! reports no hit there: either no hit at all, or a first hit beyond the target
//! (it went through the surface and hit the far side). The transversality margin
//! (see `MIN_SIN`) makes a far-side hit at least 0.4 r beyond the target, while the
//! rounding of the set-up moves the real crossing by less than 0.05 r, so "beyond
//! the target by more than 0.2 r" cannot be mistaken either way.
//!
//! `cargo test --release --test watertight -- --ignored --nocapture` runs the
//! 10⁶-ray test and prints the counts.

use glam::{DVec3, Vec3};
use lancer::accel::{AccelKind, Accelerated, AnyAccel};
use lancer::procedural::icosphere;
use lancer::{Ray, Shape, TriangleMesh};
use std::collections::HashMap;
use std::time::Instant;

/// Outside rays must enter every face around the target with −d̂·n ≥ MIN_SIN (and
/// inside rays leave with d̂·n ≥ MIN_SIN): then a ray that missed the near side
/// would only hit the far side after a chord of at least 2r·MIN_SIN = 0.4r.
const MIN_SIN: f64 = 0.2;

/// A hit more than LATE·r beyond the target (along the ray) went through it. The
/// crossing itself is displaced from the f32 target by the target's own rounding
/// (≤ ½ ulp per coordinate off the edge: ≤ 0.0135 = 0.007 r for the offset mesh)
/// and the direction's (≤ 4u·|P − o| ≤ 5·10⁻⁴ at 10³ r), both divided by MIN_SIN:
/// < 0.04 r.
const LATE: f64 = 0.2;

/// f32 unit roundoff.
const U: f64 = 1.0 / (1u64 << 24) as f64;

struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next_f64()
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.next_f64() * n as f64) as usize).min(n - 1)
    }
    fn unit(&mut self) -> DVec3 {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f64::consts::TAU);
        let s = (1.0 - z * z).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    }
    /// The edge parameter: uniform half the time, otherwise within 10⁻⁷..1 of an end
    /// (near-vertex points, where lerp rounds hardest).
    fn edge_param(&mut self) -> f32 {
        if self.next_f64() < 0.5 {
            self.range(0.0, 1.0) as f32
        } else {
            let s = 10f64.powf(self.range(-7.0, 0.0)) as f32;
            if self.next_f64() < 0.5 { s } else { 1.0 - s }
        }
    }
}

/// A closed mesh with what the ray generator needs: its edges (checked to have two
/// faces each), the fan of every vertex, and unit face normals (f64, from the f32 vertices).
struct Closed {
    name: &'static str,
    mesh: TriangleMesh,
    center: DVec3,
    radius: f64,
    edges: Vec<[u32; 2]>,
    fans: Vec<Vec<usize>>,
    normals: Vec<DVec3>,
}

impl Closed {
    fn new(name: &'static str, center: Vec3, radius: f32, subdivisions: u32) -> Closed {
        let mesh = icosphere(center, radius, subdivisions);
        let mut edge_map: HashMap<[u32; 2], Vec<usize>> = HashMap::new();
        let mut fans = vec![Vec::new(); mesh.positions().len()];
        let mut normals = Vec::new();
        for (i, &[a, b, c]) in mesh.indices().iter().enumerate() {
            for (p, q) in [(a, b), (b, c), (c, a)] {
                edge_map.entry([p.min(q), p.max(q)]).or_default().push(i);
            }
            for v in [a, b, c] {
                fans[v as usize].push(i);
            }
            let [a, b, c] = mesh.triangle(i).map(|v| v.as_dvec3());
            normals.push((b - a).cross(c - a).normalize());
        }
        assert!(edge_map.values().all(|f| f.len() == 2), "{name}: not a closed 2-manifold");
        let mut edges: Vec<_> = edge_map.into_keys().collect();
        edges.sort();
        Closed { name, mesh, center: center.as_dvec3(), radius: radius as f64, edges, fans, normals }
    }
}

#[derive(Default)]
struct Counts {
    rays: u64,
    misses: u64,
    through: u64,
    occluded_disagree: u64,
}

/// One ray aimed at `target`, from outside or inside; updates the counts.
///
/// `faces` is the star of the target: every face whose closure the target may be
/// rounded towards (an edge's target can round onto an end vertex, so an edge's
/// star is the union of its two end fans). The ray must enter (or, from inside,
/// leave) every face of the star with |d̂·n| ≥ MIN_SIN: then the star is a graph
/// over the plane ⟂ d around the target, and a line passing that close to the target
/// crosses it. (Transversality to the edge's two faces alone is not enough: near an
/// end vertex a line can graze the vertex's cone and cross nothing, as an f64
/// reference showed on the offset mesh.)
///
/// `off` bounds the target's distance from the exact surface point it stands for
/// (the rounding of lerp). The line's crossing then lies within
/// R = (off + 4u·|target − o|)/MIN_SIN of the target; the origin is kept more than
/// 2R away so that the crossing is ahead of it.
#[allow(clippy::too_many_arguments)]
fn shoot(
    m: &Closed,
    shape: &dyn Shape,
    target: Vec3,
    off: f64,
    faces: &[usize],
    inside: bool,
    rng: &mut Rng,
    counts: &mut Counts,
) {
    let p = target.as_dvec3();
    let (origin, dir) = loop {
        let o = if inside {
            let mut v = rng.unit() * rng.range(0.0, 1.0).cbrt();
            v *= 0.5 * m.radius;
            (m.center + v).as_vec3()
        } else {
            let dist = m.radius * 10f64.powf(rng.range(-2.0, 3.0));
            (p + rng.unit() * dist).as_vec3()
        };
        let dist = (p - o.as_dvec3()).length();
        let crossing_radius = (off + 4.0 * U * dist) / MIN_SIN;
        if dist <= 2.0 * crossing_radius {
            continue;
        }
        let lambda = 10f64.powf(rng.range(-1.0, 1.0)) as f32;
        let d = (target - o) * lambda;
        // Transversal at the target, judged on the actual f32 ray.
        let dn = d.as_dvec3().normalize();
        let sign = if inside { 1.0 } else { -1.0 };
        if faces.iter().all(|&f| sign * dn.dot(m.normals[f]) >= MIN_SIN) {
            break (o, d);
        }
    };
    // The line passes through the target at t ≈ |target − o| / |d|.
    let d_len = dir.as_dvec3().length();
    let t_target = (p - origin.as_dvec3()).length() / d_len;
    let t_late = t_target + LATE * m.radius / d_len;

    let ray = Ray::new(origin, dir);
    let hit = shape.intersect(&ray);
    counts.rays += 1;
    match hit {
        None => counts.misses += 1,
        Some(h) if h.t as f64 > t_late => counts.through += 1,
        Some(_) => {}
    }
    if shape.occluded(&ray) != hit.is_some() {
        counts.occluded_disagree += 1;
    }
    // The shadow-ray form, the segment (0, t_late): its closest hit would be the
    // one above if that is before t_late, else none, so `occluded` must say so.
    let segment = Ray::with_interval(origin, dir, 0.0, t_late as f32);
    if shape.occluded(&segment) != hit.is_some_and(|h| h.t < t_late as f32) {
        counts.occluded_disagree += 1;
    }
}

/// `per_group` rays for each of the 8 groups (2 meshes × {edge, vertex} × {outside,
/// inside}) against `under_test(mesh)`; prints and returns the totals.
fn run<S: Shape>(per_group: u64, under_test: impl Fn(&TriangleMesh) -> S) -> Counts {
    let meshes = [
        Closed::new("near origin (r 1, 320 triangles)", Vec3::new(0.3, -0.2, 0.1), 1.0, 2),
        Closed::new("offset 1.5e5 (r 2, 320 triangles)", Vec3::new(150_000.0, -149_000.0, 151_000.0), 2.0, 2),
    ];
    let mut total = Counts::default();
    let start = Instant::now();
    for (mi, m) in meshes.iter().enumerate() {
        let shape = under_test(&m.mesh);
        for (gi, (at_vertex, inside)) in
            [(false, false), (false, true), (true, false), (true, true)].into_iter().enumerate()
        {
            let mut rng = Rng(0xC0FFEE + (mi * 4 + gi) as u64);
            let mut c = Counts::default();
            for _ in 0..per_group {
                if at_vertex {
                    let v = rng.below(m.fans.len());
                    shoot(m, &shape, m.mesh.positions()[v], 0.0, &m.fans[v], inside, &mut rng, &mut c);
                } else {
                    let [ia, ib] = m.edges[rng.below(m.edges.len())];
                    let (a, b) = (m.mesh.positions()[ia as usize], m.mesh.positions()[ib as usize]);
                    let s = rng.edge_param();
                    let target = a.lerp(b, s);
                    let exact = a.as_dvec3() + (b.as_dvec3() - a.as_dvec3()) * s as f64;
                    let mut star = m.fans[ia as usize].clone();
                    star.extend(&m.fans[ib as usize]);
                    shoot(m, &shape, target, (target.as_dvec3() - exact).length(), &star, inside, &mut rng, &mut c);
                }
            }
            println!(
                "watertight: {}, {} {}: rays {}, leaks {} (no hit {}, through {}), occluded disagreements {}",
                m.name,
                if at_vertex { "vertices" } else { "edges" },
                if inside { "from inside" } else { "from outside" },
                c.rays,
                c.misses + c.through,
                c.misses,
                c.through,
                c.occluded_disagree
            );
            total.rays += c.rays;
            total.misses += c.misses;
            total.through += c.through;
            total.occluded_disagree += c.occluded_disagree;
        }
    }
    println!(
        "watertight total: rays {}, leaks {} (no hit {}, through {}), occluded disagreements {}, {:.2?}",
        total.rays,
        total.misses + total.through,
        total.misses,
        total.through,
        total.occluded_disagree,
        start.elapsed()
    );
    total
}

fn assert_tight(c: &Counts, min_rays: u64) {
    assert!(c.rays >= min_rays);
    assert_eq!(c.misses + c.through, 0, "{} leaks in {} rays", c.misses + c.through, c.rays);
    assert_eq!(c.occluded_disagree, 0, "occluded disagrees with intersect");
}

#[test]
fn no_leaks_small() {
    let c = run(2_000, TriangleMesh::clone);
    assert_tight(&c, 16_000);
}

#[test]
#[ignore = "10^6 rays: run in release (cargo test --release --test watertight -- --ignored)"]
fn no_leaks_in_a_million_rays() {
    let c = run(125_000, TriangleMesh::clone);
    assert_tight(&c, 1_000_000);
}

/// Watertightness must survive every accelerator: a structure that culls a node or
/// cell the ray only grazes (a shared edge on a cell boundary) leaks exactly here.
#[test]
fn no_leaks_small_through_every_accelerator() {
    for kind in AccelKind::ALL {
        println!("accelerator {}", kind.name());
        let c = run(1_000, |m| Accelerated::<TriangleMesh, AnyAccel>::with_config(m.clone(), &kind));
        assert_tight(&c, 8_000);
    }
}

#[test]
#[ignore = "10^6 rays per accelerator: run in release (cargo test --release --test watertight -- --ignored)"]
fn no_leaks_in_a_million_rays_through_every_accelerator() {
    for kind in AccelKind::ALL {
        println!("accelerator {}", kind.name());
        let c = run(125_000, |m| Accelerated::<TriangleMesh, AnyAccel>::with_config(m.clone(), &kind));
        assert_tight(&c, 1_000_000);
    }
}

/// The textbook Möller–Trumbore test in f32 with edges excluded: not watertight.
/// Only here to show that the rays above do find leaks when there are some.
struct NaiveMesh(TriangleMesh);

impl Shape for NaiveMesh {
    fn bounds(&self) -> lancer::Aabb {
        self.0.bounds()
    }

    fn intersect(&self, ray: &Ray) -> Option<lancer::Hit> {
        let mut best: Option<lancer::Hit> = None;
        for i in 0..self.0.triangle_count() {
            let [a, b, c] = self.0.triangle(i);
            let (e1, e2) = (b - a, c - a);
            let p = ray.dir.cross(e2);
            let det = e1.dot(p);
            let s = ray.origin - a;
            let u = s.dot(p) / det;
            let q = s.cross(e1);
            let v = ray.dir.dot(q) / det;
            let t = e2.dot(q) / det;
            let inside = u > 0.0 && v > 0.0 && u + v < 1.0;
            if inside && ray.contains(t) && best.is_none_or(|h| t < h.t) {
                best = Some(lancer::Hit { t, prim: i as u32, u, v, normal: e1.cross(e2).normalize() });
            }
        }
        best
    }
}

#[test]
fn the_rays_find_the_leaks_of_a_naive_test() {
    let c = run(500, |m| NaiveMesh(m.clone()));
    assert!(c.misses + c.through > 0, "the harness found no leak in a test that is not watertight");
}
