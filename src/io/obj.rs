//! A Wavefront OBJ reader for the geometry the formats need: `v` and `f` lines.
//!
//! Triangle numbering is fixed by design.md and must match every outside engine:
//! triangles in file order, polygons fan-triangulated (v0, vi, vi+1), all objects
//! and groups concatenated in file order. Face indices may be `a`, `a/b`, `a//c` or
//! `a/b/c`, and negative (relative to the vertices read so far). Every other
//! statement (`vn`, `vt`, `o`, `g`, `usemtl`, ...) is skipped. Errors name the line.

use crate::TriangleMesh;
use alloc::vec::Vec;
use glam::Vec3;

/// The geometry of an OBJ file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjMesh {
    /// Vertex positions in file order.
    pub positions: Vec<Vec3>,
    /// Triangles (0-based vertex indices) in file order after fan triangulation.
    pub triangles: Vec<[u32; 3]>,
}

impl ObjMesh {
    /// The mesh for the kernel (cannot fail: the reader already checked indices and
    /// coordinates).
    pub fn into_mesh(self) -> TriangleMesh {
        TriangleMesh::new(self.positions, self.triangles).expect("OBJ reader validated the mesh")
    }
}

/// What is wrong with an OBJ line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ObjErrorKind {
    /// A coordinate is not a number.
    BadNumber,
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// A `v` line with fewer than three coordinates.
    TooFewCoordinates,
    /// An `f` line with fewer than three vertices.
    TooFewFaceVertices,
    /// A face index that does not parse.
    BadIndex,
    /// Face index 0 (OBJ indices start at 1).
    IndexZero,
    /// A face index past the vertices of the file.
    IndexOutOfRange {
        /// The index as written.
        index: i64,
        /// How many vertices the file has (or had, for a negative index).
        vertices: usize,
    },
    /// More than 2³² − 1 vertices or triangles.
    TooLarge,
    /// A `v` or `f` line that is not UTF-8.
    NotUtf8,
}

/// An OBJ error at a 1-based line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ObjError {
    /// 1-based line number.
    pub line: usize,
    /// What is wrong.
    pub kind: ObjErrorKind,
}

impl core::fmt::Display for ObjError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "line {}: {}", self.line, self.kind)
    }
}

impl core::fmt::Display for ObjErrorKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ObjErrorKind::BadNumber => f.write_str("a vertex coordinate is not a number"),
            ObjErrorKind::NonFinite => f.write_str("a vertex coordinate is NaN or infinite"),
            ObjErrorKind::TooFewCoordinates => f.write_str("a vertex needs 3 coordinates"),
            ObjErrorKind::TooFewFaceVertices => f.write_str("a face needs at least 3 vertices"),
            ObjErrorKind::BadIndex => f.write_str("a face index is not an integer"),
            ObjErrorKind::IndexZero => f.write_str("face index 0 (OBJ indices start at 1)"),
            ObjErrorKind::IndexOutOfRange { index, vertices } => {
                write!(f, "face index {index} is out of range ({vertices} vertices)")
            }
            ObjErrorKind::TooLarge => f.write_str("more than 2^32 - 1 vertices or triangles"),
            ObjErrorKind::NotUtf8 => f.write_str("not UTF-8"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ObjError {}

/// Parses the geometry of an OBJ file.
///
/// ```
/// use lancer::io::parse_obj;
/// let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf -4/1 -3//2 -2/1/2\n";
/// let mesh = parse_obj(obj).unwrap();
/// assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
/// assert_eq!(parse_obj(b"v 0 0 0\nf 1 2 3\n").unwrap_err().line, 2);
/// ```
pub fn parse_obj(bytes: &[u8]) -> Result<ObjMesh, ObjError> {
    let mut mesh = ObjMesh::default();
    // Positive indices may point forward; they are checked once all vertices are
    // known, against the line of the face that used them.
    let mut max_positive: Vec<(usize, i64)> = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    for (n, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = n + 1;
        let err = |kind| ObjError { line, kind };
        let trimmed = trim_ascii(raw);
        let is_v = trimmed.len() > 1 && trimmed[0] == b'v' && trimmed[1].is_ascii_whitespace();
        let is_f = trimmed.len() > 1 && trimmed[0] == b'f' && trimmed[1].is_ascii_whitespace();
        if !is_v && !is_f {
            continue;
        }
        let text = core::str::from_utf8(&trimmed[2..]).map_err(|_| err(ObjErrorKind::NotUtf8))?;
        let text = text.split('#').next().unwrap_or("");
        if is_v {
            let mut c = [0.0f32; 3];
            let mut it = text.split_ascii_whitespace();
            for x in &mut c {
                let s = it.next().ok_or(err(ObjErrorKind::TooFewCoordinates))?;
                *x = s.parse::<f32>().map_err(|_| err(ObjErrorKind::BadNumber))?;
                if !x.is_finite() {
                    return Err(err(ObjErrorKind::NonFinite));
                }
            }
            if mesh.positions.len() >= u32::MAX as usize - 1 {
                return Err(err(ObjErrorKind::TooLarge));
            }
            mesh.positions.push(Vec3::from(c));
        } else {
            corners.clear();
            let mut max_index = 0i64;
            for word in text.split_ascii_whitespace() {
                let index_text = word.split('/').next().unwrap_or("");
                let index: i64 = index_text.parse().map_err(|_| err(ObjErrorKind::BadIndex))?;
                let nv = mesh.positions.len() as i64;
                let resolved = match index {
                    0 => return Err(err(ObjErrorKind::IndexZero)),
                    i if i < 0 => {
                        if -i > nv {
                            return Err(err(ObjErrorKind::IndexOutOfRange { index, vertices: nv as usize }));
                        }
                        nv + i
                    }
                    i => {
                        if i > u32::MAX as i64 - 1 {
                            return Err(err(ObjErrorKind::IndexOutOfRange { index, vertices: nv as usize }));
                        }
                        max_index = max_index.max(i);
                        i - 1
                    }
                };
                corners.push(resolved as u32);
            }
            if corners.len() < 3 {
                return Err(err(ObjErrorKind::TooFewFaceVertices));
            }
            if max_index > mesh.positions.len() as i64 {
                max_positive.push((line, max_index));
            }
            for k in 1..corners.len() - 1 {
                mesh.triangles.push([corners[0], corners[k], corners[k + 1]]);
            }
            if mesh.triangles.len() >= u32::MAX as usize {
                return Err(err(ObjErrorKind::TooLarge));
            }
        }
    }
    let nv = mesh.positions.len();
    if let Some(&(line, index)) = max_positive.iter().find(|&&(_, i)| i > nv as i64) {
        return Err(ObjError { line, kind: ObjErrorKind::IndexOutOfRange { index, vertices: nv } });
    }
    Ok(mesh)
}

fn trim_ascii(s: &[u8]) -> &[u8] {
    let start = s.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(s.len());
    let end = s.iter().rposition(|b| !b.is_ascii_whitespace()).map_or(start, |e| e + 1);
    &s[start..end]
}
