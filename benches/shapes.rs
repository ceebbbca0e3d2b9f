//! Micro-benchmarks of single intersection routines: ns per call on a fixed batch
//! of rays that hit about half the time (so both paths are measured) — every
//! shape of the kernel, the implicit ones (each quadric, the general quadric,
//! the torus) at about the unit box's size. The variants of each routine
//! (textbook vs stable, Ferrari vs bracketed, …) are in `benches/accuracy.rs`.
//!
//!     cargo bench --bench shapes

use criterion::{Criterion, criterion_group, criterion_main};
use lancer::glam::Vec3;
use lancer::{
    Cone, ConvexPolygon, Cylinder, Disk, Ellipsoid, Hyperboloid, Paraboloid, Plane, Polygon, Quadric, Ray, Shape,
    Sheets, Sphere, Torus, Transform, Triangle, WatertightRay,
};
use std::hint::black_box;

/// Rays from a ring of origins at distance 4 towards jittered points in the unit box:
/// a deterministic batch, no RNG crate needed.
fn rays(n: usize) -> Vec<Ray> {
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32
    };
    (0..n)
        .map(|_| {
            let a = next() * std::f32::consts::TAU;
            let o = Vec3::new(4.0 * a.cos(), 4.0 * next() - 2.0, 4.0 * a.sin());
            let target = Vec3::new(next() * 2.0 - 1.0, next() * 2.0 - 1.0, next() * 2.0 - 1.0) * 1.2;
            Ray::new(o, target - o)
        })
        .collect()
}

fn bench_shape(c: &mut Criterion, name: &str, shape: &dyn Shape, rays: &[Ray]) {
    c.bench_function(&format!("{name}/intersect"), |b| {
        b.iter(|| rays.iter().filter(|r| shape.intersect(black_box(r)).is_some()).count())
    });
    c.bench_function(&format!("{name}/occluded"), |b| {
        b.iter(|| rays.iter().filter(|r| shape.occluded(black_box(r))).count())
    });
}

fn shapes(c: &mut Criterion) {
    let rays = rays(1024);
    let sphere = Sphere::new(Vec3::ZERO, 1.0).unwrap();
    bench_shape(c, "sphere", &sphere, &rays);
    let plane = Plane::new(Vec3::ZERO, Vec3::new(0.2, 1.0, 0.1)).unwrap();
    bench_shape(c, "plane", &plane, &rays);
    let disk = Disk::new(Vec3::ZERO, Vec3::new(0.2, 1.0, 0.1), 1.0).unwrap();
    bench_shape(c, "disk", &disk, &rays);
    let tri = Triangle::new(Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.3));
    bench_shape(c, "triangle", &tri, &rays);
    let hexagon: Vec<Vec3> = (0..6)
        .map(|k| {
            let a = k as f32 * std::f32::consts::TAU / 6.0;
            Vec3::new(a.cos(), a.sin(), 0.1 * a.cos())
        })
        .collect();
    bench_shape(c, "convex_polygon_6", &ConvexPolygon::new(&hexagon).unwrap(), &rays);
    let star: Vec<Vec3> = (0..10)
        .map(|k| {
            let a = k as f32 * std::f32::consts::TAU / 10.0;
            let r = if k % 2 == 0 { 1.0 } else { 0.4 };
            Vec3::new(r * a.cos(), r * a.sin(), 0.0)
        })
        .collect();
    bench_shape(c, "polygon_star_10", &Polygon::new(&star).unwrap(), &rays);
    let t =
        Transform::scale(Vec3::new(1.0, 0.5, 2.0)).unwrap().then(&Transform::rotate(Vec3::Y, 30.0).unwrap()).unwrap();
    bench_shape(c, "instance_sphere", &lancer::Instance::new(sphere, t), &rays);

    // The implicit shapes, each about the size of the unit box.
    bench_shape(c, "ellipsoid", &Ellipsoid::new(Vec3::new(1.0, 0.6, 1.4)).unwrap(), &rays);
    bench_shape(c, "cylinder_capped", &Cylinder::new(0.8, -1.0, 1.0, true).unwrap(), &rays);
    bench_shape(c, "cylinder_infinite", &Cylinder::infinite(0.8).unwrap(), &rays);
    bench_shape(c, "cone_capped", &Cone::new(30.0, 0.0, 1.5, true).unwrap(), &rays);
    bench_shape(c, "paraboloid_capped", &Paraboloid::new(1.0, 1.5, true).unwrap(), &rays);
    bench_shape(c, "hyperboloid_one", &Hyperboloid::new(Sheets::One, 0.6, 0.8, -1.0, 1.0, false).unwrap(), &rays);
    bench_shape(c, "hyperboloid_two", &Hyperboloid::new(Sheets::Two, 0.5, 0.4, -1.2, 1.2, true).unwrap(), &rays);
    // x² + y²/0.36 + z²/1.96 = 1 as ten coefficients (the ellipsoid above).
    let k = [1.0, 1.0 / 0.36, 1.0 / 1.96, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0];
    bench_shape(c, "quadric_general", &Quadric::new(k, None).unwrap(), &rays);
    bench_shape(c, "torus", &Torus::new(1.0, 0.35).unwrap(), &rays);

    // The watertight test alone, with the per-ray set-up hoisted as a mesh does.
    let prepared: Vec<WatertightRay> = rays.iter().filter_map(WatertightRay::new).collect();
    let [a, b, cc] = tri.v;
    c.bench_function("triangle/watertight_prepared", |bench| {
        bench.iter(|| prepared.iter().filter(|w| black_box(w).intersect(a, b, cc).is_some()).count())
    });
}

criterion_group!(benches, shapes);
criterion_main!(benches);
