//! Every accelerator answers exactly as brute force does.
//!
//! All structures call the same primitive tests (the watertight triangle test, the
//! shapes' own intersections), so for the same primitive they compute the same t,
//! bit for bit. The only way an accelerator can differ is by culling a node or cell
//! it should have entered, or by stopping too early. Hence the strict contract:
//! - hit/miss agree exactly;
//! - t agrees bit for bit with the same primitive, or the accelerator reports a tie:
//!   another primitive, checked to be a genuine hit at the reported t, beyond
//!   brute force's t by at most the two triangles' t error bounds
//!   (`lancer::reference::tie_tolerance`, with the sliver term).
//!   Ties arise between coplanar or
//!   identical primitives, whose computed t differ by rounding: a box whose entry t
//!   rounds one ulp past the current best hit is rightly culled (Ize's bound is on
//!   exact distances), though its triangle's own rounded t would be one ulp
//!   smaller;
//! - `occluded` agrees with `intersect(..).is_some()`.
//!
//! Scenes: random soups, clusters, all-coplanar sets, many identical triangles,
//! slivers and needles, closed meshes, at scales 1e-4..1e4 and offsets to 1e5; shape
//! lists of analytic shapes; scenes of instances (the two-level structure).

mod common;

use common::Rng;
use lancer::accel::{Accel, AccelKind, AnyAccel, BruteForce, Primitives, ShapeList};
use lancer::glam::Vec3;
use lancer::procedural::icosphere;
use lancer::reference::{is_primitive_hit, tie_tolerance};
use lancer::scene::{Geometry, Scene};
use lancer::{Disk, Hit, Instance, Plane, Ray, Shape, Sphere, Transform, Triangle, TriangleMesh};
use proptest::prelude::*;

/// The kinds of triangle soup.
#[derive(Clone, Copy, Debug)]
enum Soup {
    Random,
    Clustered,
    Coplanar,
    Identical,
    Slivers,
    Needles,
    Closed,
}

const SOUPS: [Soup; 7] =
    [Soup::Random, Soup::Clustered, Soup::Coplanar, Soup::Identical, Soup::Slivers, Soup::Needles, Soup::Closed];

/// A soup of about `n` triangles in [-1, 1]³, then scaled by `scale` and moved by
/// `offset`.
fn soup(kind: Soup, n: usize, seed: u64, scale: f32, offset: Vec3) -> TriangleMesh {
    let mut rng = Rng(seed);
    let mut tris: Vec<[Vec3; 3]> = Vec::with_capacity(n);
    match kind {
        Soup::Random => {
            for _ in 0..n {
                let c = rng.in_cube(1.0);
                let s = rng.log_uniform(1e-3, 0.5) as f32;
                tris.push([c + rng.in_cube(s), c + rng.in_cube(s), c + rng.in_cube(s)]);
            }
        }
        Soup::Clustered => {
            let centers: Vec<Vec3> = (0..4).map(|_| rng.in_cube(0.9)).collect();
            for i in 0..n {
                let c = centers[i % 4] + rng.in_cube(0.05);
                let s = 0.01;
                tris.push([c + rng.in_cube(s), c + rng.in_cube(s), c + rng.in_cube(s)]);
            }
        }
        Soup::Coplanar => {
            // All in the plane z = 0.25, overlapping freely.
            for _ in 0..n {
                let mut p = || {
                    let mut v = rng.in_cube(1.0);
                    v.z = 0.25;
                    v
                };
                tris.push([p(), p(), p()]);
            }
        }
        Soup::Identical => {
            let t = [rng.in_cube(1.0), rng.in_cube(1.0), rng.in_cube(1.0)];
            tris.resize(n, t);
        }
        Soup::Slivers => {
            for _ in 0..n {
                let a = rng.in_cube(1.0);
                let b = rng.in_cube(1.0);
                let c = a.lerp(b, rng.f32(0.0, 1.0)) + rng.unit() * 1e-4;
                tris.push([a, b, c]);
            }
        }
        Soup::Needles => {
            // Long, thin, parallel-ish: the worst case for box-based structures.
            for _ in 0..n {
                let a = rng.in_cube(1.0);
                let d = Vec3::new(1.5, 0.1, 0.0) + rng.in_cube(0.05);
                tris.push([a, a + d, a + d + rng.unit() * 1e-3]);
            }
        }
        Soup::Closed => {
            let m = icosphere(Vec3::ZERO, 0.8, if n > 300 { 3 } else { 2 });
            for i in 0..m.triangle_count() {
                tris.push(m.triangle(i));
            }
        }
    }
    let positions: Vec<Vec3> = tris.iter().flatten().map(|&p| p * scale + offset).collect();
    let indices = (0..tris.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    TriangleMesh::new(positions, indices).expect("finite soup")
}

/// Rays for a scene inside [-1, 1]³·scale + offset: from outside and inside, aimed
/// at random points, at primitives' vertices and edges, with finite and infinite
/// t_max, and a few invalid ones.
fn rays(mesh_points: &[Vec3], n: usize, seed: u64, scale: f32, offset: Vec3) -> Vec<Ray> {
    let mut rng = Rng(seed ^ 0x5EED);
    let mut out = Vec::with_capacity(n + 4);
    for k in 0..n {
        let origin = if k % 3 == 0 { rng.in_cube(0.9) } else { rng.unit() * rng.f32(1.5, 4.0) };
        let target = match k % 4 {
            0 if !mesh_points.is_empty() => (mesh_points[rng.below(mesh_points.len())] - offset) / scale,
            1 if mesh_points.len() > 1 => {
                let i = rng.below(mesh_points.len() - 1);
                ((mesh_points[i] - offset) / scale).lerp((mesh_points[i + 1] - offset) / scale, rng.f32(0.0, 1.0))
            }
            _ => rng.in_cube(1.0),
        };
        let o = origin * scale + offset;
        let d = (target - origin) * rng.f32(0.2, 5.0) * scale;
        let t_max = if k % 5 == 0 { rng.f32(0.1, 1.0) } else { f32::INFINITY };
        let t_min = if k % 7 == 0 { rng.f32(0.0, 0.5) } else { 0.0 };
        out.push(Ray::with_interval(o, d, t_min, t_max));
    }
    out.push(Ray::new(Vec3::splat(f32::NAN), Vec3::X));
    out.push(Ray::new(offset, Vec3::ZERO));
    out.push(Ray::new(offset, Vec3::new(f32::INFINITY, 0.0, 0.0)));
    out.push(Ray::with_interval(offset, Vec3::X, 1.0, 0.5));
    out
}

/// Brute force's closest hits for `rays`: the reference every accelerator is held
/// to (computed once per scene, not once per accelerator).
fn brute_answers<P: Primitives>(prims: &P, rays: &[Ray]) -> Vec<Option<Hit>> {
    let brute = BruteForce::build(prims, &());
    rays.iter().map(|r| brute.intersect(prims, r)).collect()
}

/// Compares `accel` with brute force's answers `wants` on `rays`; returns a
/// description of the first disagreement.
fn compare<P: Primitives, A: Accel<P>>(
    prims: &P,
    accel: &A,
    rays: &[Ray],
    wants: &[Option<Hit>],
) -> Result<(), String> {
    for (k, (ray, &want)) in rays.iter().zip(wants).enumerate() {
        let got = accel.intersect(prims, ray);
        let name = accel.stats().name;
        match (want, got) {
            (None, None) => {}
            (Some(w), Some(g)) => {
                let same = w.t.to_bits() == g.t.to_bits() && w.prim == g.prim;
                let tie = g.t >= w.t
                    && (g.t - w.t) as f64 <= tie_tolerance(prims, ray, &w, &g)
                    && is_primitive_hit(prims, ray, &g);
                if !same && !tie {
                    return Err(format!(
                        "{name}: ray {k} {ray:?}: t {} (prim {}) vs brute {} (prim {})",
                        g.t, g.prim, w.t, w.prim
                    ));
                }
            }
            (w, g) => return Err(format!("{name}: ray {k} {ray:?}: {g:?} vs brute {w:?}")),
        }
        if accel.occluded(prims, ray) != want.is_some() {
            return Err(format!("{name}: ray {k} {ray:?}: occluded disagrees with the closest hit {want:?}"));
        }
    }
    Ok(())
}

fn check_all_kinds<P: Primitives>(prims: &P, rays: &[Ray]) -> Result<(), String> {
    let wants = brute_answers(prims, rays);
    for kind in AccelKind::ALL {
        let accel = AnyAccel::build(prims, &kind);
        let s = Accel::<P>::stats(&accel);
        if s.references < (0..prims.len()).filter(|&i| !prims.prim_bounds(i).is_empty()).count() {
            return Err(format!("{}: {} references for {} primitives", s.name, s.references, prims.len()));
        }
        compare(prims, &accel, rays, &wants)?;
    }
    Ok(())
}

proptest! {
    // 24 cases (was 48): every accelerator runs on every case, and with six of them
    // the dev-profile run must stay within the suite's time budget.
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn triangle_soups_agree_with_brute_force(
        kind in 0..SOUPS.len(),
        n in 1usize..600,
        seed in any::<u64>(),
        scale_exp in -4.0f64..4.0,
        offset_exp in -1.0f64..5.0,
    ) {
        let scale = 10f64.powf(scale_exp) as f32;
        let offset = Vec3::new(1.0, -0.7, 0.4) * 10f64.powf(offset_exp) as f32;
        let mesh = soup(SOUPS[kind], n, seed, scale, offset);
        let rays = rays(mesh.positions(), 300, seed, scale, offset);
        if let Err(e) = check_all_kinds(&mesh, &rays) {
            return Err(TestCaseError::fail(format!("{:?} n={n} scale={scale} offset={offset}: {e}", SOUPS[kind])));
        }
    }

    #[test]
    fn analytic_shape_lists_agree_with_brute_force(n in 1usize..120, seed in any::<u64>()) {
        let mut rng = Rng(seed);
        let mut shapes: Vec<Geometry> = Vec::new();
        for k in 0..n {
            let c = rng.in_cube(1.0);
            shapes.push(match k % 5 {
                0 | 1 => Geometry::Sphere(Sphere::new(c, rng.log_uniform(1e-3, 0.3) as f32).unwrap()),
                2 => Geometry::Disk(Disk::new(c, rng.unit(), rng.f32(0.01, 0.3)).unwrap()),
                3 => Geometry::Triangle(Triangle::new(c, c + rng.in_cube(0.2), c + rng.in_cube(0.2))),
                _ if k % 40 == 4 => Geometry::Plane(Plane::new(c * 2.0, rng.unit()).unwrap()), // unbounded
                _ => Geometry::Sphere(Sphere::new(c, 0.05).unwrap()),
            });
        }
        let list = ShapeList::new(shapes);
        let points: Vec<Vec3> = list.shapes().iter().map(|s| s.bounds().center()).filter(|c| c.is_finite()).collect();
        let rays = rays(&points, 300, seed, 1.0, Vec3::ZERO);
        check_all_kinds(&list, &rays).map_err(TestCaseError::fail)?;
    }

    #[test]
    fn instanced_scenes_agree_with_brute_force(n in 1usize..40, seed in any::<u64>()) {
        // The two-level structure: one mesh accelerated once, instanced n times,
        // plus a few analytic shapes, under every top-level accelerator.
        let mut rng = Rng(seed);
        let base = soup(SOUPS[rng.below(SOUPS.len())], 200, seed, 0.2, Vec3::ZERO);
        // (Brute is left out: its top level tests every object, as the reference does.)
        for kind in AccelKind::ALL.into_iter().filter(|&k| k != AccelKind::Brute) {
            let mesh = Geometry::mesh(base.clone(), kind);
            let mut rng = Rng(seed);
            let mut scene = Scene::new();
            for k in 0..n {
                let t = Transform::scale(Vec3::new(rng.f32(0.3, 2.0), rng.f32(0.3, 2.0), rng.f32(0.3, 2.0)))
                    .unwrap()
                    .then(&Transform::rotate(rng.unit(), rng.range(0.0, 360.0)).unwrap())
                    .unwrap()
                    .then(&Transform::translate(rng.in_cube(1.0)).unwrap())
                    .unwrap();
                if k % 4 == 3 {
                    scene.push(Geometry::Sphere(Sphere::new(rng.in_cube(1.0), 0.1).unwrap()));
                } else {
                    scene.push(Geometry::Instance(Box::new(Instance::new(mesh.clone(), t))));
                }
            }
            let reference = scene.clone(); // no top-level accelerator: every object
            scene.accelerate(kind);
            let points: Vec<Vec3> = scene.objects().iter().map(|o| o.bounds().center()).collect();
            for (k, ray) in rays(&points, 200, seed, 1.0, Vec3::ZERO).iter().enumerate() {
                let (w, g) = (reference.intersect(ray), scene.intersect(ray));
                prop_assert_eq!(w.map(|h| h.t.to_bits()), g.map(|h| h.t.to_bits()), "{} ray {}: {:?} vs {:?}", kind.name(), k, g, w);
                prop_assert_eq!(scene.occluded(ray), w.is_some(), "{} ray {} occluded", kind.name(), k);
            }
        }
    }
}

/// Axis-parallel rays whose origins take their other two coordinates from vertices:
/// they lie exactly in the face planes of primitive and node boxes (a ±0 direction
/// component), through vertices on box edges — where a slab test that turns
/// (face − o)·(1/±0) into 0 culls a box the ray touches.
#[test]
fn rays_in_box_face_planes_agree_with_brute_force() {
    for (kind, seed) in [(Soup::Identical, 1), (Soup::Random, 2), (Soup::Closed, 3), (Soup::Coplanar, 4)] {
        let mesh = soup(kind, 200, seed, 1.0, Vec3::ZERO);
        let mut rng = Rng(seed);
        let mut rays = Vec::new();
        for _ in 0..300 {
            let p = mesh.positions()[rng.below(mesh.positions().len())];
            let q = mesh.positions()[rng.below(mesh.positions().len())];
            let a = rng.below(3);
            let mut o = p;
            o[a] = if rng.below(2) == 0 { -3.0 } else { 3.0 };
            // The other coordinates from one vertex, or mixed from two (an edge's box).
            o[(a + 1) % 3] = q[(a + 1) % 3];
            let mut d = Vec3::ZERO;
            d[a] = -o[a].signum();
            // Both signs of zero in the parallel components.
            for b in 0..3 {
                if b != a && rng.below(2) == 0 {
                    d[b] = -0.0;
                }
            }
            rays.push(Ray::new(o, d));
        }
        check_all_kinds(&mesh, &rays).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
    }
}

#[test]
fn empty_and_tiny_sets() {
    let empty = TriangleMesh::new(vec![], vec![]).unwrap();
    let one = soup(Soup::Random, 1, 7, 1.0, Vec3::ZERO);
    let degenerate = TriangleMesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0], vec![[0, 1, 2]]).unwrap();
    for mesh in [&empty, &one, &degenerate] {
        let r = rays(mesh.positions(), 200, 3, 1.0, Vec3::ZERO);
        check_all_kinds(mesh, &r).unwrap();
    }
}
