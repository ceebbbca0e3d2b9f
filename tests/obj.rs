//! The OBJ reader: the triangle-numbering contract of design.md, checked against the
//! expected layout of a hand-written fixture and against tobj's triangulation.

use lancer::io::{ObjErrorKind, parse_obj};
use std::path::Path;

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures").join(name)).unwrap()
}

#[test]
fn polygons_fixture_has_the_contract_numbering() {
    let mesh = parse_obj(&fixture("polygons.obj")).unwrap();
    let expected: Vec<[u32; 3]> = vec![
        [0, 1, 2],
        [0, 2, 3], // quad
        [4, 5, 6],
        [4, 6, 7],
        [4, 7, 8], // pentagon
        [9, 10, 11],
        [9, 11, 12],
        [9, 12, 13],
        [9, 13, 14], // hexagon, negative indices
        [0, 1, 3],   // a/b/c triangle
        [0, 1, 2],
        [0, 2, 3], // mixed quad: -15 is vertex 0 of 15
    ];
    assert_eq!(mesh.triangles, expected);
    assert_eq!(mesh.positions.len(), 15);
}

#[test]
fn numbering_matches_tobj_fan_triangulation() {
    // tobj is an independent reader: its models, concatenated in file order, must
    // give the same position triples.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/polygons.obj");
    let opts = tobj::LoadOptions { triangulate: true, single_index: false, ..Default::default() };
    let (models, _) = tobj::load_obj(&path, &opts).unwrap();
    let mesh = parse_obj(&fixture("polygons.obj")).unwrap();
    let ours: Vec<[f32; 9]> = mesh
        .triangles
        .iter()
        .map(|t| {
            let p = t.map(|i| mesh.positions[i as usize]);
            [p[0].x, p[0].y, p[0].z, p[1].x, p[1].y, p[1].z, p[2].x, p[2].y, p[2].z]
        })
        .collect();
    let mut theirs = Vec::new();
    for m in &models {
        let pos = &m.mesh.positions;
        for tri in m.mesh.indices.chunks(3) {
            let mut t = [0.0f32; 9];
            for (k, &i) in tri.iter().enumerate() {
                t[3 * k..3 * k + 3].copy_from_slice(&pos[3 * i as usize..3 * i as usize + 3]);
            }
            theirs.push(t);
        }
    }
    assert_eq!(ours, theirs);
}

#[test]
fn errors_name_the_line() {
    let cases: &[(&str, usize, ObjErrorKind)] = &[
        ("v 0 0 0\nv 1 0 0\nf 1 2 3\n", 3, ObjErrorKind::IndexOutOfRange { index: 3, vertices: 2 }),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", 4, ObjErrorKind::IndexOutOfRange { index: -4, vertices: 3 }),
        ("v 0 0 0\nv nan 0 0\n", 2, ObjErrorKind::NonFinite),
        ("v 0 0 inf\n", 1, ObjErrorKind::NonFinite),
        ("v 0 0\n", 1, ObjErrorKind::TooFewCoordinates),
        ("v 0 zero 0\n", 1, ObjErrorKind::BadNumber),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2\n", 5, ObjErrorKind::TooFewFaceVertices),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4, ObjErrorKind::IndexZero),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 2\n", 4, ObjErrorKind::BadIndex),
    ];
    for (text, line, kind) in cases {
        let e = parse_obj(text.as_bytes()).unwrap_err();
        assert_eq!((e.line, &e.kind), (*line, kind), "{text:?}");
    }
}

#[test]
fn forward_references_resolve_and_comments_are_skipped() {
    let m = parse_obj(b"f 1 2 3 # a face before its vertices\nv 0 0 0\nv 1 0 0 # x\nv 0 1 0\n").unwrap();
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    let e = parse_obj(b"f 1 2 4\nv 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap_err();
    assert_eq!(e.line, 1);
}

/// The real meshes of `../shared/fixtures` (or `$LANCER_MESHES`), when present: our
/// reader and tobj agree on every triangle. Skipped, with a note, on a fresh machine.
#[test]
fn shared_meshes_match_tobj_when_present() {
    let dir = std::env::var_os("LANCER_MESHES")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/fixtures"));
    let Ok(entries) = std::fs::read_dir(&dir) else {
        eprintln!("no shared meshes at {}: skipped", dir.display());
        return;
    };
    let opts = tobj::LoadOptions { triangulate: true, single_index: false, ..Default::default() };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.extension().is_none_or(|e| e != "obj") {
            continue;
        }
        let mesh = parse_obj(&std::fs::read(&path).unwrap()).unwrap();
        let (models, _) = tobj::load_obj(&path, &opts).unwrap();
        let mut k = 0;
        for m in &models {
            for tri in m.mesh.indices.chunks(3) {
                let ours = mesh.triangles[k].map(|i| mesh.positions[i as usize].to_array());
                let theirs = [0, 1, 2].map(|c| {
                    let i = 3 * tri[c] as usize;
                    [m.mesh.positions[i], m.mesh.positions[i + 1], m.mesh.positions[i + 2]]
                });
                assert_eq!(ours, theirs, "{} triangle {k}", path.display());
                k += 1;
            }
        }
        assert_eq!(k, mesh.triangles.len(), "{}", path.display());
    }
}
