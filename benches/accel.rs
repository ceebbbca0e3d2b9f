//! Criterion benchmarks of the accelerators: build and trace per structure and
//! mesh, and the brute-force crossover that `AccelKind::Auto` is set from.
//!
//!     cargo bench --bench accel                 # everything
//!     cargo bench --bench accel -- crossover    # only the crossover group
//!
//! Meshes are procedural (so the bench runs on a fresh machine); `lancer bench`
//! covers the shared real meshes.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use lancer::accel::{Accel, AccelKind, AnyAccel};
use lancer::glam::Vec3;
use lancer::procedural::{icosphere, small_object_in_room, torus_knot, triangle_soup};
use lancer::{Ray, TriangleMesh};
use std::hint::black_box;

/// Rays from a sphere of radius 3 around the unit cube towards random points in it.
fn rays(n: usize, seed: u64) -> Vec<Ray> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    };
    (0..n)
        .map(|_| {
            let o = Vec3::new(next(), next(), next()).normalize_or(Vec3::X) * 3.0;
            let target = Vec3::new(next(), next(), next());
            Ray::new(o, target - o)
        })
        .collect()
}

fn meshes() -> Vec<(&'static str, TriangleMesh)> {
    vec![
        ("sphere_5k", icosphere(Vec3::ZERO, 1.0, 4)),
        ("knot_12k", torus_knot(2, 3, 0.6, 0.1, 512, 12)),
        ("soup_10k", triangle_soup(10_000, 0.005, 0.1, 3)),
        ("room_5k", small_object_in_room(1.0, 0.02, 4)),
    ]
}

fn kinds() -> impl Iterator<Item = AccelKind> {
    AccelKind::ALL.into_iter().filter(|&k| k != AccelKind::Brute)
}

fn build(c: &mut Criterion) {
    let mut g = c.benchmark_group("build");
    g.sample_size(10);
    for (name, mesh) in meshes() {
        for kind in kinds() {
            g.bench_with_input(BenchmarkId::new(kind.name(), name), &mesh, |b, m| {
                b.iter(|| AnyAccel::build(black_box(m), &kind))
            });
        }
    }
    g.finish();
}

fn trace(c: &mut Criterion) {
    let rays = rays(4096, 1);
    for (query, any_hit) in [("closest", false), ("occluded", true)] {
        let mut g = c.benchmark_group(format!("trace_{query}"));
        g.throughput(Throughput::Elements(rays.len() as u64));
        for (name, mesh) in meshes() {
            for kind in kinds() {
                let accel = AnyAccel::build(&mesh, &kind);
                g.bench_function(BenchmarkId::new(kind.name(), name), |b| {
                    b.iter(|| {
                        if any_hit {
                            rays.iter().filter(|r| accel.occluded(&mesh, black_box(r))).count()
                        } else {
                            rays.iter().filter(|r| accel.intersect(&mesh, black_box(r)).is_some()).count()
                        }
                    })
                });
            }
        }
        g.finish();
    }
}

/// Brute force against the BVHs on tiny sets: where the lines cross is
/// `AUTO_BRUTE_MAX`.
fn crossover(c: &mut Criterion) {
    let rays = rays(1024, 2);
    let mut g = c.benchmark_group("crossover");
    g.throughput(Throughput::Elements(rays.len() as u64));
    for n in [1usize, 2, 4, 8, 16, 32, 64] {
        let mesh = triangle_soup(n, 0.1, 0.5, n as u64);
        for kind in [AccelKind::Brute, AccelKind::Bvh, AccelKind::Bvh2] {
            let accel = AnyAccel::build(&mesh, &kind);
            g.bench_function(BenchmarkId::new(kind.name(), n), |b| {
                b.iter(|| rays.iter().filter(|r| accel.intersect(&mesh, black_box(r)).is_some()).count())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, build, trace, crossover);
criterion_main!(benches);
