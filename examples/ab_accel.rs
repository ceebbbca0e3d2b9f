//! A/B timing of accelerators on one mesh and ray file, passes interleaved (ABAB…)
//! so that the machine's drift hits both alike; prints the best pass of each.
//! `cargo run --release --example ab_accel -- MESH.obj RAYS bvh,bvh4 [occluded] [passes]`
use lancer::accel::{AccelKind, Accelerated, AnyAccel};
use lancer::io::{load_obj, read_rays};
use lancer::{Shape, TriangleMesh};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let mesh = load_obj(a[1].as_ref()).expect("mesh");
    let rays = read_rays(a[2].as_ref()).expect("rays");
    let kinds: Vec<AccelKind> = a[3].split(',').map(|k| AccelKind::from_name(k).expect("accel")).collect();
    let any_hit = a.get(4).is_some_and(|s| s == "occluded");
    let passes: usize = a.get(5).map_or(10, |s| s.parse().unwrap());
    let accels: Vec<_> =
        kinds.iter().map(|k| Accelerated::<TriangleMesh, AnyAccel>::with_config(mesh.clone(), k)).collect();
    let mut best = vec![f64::INFINITY; accels.len()];
    let mut hits = vec![0; accels.len()];
    for _ in 0..passes {
        for (i, acc) in accels.iter().enumerate() {
            let t = std::time::Instant::now();
            hits[i] = if any_hit {
                rays.iter().filter(|r| acc.occluded(r)).count()
            } else {
                rays.iter().filter(|r| acc.intersect(r).is_some()).count()
            };
            best[i] = best[i].min(t.elapsed().as_secs_f64());
        }
    }
    for (i, k) in kinds.iter().enumerate() {
        println!(
            "{:8} {:>8} hits {:7.3} Mrays/s (best of {passes})",
            k.name(),
            hits[i],
            rays.len() as f64 / best[i] / 1e6
        );
    }
}
