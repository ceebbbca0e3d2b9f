//! The f64 reference closest hit of a ray with a whole triangle set: every
//! triangle's [`reference::triangle`] verdict, the union of a [`Patch`] where a ray
//! is aimed at a shared edge or vertex ([`reference::triangle_patch`]: what makes a
//! leak certain), and "too close to call" when an undecided triangle could be the
//! closest.

use crate::reference::{self, Reference, Verdict};
use crate::{Ray, TriangleMesh};
use glam::{DVec3, Vec3};
use std::vec::Vec;

/// Faces of a mesh around a target (the star of an edge or a vertex) and which of
/// their edges are shared inside the patch (`interior[i][k]`: the edge of face
/// `faces[i]` opposite its vertex k), as [`reference::triangle_patch`] takes them.
/// The patch must be a topological disc that the ray crosses transversally (every
/// face seen from the same side): then a line within the reference's bound of an
/// interior edge crosses one of the two faces.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Patch {
    /// Face numbers in the mesh.
    pub faces: Vec<u32>,
    /// Shared-edge flags, one triple per face.
    pub interior: Vec<[bool; 3]>,
}

/// The reference closest hit of one ray with a triangle set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestReference {
    /// Hit (with t and its bound; t_err = +∞ when the hit is certain only for the
    /// union of a patch), miss, or too close to call.
    pub reference: Reference,
    /// The triangle hit, when one triangle is certainly the closest (`None` for a
    /// patch hit or a tie).
    pub prim: Option<u32>,
}

impl ClosestReference {
    const TOO_CLOSE: ClosestReference = ClosestReference { reference: Reference::TOO_CLOSE, prim: None };
}

/// Per-triangle data for fast certain-miss rejection, and the reference query.
#[derive(Clone, Debug)]
pub struct MeshReference {
    tris: Vec<[Vec3; 3]>,
    /// Centroid and radius (f64) of each triangle's bounding sphere.
    spheres: Vec<(DVec3, f64)>,
}

impl MeshReference {
    /// The reference for a triangle list (triangle i is primitive i).
    pub fn new(tris: Vec<[Vec3; 3]>) -> MeshReference {
        let spheres = tris
            .iter()
            .map(|t| {
                let p = t.map(Vec3::as_dvec3);
                let c = (p[0] + p[1] + p[2]) / 3.0;
                let r = p.iter().map(|v| (*v - c).length()).fold(0.0, f64::max);
                (c, r)
            })
            .collect();
        MeshReference { tris, spheres }
    }

    /// The reference for a mesh's triangles.
    pub fn from_mesh(mesh: &TriangleMesh) -> MeshReference {
        MeshReference::new((0..mesh.triangle_count()).map(|i| mesh.triangle(i)).collect())
    }

    /// The triangles.
    pub fn triangles(&self) -> &[[Vec3; 3]] {
        &self.tris
    }

    /// Whether the line of `ray` certainly misses triangle `i`'s bounding sphere
    /// (distance from its centre beyond the radius by far more than the f64
    /// rounding of the distance, ~4u₆₄·|c − o|).
    fn certainly_far(&self, i: usize, o: DVec3, d: DVec3, d_len: f64) -> bool {
        let (c, r) = self.spheres[i];
        let f = c - o;
        let dist = f.cross(d).length() / d_len;
        dist > r * (1.0 + 1e-9) + 1e-12 * f.length()
    }

    /// The reference closest hit of `ray`; `patch` (faces around the ray's target)
    /// is decided as one union ([`reference::triangle_patch`]), every other triangle
    /// alone ([`reference::triangle`]).
    ///
    /// Too close to call when no triangle is certainly hit but some is undecided in
    /// the interval, or when an undecided triangle's plane lies before the closest
    /// certain hit (by more than a relative 10⁻⁹: one at the same t is a tie that
    /// changes neither hit/miss nor t).
    pub fn closest(&self, ray: &Ray, patch: Option<&Patch>) -> ClosestReference {
        if !ray.is_valid() {
            return ClosestReference { reference: Reference::MISS, prim: None };
        }
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let d_len = d.length();
        let mut best: Option<ClosestReference> = None;
        // Planes' t of undecided triangles (−∞ when the ray lies in the plane).
        let mut undecided: Vec<f64> = Vec::new();
        let in_patch = |i: usize| patch.is_some_and(|p| p.faces.contains(&(i as u32)));
        for i in 0..self.tris.len() {
            if in_patch(i) || self.certainly_far(i, o, d, d_len) {
                continue;
            }
            let [a, b, c] = self.tris[i];
            let r = reference::triangle(a, b, c, ray).reference;
            match r.verdict {
                Verdict::Miss => {}
                Verdict::Hit => consider(&mut best, ClosestReference { reference: r, prim: Some(i as u32) }),
                Verdict::TooClose => undecided.push(plane_t(self.tris[i], o, d)),
            }
        }
        if let Some(p) = patch {
            let tris: Vec<[Vec3; 3]> = p.faces.iter().map(|&f| self.tris[f as usize]).collect();
            let r = reference::triangle_patch(&tris, &p.interior, ray);
            match r.verdict {
                Verdict::Miss => {}
                Verdict::Hit => consider(&mut best, ClosestReference { reference: r, prim: None }),
                Verdict::TooClose => {
                    undecided.extend(tris.iter().map(|t| plane_t(*t, o, d)));
                }
            }
        }
        let (t_min, t_max) = (ray.t_min as f64, ray.t_max as f64);
        // An undecided plane clearly outside the interval cannot matter.
        let slack = |t: f64| 1e-9 * t.abs();
        let relevant = |t: f64| !t.is_finite() || (t > t_min - slack(t) && t < t_max + slack(t));
        match best {
            None if undecided.iter().any(|&t| relevant(t)) => ClosestReference::TOO_CLOSE,
            None => ClosestReference { reference: Reference::MISS, prim: None },
            Some(b) => {
                let before = |t: f64| relevant(t) && !(t >= b.reference.t - 1e-9 * b.reference.t.abs());
                if undecided.iter().any(|&t| before(t)) { ClosestReference::TOO_CLOSE } else { b }
            }
        }
    }
}

/// Keeps the closer of two certain hits; a tie (within either's bound) keeps the
/// first's t but no longer names one triangle.
fn consider(best: &mut Option<ClosestReference>, c: ClosestReference) {
    *best = Some(match *best {
        None => c,
        Some(b) => {
            let tie = (b.reference.t - c.reference.t).abs()
                <= (b.reference.t_err.min(1e300) + c.reference.t_err.min(1e300)).max(1e-9 * b.reference.t.abs());
            let (mut keep, other) = if c.reference.t < b.reference.t { (c, b) } else { (b, c) };
            if tie {
                keep.prim = None;
                keep.reference.t_err = keep.reference.t_err.max(other.reference.t_err);
            }
            keep
        }
    });
}

/// The t of the triangle's plane along the ray in f64 (−∞ for a ray parallel to
/// it: undecided anywhere).
fn plane_t(t: [Vec3; 3], o: DVec3, d: DVec3) -> f64 {
    let p = t.map(Vec3::as_dvec3);
    let n = (p[1] - p[0]).cross(p[2] - p[0]);
    let den = n.dot(d);
    if den == 0.0 { f64::NEG_INFINITY } else { n.dot(p[0] - o) / den }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_of_two_parallel_triangles_and_a_tie() {
        let tri = |z: f32| [Vec3::new(-1.0, -1.0, z), Vec3::new(2.0, -1.0, z), Vec3::new(-1.0, 2.0, z)];
        let m = MeshReference::new(std::vec![tri(-3.0), tri(-1.0), tri(-1.0)]);
        let ray = Ray::new(Vec3::new(0.1, 0.2, 1.0), -Vec3::Z);
        let r = m.closest(&ray, None);
        assert_eq!((r.reference.verdict, r.reference.t, r.prim), (Verdict::Hit, 2.0, None)); // 1 and 2 tie
        let m = MeshReference::new(std::vec![tri(-3.0), tri(-1.0)]);
        assert_eq!(m.closest(&ray, None).prim, Some(1));
        // Past t_max: a miss; the near one undecided at an edge: too close.
        assert_eq!(m.closest(&Ray { t_max: 1.5, ..ray }, None).reference.verdict, Verdict::Miss);
        let edge = Ray::new(Vec3::new(0.5, -1.0, 1.0), -Vec3::Z);
        assert_eq!(m.closest(&edge, None).reference.verdict, Verdict::TooClose);
    }
}
