//! Target `scene`: the TOML scene loader on arbitrary text.
//!
//! Always: no panic; an error is one line that starts with the file's name (and
//! a line number within the file, when it has one). A loaded scene keeps the
//! `Shape` contract ([`crate::contract`]) for rays aimed at each object from
//! seven directions, and every accelerator answers as the brute-force load.
//!
//! Mesh paths resolve against `fixtures/` (so `octahedron.obj` and
//! `polygons.obj` load); inputs with `/` or `\` are skipped, so the fuzzer never
//! reads files outside the repository.

use crate::contract::{Expect, check_query};
use lancer::accel::AccelKind;
use lancer::glam::Vec3;
use lancer::scene::parse_scene;
use lancer::{Ray, Shape};
use std::path::PathBuf;

/// Where scene files "are": mesh names resolve against the fixtures.
pub fn scene_path() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../fixtures/fuzz-scene.toml"))
}

/// Panics if the scene loader breaks its contract on `data`.
pub fn check(data: &[u8]) {
    let Ok(text) = core::str::from_utf8(data) else { return };
    if text.contains('/') || text.contains('\\') {
        return;
    }
    let path = scene_path();
    let lines = text.split('\n').count();
    let brute = match parse_scene(text, &path, AccelKind::Brute) {
        Err(e) => {
            let shown = e.to_string();
            assert!(!shown.contains('\n'), "a multi-line error: {shown:?}");
            // The scene file, or a mesh file it names (a missing or malformed
            // OBJ is reported against that file and its line, e.g.
            // `fixtures/o0tahedron.obj: No such file or directory`: the file at
            // fault, not the scene).
            let names_a_mesh = e.file.parent() == path.parent()
                && e.file.file_name().and_then(|n| n.to_str()).is_some_and(|n| text.contains(n));
            assert!(
                shown.starts_with(&e.file.display().to_string()) && (e.file == path || names_a_mesh),
                "the error does not name the file: {shown}"
            );
            if e.file == path {
                assert!(e.line.is_none_or(|l| l >= 1 && l <= lines), "line {:?} of {lines}: {shown}", e.line);
            }
            for kind in AccelKind::ALL {
                assert!(parse_scene(text, &path, kind).is_err(), "{} loads what brute refuses", kind.name());
            }
            return;
        }
        Ok(s) => s,
    };
    let rays = rays(&brute);
    for r in &rays {
        check_query(&brute, r, Expect::default(), &text);
    }
    for kind in AccelKind::ALL {
        let scene = parse_scene(text, &path, kind).expect("loads under brute force, so under every accelerator");
        for r in &rays {
            let (w, g) = (brute.intersect(r), check_query(&scene, r, Expect::default(), &text));
            // t bit for bit; the primitive may differ on ties (a ray through a
            // vertex or edge meets several triangles at the same t).
            assert_eq!(w.map(|h| h.t.to_bits()), g.map(|h| h.t.to_bits()), "{} vs brute: {r:?}", kind.name());
        }
    }
}

/// Rays at each object's box centre (or the origin, for unbounded ones) from the
/// six axis directions and a diagonal, three box sizes away.
fn rays(scene: &lancer::scene::Scene) -> Vec<Ray> {
    let dirs = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z, Vec3::new(0.6, -0.48, 0.64)];
    let mut out = Vec::new();
    for o in scene.objects().iter().take(16) {
        let b = o.bounds();
        let (c, size) = if b.is_finite() && !b.is_empty() {
            (b.center(), b.extent().max_element().max(1e-30))
        } else {
            (Vec3::ZERO, 1.0)
        };
        for d in dirs {
            let from = c + d * 3.0 * size;
            out.push(Ray::new(from, c - from));
        }
    }
    out
}
