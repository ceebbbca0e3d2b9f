//! `lancer trace`: the file contract and its errors, run as a user would run it.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lancer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lancer")).args(args).output().expect("run lancer")
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures")
}

fn tmp(name: &str) -> PathBuf {
    common::scratch_dir("cli-test").join(name)
}

fn ray_record(o: [f32; 3], t_min: f32, d: [f32; 3], t_max: f32) -> Vec<u8> {
    [o[0], o[1], o[2], t_min, d[0], d[1], d[2], t_max].iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Asserts a failure reported as one line naming `file` (and `line:` if given),
/// exit status 2, no panic.
fn assert_one_line_error(out: &Output, file: &str, line: Option<usize>) -> String {
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected: {err}");
    assert!(err.starts_with("lancer: error: "), "{err}");
    assert!(err.contains(file), "{err} should name {file}");
    if let Some(l) = line {
        assert!(err.contains(&format!("{file}:{l}:")), "{err} should name line {l}");
    }
    err
}

#[test]
fn traces_the_octahedron_and_writes_the_formats() {
    let rays = tmp("oct.rays");
    let mut bytes = ray_record([0.0, 0.0, 5.0], 0.0, [0.0, 0.0, -1.0], f32::INFINITY); // hits the +z vertex
    bytes.extend(ray_record([0.1, 0.1, 5.0], 0.0, [0.0, 0.0, -1.0], 3.0)); // hits face 0 at t = 4.2
    bytes.extend(ray_record([5.0, 5.0, 5.0], 0.0, [1.0, 0.0, 0.0], f32::INFINITY)); // misses
    std::fs::write(&rays, bytes).unwrap();
    let mesh = fixtures().join("octahedron.obj");
    let hits = tmp("oct.hits");
    let out =
        lancer(&["trace", mesh.to_str().unwrap(), rays.to_str().unwrap(), "--out", hits.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys: Vec<&str> = json.as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(keys[..8], ["accel", "query", "primitives", "rays", "hits", "build_ms", "best_trace_s", "mrays_per_s"]);
    assert_eq!(
        (json["primitives"].as_u64(), json["rays"].as_u64(), json["hits"].as_u64()),
        (Some(8), Some(3), Some(1))
    );

    let h = std::fs::read(&hits).unwrap();
    assert_eq!(h.len(), 48);
    let f = |i: usize| f32::from_le_bytes(h[4 * i..4 * i + 4].try_into().unwrap());
    let u = |i: usize| u32::from_le_bytes(h[4 * i..4 * i + 4].try_into().unwrap());
    assert_eq!(f(0), 4.0, "vertex hit at t = 4");
    assert!(u(1) < 8);
    assert_eq!((f(4), u(5)), (f32::INFINITY, u32::MAX), "t_max = 3 excludes the hit");
    assert_eq!((f(8), u(9)), (f32::INFINITY, u32::MAX));

    let occ = tmp("oct.occ");
    let out = lancer(&[
        "trace",
        mesh.to_str().unwrap(),
        rays.to_str().unwrap(),
        "--out",
        occ.to_str().unwrap(),
        "--query",
        "occluded",
    ]);
    assert!(out.status.success());
    assert_eq!(std::fs::read(&occ).unwrap(), vec![1, 0, 0]);
}

#[test]
fn traces_a_scene_file() {
    let rays = tmp("scene.rays");
    std::fs::write(&rays, ray_record([0.0, 1.0, 5.0], 0.0, [0.0, 0.0, -1.0], f32::INFINITY)).unwrap();
    let hits = tmp("scene.hits");
    let scene = fixtures().join("shapes.toml");
    let out =
        lancer(&["trace", scene.to_str().unwrap(), rays.to_str().unwrap(), "--out", hits.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["primitives"].as_u64(), Some(22));
    let h = std::fs::read(&hits).unwrap();
    assert_eq!(f32::from_le_bytes(h[0..4].try_into().unwrap()), 4.0, "the unit sphere at y = 1");
    assert_eq!(u32::from_le_bytes(h[4..8].try_into().unwrap()), 0);
}

/// The implicit shapes of `fixtures/implicit.toml`, each hit by a ray down −z
/// at a point where t is known in closed form (f64, from the fixture's numbers).
#[test]
fn traces_the_implicit_shapes() {
    let ellipsoid_t = 10.0 - 1.0 / (0.25f64 + 0.75 / 0.16).sqrt(); // rotated 30° about y
    // The torus (R = 0.8, r = 0.25) scaled by 1.5 in y, rotated 60° about x, at
    // x = 7: the first sign change of (ρ − R)² + y² − r² along the ray, bisected.
    let torus_t = |x: f64| {
        let (c, s) = (60f64.to_radians().cos(), 60f64.to_radians().sin());
        let g = |t: f64| {
            let (px, py, pz) = (x - 7.0, 0.0, 10.0 - t);
            let (ox, oy, oz) = (px, (c * py + s * pz) / 1.5, -s * py + c * pz);
            ((ox * ox + oz * oz).sqrt() - 0.8).powi(2) + oy * oy - 0.0625
        };
        let mut lo = 0.0;
        while g(lo + 1e-3) > 0.0 {
            lo += 1e-3;
        }
        let mut hi = lo + 1e-3;
        for _ in 0..60 {
            let m = 0.5 * (lo + hi);
            if g(m) > 0.0 { lo = m } else { hi = m }
        }
        lo
    };
    let cases: [([f32; 2], u32, f64, f64); 8] = [
        ([-6.0, 0.0], 0, ellipsoid_t, 1e-5),
        ([-3.5, 0.0], 3, 9.25, 1e-5),                  // the cylinder's cap at y_max
        ([-1.5, 0.0], 6, 8.8, 1e-5),                   // the cone's cap
        ([0.5, 0.0], 7, 10.0 - 0.32f64.sqrt(), 1e-5),  // the bowl's side at y = 0.5
        ([2.5, 0.0], 10, 9.6, 1e-5),                   // the hyperboloid's waist
        ([4.5, -0.2], 11, 10.0 - 0.2f64.sqrt(), 1e-5), // the saddle
        ([7.8, 0.0], 12, torus_t(7.8), 1e-5),          // the tilted torus's tube
        ([7.0, 0.0], u32::MAX, f64::INFINITY, 0.0),    // through its hole
    ];
    let rays = tmp("implicit.rays");
    let bytes: Vec<u8> = cases
        .iter()
        .flat_map(|(xy, ..)| ray_record([xy[0], xy[1], 10.0], 0.0, [0.0, 0.0, -1.0], f32::INFINITY))
        .collect();
    std::fs::write(&rays, bytes).unwrap();
    let hits = tmp("implicit.hits");
    let scene = fixtures().join("implicit.toml");
    let out =
        lancer(&["trace", scene.to_str().unwrap(), rays.to_str().unwrap(), "--out", hits.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((json["primitives"].as_u64(), json["hits"].as_u64()), (Some(13), Some(7)));
    let h = std::fs::read(&hits).unwrap();
    for (i, (xy, prim, t, tol)) in cases.iter().enumerate() {
        let got_t = f32::from_le_bytes(h[16 * i..16 * i + 4].try_into().unwrap()) as f64;
        let got_prim = u32::from_le_bytes(h[16 * i + 4..16 * i + 8].try_into().unwrap());
        assert_eq!(got_prim, *prim, "ray at {xy:?}: t = {got_t}");
        assert!(got_t == *t || (got_t - t).abs() <= *tol, "ray at {xy:?}: t = {got_t}, want {t}");
    }
}

#[test]
fn bad_implicit_parameters_name_file_and_line() {
    let rays = tmp("r4.rays");
    std::fs::write(&rays, ray_record([0.0; 3], 0.0, [0.0, 0.0, 1.0], 1.0)).unwrap();
    let sphere = "[[object]]\nshape = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\n\n";
    for (name, body, needle) in [
        ("fat_torus.toml", "[[object]]\nshape = \"torus\"\nmajor = 1\nminor = 1.5\n", "0 < minor < major"),
        ("no_minor.toml", "[[object]]\nshape = \"torus\"\nmajor = 1\n", "minor"),
        ("short_quadric.toml", "[[object]]\nshape = \"quadric\"\ncoefficients = [1, 2, 3]\n", "length 10"),
        ("three_sheets.toml", "[[object]]\nshape = \"hyperboloid\"\nsheets = 3\na = 1\nc = 1\n", "sheets"),
    ] {
        let scene = tmp(name);
        std::fs::write(&scene, format!("{sphere}{body}")).unwrap();
        let out =
            lancer(&["trace", scene.to_str().unwrap(), rays.to_str().unwrap(), "--out", tmp("o4").to_str().unwrap()]);
        let err = assert_one_line_error(&out, name, Some(6));
        assert!(err.contains(needle), "{err}");
    }
}

#[test]
fn missing_files_are_one_line_errors() {
    let rays = tmp("one.rays");
    std::fs::write(&rays, ray_record([0.0; 3], 0.0, [0.0, 0.0, 1.0], 1.0)).unwrap();
    let mesh = fixtures().join("octahedron.obj");
    let out = lancer(&["trace", "/nonexistent/mesh.obj", rays.to_str().unwrap(), "--out", "/tmp/x"]);
    assert_one_line_error(&out, "/nonexistent/mesh.obj", None);
    let out = lancer(&["trace", mesh.to_str().unwrap(), "/nonexistent/r.rays", "--out", "/tmp/x"]);
    assert_one_line_error(&out, "/nonexistent/r.rays", None);
    let out = lancer(&["trace", mesh.to_str().unwrap(), rays.to_str().unwrap(), "--out", "/nonexistent/dir/out.hits"]);
    assert_one_line_error(&out, "/nonexistent/dir/out.hits", None);
}

#[test]
fn a_ray_file_of_the_wrong_length_is_refused() {
    let rays = tmp("short.rays");
    let mut bytes = ray_record([0.0; 3], 0.0, [0.0, 0.0, 1.0], 1.0);
    bytes.push(0);
    std::fs::write(&rays, bytes).unwrap();
    let mesh = fixtures().join("octahedron.obj");
    let out = lancer(&[
        "trace",
        mesh.to_str().unwrap(),
        rays.to_str().unwrap(),
        "--out",
        tmp("short.hits").to_str().unwrap(),
    ]);
    let err = assert_one_line_error(&out, "short.rays", None);
    assert!(err.contains("multiple of the 32-byte"), "{err}");
}

#[test]
fn bad_meshes_name_file_and_line() {
    let rays = tmp("r.rays");
    std::fs::write(&rays, ray_record([0.0; 3], 0.0, [0.0, 0.0, 1.0], 1.0)).unwrap();
    for (name, text, line) in [
        ("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", 4),
        ("nan.obj", "v 0 0 0\nv NaN 0 0\nv 0 1 0\nf 1 2 3\n", 2),
    ] {
        let mesh = tmp(name);
        std::fs::write(&mesh, text).unwrap();
        let out =
            lancer(&["trace", mesh.to_str().unwrap(), rays.to_str().unwrap(), "--out", tmp("o").to_str().unwrap()]);
        assert_one_line_error(&out, name, Some(line));
    }
}

#[test]
fn bad_scenes_name_file_and_line() {
    let rays = tmp("r2.rays");
    std::fs::write(&rays, ray_record([0.0; 3], 0.0, [0.0, 0.0, 1.0], 1.0)).unwrap();
    for (name, text, line) in [
        ("unknown_key.toml", "[[object]]\nshape = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\ncolour = 3\n", 5),
        ("unknown_shape.toml", "\n[[object]]\nshape = \"cube\"\n", 3),
        ("bad_radius.toml", "[[object]]\nshape = \"sphere\"\ncenter = [0, 0, 0]\nradius = -2\n", 1),
        ("syntax.toml", "[[object]\nshape = 1\n", 1),
    ] {
        let scene = tmp(name);
        std::fs::write(&scene, text).unwrap();
        let out =
            lancer(&["trace", scene.to_str().unwrap(), rays.to_str().unwrap(), "--out", tmp("o2").to_str().unwrap()]);
        assert_one_line_error(&out, name, Some(line));
    }
    // A mesh named by a scene: the error names the mesh file and its line.
    let mesh = tmp("inner_bad.obj");
    std::fs::write(&mesh, "v 0 0 0\nf 1 2 3\n").unwrap();
    let scene = tmp("with_mesh.toml");
    std::fs::write(&scene, "[[object]]\nshape = \"mesh\"\nfile = \"inner_bad.obj\"\n").unwrap();
    let out = lancer(&["trace", scene.to_str().unwrap(), rays.to_str().unwrap(), "--out", tmp("o3").to_str().unwrap()]);
    assert_one_line_error(&out, "inner_bad.obj", Some(2));
}

#[test]
fn usage_errors_exit_2() {
    let out = lancer(&["trace", "only-one-arg"]);
    assert_eq!(out.status.code(), Some(2));
    let out = lancer(&["trace", "a.obj", "b.rays", "--out", "c", "--query", "nearest"]);
    assert_eq!(out.status.code(), Some(2));
}
