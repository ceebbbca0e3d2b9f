//! Measuring harness for `AUTO_BRUTE_MAX` (not part of the test suite): trace rays
//! through N primitives with one structure, the traversal in its own function so
//! that `valgrind --tool=callgrind --toggle-collect=` counts it alone — repeatable
//! instruction counts on a loaded machine, where the criterion `crossover` group
//! (`cargo bench --bench accel -- crossover`) needs a quiet one.
//!
//!     cargo build --release --example auto_crossover
//!     valgrind --tool=callgrind --toggle-collect='*trace_all*' --callgrind-out-file=/tmp/cg.out \
//!         target/release/examples/auto_crossover triangles bvh 8 4096
//!
//! Arguments: `triangles` (a soup, `procedural::triangle_soup`) or `spheres`, the
//! accelerator's name, N, the ray count. Prints the hit count; the instruction count
//! per ray is callgrind's total over the ray count.
//!
//! A sixth argument `aimed` turns every ray towards a primitive's centre (nearly
//! every ray hits) instead of a random point of the cube (most rays miss small sets).
//!
//! With the accelerator name `time`, it times every structure of `KINDS` instead,
//! interleaved (one batch of each in turn, 400 rounds) and prints the fastest batch's
//! ns per ray for each: the minimum over many short batches is what a preempted
//! batch cannot lower, so it stands on a loaded machine where a mean would not.

use lancer::accel::{Accel, AccelKind, AnyAccel, Primitives, ShapeList};
use lancer::glam::Vec3;
use lancer::procedural::triangle_soup;
use lancer::{Ray, Sphere};
use std::hint::black_box;

/// Rays from a sphere of radius 3 around the unit cube towards random points in it
/// (the criterion bench's rays).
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

/// The structures `time` compares.
const KINDS: [AccelKind; 5] = [AccelKind::Brute, AccelKind::Bvh, AccelKind::Bvh2, AccelKind::KdTree, AccelKind::Grid];

/// The fastest of 400 interleaved batches, ns per ray, for each of `KINDS`.
fn time_all<P: Primitives>(prims: &P, rays: &[Ray]) -> Vec<f64> {
    let accels: Vec<AnyAccel> = KINDS.iter().map(|k| AnyAccel::build(prims, k)).collect();
    let mut best = vec![f64::INFINITY; KINDS.len()];
    for _ in 0..400 {
        for (b, accel) in best.iter_mut().zip(&accels) {
            let t = std::time::Instant::now();
            black_box(trace_all(prims, accel, rays));
            *b = b.min(t.elapsed().as_nanos() as f64 / rays.len() as f64);
        }
    }
    best
}

#[inline(never)]
fn trace_all<P: Primitives>(prims: &P, accel: &AnyAccel, rays: &[Ray]) -> usize {
    rays.iter().filter(|r| accel.intersect(prims, black_box(r)).is_some()).count()
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a.len() != 5 && !(a.len() == 6 && a[5] == "aimed") {
        eprintln!("usage: auto_crossover triangles|spheres ACCEL N RAYS [aimed]");
        std::process::exit(2);
    }
    let timing = a[2] == "time";
    let kind = if timing { AccelKind::Brute } else { AccelKind::from_name(&a[2]).expect("accelerator name") };
    let n: usize = a[3].parse().expect("N");
    let mut rays = rays(a[4].parse().expect("ray count"), 2);
    let hits = if a[1] == "spheres" {
        let mut s = n as u64 * 7919 + 1;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 40) as f32 / (1u64 << 24) as f32
        };
        let balls: Vec<Sphere> = (0..n)
            .map(|_| {
                let c = Vec3::new(next(), next(), next()) * 2.0 - 1.0;
                Sphere::new(c, 0.05 + 0.2 * next()).unwrap()
            })
            .collect();
        if a.len() == 6 {
            aim(&mut rays, &balls.iter().map(|b| b.center).collect::<Vec<_>>());
        }
        let list = ShapeList::new(balls);
        if timing {
            return report(&time_all(&list, &rays));
        }
        let accel = AnyAccel::build(&list, &kind);
        trace_all(&list, &accel, &rays)
    } else {
        let mesh = triangle_soup(n, 0.1, 0.5, n as u64);
        if a.len() == 6 {
            let centroids: Vec<Vec3> =
                (0..mesh.triangle_count()).map(|i| mesh.triangle(i).iter().sum::<Vec3>() / 3.0).collect();
            aim(&mut rays, &centroids);
        }
        if timing {
            return report(&time_all(&mesh, &rays));
        }
        let accel = AnyAccel::build(&mesh, &kind);
        trace_all(&mesh, &accel, &rays)
    };
    println!("{hits}");
}

/// `aimed`: every ray turned towards one of `targets` (in turn), so that nearly
/// all rays hit — the other end of the hit rate from the default rays.
fn aim(rays: &mut [Ray], targets: &[Vec3]) {
    for (k, r) in rays.iter_mut().enumerate() {
        let t = targets[k % targets.len()];
        *r = Ray::new(r.origin, t - r.origin);
    }
}

fn report(ns: &[f64]) {
    let cells: Vec<String> = KINDS.iter().zip(ns).map(|(k, t)| format!("{} {t:.1}", k.name())).collect();
    println!("{}", cells.join(" | "));
}
