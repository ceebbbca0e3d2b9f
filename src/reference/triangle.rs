//! The triangle's reference: signed volumes (Plücker edge tests) and the plane's
//! t in f64 with running error bounds; and the union of a patch of triangles
//! sharing edges, which decides *leaks*.

use super::{Reference, U64, Verdict};
use crate::Ray;
use glam::{DVec3, Vec3};

/// The reference for one ray and one triangle (v0, v1, v2), both faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleReference {
    /// Hit / miss / too close, with the first t in the ray's interval.
    pub reference: Reference,
    /// The edge functions w_k = d · ((v_i − o) × (v_j − o)) of the edge opposite
    /// v_k, (i, j) = (1, 2), (2, 0), (0, 1): the line passes inside iff all three
    /// have one sign, and the barycentric of v_k is w_k / Σw.
    pub w: [f64; 3],
    /// Bounds on |w_k − exact|: 16u₆₄·|d|·|v_i − o|·|v_j − o|.
    pub w_err: [f64; 3],
}

impl TriangleReference {
    /// The barycentrics (u, v) of v1 and v2 at the line's crossing of the plane.
    pub fn barycentrics(&self) -> (f64, f64) {
        let sum = self.w[0] + self.w[1] + self.w[2];
        (self.w[1] / sum, self.w[2] / sum)
    }

    /// The sign of edge function `k` if it is certain: `Some(1)`, `Some(-1)`, or
    /// `None` when |w_k| is within its bound.
    pub fn edge_sign(&self, k: usize) -> Option<i8> {
        if self.w[k] > self.w_err[k] {
            Some(1)
        } else if self.w[k] < -self.w_err[k] {
            Some(-1)
        } else {
            None
        }
    }
}

/// The reference closest hit of `ray` with the triangle, from the f32 inputs.
///
/// Error bounds (first order, constants rounded up): each vᵢ − o is within
/// u₆₄|vᵢ − o|; a cross product of two of them within 5.5u₆₄·|vᵢ − o||vⱼ − o|
/// (their rounding and its own), a dot product with d adds 3u₆₄ of the same: w_k
/// within 9u₆₄·|d||vᵢ − o||vⱼ − o|, used as 16u₆₄. The line is decided inside
/// when all three w have one certain sign, outside when two have certain opposite
/// signs, and too close to call otherwise (within the bound of an edge or a
/// vertex, or a ray in the plane). t = n·(v₀ − o) / (n·d), n = (v₁ − v₀) × (v₂ − v₀),
/// with its running bound doubled.
///
/// ```
/// use lancer::reference::{Verdict, triangle};
/// use lancer::{Ray, glam::Vec3};
/// let r = triangle(Vec3::ZERO, Vec3::X, Vec3::Y, &Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z));
/// assert_eq!((r.reference.verdict, r.reference.t, r.barycentrics()), (Verdict::Hit, 1.0, (0.25, 0.25)));
/// // Exactly through an edge: too close to call.
/// let r = triangle(Vec3::ZERO, Vec3::X, Vec3::Y, &Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z));
/// assert_eq!(r.reference.verdict, Verdict::TooClose);
/// ```
pub fn triangle(v0: Vec3, v1: Vec3, v2: Vec3, ray: &Ray) -> TriangleReference {
    let invalid = TriangleReference { reference: Reference::MISS, w: [0.0; 3], w_err: [0.0; 3] };
    if !(ray.is_valid() && v0.is_finite() && v1.is_finite() && v2.is_finite()) {
        return invalid;
    }
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let p = [v0, v1, v2].map(|v| v.as_dvec3());
    let a = p.map(|v| v - o);
    let a_len = a.map(DVec3::length);
    let d_len = d.length();
    let edge = |i: usize, j: usize| (d.dot(a[i].cross(a[j])), 16.0 * U64 * d_len * a_len[i] * a_len[j]);
    let (w0, e0) = edge(1, 2);
    let (w1, e1) = edge(2, 0);
    let (w2, e2) = edge(0, 1);
    let tri = TriangleReference { reference: Reference::MISS, w: [w0, w1, w2], w_err: [e0, e1, e2] };
    let signs = [0, 1, 2].map(|k| tri.edge_sign(k));
    let pos = signs.contains(&Some(1));
    let neg = signs.contains(&Some(-1));
    if pos && neg {
        return tri;
    }
    if signs.contains(&None) {
        return TriangleReference { reference: Reference::TOO_CLOSE, ..tri };
    }
    TriangleReference { reference: plane_t(&p, &a[0], d, ray), ..tri }
}

/// The first (only) root of the triangle's plane in the ray's interval.
fn plane_t(p: &[DVec3; 3], a0: &DVec3, d: DVec3, ray: &Ray) -> Reference {
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let n = e1.cross(e2);
    let scale = e1.length() * e2.length();
    let num = n.dot(*a0);
    let den = n.dot(d);
    if den == 0.0 {
        return Reference::TOO_CLOSE;
    }
    let num_err = 9.5 * U64 * scale * a0.length();
    let den_err = 8.5 * U64 * scale * d.length();
    let t = num / den;
    let t_err = 2.0 * (num_err / den.abs() + t.abs() * (den_err / den.abs() + U64));
    Reference::first_in_interval(&[(t, t_err)], ray.t_min as f64, ray.t_max as f64)
}

/// The reference closest hit of `ray` with the *union* of a patch of triangles
/// (a mesh piece that is a topological disc, e.g. two triangles sharing an edge,
/// or the closed fan around a vertex), where `interior[i][k]` says that the edge
/// of triangle `i` opposite its vertex `k` is shared with another triangle of the
/// patch.
///
/// A ray within the reference's bound of a shared edge (or vertex) cannot be
/// decided for either triangle alone, but it certainly crosses the union when it
/// is certainly inside every *boundary* edge of one of them: that is what makes a
/// leak — a kernel reporting none of the triangles — certain. Such a hit has
/// t_err = +∞ (its t is not scored: which triangle's plane is unknown). A ray
/// within the bound of a boundary edge is too close to call.
///
/// ```
/// use lancer::reference::{Verdict, triangle_patch};
/// use lancer::{Ray, glam::Vec3};
/// // Two triangles sharing the diagonal (0,0)–(1,1) of the unit square.
/// let (a, b, c, d) = (Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y);
/// let patch = [[a, b, c], [a, c, d]];
/// let interior = [[false, true, false], [false, false, true]];
/// let ray = Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z); // exactly on the diagonal
/// assert_eq!(triangle_patch(&patch, &interior, &ray).verdict, Verdict::Hit);
/// ```
pub fn triangle_patch(tris: &[[Vec3; 3]], interior: &[[bool; 3]], ray: &Ray) -> Reference {
    let mut best: Option<Reference> = None;
    for (tri, inner) in tris.iter().zip(interior) {
        let r = triangle(tri[0], tri[1], tri[2], ray);
        let candidate = match r.reference.verdict {
            Verdict::Hit => r.reference,
            Verdict::Miss => continue,
            Verdict::TooClose => {
                // Undecided only on shared edges, certainly inside the others
                // (all certain signs agree)?
                let signs = [0, 1, 2].map(|k| r.edge_sign(k));
                let certain: [i8; 3] = signs.map(|s| s.unwrap_or(0));
                let same_side = !(certain.contains(&1) && certain.contains(&-1));
                let only_shared_undecided = (0..3).all(|k| signs[k].is_some() || inner[k]);
                let some_certain = certain.iter().any(|&s| s != 0);
                if !(same_side && only_shared_undecided && some_certain) {
                    return Reference::TOO_CLOSE;
                }
                let p = [tri[0], tri[1], tri[2]].map(|v| v.as_dvec3());
                let plane = plane_t(&p, &(p[0] - ray.origin.as_dvec3()), ray.dir.as_dvec3(), ray);
                match plane.verdict {
                    Verdict::Hit => Reference { t_err: f64::INFINITY, ..plane },
                    Verdict::Miss => continue,
                    Verdict::TooClose => return Reference::TOO_CLOSE,
                }
            }
        };
        best = Some(match best {
            Some(b) if b.t <= candidate.t => {
                if candidate.t_err.is_infinite() && candidate.t - b.t <= b.t_err {
                    Reference { t_err: f64::INFINITY, ..b }
                } else {
                    b
                }
            }
            _ => candidate,
        });
    }
    best.unwrap_or(Reference::MISS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signs_barycentrics_and_t() {
        let (a, b, c) = (Vec3::new(1.0, 0.0, -2.0), Vec3::new(3.0, 0.0, -2.0), Vec3::new(1.0, 4.0, -2.0));
        let ray = Ray::new(Vec3::new(1.5, 1.0, 2.0), Vec3::new(0.0, 0.0, -2.0));
        let r = triangle(a, b, c, &ray);
        assert_eq!(r.reference.verdict, Verdict::Hit);
        assert_eq!(r.reference.t, 2.0);
        assert_eq!(r.barycentrics(), (0.25, 0.25));
        // Back face, and a clear miss.
        assert_eq!(triangle(a, c, b, &ray).reference.verdict, Verdict::Hit);
        let miss = Ray::new(Vec3::new(2.5, 2.5, 2.0), -Vec3::Z);
        assert_eq!(triangle(a, b, c, &miss).reference.verdict, Verdict::Miss);
        // Interval: hit at t = 2 excluded by t_max = 2 (within the bound): too close.
        assert_eq!(triangle(a, b, c, &Ray { t_max: 2.0, ..ray }).reference.verdict, Verdict::TooClose);
        assert_eq!(triangle(a, b, c, &Ray { t_max: 1.0, ..ray }).reference.verdict, Verdict::Miss);
    }

    #[test]
    fn a_vertex_of_a_closed_fan_is_a_certain_hit() {
        use alloc::vec::Vec;
        // Apex above a square rim: four triangles, each sharing two edges.
        let apex = Vec3::new(0.0, 0.0, 1.0);
        let rim = [Vec3::X, Vec3::Y, -Vec3::X, -Vec3::Y];
        let tris: Vec<[Vec3; 3]> = (0..4).map(|i| [apex, rim[i], rim[(i + 1) % 4]]).collect();
        let interior = [[false, true, true]; 4]; // opposite v1, v2: the edges to the apex
        let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
        let r = triangle_patch(&tris, &interior, &ray);
        assert_eq!(r.verdict, Verdict::Hit);
        assert_eq!(r.t, 4.0);
        assert!(r.t_err.is_infinite());
        // Through a rim vertex (a boundary vertex): too close.
        let r = triangle_patch(&tris, &interior, &Ray::new(Vec3::new(1.0, 0.0, 5.0), -Vec3::Z));
        assert_eq!(r.verdict, Verdict::TooClose);
        // Inside one face: an ordinary hit with a finite bound.
        let r = triangle_patch(&tris, &interior, &Ray::new(Vec3::new(0.3, 0.3, 5.0), -Vec3::Z));
        assert_eq!(r.verdict, Verdict::Hit);
        // The face through the apex, X and Y is x + y + z = 1: z = 0.4, t = 4.6.
        assert!((r.t - 4.6).abs() < 1e-7 && r.t_err < 1e-12, "{r:?}"); // 0.3 in f32
    }
}
