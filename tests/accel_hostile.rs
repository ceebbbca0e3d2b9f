//! Builders never blow up (issue 4): on the inputs that defeat subdivision — many
//! identical triangles (every split copies every reference) and long needles
//! spanning the scene (each straddles every splitting plane it meets) — every
//! accelerator of `AccelKind::ALL` builds with bounded depth, references and memory,
//! and answers queries exactly as brute force does. Accelerators added to
//! `AccelKind::ALL` later are covered without touching this file.
//!
//! The default run uses 10⁴ identical triangles and 2·10³ needles (dev profile).
//! The issue's sizes, 10⁵ and 10⁴, run in release:
//!
//!     cargo test --release --test accel_hostile -- --ignored --nocapture
//!
//! which prints build time, nodes, depth, references per primitive and bytes per
//! structure.

mod common;

use common::Rng;
use lancer::accel::{Accel, AccelKind, AnyAccel, BruteForce, Primitives};
use lancer::glam::Vec3;
use lancer::{Hit, Ray, TriangleMesh};

fn mesh(tris: &[[Vec3; 3]]) -> TriangleMesh {
    let positions = tris.iter().flatten().copied().collect();
    let indices = (0..tris.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    TriangleMesh::new(positions, indices).unwrap()
}

/// `n` copies of one triangle.
fn identical(n: usize) -> TriangleMesh {
    let t = [Vec3::new(-0.7, -0.4, 0.1), Vec3::new(0.8, -0.2, -0.3), Vec3::new(0.1, 0.9, 0.4)];
    mesh(&vec![t; n])
}

/// `n` needles from the face x = −1 of the scene box to the face x = 1, at random
/// heights and slopes (so they cross in every direction), 10⁻³ wide.
fn needles(n: usize, seed: u64) -> TriangleMesh {
    let mut rng = Rng(seed);
    let tris: Vec<[Vec3; 3]> = (0..n)
        .map(|_| {
            let a = Vec3::new(-1.0, rng.f32(-1.0, 1.0), rng.f32(-1.0, 1.0));
            let b = Vec3::new(1.0, rng.f32(-1.0, 1.0), rng.f32(-1.0, 1.0));
            [a, b, b + rng.unit() * 1e-3]
        })
        .collect();
    mesh(&tris)
}

/// Rays from a sphere of radius 3 at random points of [-1, 1]³, a third of them
/// aimed at vertices, a fifth of them shadow segments.
fn rays(m: &TriangleMesh, n: usize, seed: u64) -> Vec<Ray> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|k| {
            let o = rng.unit() * 3.0;
            let target = if k % 3 == 0 { m.positions()[rng.below(m.positions().len())] } else { rng.in_cube(1.0) };
            let t_max = if k % 5 == 0 { rng.f32(0.3, 1.0) } else { f32::INFINITY };
            Ray::with_interval(o, target - o, 0.0, t_max)
        })
        .collect()
}

/// Equal to brute force: the same hit or miss; the same t bit for bit, or another
/// primitive genuinely hit at a t within 64 u of it (identical and crossing needles
/// tie; 64 u covers the watertight test's error at these distances and angles);
/// `occluded` consistent.
fn agree<P: Primitives>(prims: &P, accel: &AnyAccel, rays: &[Ray], wants: &[Option<Hit>]) -> Result<(), String> {
    let name = Accel::<P>::stats(accel).name;
    for (k, (ray, want)) in rays.iter().zip(wants).enumerate() {
        let got = accel.intersect(prims, ray);
        let ok = match (want, got) {
            (None, None) => true,
            (Some(w), Some(g)) => {
                let prep = prims.prepare(ray).unwrap();
                let genuine = prims.prim_intersect(g.prim as usize, &prep, f32::INFINITY).is_some_and(|h| h.t == g.t);
                (w.t == g.t && w.prim == g.prim) || (genuine && g.t >= w.t && g.t - w.t <= 64.0 * f32::EPSILON * w.t)
            }
            _ => false,
        };
        if !ok {
            return Err(format!("{name}: ray {k} {ray:?}: {got:?} vs brute {want:?}"));
        }
        if accel.occluded(prims, ray) != want.is_some() {
            return Err(format!("{name}: ray {k} {ray:?}: occluded disagrees with {want:?}"));
        }
    }
    Ok(())
}

/// Builds every accelerator over `m`, checks the structural bounds and the answers,
/// and returns one line of figures per structure.
fn check(name: &str, m: &TriangleMesh, n_rays: usize) -> Vec<String> {
    let n = m.triangle_count();
    let rays = rays(m, n_rays, n as u64);
    let brute = BruteForce::build(m, &());
    let wants: Vec<Option<Hit>> = rays.iter().map(|r| brute.intersect(m, r)).collect();
    assert!(wants.iter().filter(|w| w.is_some()).count() > n_rays / 10, "{name}: the rays must hit something");
    let mut lines = Vec::new();
    for kind in AccelKind::ALL {
        let accel = AnyAccel::build(m, &kind);
        let s = Accel::<TriangleMesh>::stats(&accel);
        // Duplication caps: every structure here allows at most 8 references per
        // primitive (+ a constant); 16 leaves room for a new one's own rule.
        assert!(s.references >= n && s.refs_per_prim() <= 16.0 + 64.0 / n as f64, "{name}: {s:?}");
        assert!(s.depth <= 64, "{name}: {s:?}");
        // Memory: nodes and references, a few hundred bytes per primitive at most:
        // ~90 per reference in the 4-wide BVH (its node share and a 40-byte leaf
        // triangle), whose pre-splitting makes up to 8 references of a needle.
        assert!(s.bytes <= 1024 * n + (1 << 16), "{name}: {s:?}");
        agree(m, &accel, &rays, &wants).unwrap();
        lines.push(format!(
            "{name}: {:>7}: build {:>8.1} ms, {:>7} nodes, depth {:>2}, max leaf {:>6}, {:>5.2} refs/prim, {:>9} bytes",
            s.name,
            s.build_seconds * 1e3,
            s.nodes,
            s.depth,
            s.max_leaf,
            s.refs_per_prim(),
            s.bytes
        ));
    }
    lines
}

#[test]
fn identical_triangles_build_and_answer() {
    for line in check("1e4 identical", &identical(10_000), 100) {
        println!("{line}");
    }
}

#[test]
fn needles_spanning_the_scene_build_and_answer() {
    for line in check("2e3 needles", &needles(2_000, 1), 200) {
        println!("{line}");
    }
}

/// The issue's sizes. Builds must finish "in seconds": 20 s per structure is a
/// blow-up detector on a loaded machine, not a performance figure (those are in
/// `benches/accel.rs` and `lancer bench`).
#[test]
#[ignore = "10^5 identical triangles and 10^4 needles: run in release (cargo test --release --test accel_hostile -- --ignored --nocapture)"]
fn the_issue_sizes_build_in_seconds() {
    for (name, m) in [("1e5 identical", identical(100_000)), ("1e4 needles", needles(10_000, 2))] {
        let start = std::time::Instant::now();
        for line in check(name, &m, 300) {
            println!("{line}");
        }
        let secs = start.elapsed().as_secs_f64();
        println!("{name}: every structure built and checked against brute force on 300 rays in {secs:.2} s");
        for kind in AccelKind::ALL {
            let s = Accel::<TriangleMesh>::stats(&AnyAccel::build(&m, &kind));
            assert!(s.build_seconds < 20.0, "{name}: {s:?}");
        }
    }
}
