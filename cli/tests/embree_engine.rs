//! `--accel embree`: Embree through lancer's own FFI answers the same ray files as
//! lancer (feature `embree`), and a build without the feature refuses it clearly.

#[cfg(feature = "embree")]
mod common;

#[cfg(feature = "embree")]
use lancer::io::decode_hits;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lancer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lancer")).args(args).output().expect("run lancer")
}

#[cfg(feature = "embree")]
fn tmp(name: &str) -> PathBuf {
    common::scratch_dir("embree-test").join(name)
}

#[cfg(not(feature = "embree"))]
fn octahedron() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/octahedron.obj")
}

#[cfg(not(feature = "embree"))]
#[test]
fn without_the_feature_embree_is_refused_in_one_line() {
    let out = lancer(&["trace", octahedron().to_str().unwrap(), "x.rays", "--out", "x.hits", "--accel", "embree"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--features embree"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// An icosphere (closed, 20·4⁴ triangles) written as OBJ, and 20 000 random rays
/// from `lancer gen`.
#[cfg(feature = "embree")]
fn sphere_and_rays(kind: &str) -> (PathBuf, PathBuf) {
    use std::fmt::Write as _;
    let mesh = lancer::procedural::icosphere(lancer::glam::Vec3::new(0.3, -0.2, 0.1), 1.5, 4);
    let mut obj = String::new();
    for p in mesh.positions() {
        let _ = writeln!(obj, "v {} {} {}", p.x, p.y, p.z);
    }
    for t in mesh.indices() {
        let _ = writeln!(obj, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let obj_path = tmp(&format!("sphere-{kind}.obj"));
    std::fs::write(&obj_path, obj).unwrap();
    let rays = tmp(&format!("sphere.{kind}.rays"));
    let out = lancer(&["gen", obj_path.to_str().unwrap(), kind, "20000", "7", rays.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    (obj_path, rays)
}

#[cfg(feature = "embree")]
fn trace(mesh: &Path, rays: &Path, accel: &str, query: &str) -> (Vec<u8>, serde_json::Value) {
    let stem = rays.file_stem().unwrap().to_string_lossy();
    let out_path = tmp(&format!("{stem}.{accel}.{query}.out"));
    let out = lancer(&[
        "trace",
        mesh.to_str().unwrap(),
        rays.to_str().unwrap(),
        "--out",
        out_path.to_str().unwrap(),
        "--accel",
        accel,
        "--query",
        query,
        "--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    (std::fs::read(out_path).unwrap(), serde_json::from_slice(&out.stdout).unwrap())
}

/// Closest hits: Embree robust and lancer's BVH agree on hit/miss for every ray
/// (no ray of this set is within rounding of an edge: a disagreement is a bug in
/// the FFI, e.g. a wrong struct layout), on the primitive, and on t within 1e-5
/// relative (both tests are watertight single-precision; ray 2499 of the primary
/// set: 1.1e-6).
#[cfg(feature = "embree")]
#[test]
fn embree_and_lancer_agree_on_closest_hits() {
    for kind in ["primary", "random"] {
        let (mesh, rays) = sphere_and_rays(kind);
        let (l, _) = trace(&mesh, &rays, "bvh", "closest");
        let (e, json) = trace(&mesh, &rays, "embree", "closest");
        assert_eq!(json["accel"], "embree");
        let (l, e) = (decode_hits(&l).unwrap(), decode_hits(&e).unwrap());
        assert_eq!(l.len(), 20000);
        let mut hits = 0;
        for (i, (a, b)) in l.iter().zip(&e).enumerate() {
            assert_eq!(a.is_hit(), b.is_hit(), "{kind} ray {i}: lancer {a:?} embree {b:?}");
            if a.is_hit() {
                hits += 1;
                assert_eq!(a.prim, b.prim, "{kind} ray {i}");
                assert!((a.t - b.t).abs() <= 1e-5 * a.t.abs().max(1.0), "{kind} ray {i}: {} vs {}", a.t, b.t);
                // Both take barycentrics from edge functions of vertices relative to
                // the ray origin: cancellation ~ |p - o|² / area (≈ 2e3 here) times
                // 2⁻²⁴ → ~1e-4; ray 2499 of the primary set measured 4.8e-5 (lancer)
                // and 1.2e-4 (Embree) from the f64 value.
                assert!((a.u - b.u).abs() < 1e-3 && (a.v - b.v).abs() < 1e-3, "{kind} ray {i}: {a:?} {b:?}");
            }
        }
        assert!(hits > 1000, "{kind}: the set must exercise hits ({hits})");
    }
}

/// Occlusion: the same answer ray for ray on shadow rays.
#[cfg(feature = "embree")]
#[test]
fn embree_and_lancer_agree_on_occlusion() {
    let (mesh, rays) = sphere_and_rays("shadow");
    let (l, _) = trace(&mesh, &rays, "bvh", "occluded");
    let (e, json) = trace(&mesh, &rays, "embree-fast", "occluded");
    assert_eq!(json["accel"], "embree-fast");
    assert_eq!(l.len(), e.len());
    let differ = l.iter().zip(&e).filter(|(a, b)| a != b).count();
    // embree-fast is Möller–Trumbore: it may leak on an edge, never on many rays.
    assert!(differ <= 2, "{differ} of {} occlusion answers differ", l.len());
    assert!(l.iter().any(|&b| b != 0) && l.contains(&0));
}
