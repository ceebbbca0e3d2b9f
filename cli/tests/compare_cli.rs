//! `lancer compare`: rays where answer files disagree are found and each file's
//! wrong answers there are named by the f64 reference; bad input exits 2.

use lancer::Ray;
use lancer::glam::Vec3;
use lancer::io::{HitRecord, encode_hits, encode_occlusion, encode_rays};
use std::path::PathBuf;
use std::process::{Command, Output};

fn lancer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lancer")).args(args).output().expect("run lancer")
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lancer-compare-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn hit(t: f32, prim: u32) -> HitRecord {
    HitRecord { t, prim, u: 0.25, v: 0.25 }
}

/// The unit square at z = 0 as two triangles (0: below the diagonal y = x, 1:
/// above), and five rays straight down from z = 2 (t = 2 at the square): inside
/// triangle 0, beside the square, inside triangle 1, inside 0 again, inside 1.
fn scene(d: &std::path::Path) -> (String, String) {
    let mesh = d.join("square.obj");
    std::fs::write(&mesh, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n").unwrap();
    let down = |x: f32, y: f32| Ray::new(Vec3::new(x, y, 2.0), -Vec3::Z);
    let rays = [down(0.7, 0.2), down(3.0, 3.0), down(0.2, 0.7), down(0.8, 0.1), down(0.1, 0.9)];
    let ray_path = d.join("square.rays");
    std::fs::write(&ray_path, encode_rays(&rays)).unwrap();
    (mesh.display().to_string(), ray_path.display().to_string())
}

#[test]
fn the_wrong_answers_of_each_file_are_named() {
    let d = dir("closest");
    let (mesh, rays) = scene(&d);
    let right = [hit(2.0, 0), HitRecord::MISS, hit(2.0, 1), hit(2.0, 0), hit(2.0, 1)];
    // A false hit beside the square, a false miss, a t 10% short; the last ray
    // agrees in t on the wrong triangle (an equal-t difference, not judged).
    let wrong = [hit(2.0, 0), hit(1.0, 0), HitRecord::MISS, hit(1.8, 0), hit(2.0, 0)];
    let (a, b) = (d.join("right.hits"), d.join("wrong.hits"));
    std::fs::write(&a, encode_hits(&right)).unwrap();
    std::fs::write(&b, encode_hits(&wrong)).unwrap();
    let out = lancer(&["compare", &mesh, &rays, &format!("good={}", a.display()), &b.display().to_string(), "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON line");
    assert_eq!((j["rays"].as_u64(), j["agree"].as_u64(), j["disagree"].as_u64()), (Some(5), Some(2), Some(3)), "{j}");
    assert_eq!((j["hit_miss"].as_u64(), j["same_t_other_prim"].as_u64()), (Some(2), Some(1)), "{j}");
    assert_eq!((j["judged"].as_u64(), j["too_close"].as_u64()), (Some(3), Some(0)), "{j}");
    let good = &j["engines"][0];
    assert_eq!(
        (good["engine"].as_str(), good["scored"].as_u64(), good["defects"].as_u64()),
        (Some("good"), Some(3), Some(0))
    );
    let bad = &j["engines"][1];
    assert_eq!(bad["engine"].as_str(), Some("wrong.hits"));
    let counts = ["false_hits", "false_misses", "wrong_hits"].map(|k| bad[k].as_u64().unwrap());
    assert_eq!(counts, [1, 1, 1], "{bad}");
    // The table form says the same.
    let out = lancer(&["compare", &mesh, &rays, &a.display().to_string(), &b.display().to_string(), "--list", "3"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("disagree on 3: 2 hit against miss, 1 t beyond 1e-4 relative"), "{text}");
    assert!(text.contains("| wrong.hits | 3 | 0 | 1 | 1 | 1 |"), "{text}");
    assert!(text.contains("ray 1: reference Miss"), "{text}");
}

#[test]
fn occlusion_files_are_compared_and_judged() {
    let d = dir("occluded");
    let (mesh, rays) = scene(&d);
    let (a, b) = (d.join("a.occ"), d.join("b.occ"));
    std::fs::write(&a, encode_occlusion(&[true, false, true, true, true])).unwrap();
    std::fs::write(&b, encode_occlusion(&[true, true, false, true, true])).unwrap();
    let out = lancer(&[
        "compare",
        &mesh,
        &rays,
        &a.display().to_string(),
        &b.display().to_string(),
        "--query",
        "occluded",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((j["disagree"].as_u64(), j["judged"].as_u64()), (Some(2), Some(2)), "{j}");
    assert_eq!(j["engines"][0]["defects"].as_u64(), Some(0), "{j}");
    let bad = &j["engines"][1];
    assert_eq!((bad["false_hits"].as_u64(), bad["false_misses"].as_u64()), (Some(1), Some(1)), "{j}");
}

#[test]
fn a_file_of_the_wrong_length_is_named() {
    let d = dir("length");
    let (mesh, rays) = scene(&d);
    let (a, b) = (d.join("a.hits"), d.join("short.hits"));
    std::fs::write(&a, encode_hits(&[HitRecord::MISS; 5])).unwrap();
    std::fs::write(&b, encode_hits(&[HitRecord::MISS; 4])).unwrap();
    let out = lancer(&["compare", &mesh, &rays, &a.display().to_string(), &b.display().to_string()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("short.hits") && err.contains("4 answers for 5 rays"), "{err}");
    let out = lancer(&["compare", &mesh, &rays, &a.display().to_string()]);
    assert_eq!(out.status.code(), Some(2), "one file is refused");
}
