//! `lancer` on malformed and hostile files (docs/input-policy.md): every failure is
//! one line on stderr naming the file (and line), exit status 2, never a panic.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lancer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lancer")).args(args).output().expect("run lancer")
}

fn tmp(name: &str) -> PathBuf {
    common::scratch_dir("hostile").join(name)
}

fn fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures").join(name).to_str().unwrap().to_string()
}

/// Asserts one line `lancer: error: FILE[:LINE]: …`, exit status 2, no panic.
fn one_line_error(out: &Output, file: &str, line: Option<usize>) {
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected: {err}");
    assert!(err.starts_with("lancer: error: "), "{err}");
    assert!(err.contains(file), "{err} should name {file}");
    if let Some(l) = line {
        assert!(err.contains(&format!("{file}:{l}:")), "{err} should name line {l}");
    }
}

fn trace(scene: &str, rays: &str) -> Output {
    let out = tmp("out.hits");
    lancer(&["trace", scene, rays, "--out", out.to_str().unwrap()])
}

fn good_rays() -> String {
    let p = tmp("good.rays");
    let rec: Vec<u8> =
        [0.0f32, 0.0, 5.0, 0.0, 0.0, 0.0, -1.0, f32::INFINITY].iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(&p, rec).unwrap();
    p.to_str().unwrap().to_string()
}

fn write(name: &str, bytes: &[u8]) -> String {
    let p = tmp(name);
    std::fs::write(&p, bytes).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn ragged_ray_file() {
    for len in [1usize, 31, 33, 1000] {
        let rays = write(&format!("ragged{len}.rays"), &vec![0xFFu8; len]);
        one_line_error(&trace(&fixture("octahedron.obj"), &rays), &rays, None);
    }
    // NaN-filled records are rays (they miss): accepted.
    let nan = write("nan.rays", &[0xFFu8; 64]);
    assert!(trace(&fixture("octahedron.obj"), &nan).status.success());
}

#[test]
fn malformed_obj_files() {
    let cases: [(&str, &[u8], usize); 7] = [
        ("nan.obj", b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", 2),
        ("inf.obj", b"v 0 0 0\nv 1 0 0\nv 1e39 1 0\nf 1 2 3\n", 3),
        ("word.obj", b"v 0 0 zero\n", 1),
        ("short.obj", b"v 0 0\n", 1),
        ("zero.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4),
        ("range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 99999999999\n", 5),
        ("binary.obj", b"v 0 0 0\nf \xff\xfe\x00 1 2\n", 2),
    ];
    for (name, bytes, line) in cases {
        let obj = write(name, bytes);
        one_line_error(&trace(&obj, &good_rays()), &obj, Some(line));
    }
}

#[test]
fn malformed_scene_files() {
    let cases: [(&str, &str, Option<usize>); 6] = [
        ("syntax.toml", "[[object]\nshape = \"sphere\"\n", Some(1)),
        ("huge.toml", "[[object]]\nshape = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1e300\n", Some(1)),
        ("nan.toml", "[[object]]\nshape = \"sphere\"\ncenter = [nan, 0, 0]\nradius = 1\n", Some(1)),
        (
            "singular.toml",
            "[[object]]\nshape = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\ntransform = { scale = 0 }\n",
            Some(1),
        ),
        ("deep.toml", &format!("a = {}{}\n", "[".repeat(5000), "]".repeat(5000)), None),
        ("missing-mesh.toml", "[[object]]\nshape = \"mesh\"\nfile = \"no-such-mesh.obj\"\n", None),
    ];
    for (name, text, line) in cases {
        let scene = write(name, text.as_bytes());
        let out = trace(&scene, &good_rays());
        let file = if name == "missing-mesh.toml" { "no-such-mesh.obj".to_string() } else { scene };
        one_line_error(&out, &file, line);
    }
    let binary = write("binary.toml", b"\xff\xfe\x00\x01");
    one_line_error(&trace(&binary, &good_rays()), &binary, None);
}

#[test]
fn non_regular_files_are_refused() {
    let dir = tmp("a-directory.obj");
    std::fs::create_dir_all(&dir).unwrap();
    let dir = dir.to_str().unwrap().to_string();
    one_line_error(&trace(&dir, &good_rays()), &dir, None);
    if Path::new("/dev/zero").exists() {
        // Would never end if read: refused from its metadata.
        one_line_error(&trace(&fixture("octahedron.obj"), "/dev/zero"), "/dev/zero", None);
    }
}

/// `lancer render` refuses absurd sizes and sample counts before rendering
/// anything (docs/input-policy.md, hard limits): one line naming the cause,
/// exit status 2, no image written.
#[test]
fn render_limits() {
    let scene = fixture("cornell_box.toml");
    let png = tmp("limits.png");
    let _ = std::fs::remove_file(&png);
    let cases: [(&[&str], &str); 8] = [
        (&["--width", "16385", "--height", "1"], "exceeds the image limits"),
        (&["--width", "16384", "--height", "16384"], "exceeds the image limits"),
        (&["--width", "0", "--height", "8"], "resolution must be at least 1 x 1"),
        (&["--spp", "0"], "samples per pixel must be in 1..=4096"),
        (&["--spp", "4097"], "samples per pixel must be in 1..=4096"),
        (&["--max-depth", "65"], "max depth must be at most 64"),
        (&["--area", "grid", "--area-samples", "65"], "area-light samples must be in 1..=4096"),
        (&["--area", "monte-carlo", "--area-samples", "4097"], "area-light samples must be in 1..=4096"),
    ];
    for (extra, cause) in cases {
        let mut args = vec!["render", scene.as_str(), "--out", png.to_str().unwrap(), "--quiet"];
        args.extend_from_slice(extra);
        let out = lancer(&args);
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(!err.contains("panicked") && err.trim_end().lines().count() == 1, "{extra:?}: {err}");
        assert!(err.starts_with("lancer: error: ") && err.contains(cause), "{extra:?}: {err} should say {cause}");
        assert!(!png.exists(), "{extra:?} wrote an image");
    }
    // The largest accepted sizes are not refused by the limit check itself: a
    // 16384 × 1 strip of a one-sphere scene renders.
    let tiny = write(
        "strip.toml",
        b"[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\nup = [0, 1, 0]\nfov = 40\nwidth = 4\nheight = 4\n\n[[object]]\nshape = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\n",
    );
    let out =
        lancer(&["render", &tiny, "--out", png.to_str().unwrap(), "--quiet", "--width", "16384", "--height", "1"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let _ = std::fs::remove_file(&png);
}

/// A malformed render scene file: one line naming the file and line, exit 2.
#[test]
fn malformed_render_scene() {
    let bad = write("bad-render.toml", b"[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\nfov = \"wide\"\n");
    let png = tmp("bad.png");
    let out = lancer(&["render", &bad, "--out", png.to_str().unwrap(), "--quiet"]);
    one_line_error(&out, &bad, None);
    assert!(!png.exists());
}
