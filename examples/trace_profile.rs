//! Profiling harness (not part of the test suite): trace a ray file against a mesh
//! with one accelerator, closest-hit, once. `valgrind --tool=callgrind` on it gives
//! repeatable instruction counts of the traversal.
use lancer::accel::{AccelKind, Accelerated, AnyAccel};
use lancer::io::{load_obj, read_rays};
use lancer::{Shape, TriangleMesh};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let mesh = load_obj(a[1].as_ref()).expect("mesh");
    let rays = read_rays(a[2].as_ref()).expect("rays");
    let kind = AccelKind::from_name(a.get(3).map_or("bvh", String::as_str)).expect("accel");
    let any_hit = a.get(4).is_some_and(|s| s == "occluded");
    let accel = Accelerated::<TriangleMesh, AnyAccel>::with_config(mesh, &kind);
    let t = std::time::Instant::now();
    let hits = if any_hit {
        rays.iter().filter(|r| accel.occluded(r)).count()
    } else {
        rays.iter().filter(|r| accel.intersect(r).is_some()).count()
    };
    let s = t.elapsed().as_secs_f64();
    println!("{hits} hits, {:.3} Mrays/s", rays.len() as f64 / s / 1e6);
}
