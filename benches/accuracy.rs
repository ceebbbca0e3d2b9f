//! Criterion benchmarks of every intersection routine and variant that
//! `lancer accuracy` compares (the kernel's own form of each is the last):
//! ns per call on fixed batches (half hits, half misses), to set beside the
//! harness's error figures. The kernel's shapes are timed by their any-hit
//! query (the first root, as the harness times them) and, as `…-hit`, by the
//! closest hit with its normal and surface parameters. Compare ratios within one run.
//!
//!     cargo bench --bench accuracy
//!
//! The `mul_add` backend (hardware FMA or the f64 emulation) is chosen at compile
//! time: `RUSTFLAGS="-C target-cpu=native" cargo bench --bench accuracy` measures
//! the FMA variants with the hardware instruction where the CPU has it.

use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main, measurement::WallTime};
use lancer::glam::{DVec3, Vec3};
use lancer::numeric::solve_quadratic;
use lancer::variants::quadratic::{discriminant_kahan, discriminant_one_fma, discriminant_plain, textbook};
use lancer::variants::quadric::{
    coefficient_qform_roots as quadric_qform_roots, ellipsoid_coefficients, textbook_roots as quadric_textbook_roots,
};
use lancer::variants::sphere::{
    coefficient_qform_roots, f64_offset_roots, first_in_interval, perpendicular_qform_f32_roots,
    perpendicular_textbook_roots, textbook_roots,
};
use lancer::variants::triangle::{EdgeRule, moller_trumbore, moller_trumbore_fma};
use lancer::variants::{
    DiscriminantVariant, MUL_ADD_BACKEND, QuadraticVariant, QuadricVariant, SphereVariant, TextbookQuadric,
    TriangleVariant,
};
use lancer::{Ellipsoid, Instance, Quadric, QuarticSolver, Ray, Shape, Sphere, Torus, Transform, WatertightRay};
use std::hint::black_box;

const N: usize = 1024;

/// SplitMix64 in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn unit(&mut self) -> DVec3 {
        let z = 2.0 * self.next() - 1.0;
        let phi = std::f64::consts::TAU * self.next();
        let s = (1.0 - z * z).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    }
}

/// A unit sphere and rays from 10..1000 radii away whose lines pass within
/// 1.25 r of the centre (area-uniform): ~64% hits.
fn sphere_batch() -> (Sphere, Vec<Ray>) {
    let mut rng = Rng(1);
    let sphere = Sphere::new(Vec3::new(0.3, -0.2, 0.5), 1.0).unwrap();
    let c = sphere.center.as_dvec3();
    let rays = (0..N)
        .map(|_| {
            let rho = 10f64.powf(1.0 + 2.0 * rng.next());
            let k = 1.25 * rng.next().sqrt();
            let w = rng.unit();
            let (a, b) = w.any_orthonormal_pair();
            let psi = std::f64::consts::TAU * rng.next();
            let e = a * psi.cos() + b * psi.sin();
            let sin = (k / rho).min(1.0);
            let d = -w * (1.0 - sin * sin).sqrt() + e * sin;
            Ray::new((c + w * rho).as_vec3(), d.as_vec3())
        })
        .collect();
    (sphere, rays)
}

/// Quadratics with roots ±10^U(−3, 3) (both real) and with no real roots, mixed.
fn quadratic_batch() -> Vec<(f32, f32, f32)> {
    let mut rng = Rng(2);
    (0..N)
        .map(|i| {
            let t0 = 10f64.powf(6.0 * rng.next() - 3.0) * if rng.next() < 0.5 { -1.0 } else { 1.0 };
            let t1 = 10f64.powf(6.0 * rng.next() - 3.0);
            let a = 10f64.powf(2.0 * rng.next() - 1.0);
            let (b, c) = (-a * (t0 + t1), a * t0 * t1);
            // Every other one: lift c so that Δ < 0.
            let c = if i % 2 == 0 { c } else { b * b / (4.0 * a) * 1.5 };
            (a as f32, b as f32, c as f32)
        })
        .collect()
}

/// A triangle and rays from 1..100 sizes away aimed at its grown bounding box: ~half hits.
fn triangle_batch() -> ([Vec3; 3], Vec<Ray>) {
    let mut rng = Rng(3);
    let tri = [Vec3::new(-1.0, -0.8, 0.1), Vec3::new(1.1, -0.9, -0.1), Vec3::new(0.1, 1.0, 0.05)];
    let rays = (0..N)
        .map(|_| {
            let target = DVec3::new(2.4 * rng.next() - 1.2, 2.4 * rng.next() - 1.2, 0.0);
            let mut w = rng.unit();
            w.z = w.z.abs().max(0.2);
            let o = target + w.normalize() * 10f64.powf(2.0 * rng.next());
            Ray::new(o.as_vec3(), (target - o).as_vec3())
        })
        .collect();
    (tri, rays)
}

/// Rays from `distance`·R (R = 1, r = 0.4) toward points uniform in the torus's
/// box: about 60% hits.
fn torus_batch(distance: f64) -> Vec<Ray> {
    let mut rng = Rng(4);
    (0..N)
        .map(|_| {
            let o = rng.unit() * distance;
            let target = DVec3::new(2.8 * rng.next() - 1.4, 0.8 * rng.next() - 0.4, 2.8 * rng.next() - 1.4);
            Ray::new(o.as_vec3(), (target - o).as_vec3())
        })
        .collect()
}

/// Benchmarks `f` over `inputs` as `name` in `g` (one monomorphic loop per variant).
fn run<T, R>(g: &mut BenchmarkGroup<'_, WallTime>, name: &str, inputs: &[T], f: impl Fn(&T) -> R) {
    g.bench_function(name, |b| {
        b.iter(|| {
            for x in inputs {
                black_box(f(black_box(x)));
            }
        })
    });
}

fn bench_all(c: &mut Criterion) {
    eprintln!("mul_add backend: {MUL_ADD_BACKEND}");
    let (sphere, rays) = sphere_batch();
    let pairs: Vec<(Sphere, Ray)> = rays.iter().map(|r| (sphere, *r)).collect();
    let mut g = c.benchmark_group("sphere");
    g.throughput(Throughput::Elements(N as u64));
    for v in SphereVariant::ALL {
        match v {
            SphereVariant::Textbook => {
                run(&mut g, v.name(), &pairs, |(s, r)| first_in_interval(textbook_roots(s, r), r))
            }
            SphereVariant::CoefficientQform => {
                run(&mut g, v.name(), &pairs, |(s, r)| first_in_interval(coefficient_qform_roots(s, r), r))
            }
            SphereVariant::PerpendicularTextbook => {
                run(&mut g, v.name(), &pairs, |(s, r)| first_in_interval(perpendicular_textbook_roots(s, r), r))
            }
            SphereVariant::F64Offset => {
                run(&mut g, v.name(), &pairs, |(s, r)| first_in_interval(f64_offset_roots(s, r), r))
            }
            SphereVariant::PerpendicularQformF32 => {
                run(&mut g, v.name(), &pairs, |(s, r)| first_in_interval(perpendicular_qform_f32_roots(s, r), r))
            }
            SphereVariant::Kernel => run(&mut g, v.name(), &pairs, |(s, r)| first_in_interval(s.roots(r), r)),
        }
    }
    g.finish();

    // The same rays at an ellipsoid of semi-axes (1, 0.6, 1.4) about the sphere's
    // centre, in the three representations `lancer accuracy` compares.
    let axes = Vec3::new(1.0, 0.6, 1.4);
    let k = ellipsoid_coefficients(sphere.center, axes);
    let textbook_q = TextbookQuadric::new(k.map(|x| x as f32));
    let general = Quadric::new(k, None).unwrap();
    let ellipsoid = Instance::new(Ellipsoid::new(axes).unwrap(), Transform::translate(sphere.center).unwrap());
    let mut g = c.benchmark_group("quadric");
    g.throughput(Throughput::Elements(N as u64));
    for v in QuadricVariant::ALL {
        match v {
            QuadricVariant::Textbook => {
                run(&mut g, v.name(), &rays, |r| first_in_interval(quadric_textbook_roots(&textbook_q, r), r))
            }
            QuadricVariant::CoefficientQform => {
                run(&mut g, v.name(), &rays, |r| first_in_interval(quadric_qform_roots(&textbook_q, r), r))
            }
        }
    }
    run(&mut g, "kernel-quadric", &rays, |r| general.occluded(r));
    run(&mut g, "kernel-ellipsoid", &rays, |r| ellipsoid.occluded(r));
    run(&mut g, "kernel-quadric-hit", &rays, |r| general.intersect(r));
    run(&mut g, "kernel-ellipsoid-hit", &rays, |r| ellipsoid.intersect(r));
    g.finish();

    // A torus (R = 1, r = 0.4) seen from 3R and from 100R, aimed at its box:
    // each quartic solver through the same ray set-up.
    let torus = Torus::new(1.0, 0.4).unwrap();
    for (name, distance) in [("torus-3R", 3.0), ("torus-100R", 100.0)] {
        let rays = torus_batch(distance);
        let mut g = c.benchmark_group(name);
        g.throughput(Throughput::Elements(N as u64));
        for solver in QuarticSolver::ALL {
            run(&mut g, solver.name(), &rays, |r| torus.intersect_with(r, solver));
        }
        g.finish();
    }

    let coefficients = quadratic_batch();
    let mut g = c.benchmark_group("quadratic");
    g.throughput(Throughput::Elements(N as u64));
    for v in QuadraticVariant::ALL {
        match v {
            QuadraticVariant::Textbook => run(&mut g, v.name(), &coefficients, |&(a, b, c)| textbook(a, b, c)),
            QuadraticVariant::QformPlain => {
                run(&mut g, v.name(), &coefficients, |&(a, b, c)| QuadraticVariant::QformPlain.solve(a, b, c))
            }
            QuadraticVariant::QformOneFma => {
                run(&mut g, v.name(), &coefficients, |&(a, b, c)| QuadraticVariant::QformOneFma.solve(a, b, c))
            }
            QuadraticVariant::Kernel => run(&mut g, v.name(), &coefficients, |&(a, b, c)| solve_quadratic(a, b, c)),
        }
    }
    g.finish();

    let mut g = c.benchmark_group("discriminant");
    g.throughput(Throughput::Elements(N as u64));
    for v in DiscriminantVariant::ALL {
        match v {
            DiscriminantVariant::Plain => {
                run(&mut g, v.name(), &coefficients, |&(a, b, c)| discriminant_plain(a, b, c))
            }
            DiscriminantVariant::OneFma => {
                run(&mut g, v.name(), &coefficients, |&(a, b, c)| discriminant_one_fma(a, b, c))
            }
            DiscriminantVariant::Kahan => {
                run(&mut g, v.name(), &coefficients, |&(a, b, c)| discriminant_kahan(a, b, c))
            }
        }
    }
    g.finish();

    let (tri, rays) = triangle_batch();
    let [v0, v1, v2] = tri;
    let mut g = c.benchmark_group("triangle");
    g.throughput(Throughput::Elements(N as u64));
    for v in TriangleVariant::ALL {
        match v {
            TriangleVariant::MtExclusive => {
                run(&mut g, v.name(), &rays, |r| moller_trumbore(v0, v1, v2, r, EdgeRule::Exclusive))
            }
            TriangleVariant::MtInclusive => {
                run(&mut g, v.name(), &rays, |r| moller_trumbore(v0, v1, v2, r, EdgeRule::Inclusive))
            }
            TriangleVariant::MtFma => run(&mut g, v.name(), &rays, |r| moller_trumbore_fma(v0, v1, v2, r)),
            TriangleVariant::Watertight => {
                run(&mut g, v.name(), &rays, |r| WatertightRay::new(r).and_then(|w| w.intersect(v0, v1, v2)))
            }
        }
    }
    g.finish();
}

criterion_group!(benches, bench_all);
criterion_main!(benches);
