//! Triangle pre-splitting for the 4-wide BVH: before the SAH build, the triangles
//! whose boxes are much larger than the triangles themselves (long diagonal
//! slivers, whose box fills space that no ray can hit them in) are cut into pieces,
//! each piece a reference to the same triangle with the box of the part of it inside
//! one half of its box (Ernst & Greiner, "Early Split Clipping for Bounding Volume
//! Hierarchies", RT 2007; the budget and priority of Karras & Aila, "Fast Parallel
//! Construction of High-Quality Bounding Volume Hierarchies", HPG 2013).
//!
//! The budget: a triangle whose box's area is r times the least any box around it
//! can have (twice the triangle's area) asks for r/16 pieces (at most 64; none for
//! r ≤ 16, which leaves well-shaped meshes alone), and when all ask for more than
//! `budget`·N extra references, every request is scaled down alike. A triangle with k pieces is cut recursively at the
//! middle of its box's longest axis, the pieces divided between the halves. Every
//! piece's box holds the exact part of the triangle in its half (`slab_clip`,
//! rounded outwards), so the pieces' boxes cover the triangle and a ray
//! that hits it enters at least one of them: the watertight test sees the whole
//! triangle in every leaf it is in, and a triangle found twice gives the same t.

use crate::{Aabb, TriangleMesh};
use alloc::vec::Vec;

/// A triangle splits only if its box's area exceeds this many times the least a
/// box around it can have (twice its area); one piece per this much excess.
const MIN_EXCESS_RATIO: f64 = 16.0;

/// Triangles per task of the parallel pre-split.
const CHUNK: usize = 1024;

/// Most pieces per triangle.
const MAX_PIECES: u32 = 64;

/// The references to build over: `(box, triangle)` for each piece of each
/// triangle in `bounded` (their boxes `bounds`), with at most `budget`·N extra ones.
pub(super) fn presplit(mesh: &TriangleMesh, bounded: &[u32], bounds: &[Aabb], budget: f32) -> Vec<(Aabb, u32)> {
    let n = bounded.len();
    let extra = if budget.is_finite() && budget > 0.0 { (budget as f64 * n as f64) as usize } else { 0 };
    // Pieces wanted: one per PIECE_RATIO of box area over the ideal (cutting a
    // needle in k pieces divides its boxes' total area by about k), at most
    // MAX_PIECES; none below MIN_EXCESS_RATIO.
    let wanted: Vec<u32> = bounded
        .iter()
        .map(|&i| {
            let [a, b, c] = mesh.triangle(i as usize).map(|v| v.as_dvec3());
            let ideal = (b - a).cross(c - a).length(); // twice the area = the flat box's area
            let ratio = bounds[i as usize].surface_area() as f64 / ideal;
            if extra > 0 && ratio > MIN_EXCESS_RATIO {
                (ratio / MIN_EXCESS_RATIO).min(MAX_PIECES as f64) as u32
            } else {
                1
            }
        })
        .collect();
    // Over budget: every triangle's extra pieces scaled down alike.
    let asked: u64 = wanted.iter().map(|&k| (k - 1) as u64).sum();
    let scale = if asked > extra as u64 { extra as f64 / asked as f64 } else { 1.0 };
    let pieces_of = |k: u32| 1 + ((k - 1) as f64 * scale) as u32;
    // The pieces of the triangles `bounded[r]`, in order (at most `pieces_of`
    // each: a piece too thin to halve stays whole).
    let emit = |r: core::ops::Range<usize>, out: &mut Vec<(Aabb, u32)>| {
        let (ids, ks) = (&bounded[r.clone()], &wanted[r]);
        out.reserve(ks.iter().map(|&k| pieces_of(k) as usize).sum());
        for (&i, &k) in ids.iter().zip(ks) {
            let b = bounds[i as usize];
            let pieces = pieces_of(k);
            if pieces == 1 {
                out.push((b, i));
            } else {
                split(&Clipped::new(mesh.triangle(i as usize)), b, i, pieces, out);
            }
        }
    };
    if asked == 0 {
        return bounded.iter().map(|&i| (bounds[i as usize], i)).collect(); // nothing to split
    }
    // Chunks on rayon's threads where worth it, joined in order.
    let mut refs = Vec::new();
    crate::accel::in_order::gather(n, CHUNK, emit, &mut refs);
    refs
}

/// Pushes `pieces` references of triangle `id` (the part inside `b`), cutting `b`
/// in half along its longest axis.
fn split(tri: &Clipped, b: Aabb, id: u32, pieces: u32, out: &mut Vec<(Aabb, u32)>) {
    if b.is_empty() {
        return;
    }
    if pieces <= 1 {
        out.push((b, id));
        return;
    }
    let e = b.extent();
    let axis = if e.x >= e.y && e.x >= e.z {
        0
    } else if e.y >= e.z {
        1
    } else {
        2
    };
    let mid = 0.5 * (b.min[axis] + b.max[axis]);
    if !(mid > b.min[axis] && mid < b.max[axis]) {
        out.push((b, id)); // too thin to halve in f32
        return;
    }
    let (mut lo, mut hi) = (b, b);
    lo.max[axis] = mid;
    hi.min[axis] = mid;
    let (l, r) = (
        slab_clip(tri, axis, b.min[axis], mid).intersection(lo),
        slab_clip(tri, axis, mid, b.max[axis]).intersection(hi),
    );
    match (l.is_empty(), r.is_empty()) {
        (true, true) => out.push((b, id)), // cannot happen for a box of the triangle; keep it whole
        (false, true) => split(tri, l, id, pieces, out),
        (true, false) => split(tri, r, id, pieces, out),
        (false, false) => {
            split(tri, l, id, pieces / 2, out);
            split(tri, r, id, pieces - pieces / 2, out);
        }
    }
}

/// A triangle to clip: its vertices in f64 and the tolerance of a crossing,
/// formed once for all its pieces' clips, not once per clip (−9.5% of the
/// pre-split's instructions on `thin_triangles`, where a triangle of 64 pieces
/// is clipped 126 times).
struct Clipped {
    v: [glam::DVec3; 3],
    /// 8 f64 ulps of the coordinates' scale (see [`slab_clip`]).
    tol: f64,
}

impl Clipped {
    fn new(tri: [glam::Vec3; 3]) -> Clipped {
        let v = tri.map(|p| p.as_dvec3());
        let m = v.iter().map(|p| p.abs().max_element()).fold(0.0, f64::max);
        Clipped { v, tol: 8.0 * f64::EPSILON * m }
    }
}

/// The box of the part of `tri` between the planes x_axis = `lo` and `hi`, rounded
/// outwards: the vertices inside the slab and the edges' crossings of its two
/// planes, each computed in one step from the f32 vertices in f64 (no clip
/// feeds another, so no error accumulates; cf. `clip.rs`), with 8 f64 ulps of the
/// coordinates' scale for the crossing's rounding. A superset of the exact part's
/// box; intersected with the parent piece by the caller, it is what the exact
/// `clip_triangle` gives along this axis at a fraction of its cost (measured
/// 17× the build's instructions on `thin_triangles` with exact clipping).
fn slab_clip(tri: &Clipped, axis: usize, lo: f32, hi: f32) -> Aabb {
    let (v, tol) = (tri.v, tri.tol);
    let (lo, hi) = (lo as f64, hi as f64);
    let (mut min, mut max) = (glam::DVec3::INFINITY, glam::DVec3::NEG_INFINITY);
    let mut add = |x: glam::DVec3, t: f64| {
        min = min.min(x - glam::DVec3::splat(t));
        max = max.max(x + glam::DVec3::splat(t));
    };
    for p in v {
        if lo <= p[axis] && p[axis] <= hi {
            add(p, 0.0);
        }
    }
    for i in 0..3 {
        let (p, q) = (v[i], v[(i + 1) % 3]);
        if p[axis] == q[axis] {
            continue;
        }
        for bound in [lo, hi] {
            if p[axis].min(q[axis]) < bound && bound < p[axis].max(q[axis]) {
                let s = (bound - p[axis]) / (q[axis] - p[axis]);
                let mut x = p + (q - p) * s;
                x[axis] = bound;
                add(x, tol);
            }
        }
    }
    if !min.cmple(max).all() {
        return Aabb::EMPTY;
    }
    Aabb::around_f64(min, max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::prim_info::PrimInfo;
    use glam::Vec3;

    /// A diagonal sliver is cut into pieces whose boxes cover it, are smaller in
    /// total area, and stay inside its box; a well-shaped triangle is left whole.
    #[test]
    fn slivers_split_and_compact_triangles_do_not() {
        let mesh = TriangleMesh::new(
            alloc::vec![
                Vec3::ZERO,
                Vec3::new(100.0, 100.0, 100.0),
                Vec3::new(100.0, 100.5, 100.0),
                Vec3::new(0.0, 0.0, 50.0),
                Vec3::new(1.0, 0.0, 50.0),
                Vec3::new(0.0, 1.0, 50.0),
            ],
            alloc::vec![[0, 1, 2], [3, 4, 5]],
        )
        .unwrap();
        let info = PrimInfo::new(&mesh);
        let refs = presplit(&mesh, &info.bounded, &info.bounds, 4.0);
        let sliver: Vec<_> = refs.iter().filter(|r| r.1 == 0).collect();
        let compact: Vec<_> = refs.iter().filter(|r| r.1 == 1).collect();
        assert_eq!(compact.len(), 1);
        assert!(sliver.len() >= 4, "{}", sliver.len());
        let whole = info.bounds[0];
        let area: f32 = sliver.iter().map(|r| r.0.surface_area()).sum();
        assert!(area < 0.5 * whole.surface_area(), "{area} vs {}", whole.surface_area());
        for r in &sliver {
            assert!(whole.contains(r.0.min) && whole.contains(r.0.max));
        }
        // Every point of the sliver lies in some piece.
        let [a, b, c] = mesh.triangle(0);
        for i in 0..=40 {
            for j in 0..=(40 - i) {
                let (u, v) = (i as f32 / 40.0, j as f32 / 40.0);
                let p = a * (1.0 - u - v) + b * u + c * v;
                assert!(sliver.iter().any(|r| r.0.contains(p)), "{p} is in no piece");
            }
        }
        // No budget, no split.
        assert_eq!(presplit(&mesh, &info.bounded, &info.bounds, 0.0).len(), 2);
    }
}

#[cfg(all(test, feature = "parallel"))]
mod parallel_tests {
    use super::*;
    use crate::accel::prim_info::PrimInfo;
    use crate::accel::test_rng::Rng;

    /// Pre-splitting in chunks on rayon's threads gives the references of the
    /// one-thread run, in the same order.
    #[test]
    fn the_parallel_presplit_is_the_sequential_presplit() {
        let mut rng = Rng(5);
        let mut vertices = Vec::new();
        for _ in 0..3000 {
            // Needles in random directions, and some compact triangles.
            let a = rng.in_cube(50.0);
            let d = if rng.below(3) == 0 { rng.in_cube(1.0) } else { rng.in_cube(40.0) };
            vertices.extend([a, a + d, a + d + rng.in_cube(0.05)]);
        }
        let faces = (0..3000u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        let mesh = TriangleMesh::new(vertices, faces).unwrap();
        let info = PrimInfo::new(&mesh);
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| presplit(&mesh, &info.bounded, &info.bounds, 7.0))
        };
        let (one, two) = (run(1), run(2));
        assert!(one.len() > 4 * 3000, "{}", one.len());
        let key = |r: &Vec<(Aabb, u32)>| r.iter().map(|(b, i)| (b.min, b.max, *i)).collect::<Vec<_>>();
        assert_eq!(key(&one), key(&two));
    }
}
