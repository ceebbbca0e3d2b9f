//! Split clipping (Havran 2000, §4.5; Wald & Havran 2006, "perfect splits"): the box
//! of the part of a triangle inside a box, conservative and tight.
//!
//! Sequential Sutherland–Hodgman clipping against the six planes is *not* safe in
//! floating point: each clip interpolates between vertices the previous clips
//! computed, and an edge nearly parallel to a plane amplifies their error without
//! bound (a clipped box came out 4·10⁻⁹ short of the exact part of a triangle of
//! size 0.1, beyond any padding relative to the box). Instead every vertex of the
//! convex polygon T ∩ B is computed in one step from the f32 inputs, in f64:
//! (a) vertices of T inside B; (b) edges of T crossing faces of B, inside the face;
//! (c) edges of B crossing T. One-step f64 computations err by a few f64 ulps of
//! the scale, which the tolerances below bound; the result is rounded outwards to
//! f32. So the box holds the exact part (a missed sliver would hide the triangle
//! from a cell that a ray crosses it in) and exceeds it by about an f32 ulp of the
//! scale. A box edge (nearly) parallel to T, whose crossing is ill-conditioned, is
//! bounded instead by T's sections with the two planes the edge lies in, which is
//! exact when the edge lies in T's plane.

use crate::Aabb;
use glam::{DVec3, Vec3};

/// The box of the part of `tri` inside `clip` (empty if they do not meet).
pub(crate) fn clip_triangle(tri: [Vec3; 3], clip: &Aabb) -> Aabb {
    let full = Aabb::from_points(tri);
    // T ⊆ full, so T ∩ clip = T ∩ b, and b is finite.
    let b = full.intersection(*clip);
    if b.is_empty() || b == full || !full.is_finite() {
        return b;
    }
    let v = tri.map(Vec3::as_dvec3);
    let (lo, hi) = (b.min.as_dvec3(), b.max.as_dvec3());
    let m = full.max_abs() as f64;
    let mut acc = Acc { lo: DVec3::INFINITY, hi: DVec3::NEG_INFINITY };
    // Coordinates are ≤ m, differences ≤ 2m: a few f64 roundings of such terms.
    let tol = 16.0 * f64::EPSILON * m;
    // (a) Vertices inside (exact).
    for p in tri {
        if b.contains(p) {
            acc.add(p.as_dvec3(), 0.0);
        }
    }
    // (b) Edges crossing a face plane, where the crossing lies within the face.
    // s = (bound − p_a)/(q_a − p_a) has 3 roundings, x_j = p_j + (q_j − p_j)·s two
    // more: |δx_j| ≤ 2.5ε·2m + ε/2·m < tol.
    for i in 0..3 {
        let (p, q) = (v[i], v[(i + 1) % 3]);
        for a in 0..3 {
            if p[a] == q[a] {
                continue; // parallel: its crossings with B are on other faces
            }
            for bound in [lo[a], hi[a]] {
                if !(p[a].min(q[a]) <= bound && bound <= p[a].max(q[a])) {
                    continue;
                }
                let s = ((bound - p[a]) / (q[a] - p[a])).clamp(0.0, 1.0);
                let mut x = p + (q - p) * s;
                x[a] = bound;
                let inside = (0..3).all(|j| j == a || (lo[j] - tol <= x[j] && x[j] <= hi[j] + tol));
                if inside {
                    acc.add(x, tol);
                }
            }
        }
    }
    // (c) Box edges (along axis a, at fixed coordinates of the other two) crossing T.
    for a in 0..3 {
        let (j, k) = ((a + 1) % 3, (a + 2) % 3);
        for pj in [lo[j], hi[j]] {
            for pk in [lo[k], hi[k]] {
                box_edge(&v, &full, a, (j, k), (pj, pk), (lo[a], hi[a]), m, &mut acc);
            }
        }
    }
    if !(acc.lo.cmple(acc.hi).all()) {
        return Aabb::EMPTY;
    }
    Aabb::around_f64(acc.lo, acc.hi).intersection(b)
}

/// The running box of the polygon's vertices.
struct Acc {
    lo: DVec3,
    hi: DVec3,
}

impl Acc {
    fn add(&mut self, p: DVec3, pad: f64) {
        self.lo = self.lo.min(p - pad);
        self.hi = self.hi.max(p + pad);
    }
}

/// 2D cross product of (p − o) and (q − o), with a bound on its rounding error:
/// the differences of f32 values (exact in f64 unless their exponents are 29
/// apart, else ε/2), two products and a difference: ≤ 2.5ε·(|ad| + |bc|).
fn cross(o: (f64, f64), p: (f64, f64), q: (f64, f64)) -> (f64, f64) {
    let (x, y) = ((p.0 - o.0) * (q.1 - o.1), (p.1 - o.1) * (q.0 - o.0));
    (x - y, 4.0 * f64::EPSILON * (x.abs() + y.abs()))
}

/// Where a point lies in a 2D triangle.
enum Place {
    /// Inside or within rounding of it: the barycentric weights, and a bound on
    /// their total error.
    Inside([f64; 3], f64),
    Outside,
    /// The triangle is too thin to tell (|2·area| within the weights' rounding),
    /// and the point lies within rounding of it.
    Thin,
}

/// Where `p` lies in the 2D triangle `t`.
fn barycentric(t: [(f64, f64); 3], p: (f64, f64)) -> Place {
    let (c0, c1, c2) = (cross(p, t[1], t[2]), cross(p, t[2], t[0]), cross(p, t[0], t[1]));
    let (w, tol) = ([c0.0, c1.0, c2.0], [c0.1, c1.1, c2.1]);
    let s = w[0] + w[1] + w[2];
    let tol_s = tol[0] + tol[1] + tol[2];
    if !(s.abs() > 4.0 * tol_s) {
        // Exactly, p in t means 0 ≤ w_i·sign(s) ≤ |s| for every i: the computed
        // |w_i| then stay below |s| + tol_s + tol_i < 8·tol_s (sum rounding
        // included). Beyond that p is off the thin triangle.
        return if w.iter().all(|wi| wi.abs() <= 8.0 * tol_s) { Place::Thin } else { Place::Outside };
    }
    let sign = s.signum();
    if (0..3).any(|i| w[i] * sign < -tol[i]) {
        return Place::Outside;
    }
    let w = w.map(|wi| (wi * sign).max(0.0));
    let sum = w[0] + w[1] + w[2];
    // |δλ_i| ≤ |δw_i|/|s| + λ_i·|δs|/|s| (clamping only moves towards the exact
    // values): Σ ≤ 2·tol_s/|s|, with margin for the sum's own rounding.
    Place::Inside(w.map(|wi| wi / sum), 4.0 * tol_s / s.abs())
}

/// Adds where the box edge {x_a ∈ [a_lo, a_hi], x_j = pj, x_k = pk} meets `v`.
#[allow(clippy::too_many_arguments)]
fn box_edge(
    v: &[DVec3; 3],
    full: &Aabb,
    a: usize,
    (j, k): (usize, usize),
    (pj, pk): (f64, f64),
    (a_lo, a_hi): (f64, f64),
    m: f64,
    acc: &mut Acc,
) {
    let tol = 16.0 * f64::EPSILON * m;
    let point = |xa: f64| {
        let mut x = DVec3::ZERO;
        x[a] = xa;
        x[j] = pj;
        x[k] = pk;
        x
    };
    // Any point of T on the edge has x_a in the range of T ∩ {x_j = pj} and in that
    // of T ∩ {x_k = pk}: conservative bounds, and exact when the edge lies in T's
    // plane (then L ∩ T is a segment between such points).
    let Some((r0, r1)) =
        section(v, a, j, pj).zip(section(v, a, k, pk)).map(|((a0, a1), (b0, b1))| (a0.max(b0), a1.min(b1)))
    else {
        return;
    };
    let (r0, r1) = ((r0 - tol).max(a_lo), (r1 + tol).min(a_hi));
    if r0 > r1 {
        return;
    }
    let t = v.map(|p| (p[j], p[k]));
    match barycentric(t, (pj, pk)) {
        Place::Inside(lambda, err) => {
            // One crossing, x_a = Σ λ_i v_i[a]; written from v_0 so that the error
            // scales with T's extent.
            let range = (full.max[a] - full.min[a]) as f64;
            let xa = v[0][a] + lambda[1] * (v[1][a] - v[0][a]) + lambda[2] * (v[2][a] - v[0][a]);
            let e = err * range + tol;
            let (x0, x1) = ((xa - e).max(r0), (xa + e).min(r1));
            if x0 <= x1 {
                acc.add(point(x0), 0.0);
                acc.add(point(x1), 0.0);
            }
        }
        Place::Outside => {}
        // T (nearly) contains the edge's direction: the sections bound the meeting.
        Place::Thin => {
            acc.add(point(r0), 0.0);
            acc.add(point(r1), 0.0);
        }
    }
}

/// The range of x_a over T ∩ {x_j = c}: over the crossings of T's edges with that
/// plane (one interpolation from the f32 vertices each), `None` if T misses it.
fn section(v: &[DVec3; 3], a: usize, j: usize, c: f64) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..3 {
        let (p, q) = (v[i], v[(i + 1) % 3]);
        if p[j] == q[j] {
            if p[j] == c {
                (lo, hi) = (lo.min(p[a]).min(q[a]), hi.max(p[a]).max(q[a]));
            }
        } else if p[j].min(q[j]) <= c && c <= p[j].max(q[j]) {
            let s = ((c - p[j]) / (q[j] - p[j])).clamp(0.0, 1.0);
            let x = p[a] + (q[a] - p[a]) * s;
            (lo, hi) = (lo.min(x), hi.max(x));
        }
    }
    (lo <= hi).then_some((lo, hi))
}
