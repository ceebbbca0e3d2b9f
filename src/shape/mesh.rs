//! The indexed triangle mesh with optional per-vertex normals and texture
//! coordinates, interpolated by the hit's barycentrics (Phong shading normals).

use super::Shape;
use super::triangle::{WatertightRay, triangle_normal};
use crate::{Aabb, Hit, Ray};
use alloc::vec::Vec;
use glam::{Vec2, Vec3};

/// Why a mesh was refused at build time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshError {
    /// A triangle names a vertex that does not exist.
    IndexOutOfRange {
        /// The triangle's number.
        triangle: usize,
        /// The offending index.
        index: u32,
    },
    /// A vertex position is NaN or infinite.
    NonFiniteVertex {
        /// The vertex's number.
        vertex: usize,
    },
    /// Per-vertex normals or uvs whose count differs from the positions'.
    AttributeCount {
        /// Expected count (the number of positions).
        expected: usize,
        /// Count given.
        got: usize,
    },
    /// More vertices or triangles than a `u32` id can name.
    TooLarge,
}

impl core::fmt::Display for MeshError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            MeshError::IndexOutOfRange { triangle, index } => {
                write!(f, "triangle {triangle} uses vertex index {index}, which does not exist")
            }
            MeshError::NonFiniteVertex { vertex } => write!(f, "vertex {vertex} is not finite"),
            MeshError::AttributeCount { expected, got } => {
                write!(f, "{got} per-vertex attributes for {expected} vertices")
            }
            MeshError::TooLarge => f.write_str("the mesh has more than 2^32 - 1 vertices or triangles"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for MeshError {}

/// Triangles sharing a vertex array. Triangle `i` is primitive `i`.
///
/// Degenerate (zero-area) triangles are kept, so that ids stay those of the file;
/// the watertight test never reports a hit on one whose sheared edge functions sum
/// to zero.
#[derive(Clone, Debug, PartialEq)]
pub struct TriangleMesh {
    positions: Vec<Vec3>,
    indices: Vec<[u32; 3]>,
    normals: Option<Vec<Vec3>>,
    uvs: Option<Vec<Vec2>>,
    bounds: Aabb,
}

impl TriangleMesh {
    /// A mesh from vertex positions and index triples. Every position must be finite
    /// and every index in range (the build-time half of the input policy).
    ///
    /// ```
    /// use lancer::{Ray, Shape, TriangleMesh, glam::Vec3};
    /// let quad = TriangleMesh::new(
    ///     vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
    ///     vec![[0, 1, 2], [0, 2, 3]],
    /// ).unwrap();
    /// let hit = quad.intersect(&Ray::new(Vec3::new(0.2, 0.7, 1.0), -Vec3::Z)).unwrap();
    /// assert_eq!(hit.prim, 1);
    /// ```
    pub fn new(positions: Vec<Vec3>, indices: Vec<[u32; 3]>) -> Result<TriangleMesh, MeshError> {
        if positions.len() >= u32::MAX as usize || indices.len() >= u32::MAX as usize {
            return Err(MeshError::TooLarge);
        }
        if let Some(vertex) = positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NonFiniteVertex { vertex });
        }
        let n = positions.len() as u32;
        for (triangle, tri) in indices.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i >= n) {
                return Err(MeshError::IndexOutOfRange { triangle, index });
            }
        }
        let bounds = indices.iter().flatten().fold(Aabb::EMPTY, |b, &i| b.grow(positions[i as usize]));
        Ok(TriangleMesh { positions, indices, normals: None, uvs: None, bounds })
    }

    /// Adds per-vertex shading normals (normalised when interpolated).
    pub fn with_normals(mut self, normals: Vec<Vec3>) -> Result<TriangleMesh, MeshError> {
        if normals.len() != self.positions.len() {
            return Err(MeshError::AttributeCount { expected: self.positions.len(), got: normals.len() });
        }
        self.normals = Some(normals);
        Ok(self)
    }

    /// Adds per-vertex texture coordinates.
    pub fn with_uvs(mut self, uvs: Vec<Vec2>) -> Result<TriangleMesh, MeshError> {
        if uvs.len() != self.positions.len() {
            return Err(MeshError::AttributeCount { expected: self.positions.len(), got: uvs.len() });
        }
        self.uvs = Some(uvs);
        Ok(self)
    }

    /// Vertex positions.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Index triples, one per triangle.
    pub fn indices(&self) -> &[[u32; 3]] {
        &self.indices
    }

    /// Per-vertex normals, if any.
    pub fn normals(&self) -> Option<&[Vec3]> {
        self.normals.as_deref()
    }

    /// Per-vertex uvs, if any.
    pub fn uvs(&self) -> Option<&[Vec2]> {
        self.uvs.as_deref()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// The vertices of triangle `i` (panics if out of range, like slice indexing).
    #[inline(always)]
    pub fn triangle(&self, i: usize) -> [Vec3; 3] {
        let [a, b, c] = self.indices[i];
        [self.positions[a as usize], self.positions[b as usize], self.positions[c as usize]]
    }

    /// The unit geometric normal of triangle `i` ((v1−v0)×(v2−v0)).
    pub fn geometric_normal(&self, i: usize, ray_dir: Vec3) -> Vec3 {
        let [a, b, c] = self.triangle(i);
        triangle_normal(a, b, c, ray_dir)
    }

    /// A full hit record for triangle `prim` from its `(t, u, v)`.
    #[inline]
    pub fn hit(&self, prim: u32, (t, u, v): (f32, f32, f32), ray_dir: Vec3) -> Hit {
        Hit { t, prim, u, v, normal: self.geometric_normal(prim as usize, ray_dir) }
    }

    /// The per-vertex uvs interpolated at a hit, if the mesh has uvs.
    pub fn uv_at(&self, hit: &Hit) -> Option<Vec2> {
        let uvs = self.uvs.as_ref()?;
        let [a, b, c] = self.indices[hit.prim as usize];
        Some(uvs[a as usize] * (1.0 - hit.u - hit.v) + uvs[b as usize] * hit.u + uvs[c as usize] * hit.v)
    }
}

impl Shape for TriangleMesh {
    fn spawn_error(&self, p: Vec3, hit: &Hit) -> Option<f32> {
        if hit.prim as usize >= self.triangle_count() {
            return None;
        }
        super::triangle::triangle_spawn_error(self.triangle(hit.prim as usize), p)
    }

    fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Brute force over all triangles, one ray set-up for all of them. The
    /// accelerators of `crate::accel` do the same test with far fewer triangles.
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let mut wray = WatertightRay::new(ray)?;
        let mut best = None;
        for i in 0..self.indices.len() {
            let [a, b, c] = self.triangle(i);
            if let Some(tuv) = wray.intersect(a, b, c) {
                wray.t_max = tuv.0;
                best = Some((i as u32, tuv));
            }
        }
        best.map(|(prim, tuv)| self.hit(prim, tuv, ray.dir))
    }

    fn occluded(&self, ray: &Ray) -> bool {
        let Some(wray) = WatertightRay::new(ray) else { return false };
        (0..self.indices.len()).any(|i| {
            let [a, b, c] = self.triangle(i);
            wray.intersect(a, b, c).is_some()
        })
    }

    /// The vertex normals interpolated by the barycentrics and normalised (Phong);
    /// the geometric normal if the mesh has none or they cancel.
    fn shading_normal(&self, hit: &Hit) -> Vec3 {
        let Some(normals) = &self.normals else { return hit.normal };
        let Some(&[a, b, c]) = self.indices.get(hit.prim as usize) else { return hit.normal };
        // In f64: f32 vertex normals of any magnitude (10⁻³⁰ was fuzzed) square
        // and sum there without underflow, so the result is unit within 2u.
        let (u, v) = (hit.u as f64, hit.v as f64);
        let n = normals[a as usize].as_dvec3() * (1.0 - u - v)
            + normals[b as usize].as_dvec3() * u
            + normals[c as usize].as_dvec3() * v;
        n.try_normalize().map_or(hit.normal, |n| n.as_vec3())
    }

    fn primitive_count(&self) -> u32 {
        self.indices.len() as u32
    }
}
