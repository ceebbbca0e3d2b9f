//! The testkit's checkers hold: lancer's own routines pass each of them, and each
//! deliberately weakened routine fails at least one, with the report naming the
//! worst case.

use lancer::accel::{Accel, AccelKind, AnyAccel, BruteForce, Primitives};
use lancer::glam::Vec3;
use lancer::optics::refract;
use lancer::procedural::icosphere;
use lancer::testkit::strategies::{any_triangle, ray_at_triangle, refraction_case, soup};
use lancer::testkit::{
    RefractionCase, Rng, check_accel_against_brute, check_intersector_against_brute, check_refraction,
    check_sphere_intersector, check_triangle_intersector, check_watertight,
};
use lancer::variants::{SphereVariant, TriangleVariant};
use lancer::{Hit, Ray, Shape, Sphere, TriangleMesh, WatertightRay};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::TestRunner;

fn watertight(a: Vec3, b: Vec3, c: Vec3, r: &Ray) -> Option<(f32, f32, f32)> {
    WatertightRay::new(r)?.intersect(a, b, c)
}

/// Closest hit over a mesh with any triangle routine.
fn brute(mesh: &TriangleMesh, tri: impl Fn(Vec3, Vec3, Vec3, &Ray) -> Option<(f32, f32, f32)>, r: &Ray) -> Option<f32> {
    (0..mesh.triangle_count())
        .filter_map(|i| {
            let [a, b, c] = mesh.triangle(i);
            tri(a, b, c, r).map(|h| h.0)
        })
        .min_by(f32::total_cmp)
}

/// Triangle cases drawn from the exported strategies.
fn triangle_cases(n: usize) -> Vec<([Vec3; 3], Ray)> {
    let mut runner = TestRunner::deterministic();
    let s = any_triangle().prop_flat_map(|t| (Just(t), ray_at_triangle(t)));
    (0..n).map(|_| s.new_tree(&mut runner).unwrap().current()).collect()
}

#[test]
fn triangle_checker_passes_the_kernel_and_catches_fixed_epsilon_and_culling() {
    let cases = triangle_cases(4000);
    let ok = check_triangle_intersector(watertight, cases.iter().copied());
    println!("{ok}");
    ok.assert_passed();
    assert!(ok.scored > 3000, "{ok}");
    // Möller–Trumbore as published: |det| < 1e-6 rejects. det = e1·(d × e2) scales
    // with |d|·L², so small triangles (or short directions) are missed.
    let eps = |a: Vec3, b: Vec3, c: Vec3, r: &Ray| {
        let (e1, e2) = (b - a, c - a);
        let det = e1.dot(r.dir.cross(e2));
        if det.abs() < 1e-6 { None } else { TriangleVariant::MtInclusive.intersect(a, b, c, r) }
    };
    let bad = check_triangle_intersector(eps, cases.iter().copied());
    println!("{bad}");
    assert!(bad.count("false miss") > 0, "{bad}");
    assert_eq!(bad.worst.as_ref().unwrap().kind, "false miss");
    // Back-face culling where both faces must count.
    let culled = |a: Vec3, b: Vec3, c: Vec3, r: &Ray| {
        if (b - a).cross(c - a).dot(r.dir) > 0.0 { None } else { watertight(a, b, c, r) }
    };
    assert!(check_triangle_intersector(culled, cases.iter().copied()).count("false miss") > 0);
    // A t that forgets the interval's end.
    let open_end = |a: Vec3, b: Vec3, c: Vec3, r: &Ray| watertight(a, b, c, &Ray { t_max: f32::INFINITY, ..*r });
    let short: Vec<_> = cases.iter().map(|(t, r)| (*t, Ray { t_max: 0.5, ..*r })).collect();
    assert!(check_triangle_intersector(open_end, short).count("invalid hit") > 0);
}

#[test]
fn watertight_checker_passes_the_kernel_and_finds_leaks_in_every_moller_trumbore() {
    for (name, center) in [("near", Vec3::new(0.3, -0.2, 0.1)), ("far", Vec3::new(1.5e5, -1.49e5, 1.51e5))] {
        let mesh = icosphere(center, 2.0, 2);
        let ok = check_watertight(&mesh, 400, 3, |r| mesh.intersect(r).map(|h| h.t)).unwrap();
        println!("{name} kernel: {ok}");
        ok.assert_passed();
        assert!(ok.scored >= 1500, "{ok}");
        for v in TriangleVariant::ALL {
            let r =
                check_watertight(&mesh, 400, 3, |ray| brute(&mesh, |a, b, c, r| v.intersect(a, b, c, r), ray)).unwrap();
            println!("{name} {}: {r}", v.name());
            if v == TriangleVariant::Watertight {
                r.assert_passed();
            } else {
                assert!(r.count("leak") > 0, "{}: {r}", v.name());
                let worst = r.worst.as_ref().unwrap();
                assert_eq!(worst.kind, "leak");
                assert!(worst.detail.contains(" ray at "), "{}", worst.detail);
                assert!(worst.ray.is_some());
            }
        }
    }
    assert!(check_watertight(&lancer::procedural::triangle_soup(10, 0.1, 0.2, 1), 10, 1, |_| None).is_err());
}

/// The lecture's BSP traversal in miniature: split the primitives by the plane
/// x = 0, test the origin's side first and return its hit without checking that it
/// lies before the plane.
struct LectureSplit<'a> {
    mesh: &'a TriangleMesh,
    sides: [Vec<usize>; 2],
}

impl LectureSplit<'_> {
    fn new(mesh: &TriangleMesh) -> LectureSplit<'_> {
        let mut sides = [Vec::new(), Vec::new()];
        for i in 0..mesh.triangle_count() {
            let t = mesh.triangle(i);
            if t.iter().any(|p| p.x < 0.0) {
                sides[0].push(i);
            }
            if t.iter().any(|p| p.x >= 0.0) {
                sides[1].push(i);
            }
        }
        LectureSplit { mesh, sides }
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let near = usize::from(ray.origin.x >= 0.0);
        let prep = self.mesh.prepare(ray)?;
        for side in [near, 1 - near] {
            let best = self.sides[side]
                .iter()
                .filter_map(|&i| self.mesh.prim_intersect(i, &prep, ray.t_max))
                .min_by(|a, b| a.t.total_cmp(&b.t));
            if let Some(h) = best {
                return Some(self.mesh.finish(ray, h)); // the bug: h may lie beyond the plane
            }
        }
        None
    }
}

#[test]
fn accel_checker_passes_every_structure_and_catches_the_lectures_traversal() {
    let mut runner = TestRunner::deterministic();
    let mut rng = Rng(11);
    for _ in 0..6 {
        let mesh = soup(400).new_tree(&mut runner).unwrap().current();
        let rays: Vec<Ray> =
            (0..300).map(|_| Ray::new(rng.in_cube(2.0), (rng.in_cube(1.0) - rng.in_cube(2.0)) * 2.0)).collect();
        for kind in AccelKind::ALL {
            let accel = AnyAccel::build(&mesh, &kind);
            check_accel_against_brute(&mesh, &accel, &rays).assert_passed();
        }
        let brute = BruteForce::build(&mesh, &());
        check_accel_against_brute(&mesh, &brute, &rays).assert_passed();
    }
    // A slanted quad on the origin's side of x = 0 reaching across it (hit at
    // x ≈ 2) and a sphere beyond the plane (hit at x ≈ 0.5): the near side's hit is
    // returned though the far side's is closer.
    let sphere = icosphere(Vec3::new(1.0, 0.0, 0.0), 0.5, 2);
    let mut positions = sphere.positions().to_vec();
    let base = positions.len() as u32;
    positions.extend([
        Vec3::new(-0.5, -1.0, 2.5),
        Vec3::new(3.0, -1.0, -1.0),
        Vec3::new(3.0, 1.0, -1.0),
        Vec3::new(-0.5, 1.0, 2.5),
    ]);
    let mut indices = sphere.indices().to_vec();
    indices.extend([[base, base + 1, base + 2], [base, base + 2, base + 3]]);
    let mesh = TriangleMesh::new(positions, indices).unwrap();
    let naive = LectureSplit::new(&mesh);
    let rays: Vec<Ray> =
        (0..400).map(|_| Ray::new(Vec3::new(-3.0, 0.0, 0.0) + rng.in_cube(0.2), Vec3::X + rng.in_cube(0.05))).collect();
    let r = check_intersector_against_brute(&mesh, |ray| naive.intersect(ray), None::<fn(&Ray) -> bool>, &rays);
    println!("lecture split: {r}");
    assert!(r.count("wrong hit") > 0, "{r}");
    assert_eq!(r.worst.as_ref().unwrap().kind, "wrong hit");
}

fn sphere_cases(n: usize, seed: u64) -> Vec<(Vec3, f32, Ray)> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|k| {
            let center = rng.in_cube(1e3);
            let radius = rng.log_uniform(1e-2, 10.0) as f32;
            // Far away (distance/radius up to 1e5), or just off the surface.
            let dist = if k % 2 == 0 { rng.log_uniform(2.0, 1e5) } else { 1.0 + rng.log_uniform(1e-6, 1e-2) };
            let o = center + (rng.unit() * dist * radius as f64).as_vec3();
            let aim = center + rng.in_cube(radius);
            (center, radius, Ray::new(o, (aim - o) * rng.log_uniform(0.1, 10.0) as f32))
        })
        .collect()
}

#[test]
fn sphere_checker_passes_the_kernel_and_catches_the_textbook_forms() {
    let cases = sphere_cases(6000, 2);
    let with = |v: SphereVariant| {
        check_sphere_intersector(|c, r, ray| v.first_hit(&Sphere::new(c, r).unwrap(), ray), cases.iter().copied())
    };
    let kernel = with(SphereVariant::Kernel);
    println!("kernel: {kernel}");
    kernel.assert_passed();
    let shape = check_sphere_intersector(
        |c, r, ray| Sphere::new(c, r).unwrap().intersect(ray).map(|h| h.t),
        cases.iter().copied(),
    );
    shape.assert_passed();
    for v in [SphereVariant::Textbook, SphereVariant::CoefficientQform] {
        let r = with(v);
        println!("{}: {r}", v.name());
        // Far away (|o − c|/r ≳ 10³) the raw coefficients lose the sphere.
        assert!(r.count("false miss") + r.count("false hit") > 0, "{}: {r}", v.name());
        assert_eq!(r.worst.as_ref().unwrap().severity, f64::INFINITY);
    }
    // The perpendicular form with textbook roots passes: its cancellation in the
    // near root costs ~u·|o − c|/|d| in t, no more than the rounding of o − c that
    // every f32 form pays (the checker's t tolerance).
    with(SphereVariant::PerpendicularTextbook).assert_passed();
}

#[test]
fn refraction_checker_passes_the_kernel_and_catches_two_classic_slips() {
    let mut runner = TestRunner::deterministic();
    let cases: Vec<RefractionCase> =
        (0..20_000).map(|_| refraction_case().new_tree(&mut runner).unwrap().current()).collect();
    let ok = check_refraction(refract, cases.iter().copied());
    println!("kernel: {ok}");
    ok.assert_passed();
    // The normal taken as given (no flip when it faces away from the incident side).
    let no_flip = |i: Vec3, n: Vec3, n1: f32, n2: f32| {
        let eta = n1 / n2;
        let cos_i = -i.dot(n);
        let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
        (k >= 0.0).then(|| i * eta + n * (eta * cos_i - k.sqrt()))
    };
    let r = check_refraction(no_flip, cases.iter().copied());
    println!("no flip: {r}");
    assert!(!r.passed());
    // η inverted.
    let inverted = |i: Vec3, n: Vec3, n1: f32, n2: f32| refract(i, n, n2, n1);
    let r = check_refraction(inverted, cases.iter().copied());
    println!("inverted: {r}");
    assert!(r.count("tir disagrees") + r.count("snell") > 0, "{r}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// What a downstream crate writes: three lines per invariant.
    #[test]
    fn a_downstream_property_test(mesh in lancer::testkit::strategies::closed_mesh(), seed in any::<u64>()) {
        // `closed_mesh()` can still yield a face that rounds to zero area in f32 (seen in
        // CI on 2026-12-13: "triangle 56 has no area"); `check_watertight` refuses such a
        // mesh with that error, so it is skipped here until the strategy excludes it.
        let result = check_watertight(&mesh, 40, seed, |r| mesh.intersect(r).map(|h| h.t));
        prop_assume!(result.as_ref().map_or_else(|e| !e.contains("has no area"), |_| true), "degenerate face");
        let report = result.unwrap();
        prop_assert!(report.passed(), "{}", report);
    }
}
