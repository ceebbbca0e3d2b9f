//! `lancer compare`: rays where answer files disagree are found and each file's
//! wrong answers there are named by the f64 reference; bad input exits 2.

mod common;

use lancer::Ray;
use lancer::glam::Vec3;
use lancer::io::{HitRecord, encode_hits, encode_occlusion, encode_rays};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lancer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lancer")).args(args).output().expect("run lancer")
}

fn dir(name: &str) -> PathBuf {
    common::scratch_dir(&format!("compare-{name}"))
}

fn hit(t: f32, prim: u32) -> HitRecord {
    HitRecord { t, prim, u: 0.25, v: 0.25 }
}

/// The unit square at z = 0 as two triangles (0: below the diagonal y = x, 1:
/// above), and five rays straight down from z = 2 (t = 2 at the square): inside
/// triangle 0, beside the square, inside triangle 1, inside 0 again, inside 1.
fn scene(d: &Path) -> (String, String) {
    let mesh = d.join("square.obj");
    std::fs::write(&mesh, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n").unwrap();
    let down = |x: f32, y: f32| Ray::new(Vec3::new(x, y, 2.0), -Vec3::Z);
    let rays = [down(0.7, 0.2), down(3.0, 3.0), down(0.2, 0.7), down(0.8, 0.1), down(0.1, 0.9)];
    let ray_path = d.join("square.rays");
    std::fs::write(&ray_path, encode_rays(&rays)).unwrap();
    (mesh.display().to_string(), ray_path.display().to_string())
}

/// Writes `bytes` to `name` in `d`; its path, as an argument.
fn file(d: &Path, name: &str, bytes: &[u8]) -> String {
    let p = d.join(name);
    std::fs::write(&p, bytes).unwrap();
    p.display().to_string()
}

/// The right answers to the rays of [`scene`].
fn right() -> [HitRecord; 5] {
    [hit(2.0, 0), HitRecord::MISS, hit(2.0, 1), hit(2.0, 0), hit(2.0, 1)]
}

/// Wrong ones: a false hit beside the square, a false miss, a t 10% short; the
/// last ray agrees in t on the wrong triangle (an equal-t difference, not judged).
fn wrong() -> [HitRecord; 5] {
    [hit(2.0, 0), hit(1.0, 0), HitRecord::MISS, hit(1.8, 0), hit(2.0, 0)]
}

#[test]
fn the_wrong_answers_of_each_file_are_named() {
    let d = dir("closest");
    let (mesh, rays) = scene(&d);
    let (a, b) = (file(&d, "right.hits", &encode_hits(&right())), file(&d, "wrong.hits", &encode_hits(&wrong())));
    let out = lancer(&["compare", &mesh, &rays, &format!("good={a}"), &b, "--json"]);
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
    let out = lancer(&["compare", &mesh, &rays, &a, &b, "--list", "3"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("disagree on 3: 2 hit against miss, 1 t beyond 1e-4 relative"), "{text}");
    assert!(text.contains("| wrong.hits | 3 | 0 | 1 | 1 | 1 |"), "{text}");
    assert!(text.contains("ray 1: reference Miss"), "{text}");
}

#[test]
fn occlusion_files_are_compared_and_judged() {
    let d = dir("occluded");
    let (mesh, rays) = scene(&d);
    let a = file(&d, "a.occ", &encode_occlusion(&[true, false, true, true, true]));
    let b = file(&d, "b.occ", &encode_occlusion(&[true, true, false, true, true]));
    let out = lancer(&["compare", &mesh, &rays, &a, &b, "--query", "occluded", "--json"]);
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
    let a = file(&d, "a.hits", &encode_hits(&[HitRecord::MISS; 5]));
    let b = file(&d, "short.hits", &encode_hits(&[HitRecord::MISS; 4]));
    let out = lancer(&["compare", &mesh, &rays, &a, &b]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("short.hits") && err.contains("4 answers for 5 rays"), "{err}");
    let out = lancer(&["compare", &mesh, &rays, &a]);
    assert_eq!(out.status.code(), Some(2), "one file is refused");
}

/// The reviewer's case: a ray through the square's open edge (too close to call
/// for the closest hit) that certainly hits a large triangle below it. For the
/// occlusion query it is decided (occluded), and a "not occluded" is a defect of
/// a scored ray, not one of an unscored ray (which printed 2⁶⁴ − 1 as "right").
#[test]
fn an_occlusion_decided_below_an_undecided_edge_is_scored() {
    let d = dir("edge");
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -5 -5 -1\nv 5 -5 -1\nv 0 5 -1\nf 1 2 3\nf 1 3 4\nf 5 6 7\n";
    let mesh = file(&d, "two.obj", obj.as_bytes());
    let rays = file(&d, "edge.rays", &encode_rays(&[Ray::new(Vec3::new(1.0, 0.5, 2.0), -Vec3::Z)]));
    let (yes, no) = (file(&d, "yes.occ", &encode_occlusion(&[true])), file(&d, "no.occ", &encode_occlusion(&[false])));
    let args = ["compare", &mesh, &rays, &yes, &no, "--query", "occluded"];
    let out = lancer(&[&args[..], &["--json"]].concat());
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((j["judged"].as_u64(), j["too_close"].as_u64()), (Some(1), Some(0)), "{j}");
    assert_eq!((j["engines"][0]["scored"].as_u64(), j["engines"][0]["defects"].as_u64()), (Some(1), Some(0)), "{j}");
    assert_eq!(j["engines"][1]["false_misses"].as_u64(), Some(1), "{j}");
    let text = String::from_utf8_lossy(&lancer(&args).stdout).into_owned();
    assert!(text.contains("| no.occ | 1 | 0 | 0 | 1 |"), "{text}");
}

#[test]
fn a_non_finite_t_disagrees_and_defects_name_the_ray_of_the_file() {
    let d = dir("nan");
    let (mesh, rays) = scene(&d);
    let odd = [hit(2.0, 0), HitRecord::MISS, hit(f32::NAN, 1), hit(2.0, 0), hit(f32::INFINITY, 1)];
    let (a, b) = (file(&d, "right.hits", &encode_hits(&right())), file(&d, "odd=t.hits", &encode_hits(&odd)));
    // An existing file whose name holds `=` is a path, not NAME=PATH.
    let out = lancer(&["compare", &mesh, &rays, &a, &b, "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((j["disagree"].as_u64(), j["hit_miss"].as_u64()), (Some(2), Some(0)), "{j}");
    let odd = &j["engines"][1];
    assert_eq!((odd["engine"].as_str(), odd["wrong_hits"].as_u64()), (Some("odd=t.hits"), Some(2)), "{j}");
    assert_eq!(odd["first_defect_ray"].as_u64(), Some(2), "{j}");
    assert!(odd["first_defect"].as_str().unwrap().contains(": ray 2 "), "{j}");
}

#[test]
fn a_hit_on_a_triangle_the_mesh_does_not_have_is_refused() {
    let d = dir("prim");
    let (mesh, rays) = scene(&d);
    let a = file(&d, "a.hits", &encode_hits(&[HitRecord::MISS; 5]));
    let b = file(
        &d,
        "b.hits",
        &encode_hits(&[HitRecord::MISS, HitRecord::MISS, HitRecord::MISS, hit(2.0, 7), HitRecord::MISS]),
    );
    let out = lancer(&["compare", &mesh, &rays, &a, &b]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("b.hits") && err.contains("ray 3: a hit on triangle 7 of 2"), "{err}");
    // A hit file read as occlusion answers: the length says which it is.
    let out = lancer(&["compare", &mesh, &rays, &a, &b, "--query", "occluded"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("a hit file?"), "{}", String::from_utf8_lossy(&out.stderr));
}

/// With more disagreements than `--judge`, an evenly spaced sample is judged (of
/// rays 1, 2, 3: the middles of two equal runs, rays 1 and 3), not the first ones.
#[test]
fn a_capped_judgement_samples_the_whole_file() {
    let d = dir("judge");
    let (mesh, rays) = scene(&d);
    let (a, b) = (file(&d, "right.hits", &encode_hits(&right())), file(&d, "wrong.hits", &encode_hits(&wrong())));
    let out = lancer(&["compare", &mesh, &rays, &a, &b, "--judge", "2", "--list", "5"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("judged 2 by the f64 reference (evenly spaced; --judge 2)"), "{text}");
    assert!(text.contains("\nray 1:") && text.contains("\nray 3:") && !text.contains("\nray 2:"), "{text}");
}
