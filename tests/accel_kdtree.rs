//! The k-d tree through the public API: its name and kind, its configuration and
//! stats, and (ignored, release) a measurement against the BVH on the shared meshes.
//! Its internals (the sweep against an O(N²) builder, split clipping against f64
//! clipping, rays on splitting planes) are unit-tested in `src/accel/kdtree/tests.rs`;
//! agreement with brute force is `tests/accel_differential.rs`'s, and watertightness
//! `tests/watertight.rs`'s, for every accelerator.

mod common;

use common::Rng;
use lancer::accel::{
    Accel, AccelKind, AccelStats, Accelerated, AnyAccel, Bvh, BvhConfig, KdTree, KdTreeConfig, WideBvh,
};
use lancer::glam::Vec3;
use lancer::procedural::icosphere;
use lancer::{Aabb, Camera, Ray, Shape, TriangleMesh, orthonormal_basis};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[test]
fn registered_as_kdtree() {
    assert_eq!(AccelKind::from_name("kdtree"), Some(AccelKind::KdTree));
    assert_eq!(AccelKind::KdTree.name(), "kdtree");
    assert!(AccelKind::ALL.contains(&AccelKind::KdTree));
    let mesh = icosphere(Vec3::ZERO, 1.0, 2);
    let any = AnyAccel::build(&mesh, &AccelKind::KdTree);
    assert!(matches!(any, AnyAccel::KdTree(_)));
    let s = Accel::<TriangleMesh>::stats(&any);
    assert_eq!(s.name, "kdtree");
    // The defaults are documented values; a change must update the docs.
    let c = KdTreeConfig::default();
    assert_eq!(
        (c.traversal_cost, c.intersection_cost, c.empty_bonus, c.leaf_size, c.max_depth, c.max_refs_per_prim),
        (1.0, 1.5, 0.2, 1, None, 8.0)
    );
}

#[test]
fn accelerated_mesh_is_a_shape() {
    let mesh = icosphere(Vec3::new(0.0, 0.0, 0.0), 1.0, 3);
    let acc = Accelerated::<TriangleMesh, KdTree>::new(mesh.clone());
    let s: AccelStats = Accel::<TriangleMesh>::stats(acc.accel());
    assert!(s.leaves > 1 && s.references >= mesh.triangle_count() && s.bytes > 0);
    let hit = acc.intersect(&Ray::new(Vec3::new(0.1, 0.2, -3.0), Vec3::Z)).unwrap();
    assert!(hit.t > 1.9 && hit.t < 2.1, "{hit:?}");
    assert!(hit.normal.z < 0.0, "the normal is finished for the winner");
    assert!(acc.occluded(&Ray::new(Vec3::new(0.1, 0.2, -3.0), Vec3::Z)));
    assert!(!acc.occluded(&Ray::with_interval(Vec3::new(0.1, 0.2, -3.0), Vec3::Z, 0.0, 1.5)));
}

/// The shared meshes, when present.
fn shared_mesh(name: &str) -> Option<TriangleMesh> {
    let dir = std::env::var_os("LANCER_MESHES")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/fixtures"));
    lancer::io::load_obj(&dir.join(format!("{name}.obj"))).ok()
}

/// Camera rays as `lancer gen primary` places them (eye at centre + (0.4, 0.3,
/// 1.6)·extent, ±0.4 field), then cosine-weighted bounces from their hits.
fn ray_sets(mesh: &TriangleMesh, side: u32, seed: u64) -> (Vec<Ray>, Vec<Ray>) {
    let b: Aabb = mesh.bounds();
    let (c, e) = (b.center(), b.extent().max_element());
    let eye = c + Vec3::new(0.4, 0.3, 1.6) * e;
    let fov = 2.0 * (0.4f32 / (eye - c).length() * e).atan().to_degrees();
    let cam = Camera::look_at(eye, c, Vec3::Y, fov.clamp(1.0, 170.0), side, side).unwrap();
    let primary: Vec<Ray> =
        (0..side).flat_map(|j| (0..side).map(move |i| (i, j))).map(|(i, j)| cam.ray(i, j)).collect();
    let bvh = Accelerated::<TriangleMesh, Bvh>::new(mesh.clone());
    let mut rng = Rng(seed);
    let mut diffuse = Vec::new();
    for r in &primary {
        if let Some(h) = bvh.intersect(r) {
            let n = if h.normal.dot(r.dir) < 0.0 { h.normal } else { -h.normal };
            let (u, v) = orthonormal_basis(n);
            let (r1, r2) = (rng.f64(), rng.f64());
            let (s, phi) = (r1.sqrt() as f32, (std::f64::consts::TAU * r2) as f32);
            let d = u * s * phi.cos() + v * s * phi.sin() + n * (1.0 - s * s).max(0.0).sqrt();
            diffuse.push(Ray::with_interval(r.at(h.t), d, 1e-4 * e, f32::INFINITY));
        }
    }
    (primary, diffuse)
}

/// Best of three passes: Mrays/s and the hit count.
fn trace<A: Accel<TriangleMesh>>(mesh: &TriangleMesh, a: &A, rays: &[Ray]) -> (f64, usize) {
    let mut best = f64::INFINITY;
    let mut hits = 0;
    for _ in 0..3 {
        let start = Instant::now();
        hits = rays.iter().filter(|r| a.intersect(mesh, r).is_some()).count();
        best = best.min(start.elapsed().as_secs_f64());
    }
    (rays.len() as f64 / best / 1e6, hits)
}

fn row<A: Accel<TriangleMesh>>(label: &str, mesh: &TriangleMesh, a: &A, sets: &(Vec<Ray>, Vec<Ray>)) -> (usize, usize) {
    let s = a.stats();
    let (p, hp) = trace(mesh, a, &sets.0);
    let (d, hd) = trace(mesh, a, &sets.1);
    println!(
        "{label:<34} {:>9.1} {:>8.2} {:>8.2} {:>6} {:>9.2} {:>9.2}",
        s.build_seconds * 1e3,
        s.bytes as f64 / (1 << 20) as f64,
        s.refs_per_prim(),
        s.depth,
        p,
        d
    );
    (hp, hd)
}

/// `cargo test --release --test accel_kdtree -- --ignored --nocapture`: build ms,
/// MiB, refs/prim, depth and single-thread Mrays/s (primary, diffuse) of the k-d
/// tree beside the BVHs, and of the k-d tree under other SAH constants (the
/// defaults were chosen from this table).
#[test]
#[ignore = "measurement: run in release with --nocapture"]
fn measure_against_the_bvh_on_shared_meshes() {
    for name in ["stanford_bunny", "utah_teapot", "thin_triangles", "teapot_in_stadium"] {
        let Some(mesh) = shared_mesh(name) else {
            println!("{name}: not found, skipped");
            continue;
        };
        let sets = ray_sets(&mesh, 512, 7);
        println!(
            "\n{name}: {} triangles, {} primary / {} diffuse rays",
            mesh.triangle_count(),
            sets.0.len(),
            sets.1.len()
        );
        println!(
            "{:<34} {:>9} {:>8} {:>8} {:>6} {:>9} {:>9}",
            "structure", "build ms", "MiB", "refs/pr", "depth", "primary", "diffuse"
        );
        let want = row("bvh (4-wide)", &mesh, &WideBvh::build(&mesh, &BvhConfig::default()), &sets);
        assert_eq!(row("bvh2", &mesh, &Bvh::build(&mesh, &BvhConfig::default()), &sets), want);
        let d = KdTreeConfig::default();
        let configs = [
            ("kdtree (default)", d),
            ("kdtree K_I 1", KdTreeConfig { intersection_cost: 1.0, ..d }),
            ("kdtree K_I 3", KdTreeConfig { intersection_cost: 3.0, ..d }),
            ("kdtree K_I 8", KdTreeConfig { intersection_cost: 8.0, ..d }),
            ("kdtree W&H 15:20", KdTreeConfig { traversal_cost: 15.0, intersection_cost: 20.0, ..d }),
            ("kdtree bonus 0", KdTreeConfig { empty_bonus: 0.0, ..d }),
            ("kdtree bonus 0.5", KdTreeConfig { empty_bonus: 0.5, ..d }),
            ("kdtree cap 2", KdTreeConfig { max_refs_per_prim: 2.0, ..d }),
            ("kdtree cap inf", KdTreeConfig { max_refs_per_prim: f32::INFINITY, ..d }),
            ("kdtree depth 64", KdTreeConfig { max_depth: Some(64), ..d }),
        ];
        let only_default = std::env::var_os("KD_TUNE").is_none();
        for (label, cfg) in configs.iter().take(if only_default { 1 } else { configs.len() }) {
            assert_eq!(row(label, &mesh, &KdTree::build(&mesh, cfg), &sets), want, "{label}: same hits as the BVH");
        }
    }
}
