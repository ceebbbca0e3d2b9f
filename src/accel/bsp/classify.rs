//! Which side of a splitting plane a primitive lies on, and the box of its part on
//! each side.
//!
//! The rule (the invariant `traverse.rs` relies on): for a reference (P, B) of a
//! node — primitive P, box B containing every point of P inside the node's cell —
//! and a plane n·p = d with signed distance s(p) = n·p − d:
//! - P goes to the **negative** side when some point of P ∩ B has s < −τ, to the
//!   **positive** side when some point has s > τ, to both when both hold (it is
//!   referenced twice, never split);
//! - P lying in the plane (every |s| ≤ τ: coplanar, or touching the plane at a
//!   vertex or an edge with nothing beyond) goes to the **positive** side — the side
//!   the normal points to; a triangle touching the plane from one side goes to that
//!   side only.
//!
//! τ = 8u·(‖P‖₁ + |d|) with u = 2⁻²⁴ and ‖P‖₁ the largest |x|+|y|+|z| of P's box:
//! a triangle is never exactly on an f32 plane, not even its own (the plane's f32
//! normal is off by u per component and its d = fl(n·a) by γ₃·‖a‖₁, so the other
//! vertices sit up to ≈ 5u·‖P‖₁ away). Every point of P then lies in the closed
//! half-space of a side P went to, or within τ of it; the traversal's slack covers τ.
//!
//! Signed distances are computed in f64 from the f32 inputs (the three products
//! are exact; the sum's error, ≤ 3·2⁻⁵³ of the terms, is far below τ). The child
//! boxes of a straddler are the boxes of P ∩ B clipped by each half-space, computed
//! in f64 against slightly relaxed planes (by more than the f64 clipping error) and
//! rounded outward to f32, so they never lose a point of P.

use crate::Aabb;
use glam::{DVec3, Vec3};

/// A splitting plane n·p = d, n unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SplitPlane {
    pub n: Vec3,
    pub d: f32,
}

impl SplitPlane {
    /// The plane, if finite with a (near-)unit normal.
    pub fn new(n: Vec3, d: f32) -> Option<SplitPlane> {
        let ok = n.is_finite() && d.is_finite() && (n.length_squared() - 1.0).abs() < 1e-4;
        ok.then_some(SplitPlane { n, d })
    }

    /// The axis-aligned plane p[axis] = d.
    pub fn axis(axis: usize, d: f32) -> SplitPlane {
        let mut n = Vec3::ZERO;
        n[axis] = 1.0;
        SplitPlane { n, d }
    }

    /// The axis when the normal is exactly +e_axis (box splits are then exact).
    fn aligned_axis(&self) -> Option<usize> {
        (0..3).find(|&k| self.n[k] == 1.0 && self.n[(k + 1) % 3] == 0.0 && self.n[(k + 2) % 3] == 0.0)
    }

    #[inline]
    fn dist(&self, p: DVec3) -> f64 {
        let n = self.n.as_dvec3();
        n.x * p.x + n.y * p.y + n.z * p.z - self.d as f64
    }
}

const U: f64 = f32::EPSILON as f64 / 2.0;

/// The tolerance τ of a primitive with box `full` against a plane with offset `d`,
/// in units of u (see the module comment).
pub(crate) const TOL_ULPS: f64 = 8.0;

/// τ = 8u·(‖P‖₁ + |d|).
#[inline]
pub(crate) fn tolerance(full: &Aabb, d: f32) -> f64 {
    let m = full.min.abs().max(full.max.abs()).as_dvec3();
    TOL_ULPS * U * (m.x + m.y + m.z + (d as f64).abs())
}

/// Where a reference goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Side {
    Neg,
    Pos,
    Both,
}

/// The range of s over the corners of `b`.
#[inline]
fn box_range(b: &Aabb, p: &SplitPlane) -> (f64, f64) {
    let (mut lo, mut hi) = (DVec3::ZERO, DVec3::ZERO);
    for k in 0..3 {
        let (a, c) = (b.min[k] as f64, b.max[k] as f64);
        (lo[k], hi[k]) = if p.n[k] >= 0.0 { (a, c) } else { (c, a) };
    }
    (p.dist(lo), p.dist(hi))
}

/// The side of a reference with clipped box `b` of a primitive with full box `full`
/// and vertices `poly` (`None`: classify by the box), by the rule above.
pub(crate) fn classify(poly: Option<&[Vec3; 3]>, b: &Aabb, full: &Aabb, p: &SplitPlane) -> Side {
    let tol = tolerance(full, p.d);
    if let Some(tri) = poly {
        let s = tri.map(|v| p.dist(v.as_dvec3()));
        let any_neg = s.iter().any(|&x| x < -tol);
        let any_pos = s.iter().any(|&x| x > tol);
        if !any_neg {
            return Side::Pos; // also the coplanar case
        }
        if !any_pos {
            return Side::Neg;
        }
    }
    // The part inside the cell may lie on one side even if the whole does not.
    let (lo, hi) = box_range(b, p);
    if lo >= -tol {
        Side::Pos
    } else if hi <= tol {
        Side::Neg
    } else {
        Side::Both
    }
}

/// The boxes of a straddler's part on each side (`None`: nothing there after all).
/// `poly` as in [`classify`]; `b` the reference's box.
pub(crate) fn split_boxes(poly: Option<&[Vec3; 3]>, b: &Aabb, full: &Aabb, p: &SplitPlane) -> [Option<Aabb>; 2] {
    if let Some(k) = p.aligned_axis() {
        // Exact: the part with p[k] ≤ d lies in b clipped at d, and so on.
        let (mut neg, mut pos) = (*b, *b);
        neg.max[k] = neg.max[k].min(p.d);
        pos.min[k] = pos.min[k].max(p.d);
        let Some(tri) = poly else { return [Some(neg), Some(pos)] };
        // A triangle's part may be smaller still: clip it too, within these boxes.
        let cut = |side: usize, half: Aabb| {
            let c = clip_triangle_box(tri, b, full, p, side)?.intersection(half);
            (!c.is_empty()).then_some(c)
        };
        return [cut(0, neg), cut(1, pos)];
    }
    let tol = tolerance(full, p.d);
    match poly {
        Some(tri) => [0, 1].map(|side| clip_triangle_box(tri, b, full, p, side)),
        None => [0, 1].map(|side| clip_box(b, p, tol, side)),
    }
}

/// The margin the f64 clipping relaxes each plane by: 2⁻³⁰ of the primitive's
/// magnitude, far above the clip's own error (a few 2⁻⁵³ of the coordinates
/// interpolated) and far below τ.
fn margin(full: &Aabb, b: &Aabb) -> f64 {
    let m = full.max_abs().max(b.max_abs()) as f64;
    m * (1.0 / (1u64 << 30) as f64)
}

/// Up to 3 + 7 vertices: a triangle clipped by six box planes and one more.
const MAX_VERTS: usize = 12;

struct Poly {
    v: [DVec3; MAX_VERTS],
    n: usize,
}

impl Poly {
    /// Keeps the part with f(p) ≤ 0 (Sutherland–Hodgman); `exact` sets an axis
    /// coordinate of the new vertices exactly (box planes).
    fn clip(&mut self, f: impl Fn(DVec3) -> f64, exact: Option<(usize, f64)>) {
        let mut out = [DVec3::ZERO; MAX_VERTS];
        let mut m = 0;
        for i in 0..self.n {
            let (a, c) = (self.v[i], self.v[(i + 1) % self.n]);
            let (fa, fc) = (f(a), f(c));
            if fa <= 0.0 && m < MAX_VERTS {
                out[m] = a;
                m += 1;
            }
            if (fa <= 0.0) != (fc <= 0.0) && m < MAX_VERTS {
                let mut x = a + (c - a) * (fa / (fa - fc));
                if let Some((k, v)) = exact {
                    x[k] = v;
                }
                out[m] = x;
                m += 1;
            }
        }
        self.v = out;
        self.n = m;
    }

    fn bounds(&self) -> Option<(DVec3, DVec3)> {
        if self.n == 0 {
            return None;
        }
        let (mut lo, mut hi) = (self.v[0], self.v[0]);
        for v in &self.v[1..self.n] {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
        Some((lo, hi))
    }
}

/// f64 bounds rounded outward to an f32 box, then cut to `b`.
fn outward(lo: DVec3, hi: DVec3, b: &Aabb) -> Option<Aabb> {
    let r = Aabb::around_f64(lo, hi).intersection(*b);
    (!r.is_empty()).then_some(r)
}

/// The box of tri ∩ b ∩ {s ≤ 0} (`side` 0) or tri ∩ b ∩ {s ≥ 0} (`side` 1), every
/// plane relaxed by the margin (and the splitting plane by τ as well).
fn clip_triangle_box(tri: &[Vec3; 3], b: &Aabb, full: &Aabb, p: &SplitPlane, side: usize) -> Option<Aabb> {
    let m = margin(full, b);
    let tol = tolerance(full, p.d) + m;
    let mut poly = Poly { v: [DVec3::ZERO; MAX_VERTS], n: 3 };
    for (i, v) in tri.iter().enumerate() {
        poly.v[i] = v.as_dvec3();
    }
    for k in 0..3 {
        let (lo, hi) = (b.min[k] as f64 - m, b.max[k] as f64 + m);
        poly.clip(|q| lo - q[k], Some((k, lo)));
        poly.clip(|q| q[k] - hi, Some((k, hi)));
    }
    if side == 0 {
        poly.clip(|q| p.dist(q) - tol, None);
    } else {
        poly.clip(|q| -p.dist(q) - tol, None);
    }
    let (lo, hi) = poly.bounds()?;
    outward(lo, hi, b)
}

/// The box of b ∩ {s ≤ τ} (`side` 0) or b ∩ {s ≥ −τ} (`side` 1): its corners on that
/// side and its edges' crossings.
fn clip_box(b: &Aabb, p: &SplitPlane, tol: f64, side: usize) -> Option<Aabb> {
    let tol = tol + margin(b, b);
    let sign = if side == 0 { 1.0 } else { -1.0 };
    let f = |q: DVec3| sign * p.dist(q) - tol;
    let corner = |i: usize| {
        DVec3::new(
            if i & 1 == 0 { b.min.x } else { b.max.x } as f64,
            if i & 2 == 0 { b.min.y } else { b.max.y } as f64,
            if i & 4 == 0 { b.min.z } else { b.max.z } as f64,
        )
    };
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    let mut any = false;
    let mut add = |q: DVec3| {
        lo = lo.min(q);
        hi = hi.max(q);
        any = true;
    };
    for i in 0..8 {
        let c = corner(i);
        let fc = f(c);
        if fc <= 0.0 {
            add(c);
        }
        // The three edges from corner i to the corners differing in one bit above it.
        for bit in [1, 2, 4] {
            if i & bit == 0 {
                let e = corner(i | bit);
                let fe = f(e);
                if (fc <= 0.0) != (fe <= 0.0) {
                    add(c + (e - c) * (fc / (fc - fe)));
                }
            }
        }
    }
    if !any {
        return None;
    }
    outward(lo, hi, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> [Vec3; 3] {
        [Vec3::from(a), Vec3::from(b), Vec3::from(c)]
    }

    fn side_of(t: &[Vec3; 3], p: &SplitPlane) -> Side {
        let full = Aabb::from_points(*t);
        classify(Some(t), &full, &full, p)
    }

    #[test]
    fn touching_triangles_go_to_their_side_only() {
        let x0 = SplitPlane::axis(0, 0.0);
        // A vertex on the plane, the rest in front / behind.
        assert_eq!(side_of(&tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]), &x0), Side::Pos);
        assert_eq!(side_of(&tri([0.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, 1.0, 0.0]), &x0), Side::Neg);
        // An edge on the plane.
        assert_eq!(side_of(&tri([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]), &x0), Side::Pos);
        assert_eq!(side_of(&tri([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 1.0, 5.0]), &x0), Side::Neg);
        // In the plane: the positive side.
        assert_eq!(side_of(&tri([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 1.0]), &x0), Side::Pos);
        // Across it: both.
        assert_eq!(side_of(&tri([-1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0]), &x0), Side::Both);
        // A hair across it (far beyond τ): both.
        assert_eq!(side_of(&tri([-1e-3, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0]), &x0), Side::Both);
    }

    #[test]
    fn a_triangle_is_on_its_own_plane() {
        // An oblique triangle far from the origin: its own f32 plane misses its
        // vertices by rounding; the tolerance must absorb it.
        let t = tri([1000.1, 2000.3, -500.7], [1003.9, 1999.1, -498.2], [1001.7, 2004.4, -503.3]);
        let m = crate::TriangleMesh::new(t.to_vec(), alloc::vec![[0, 1, 2]]).unwrap();
        let (n, d) = crate::accel::Primitives::plane(&m, 0).unwrap();
        let p = SplitPlane::new(n, d).unwrap();
        assert_eq!(side_of(&t, &p), Side::Pos);
        // Its neighbour across an edge, bent away, is on one side only.
        let behind = tri([1000.1, 2000.3, -500.7], [1003.9, 1999.1, -498.2], [1000.0, 2000.0, -480.0]);
        assert_ne!(side_of(&behind, &p), Side::Both);
    }

    #[test]
    fn the_box_of_a_cell_clips_the_classification() {
        // The triangle straddles x = 0, but its part inside the box [0.5, 1] does not.
        let t = tri([-1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0]);
        let full = Aabb::from_points(t);
        let b = Aabb::new(Vec3::new(0.5, 0.0, 0.0), Vec3::new(1.0, 1.0, 0.0));
        assert_eq!(classify(Some(&t), &b, &full, &SplitPlane::axis(0, 0.0)), Side::Pos);
    }

    #[test]
    fn straddler_boxes_cover_each_part() {
        let t = tri([-1.0, 0.0, 0.0], [1.0, 2.0, 0.0], [1.0, 0.0, 0.0]);
        let full = Aabb::from_points(t);
        let diag = SplitPlane::new(Vec3::new(1.0, 1.0, 0.0).normalize(), 0.5).unwrap();
        let [neg, pos] = split_boxes(Some(&t), &full, &full, &diag);
        let (neg, pos) = (neg.unwrap(), pos.unwrap());
        // Sample the triangle: every point is in the box of its side.
        for i in 0..=20 {
            for j in 0..=(20 - i) {
                let (u, v) = (i as f32 / 20.0, j as f32 / 20.0);
                let q = t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v;
                let s = diag.dist(q.as_dvec3());
                if s <= 0.0 {
                    assert!(neg.contains(q), "{q} not in {neg:?}");
                }
                if s >= 0.0 {
                    assert!(pos.contains(q), "{q} not in {pos:?}");
                }
            }
        }
        assert!(neg.max.x < 1.0 && pos.min.y > -1e-6, "{neg:?} {pos:?}");
        // A box prim cut by an oblique plane.
        let b = Aabb::new(Vec3::ZERO, Vec3::ONE);
        let [n2, p2] = split_boxes(None, &b, &b, &SplitPlane::new(Vec3::ONE.normalize(), 0.2).unwrap());
        let (n2, p2) = (n2.unwrap(), p2.unwrap());
        assert!(n2.max.x < 0.4 && n2.min == Vec3::ZERO, "{n2:?}");
        assert_eq!(p2, b);
        // And by an axis plane: exact.
        let [n3, p3] = split_boxes(None, &b, &b, &SplitPlane::axis(1, 0.25));
        assert_eq!(n3.unwrap().max.y, 0.25);
        assert_eq!(p3.unwrap().min.y, 0.25);
    }
}
