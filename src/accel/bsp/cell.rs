//! A node's cell as a convex polytope (build time only): the root box cut by the
//! planes on the path to the node. Its surface area is what the SAH needs — for
//! convex cells the probability that a ray through the parent also crosses the
//! child is area(child)/area(parent) (Cauchy's formula; MacDonald & Booth 1990).
//!
//! Only the cost estimate uses cells, never the correctness of the tree, so plain
//! f64 arithmetic with a small snapping tolerance is enough here.

use super::classify::SplitPlane;
use crate::Aabb;
use alloc::vec::Vec;
use glam::DVec3;

/// Convex polygonal faces, each a cyclic vertex list (orientation not kept: areas
/// are taken as magnitudes).
#[derive(Clone, Debug, Default)]
pub(super) struct Cell {
    verts: Vec<DVec3>,
    /// (first vertex, count) of each face.
    faces: Vec<(u32, u32)>,
}

impl Cell {
    /// The box as a polytope of six faces.
    pub fn from_box(b: &Aabb) -> Cell {
        let (lo, hi) = (b.min.as_dvec3(), b.max.as_dvec3());
        let c = |i: usize| {
            DVec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        };
        let mut cell = Cell::default();
        for quad in [[0, 2, 6, 4], [1, 3, 7, 5], [0, 1, 5, 4], [2, 3, 7, 6], [0, 1, 3, 2], [4, 5, 7, 6]] {
            cell.push_face(quad.iter().map(|&i| c(i)));
        }
        cell
    }

    fn push_face(&mut self, vs: impl Iterator<Item = DVec3>) {
        let start = self.verts.len();
        self.verts.extend(vs);
        let n = self.verts.len() - start;
        if n >= 3 {
            self.faces.push((start as u32, n as u32));
        } else {
            self.verts.truncate(start);
        }
    }

    fn face(&self, f: usize) -> &[DVec3] {
        let (s, n) = self.faces[f];
        &self.verts[s as usize..(s + n) as usize]
    }

    /// Total surface area (0 for an empty cell).
    pub fn area(&self) -> f64 {
        (0..self.faces.len()).map(|f| polygon_area(self.face(f))).sum()
    }

    /// The parts with n·p ≤ d and n·p ≥ d.
    pub fn split(&self, plane: &SplitPlane) -> [Cell; 2] {
        let n = plane.n.as_dvec3();
        let d = plane.d as f64;
        let scale = self.verts.iter().fold(d.abs(), |m, v| m.max(v.abs().max_element()));
        let eps = scale * 1e-12;
        let s = |p: DVec3| n.dot(p) - d;
        let mut out = [Cell::default(), Cell::default()];
        let mut cap: Vec<DVec3> = Vec::new();
        let mut part: [Vec<DVec3>; 2] = [Vec::new(), Vec::new()];
        for f in 0..self.faces.len() {
            let face = self.face(f);
            part[0].clear();
            part[1].clear();
            for i in 0..face.len() {
                let (a, b) = (face[i], face[(i + 1) % face.len()]);
                let (sa, sb) = (s(a), s(b));
                if sa <= eps {
                    part[0].push(a);
                }
                if sa >= -eps {
                    part[1].push(a);
                }
                if sa.abs() <= eps {
                    cap.push(a);
                }
                if (sa < -eps && sb > eps) || (sa > eps && sb < -eps) {
                    let x = a + (b - a) * (sa / (sa - sb));
                    part[0].push(x);
                    part[1].push(x);
                    cap.push(x);
                }
            }
            for k in 0..2 {
                out[k].push_face(part[k].iter().copied());
            }
        }
        if cap.len() >= 3 {
            sort_around(&mut cap, n);
            for c in &mut out {
                c.push_face(cap.iter().copied());
            }
        }
        out
    }
}

/// Area of a planar convex polygon (Newell's normal: half its length).
fn polygon_area(p: &[DVec3]) -> f64 {
    let mut acc = DVec3::ZERO;
    for i in 0..p.len() {
        acc += p[i].cross(p[(i + 1) % p.len()]);
    }
    0.5 * acc.length()
}

/// Orders coplanar points of a convex polygon by angle around their centroid.
fn sort_around(pts: &mut [DVec3], n: DVec3) {
    let c = pts.iter().fold(DVec3::ZERO, |a, &p| a + p) / pts.len() as f64;
    let u = n.any_orthonormal_vector();
    let v = n.cross(u);
    // A pseudo-angle in [0, 4), monotone in the true angle: no trigonometry.
    let key = |p: &DVec3| {
        let q = *p - c;
        let (x, y) = (q.dot(u), q.dot(v));
        let r = x / (x.abs() + y.abs());
        if y < 0.0 { 3.0 + r } else { 1.0 - r }
    };
    pts.sort_unstable_by(|a, b| key(a).partial_cmp(&key(b)).unwrap_or(core::cmp::Ordering::Equal));
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn areas_of_cut_cubes() {
        let cube = Cell::from_box(&Aabb::new(Vec3::ZERO, Vec3::ONE));
        assert!((cube.area() - 6.0).abs() < 1e-12);
        let [a, b] = cube.split(&SplitPlane::axis(0, 0.25));
        assert!((a.area() - (2.0 + 4.0 * 0.25)).abs() < 1e-12, "{}", a.area());
        assert!((b.area() - (2.0 + 4.0 * 0.75)).abs() < 1e-12, "{}", b.area());
        // The diagonal plane x + y = 1 halves the cube into two prisms.
        let diag = SplitPlane::new(Vec3::new(1.0, 1.0, 0.0).normalize(), core::f32::consts::FRAC_1_SQRT_2).unwrap();
        let [a, b] = cube.split(&diag);
        let prism = 1.0 + 2.0 + core::f64::consts::SQRT_2; // two triangles, two squares, the cut
        assert!((a.area() - prism).abs() < 1e-6 && (b.area() - prism).abs() < 1e-6, "{} {}", a.area(), b.area());
        // A plane missing the cell leaves it whole on one side.
        let [a, b] = cube.split(&SplitPlane::axis(2, 5.0));
        assert!((a.area() - 6.0).abs() < 1e-12 && b.area() == 0.0);
    }
}
