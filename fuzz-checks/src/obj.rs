//! Target `obj`: the OBJ reader on arbitrary bytes.
//!
//! Always: no panic; an error names a line that exists (1 ≤ line ≤ the file's
//! line count) and displays on one line; a parsed mesh has finite positions and
//! in-range indices (so `into_mesh` cannot fail) and as many triangles as the fan
//! triangulation of its faces gives. On files in the subset both readers define
//! the same way (only `v`, `f` with plain backward indices, `o`, `g`, `s`,
//! comments), where tobj also succeeds: the same triangles, position for
//! position, as tobj's models concatenated (design.md's numbering contract).

use lancer::io::parse_obj;

/// Panics if the OBJ reader breaks its contract on `data`.
pub fn check(data: &[u8]) {
    let lines = data.split(|&b| b == b'\n').count();
    match parse_obj(data) {
        Err(e) => {
            assert!(e.line >= 1 && e.line <= lines, "error at line {} of {lines}: {e}", e.line);
            let text = e.to_string();
            assert!(!text.contains('\n'), "a multi-line error: {text:?}");
        }
        Ok(mesh) => {
            let nv = mesh.positions.len();
            assert!(mesh.positions.iter().all(|p| p.is_finite()), "a non-finite position was accepted");
            assert!(mesh.triangles.iter().flatten().all(|&i| (i as usize) < nv), "an index out of range was accepted");
            let faces = fan_triangle_count(data);
            assert_eq!(mesh.triangles.len(), faces, "triangle count differs from the fan triangulation");
            let ours: Vec<[f32; 9]> = mesh
                .triangles
                .iter()
                .map(|t| {
                    let p = t.map(|i| mesh.positions[i as usize]);
                    [p[0].x, p[0].y, p[0].z, p[1].x, p[1].y, p[1].z, p[2].x, p[2].y, p[2].z]
                })
                .collect();
            let _ = mesh.into_mesh();
            if let Some(theirs) = tobj_triangles(data) {
                assert!(
                    ours.len() == theirs.len()
                        && ours.iter().zip(&theirs).all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits)),
                    "numbering differs from tobj: ours {ours:?}, tobj {theirs:?}"
                );
            }
        }
    }
}

/// Σ (k − 2) over the `f` lines with k vertices.
fn fan_triangle_count(data: &[u8]) -> usize {
    data.split(|&b| b == b'\n')
        .filter_map(|l| {
            let l = l.trim_ascii();
            (l.len() > 1 && l[0] == b'f' && l[1].is_ascii_whitespace()).then_some(l)
        })
        .map(|l| {
            let text = core::str::from_utf8(&l[2..]).unwrap_or("");
            text.split('#').next().unwrap_or("").split_ascii_whitespace().count().saturating_sub(2)
        })
        .sum()
}

/// tobj's triangles (positions), when `data` is in the subset both readers
/// define the same way and tobj accepts it.
fn tobj_triangles(data: &[u8]) -> Option<Vec<[f32; 9]>> {
    let text = core::str::from_utf8(data).ok()?;
    let mut vertices = 0i64;
    for line in text.split('\n') {
        let line = line.trim_ascii();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if line.contains('#') || line.contains('\\') || !line.is_ascii() {
            return None;
        }
        let mut words = line.split_ascii_whitespace();
        match words.next()? {
            "v" => {
                let coords: Vec<f32> = words.map(|w| w.parse::<f32>().ok()).collect::<Option<_>>()?;
                if coords.len() != 3 || coords.iter().any(|c| !c.is_finite()) {
                    return None;
                }
                vertices += 1;
            }
            "f" => {
                let idx: Vec<i64> = words.map(|w| w.parse::<i64>().ok()).collect::<Option<_>>()?;
                if idx.len() < 3 || idx.iter().any(|&i| i == 0 || i > vertices || -i > vertices) {
                    return None;
                }
            }
            "o" | "g" | "s" => {}
            _ => return None,
        }
    }
    let opts = tobj::LoadOptions { triangulate: true, single_index: false, ..Default::default() };
    let (models, _) =
        tobj::load_obj_buf(&mut std::io::Cursor::new(data), &opts, |_| Err(tobj::LoadError::OpenFileFailed)).ok()?;
    let mut out = Vec::new();
    for m in &models {
        let pos = &m.mesh.positions;
        for tri in m.mesh.indices.chunks(3) {
            let mut t = [0.0f32; 9];
            for (k, &i) in tri.iter().enumerate() {
                t[3 * k..3 * k + 3].copy_from_slice(pos.get(3 * i as usize..3 * i as usize + 3)?);
            }
            out.push(t);
        }
    }
    Some(out)
}
