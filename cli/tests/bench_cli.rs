//! `lancer bench`: one cell per engine × mesh × ray kind, the same hit counts from
//! every accelerator on the same rays, and the Markdown / SVG outputs.

mod common;

use std::path::Path;
use std::process::Command;

#[test]
fn every_accelerator_answers_the_same_rays_alike() {
    let dir = common::scratch_dir("bench-test");
    let mesh = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/octahedron.obj");
    let (md, svg) = (dir.join("t.md"), dir.join("t.svg"));
    let out = Command::new(env!("CARGO_BIN_EXE_lancer"))
        .args(["bench", mesh.to_str().unwrap(), "--accel", "brute,bvh,bvh2", "--n", "300", "--repeat", "1", "--json"])
        .args(["--md", md.to_str().unwrap(), "--svg", svg.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let cells: Vec<serde_json::Value> =
        String::from_utf8_lossy(&out.stdout).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(cells.len(), 3 * 3, "3 accelerators × 3 ray kinds");
    for kind in ["primary", "diffuse", "shadow"] {
        let hits: Vec<u64> = cells.iter().filter(|c| c["rays"] == kind).map(|c| c["hits"].as_u64().unwrap()).collect();
        assert_eq!(hits.len(), 3);
        assert!(hits.iter().all(|&h| h == hits[0]), "{kind}: {hits:?}");
        match kind {
            "primary" => assert!(hits[0] > 0, "the camera rays must hit the mesh"),
            // Bounces leave a convex body: a hit would be a self-intersection.
            "diffuse" => assert_eq!(hits[0], 0, "diffuse rays re-hit the convex octahedron"),
            _ => {}
        }
    }
    for c in &cells {
        assert!(c["mrays_per_s"].as_f64().unwrap() > 0.0);
        assert!(c["vs_embree"].is_null(), "no embree cell in this run");
    }
    let md = std::fs::read_to_string(md).unwrap();
    assert_eq!(md.lines().count(), 2 + 9, "{md}");
    assert!(md.starts_with("| mesh | tris | accel |"));
    assert!(std::fs::read_to_string(svg).unwrap().starts_with("<svg"));
}
