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
    /// |cos θ| between the ray and the closest triangle's normal (the smallest over
    /// a patch's faces; 1 without a hit).
    pub cos: f64,
    /// Whether some triangle is certainly hit in the interval (the occlusion
    /// query's answer even when the closest one is too close to call).
    pub any_certain_hit: bool,
}

impl ClosestReference {
    fn new(reference: Reference, prim: Option<u32>, cos: f64) -> ClosestReference {
        ClosestReference { reference, prim, cos, any_certain_hit: false }
    }
}

/// Per-triangle data for fast certain-miss rejection, the mesh's edge adjacency,
/// and the reference query.
#[derive(Clone, Debug)]
pub struct MeshReference {
    tris: Vec<[Vec3; 3]>,
    /// Centroid and radius (f64) of each triangle's bounding sphere.
    spheres: Vec<(DVec3, f64)>,
    /// `across[i][k]`: for the edge of triangle i opposite its vertex k, shared with
    /// exactly one other triangle (by vertex index), that triangle's vertex off the
    /// edge; `None` for a boundary edge (or one of three or more faces).
    across: Vec<[Option<Vec3>; 3]>,
    /// `fans[i][k]`: the triangles around vertex k of triangle i (by vertex index;
    /// empty for a soup, whose every edge is a boundary edge anyway).
    fans: Vec<[Vec<u32>; 3]>,
}

/// f32 unit roundoff 2⁻²⁴.
const U: f64 = 1.0 / (1u64 << 24) as f64;

/// Relative margin by which a line must miss a triangle's bounding sphere for the
/// triangle to be skipped: 10⁻⁴ ≈ 1700u of the distance, far beyond the f32
/// position blur of any engine (a few u·|v − o| per vertex, see [`edge_band`]).
const FAR_MARGIN: f64 = 1e-4;

impl MeshReference {
    /// The reference for a triangle list (triangle i is primitive i, every edge a
    /// boundary edge).
    pub fn new(tris: Vec<[Vec3; 3]>) -> MeshReference {
        let across = std::vec![[None; 3]; tris.len()];
        let fans = std::vec![[Vec::new(), Vec::new(), Vec::new()]; tris.len()];
        Self::with_adjacency(tris, across, fans)
    }

    fn with_adjacency(tris: Vec<[Vec3; 3]>, across: Vec<[Option<Vec3>; 3]>, fans: Vec<[Vec<u32>; 3]>) -> MeshReference {
        let spheres = tris
            .iter()
            .map(|t| {
                let p = t.map(Vec3::as_dvec3);
                let c = (p[0] + p[1] + p[2]) / 3.0;
                let r = p.iter().map(|v| (*v - c).length()).fold(0.0, f64::max);
                (c, r)
            })
            .collect();
        MeshReference { tris, spheres, across, fans }
    }

    /// The reference for a mesh's triangles; an edge shared by exactly two
    /// triangles (by vertex index) is not a boundary edge.
    pub fn from_mesh(mesh: &TriangleMesh) -> MeshReference {
        let mut faces: std::collections::HashMap<[u32; 2], Vec<(u32, usize)>> = std::collections::HashMap::new();
        for (i, t) in mesh.indices().iter().enumerate() {
            for k in 0..3 {
                let (p, q) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                faces.entry([p.min(q), p.max(q)]).or_default().push((i as u32, k));
            }
        }
        let across = mesh
            .indices()
            .iter()
            .enumerate()
            .map(|(i, t)| {
                core::array::from_fn(|k| {
                    let (p, q) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                    match faces[&[p.min(q), p.max(q)]].as_slice() {
                        [(f, kf), (g, kg)] => {
                            let (other, k_other) = if *f as usize == i { (*g, *kg) } else { (*f, *kf) };
                            Some(mesh.triangle(other as usize)[k_other])
                        }
                        _ => None,
                    }
                })
            })
            .collect();
        let mut around: std::collections::HashMap<u32, Vec<u32>> = std::collections::HashMap::new();
        for (i, t) in mesh.indices().iter().enumerate() {
            for &v in t {
                around.entry(v).or_default().push(i as u32);
            }
        }
        let fans = mesh.indices().iter().map(|t| t.map(|v| around[&v].clone())).collect();
        Self::with_adjacency((0..mesh.triangle_count()).map(|i| mesh.triangle(i)).collect(), across, fans)
    }

    /// Whether the line passes within the f32 blur of an *open* edge of triangle
    /// `i`, near the triangle: every edge function at least −band on the inner side
    /// and an open one within ±band ([`edge_band`]). An edge is open when it is a
    /// boundary edge, or a shared edge *folded* as seen along the ray (both faces'
    /// third vertices on the same side of it: a silhouette edge), or one whose
    /// neighbour's third vertex lies within the band of it (a face seen edge-on).
    /// There no f32 routine can be held to hit or miss: even a watertight one
    /// decides by the f32 sign of that edge function, which its rounding can flip.
    /// The same holds within the band of both edges at a vertex whose fan is folded
    /// (a silhouette vertex: the fan's projection does not surround it). A shared
    /// edge that is not folded has no such band: a line near it crosses one of its
    /// two faces, and watertightness is exactly what is scored.
    fn blurred(&self, i: usize, r: &reference::TriangleReference, o: DVec3, d: DVec3) -> bool {
        let v = self.tris[i].map(|v| v.as_dvec3());
        let a = v.map(|v| v - o);
        let band: [f64; 3] = core::array::from_fn(|k| edge_band(a, d, k));
        let s = if r.w[0] + r.w[1] + r.w[2] < 0.0 { -1.0 } else { 1.0 };
        if !(0..3).all(|k| s * r.w[k] > -band[k]) {
            return false;
        }
        let near: [bool; 3] = core::array::from_fn(|k| (s * r.w[k]).abs() <= band[k]);
        // Within the band of both edges at vertex k: near that vertex. A watertight
        // f32 test then decides among its fan, which covers the line's
        // neighbourhood only if the fan is not folded as seen along the ray (every
        // face seen from one side); at a silhouette vertex it may miss them all.
        let folded_vertex = |k: usize| {
            let fan = &self.fans[i][k];
            let side = |f: u32| {
                let [a, b, c] = self.tris[f as usize].map(Vec3::as_dvec3);
                d.dot((b - a).cross(c - a))
            };
            let mine = side(i as u32);
            fan.iter().any(|&f| side(f) * mine <= 0.0)
        };
        if (0..3).any(|k| near[(k + 1) % 3] && near[(k + 2) % 3] && folded_vertex(k)) {
            return true;
        }
        (0..3).any(|k| {
            if !near[k] {
                return false;
            }
            let Some(x) = self.across[i][k] else { return true };
            // The edge functions of the third vertices (vₖ and the neighbour's) for
            // the edge (vᵢ, vⱼ), projected along d.
            let (p, q) = (v[(k + 1) % 3], v[(k + 2) % 3]);
            let side = |x: DVec3| d.dot((q - p).cross(x - p));
            let (mine, theirs) = (side(v[k]), side(x.as_dvec3()));
            mine * theirs >= 0.0 || theirs.abs() <= band[k]
        })
    }

    /// The triangles.
    pub fn triangles(&self) -> &[[Vec3; 3]] {
        &self.tris
    }

    /// Whether the line of `ray` certainly misses triangle `i`'s bounding sphere,
    /// with room for any f32 engine's blur: by [`FAR_MARGIN`] of the distance (the
    /// f64 rounding of the distance, ~4u₆₄·|c − o|, is far below it).
    fn certainly_far(&self, i: usize, o: DVec3, d: DVec3, d_len: f64) -> bool {
        let (c, r) = self.spheres[i];
        let f = c - o;
        let dist = f.cross(d).length() / d_len;
        dist > r * (1.0 + 1e-9) + FAR_MARGIN * (f.length() + r)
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
            return ClosestReference::new(Reference::MISS, None, 1.0);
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
            let tr = reference::triangle(a, b, c, ray);
            let r = tr.reference;
            let blurred = r.verdict != Verdict::TooClose && self.blurred(i, &tr, o, d);
            match r.verdict {
                Verdict::Miss if !blurred => {}
                Verdict::Hit if !blurred => {
                    consider(&mut best, ClosestReference::new(r, Some(i as u32), cos_to(self.tris[i], d)));
                }
                _ => undecided.push(plane_t(self.tris[i], o, d)),
            }
        }
        if let Some(p) = patch {
            let tris: Vec<[Vec3; 3]> = p.faces.iter().map(|&f| self.tris[f as usize]).collect();
            let r = reference::triangle_patch(&tris, &p.interior, ray);
            let cos = tris.iter().map(|t| cos_to(*t, d)).fold(1.0, f64::min);
            match r.verdict {
                Verdict::Miss => {}
                Verdict::Hit => {
                    consider(&mut best, ClosestReference::new(r, None, cos));
                }
                Verdict::TooClose => {
                    undecided.extend(tris.iter().map(|t| plane_t(*t, o, d)));
                }
            }
        }
        let (t_min, t_max) = (ray.t_min as f64, ray.t_max as f64);
        // An undecided plane clearly outside the interval cannot matter.
        let slack = |t: f64| 1e-9 * t.abs();
        let relevant = |t: f64| !t.is_finite() || (t > t_min - slack(t) && t < t_max + slack(t));
        let too_close = ClosestReference {
            any_certain_hit: best.is_some(),
            ..ClosestReference::new(Reference::TOO_CLOSE, None, 1.0)
        };
        match best {
            None if undecided.iter().any(|&t| relevant(t)) => too_close,
            None => ClosestReference::new(Reference::MISS, None, 1.0),
            Some(mut b) => {
                let t = b.reference.t;
                let before = |u: f64| relevant(u) && !(u >= t - slack(t));
                if undecided.iter().any(|&u| before(u)) {
                    return too_close;
                }
                b.any_certain_hit = true;
                b
            }
        }
    }
}

/// The f32 blur of the edge function w_k = d·((vᵢ − o) × (vⱼ − o)) of the edge
/// (vᵢ, vⱼ) opposite vₖ, given aᵢ = vᵢ − o (a⊥: the part of a across d):
/// u·|d|·(32·(|aᵢ||aⱼ⊥| + |aⱼ||aᵢ⊥|) + 4·(|aᵢ| + |aⱼ|)·|vᵢ − vⱼ|).
///
/// Why: w_k = |d|·(aᵢ⊥ × aⱼ⊥)·d̂ depends on the vertices only across the ray, so
/// moving aᵢ by δᵢ moves it by ≤ |d|·(|δᵢ||aⱼ⊥| + |δⱼ||aᵢ⊥|). An f32 routine forms
/// vᵢ − o (off by u|aᵢ|); the watertight test (Woop et al. 2013) then shears it
/// (factors ≤ 1: ≤ 7u|aᵢ| per sheared coordinate, √3|a⊥| the sheared size) and
/// rounds e = cₓb_y − c_yb_x three times: |δw| ≤ 27u·|d|·(|aᵢ||aⱼ⊥| + |aⱼ||aᵢ⊥|)
/// to first order — as if each vertex moved by 27u of its distance. Plücker forms
/// (Embree's robust mode) and Möller–Trumbore also round cross products of an
/// edge with a vertex, a few u·|d|·(|aᵢ| + |aⱼ|)·|vᵢ − vⱼ| more (the second term;
/// it matters only for edges nearly along the ray). In distance across the ray
/// this is ≈ 40u·|a| for a line near an edge: a few tens of f32 ulps of the
/// vertices' distance, and ≥ 10⁵ times the f64 reference's own bound (16u₆₄·
/// |d||aᵢ||aⱼ|) at the suites' distances, so it is the f32 blur that it marks.
fn edge_band(a: [DVec3; 3], d: DVec3, k: usize) -> f64 {
    let d_len = d.length();
    let dn = d / d_len;
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    let perp = |v: DVec3| (v - dn * v.dot(dn)).length();
    let (li, lj) = (a[i].length(), a[j].length());
    U * d_len * (32.0 * (li * perp(a[j]) + lj * perp(a[i])) + 4.0 * (li + lj) * (a[i] - a[j]).length())
}

/// |cos θ| between the ray direction and the triangle's normal (f64; 0 for a
/// zero-area triangle).
fn cos_to(t: [Vec3; 3], d: DVec3) -> f64 {
    let p = t.map(Vec3::as_dvec3);
    let n = (p[1] - p[0]).cross(p[2] - p[0]);
    let den = n.length() * d.length();
    if den > 0.0 { (n.dot(d) / den).abs() } else { 0.0 }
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
                keep.cos = keep.cos.min(other.cos);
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

    #[test]
    fn a_folded_shared_edge_is_blurred_an_unfolded_one_is_not() {
        // Two faces on the edge (0,0,0)–(0,1,0); the ray (along −z) passes 10⁻⁹ to
        // the left of it — certain for the f64 reference, far inside any f32 blur.
        let edge = [Vec3::ZERO, Vec3::Y];
        let ray = Ray::new(Vec3::new(-1e-9, 0.5, 5.0), -Vec3::Z);
        let mesh = |third_b: Vec3| {
            let positions = std::vec![edge[0], edge[1], Vec3::new(1.0, 0.5, 0.1), third_b];
            TriangleMesh::new(positions, std::vec![[0, 1, 2], [1, 0, 3]]).unwrap()
        };
        // Folded (a wedge opening to +x, both third vertices on one side as seen
        // along the ray): a watertight f32 test may hit both faces or neither.
        let folded = MeshReference::from_mesh(&mesh(Vec3::new(1.0, 0.5, -0.1)));
        assert_eq!(folded.closest(&ray, None).reference.verdict, Verdict::TooClose);
        // As a soup (boundary edges) the same.
        let soup = MeshReference::new((0..2).map(|i| mesh(Vec3::new(1.0, 0.5, -0.1)).triangle(i)).collect());
        assert_eq!(soup.closest(&ray, None).reference.verdict, Verdict::TooClose);
        // Unfolded (the second face on the other side): the line crosses it, and
        // a test that misses both faces leaks.
        let flat = MeshReference::from_mesh(&mesh(Vec3::new(-1.0, 0.5, -0.1)));
        let r = flat.closest(&ray, None);
        assert_eq!((r.reference.verdict, r.prim), (Verdict::Hit, Some(1)));
        // Far from the edge (10⁻³ off, beyond the band ≈ 40u·5): decided, folded too.
        let off = Ray::new(Vec3::new(1e-3, 0.5, 5.0), -Vec3::Z);
        assert_eq!(folded.closest(&off, None).reference.verdict, Verdict::Hit);
        let off = Ray::new(Vec3::new(-1e-3, 0.5, 5.0), -Vec3::Z);
        assert_eq!(folded.closest(&off, None).reference.verdict, Verdict::Miss);
    }
}
