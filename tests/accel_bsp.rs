//! The BSP tree's own properties: the lecture's traversal bug shown and fixed,
//! classification of touching primitives, the depth and duplication caps, honest
//! statistics and counters. (Agreement with brute force on every scene kind is in
//! `accel_differential.rs`, which iterates `AccelKind::ALL`.)

mod common;

use common::Rng;
use lancer::accel::{Accel, BruteForce, Bsp, BspConfig, BspNaive, Primitives};
use lancer::glam::Vec3;
use lancer::procedural::icosphere;
use lancer::{Aabb, Hit, Ray, TriangleMesh, WatertightRay};
use proptest::test_runner::{Config, TestRunner};

fn mesh(tris: &[[Vec3; 3]]) -> TriangleMesh {
    let positions = tris.iter().flatten().copied().collect();
    let indices = (0..tris.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    TriangleMesh::new(positions, indices).unwrap()
}

/// A triangle mesh whose candidate planes are all one given plane: the builder
/// has no choice, so a test can fix the tree's shape. Classification still uses
/// the true vertices, so the tree stays correct for any plane.
struct FixedPlane {
    mesh: TriangleMesh,
    plane: (Vec3, f32),
}

impl Primitives for FixedPlane {
    type Prepared = WatertightRay;
    fn len(&self) -> usize {
        self.mesh.len()
    }
    fn prim_bounds(&self, i: usize) -> Aabb {
        self.mesh.prim_bounds(i)
    }
    fn prepare(&self, ray: &Ray) -> Option<WatertightRay> {
        self.mesh.prepare(ray)
    }
    fn prim_intersect(&self, i: usize, ray: &WatertightRay, t_max: f32) -> Option<Hit> {
        self.mesh.prim_intersect(i, ray, t_max)
    }
    fn finish(&self, ray: &Ray, hit: Hit) -> Hit {
        self.mesh.finish(ray, hit)
    }
    fn plane(&self, _: usize) -> Option<(Vec3, f32)> {
        Some(self.plane)
    }
    fn polygon(&self, i: usize) -> Option<[Vec3; 3]> {
        self.mesh.polygon(i)
    }
}

/// The constructed scene of the lecture's bug, split at x = 1:
/// - Q straddles x = 1 (so it is referenced on both sides) and the ray along +x
///   hits it at x = 2, beyond the plane;
/// - P lies in the plane x = 1 (positive side) and the ray hits it at x = 1;
/// - R sits on the negative side, missed.
///
/// A ray from x = −5 starts on the negative side: the naive traversal searches the
/// negative child first, finds Q at t = 7 and returns it; P at t = 6 is closer.
fn bug_scene() -> FixedPlane {
    let q = [Vec3::new(-3.0, -10.0, -1.0), Vec3::new(-3.0, -10.0, 1.0), Vec3::new(4.0, 4.0, 0.0)];
    let p = [Vec3::new(1.0, -1.0, -1.0), Vec3::new(1.0, 2.0, 0.0), Vec3::new(1.0, -1.0, 1.0)];
    let r = [Vec3::new(-2.0, 5.0, 0.0), Vec3::new(-1.0, 5.0, 0.0), Vec3::new(-1.0, 6.0, 0.5)];
    FixedPlane { mesh: mesh(&[r, q, p]), plane: (Vec3::X, 1.0) }
}

const Q: u32 = 1;
const P: u32 = 2;

#[test]
fn the_naive_traversal_returns_the_farther_hit_and_the_fixed_one_does_not() {
    let scene = bug_scene();
    let cfg = BspConfig { max_leaf: 1, ..BspConfig::default() };
    let bsp = Bsp::build(&scene, &cfg);
    // The tree is what the scene intends: one split at x = 1, Q on both sides.
    let planes: Vec<_> = bsp.planes().collect();
    assert_eq!(planes, vec![(Vec3::X, 1.0)]);
    let s = Accel::<FixedPlane>::stats(&bsp);
    assert_eq!((s.nodes, s.leaves, s.references), (3, 2, 4), "{s:?}");

    let ray = Ray::new(Vec3::new(-5.0, 0.0, 0.0), Vec3::X);
    let brute = BruteForce::build(&scene, &()).intersect(&scene, &ray).unwrap();
    assert_eq!((brute.prim, brute.t), (P, 6.0));

    let naive = BspNaive::build(&scene, &cfg);
    let wrong = naive.intersect(&scene, &ray).unwrap();
    // Q at x = 2 (t = 7 up to the triangle test's rounding: 1 ulp seen).
    assert_eq!(wrong.prim, Q, "the lecture's traversal must show its bug here: {wrong:?}");
    assert!((wrong.t - 7.0).abs() < 1e-5 && wrong.t > brute.t, "{wrong:?}");
    assert_eq!(bsp.naive_intersect(&scene, &ray).map(|h| h.prim), Some(Q));

    let right = bsp.intersect(&scene, &ray).unwrap();
    assert_eq!((right.prim, right.t.to_bits()), (brute.prim, brute.t.to_bits()));
    assert!(bsp.occluded(&scene, &ray));
}

/// The interval logic's special cases on the same tree, each against brute force:
/// origins exactly on the plane, rays parallel to it (on it, a hair off it), rays
/// crossing it at the plane's very edge, and short intervals ending at the plane.
#[test]
fn origins_on_the_plane_and_parallel_rays_agree_with_brute_force() {
    let scene = bug_scene();
    let bsp = Bsp::build(&scene, &BspConfig { max_leaf: 1, ..BspConfig::default() });
    let brute = BruteForce::build(&scene, &());
    let mut rays = Vec::new();
    for dy in [-0.9f32, -0.3, 0.0, 0.25, 1.5] {
        for dz in [-0.9f32, 0.0, 0.4] {
            let o = Vec3::new(1.0, dy, dz); // on the plane x = 1
            for d in [Vec3::X, -Vec3::X, Vec3::new(1.0, 0.2, 0.1), Vec3::new(-1.0, 0.3, 0.0), Vec3::Y, Vec3::Z] {
                rays.push(Ray::new(o, d));
                rays.push(Ray::with_interval(o, d, -10.0, 10.0));
            }
            // Parallel to the plane, a hair in front and behind, and on it.
            for x in [1.0f32, 1.0f32.next_up(), 1.0f32.next_down(), 1.0 + 1e-6, 1.0 - 1e-6] {
                rays.push(Ray::new(Vec3::new(x, -20.0, dz), Vec3::Y));
                rays.push(Ray::new(Vec3::new(x, dy, -20.0), Vec3::Z));
            }
        }
    }
    // From both sides, intervals ending just before / after the plane.
    for (o, d) in [(Vec3::new(-5.0, 0.1, 0.0), Vec3::X), (Vec3::new(9.0, 0.1, 0.05), -Vec3::X)] {
        for t_max in [5.999f32, 6.0, 6.0f32.next_up(), 7.0, 7.5, 8.0f32.next_up()] {
            rays.push(Ray::with_interval(o, d, 0.0, t_max));
        }
    }
    for ray in &rays {
        let (w, g) = (brute.intersect(&scene, ray), bsp.intersect(&scene, ray));
        assert_eq!(w.map(|h| (h.prim, h.t.to_bits())), g.map(|h| (h.prim, h.t.to_bits())), "{ray:?}");
        assert_eq!(bsp.occluded(&scene, ray), w.is_some(), "{ray:?}");
    }
}

/// Random soups and rays: the fixed traversal equals brute force on every ray; the
/// naive one must be caught differing at least once (else this test could not
/// tell them apart and fails).
#[test]
fn proptest_fixed_traversal_equals_brute_force_where_the_naive_one_differs() {
    let naive_wrong = std::cell::Cell::new(0usize);
    let rays_total = std::cell::Cell::new(0usize);
    let mut runner = TestRunner::new(Config { cases: 24, ..Config::default() });
    let strategy = (any_seed(), 20usize..250, 0usize..3);
    let result = runner.run(&strategy, |(seed, n, kind)| {
        let mut rng = Rng(seed);
        let tris: Vec<[Vec3; 3]> = (0..n)
            .map(|_| {
                let c = rng.in_cube(1.0);
                match kind {
                    // Big overlapping triangles: many straddlers.
                    0 => [c + rng.in_cube(0.8), c + rng.in_cube(0.8), c + rng.in_cube(0.8)],
                    // Long needles.
                    1 => {
                        let d = rng.unit() * 1.5;
                        [c, c + d, c + d * 0.5 + rng.unit() * 0.05]
                    }
                    _ => [c + rng.in_cube(0.2), c + rng.in_cube(0.2), c + rng.in_cube(0.2)],
                }
            })
            .collect();
        let m = mesh(&tris);
        let cfg = BspConfig { seed, ..BspConfig::default() };
        let bsp = Bsp::build(&m, &cfg);
        let brute = BruteForce::build(&m, &());
        for _ in 0..200 {
            let o = rng.unit() * rng.f32(1.5, 3.0);
            let ray = Ray::new(o, rng.in_cube(0.8) - o);
            let want = brute.intersect(&m, &ray);
            let got = bsp.intersect(&m, &ray);
            proptest::prop_assert!(same_or_tie(&m, &ray, want, got), "{ray:?}: {got:?} vs brute {want:?}");
            proptest::prop_assert_eq!(bsp.occluded(&m, &ray), want.is_some());
            let naive = bsp.naive_intersect(&m, &ray);
            if naive.map(|h| h.t.to_bits()) != want.map(|h| h.t.to_bits()) {
                naive_wrong.set(naive_wrong.get() + 1);
            }
            rays_total.set(rays_total.get() + 1);
        }
        Ok(())
    });
    result.unwrap();
    println!("naive traversal wrong on {} of {} rays", naive_wrong.get(), rays_total.get());
    assert!(naive_wrong.get() > 0, "the naive traversal was never caught: the test cannot tell it from the fix");
}

fn any_seed() -> impl proptest::strategy::Strategy<Value = u64> {
    proptest::num::u64::ANY
}

/// Same t and primitive, or a tie: another primitive genuinely hit within 8 ulps
/// (coplanar or crossing triangles: see `accel_differential.rs`).
fn same_or_tie<P: Primitives>(prims: &P, ray: &Ray, want: Option<Hit>, got: Option<Hit>) -> bool {
    match (want, got) {
        (None, None) => true,
        (Some(w), Some(g)) => {
            if w.t.to_bits() == g.t.to_bits() && w.prim == g.prim {
                return true;
            }
            let prep = prims.prepare(ray).unwrap();
            let real = prims.prim_intersect(g.prim as usize, &prep, f32::INFINITY).is_some_and(|h| h.t == g.t);
            real && g.t >= w.t && g.t.to_bits() - w.t.to_bits() <= 8
        }
        _ => false,
    }
}

/// Primitives touching the plane (a vertex or an edge on it, the rest on one side)
/// are referenced on that side only; only true straddlers are duplicated.
#[test]
fn touching_primitives_are_not_duplicated() {
    let v = Vec3::new;
    let tris = [
        [v(1.0, 0.0, 0.0), v(2.0, 0.0, 0.0), v(2.0, 1.0, 0.0)], // vertex on x = 1, in front
        [v(1.0, 2.0, 0.0), v(1.0, 3.0, 0.0), v(0.0, 3.0, 1.0)], // edge on x = 1, behind
        [v(1.0, 4.0, 0.0), v(1.0, 5.0, 0.0), v(1.0, 5.0, 1.0)], // in the plane
        [v(0.0, 6.0, 0.0), v(-1.0, 6.0, 0.0), v(0.0, 7.0, 0.0)], // behind
        [v(0.5, 8.0, 0.0), v(1.5, 8.0, 0.0), v(1.5, 9.0, 0.0)], // across: the only straddler
        [v(3.0, 8.0, 0.0), v(3.5, 8.0, 0.0), v(3.5, 9.0, 0.0)], // in front
    ];
    let scene = FixedPlane { mesh: mesh(&tris), plane: (Vec3::X, 1.0) };
    let bsp = Bsp::build(&scene, &BspConfig { max_leaf: 1, ..BspConfig::default() });
    assert_eq!(bsp.planes().next(), Some((Vec3::X, 1.0)));
    let s = Accel::<FixedPlane>::stats(&bsp);
    assert_eq!(s.references, tris.len() + 1, "{s:?}");
    assert_eq!(s.depth, 1, "{s:?}");
    let brute = BruteForce::build(&scene, &());
    let mut rng = Rng(5);
    for _ in 0..2000 {
        let o = rng.in_cube(6.0) + Vec3::new(1.0, 5.0, 0.0);
        let ray = Ray::new(o, rng.in_cube(5.0) + Vec3::new(1.0, 5.0, 0.3) - o);
        assert_eq!(
            brute.intersect(&scene, &ray).map(|h| (h.prim, h.t)),
            bsp.intersect(&scene, &ray).map(|h| (h.prim, h.t)),
            "{ray:?}"
        );
    }
}

/// Long needles in all directions through a cube: every useful plane cuts many of
/// them, the worst case for duplication. The budget must hold, the depth cap too.
fn crossing_needles(n: usize, seed: u64) -> TriangleMesh {
    let mut rng = Rng(seed);
    let tris: Vec<[Vec3; 3]> = (0..n)
        .map(|_| {
            let c = rng.in_cube(1.0);
            let a = rng.unit() * 0.75;
            [c - a, c + a, c + rng.unit() * 0.05]
        })
        .collect();
    mesh(&tris)
}

#[test]
fn duplication_and_depth_caps_hold() {
    let m = crossing_needles(2000, 11);
    for factor in [1.0f32, 1.5, 2.0, 4.0, 8.0] {
        let bsp = Bsp::build(&m, &BspConfig { max_ref_factor: factor, ..BspConfig::default() });
        let s = Accel::<TriangleMesh>::stats(&bsp);
        println!("factor {factor}: {:.2} refs/prim, depth {}, {} nodes", s.refs_per_prim(), s.depth, s.nodes);
        assert!(s.refs_per_prim() <= factor as f64 + 1e-9, "factor {factor}: {s:?}");
        assert!(s.references >= m.len());
    }
    for depth in [0usize, 1, 3, 7] {
        let bsp = Bsp::build(&m, &BspConfig { max_depth: Some(depth), ..BspConfig::default() });
        let s = Accel::<TriangleMesh>::stats(&bsp);
        assert!(s.depth <= depth, "cap {depth}: {s:?}");
        let r = Ray::new(Vec3::new(0.1, 0.2, 5.0), -Vec3::Z);
        let want = BruteForce::build(&m, &()).intersect(&m, &r).map(|h| h.t);
        assert_eq!(bsp.intersect(&m, &r).map(|h| h.t), want);
    }
    // The automatic cap: 8 + 1.3·log2 N, never above 64.
    let cfg = BspConfig::default();
    assert_eq!(cfg.depth_for(1 << 10), 21);
    assert_eq!(cfg.depth_for(usize::MAX), 64);
    assert_eq!(BspConfig { max_depth: Some(1000), ..cfg }.depth_for(10), 64);
}

/// Every field of the statistics, checked against the tree's own structure.
#[test]
fn stats_are_honest() {
    let m = icosphere(Vec3::ZERO, 1.0, 3);
    let bsp = Bsp::build(&m, &BspConfig::default());
    let s = Accel::<TriangleMesh>::stats(&bsp);
    assert_eq!(s.name, "bsp");
    assert_eq!(s.primitives, m.len());
    assert_eq!(s.nodes, 2 * s.leaves - 1, "a binary tree: {s:?}");
    assert!(s.depth >= 1 && s.depth <= BspConfig::default().depth_for(m.len()), "{s:?}");
    assert!(s.references >= m.len() && s.refs_per_prim() <= 4.0, "{s:?}");
    assert!(s.max_leaf >= 1 && s.max_leaf <= s.references);
    assert!(s.bytes >= s.nodes * 24 + s.references * 4, "{s:?}");
    assert!(s.build_seconds > 0.0);
    // An empty set: no nodes, no references, every ray a miss.
    let empty = TriangleMesh::new(vec![], vec![]).unwrap();
    let e = Bsp::build(&empty, &BspConfig::default());
    let es = Accel::<TriangleMesh>::stats(&e);
    assert_eq!((es.nodes, es.leaves, es.references, es.depth), (0, 0, 0, 0));
    assert!(e.intersect(&empty, &Ray::new(Vec3::ZERO, Vec3::X)).is_none());
    // 10⁴ identical triangles: nothing separates them, one leaf.
    let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let same = mesh(&vec![t; 10_000]);
    let b = Bsp::build(&same, &BspConfig::default());
    let bs = Accel::<TriangleMesh>::stats(&b);
    assert_eq!((bs.leaves, bs.references), (1, 10_000), "{bs:?}");
}

/// With `--features counters`: a ray visits few nodes and tests far fewer
/// primitives than brute force on a closed mesh; a ray missing the root box visits
/// nothing.
#[cfg(feature = "counters")]
#[test]
fn counters_are_sane() {
    use lancer::accel::counters;
    let m = icosphere(Vec3::ZERO, 1.0, 4); // 5120 triangles
    let bsp = Bsp::build(&m, &BspConfig::default());
    let s = Accel::<TriangleMesh>::stats(&bsp);
    let mut rng = Rng(3);
    let (mut visits, mut tests, mut hits) = (0u64, 0u64, 0u64);
    let n = 2000;
    for _ in 0..n {
        let o = rng.unit() * 3.0;
        let ray = Ray::new(o, rng.in_cube(0.5) - o);
        counters::reset();
        let hit = bsp.intersect(&m, &ray);
        let c = counters::get();
        assert!(c.node_visits >= 1 && c.node_visits <= s.nodes as u64, "{c:?}");
        assert!(c.prim_tests <= s.references as u64, "{c:?}");
        hits += hit.is_some() as u64;
        visits += c.node_visits;
        tests += c.prim_tests;
    }
    let (v, t) = (visits as f64 / n as f64, tests as f64 / n as f64);
    println!("{v:.1} node visits/ray, {t:.1} prim tests/ray over {} triangles", m.len());
    assert!(hits > n / 2);
    assert!(t < m.len() as f64 / 20.0, "{t} tests per ray");
    counters::reset();
    assert!(bsp.intersect(&m, &Ray::new(Vec3::splat(5.0), Vec3::X)).is_none());
    assert_eq!(counters::get(), counters::Counts::default());
}
