//! What the planar shapes share: the ray–plane parameter and the projection of a
//! plane onto its dominant coordinate plane for 2D inside tests.

use crate::Ray;
use glam::{Vec2, Vec3};

/// The ray parameter where `ray` meets the plane through `point` with normal
/// `normal` (any length), if it lies in the ray's interval. A ray parallel to the
/// plane (n·d = 0) misses, even when it lies in it: a plane seen edge-on has no area.
///
/// t = n·(p₀ − o) / n·d, with p₀ − o formed first: exact by Sterbenz's lemma when
/// the origin is close to p₀, which is where the relative error of t matters.
#[inline(always)]
pub(crate) fn ray_plane_t(ray: &Ray, point: Vec3, normal: Vec3) -> Option<f32> {
    let denom = normal.dot(ray.dir);
    if denom == 0.0 || !ray.is_valid() {
        return None;
    }
    let t = normal.dot(point - ray.origin) / denom;
    ray.contains(t).then_some(t)
}

/// The axis a planar shape is projected along: the one where its normal is largest,
/// so that the projection loses the least area (Haines, "Point in Polygon
/// Strategies", Graphics Gems IV).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Projection {
    /// Kept coordinates, in an order that keeps the orientation of the normal.
    x: usize,
    y: usize,
}

impl Projection {
    /// The projection for a plane of normal `n` (non-zero).
    pub(crate) fn for_normal(n: Vec3) -> Projection {
        let a = n.abs();
        let drop = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        // Cyclic order (drop+1, drop+2) keeps a counter-clockwise polygon (seen from
        // +n) counter-clockwise when n[drop] > 0.
        let (x, y) = ((drop + 1) % 3, (drop + 2) % 3);
        Projection { x, y }
    }

    /// The 2D image of `p`.
    #[inline(always)]
    pub(crate) fn apply(&self, p: Vec3) -> Vec2 {
        Vec2::new(p[self.x], p[self.y])
    }
}

/// Twice the signed area of a 2D polygon (shoelace formula): positive when
/// counter-clockwise.
pub(crate) fn signed_area2(points: &[Vec2]) -> f32 {
    let n = points.len();
    let mut sum = 0.0f64;
    for i in 0..n {
        let (a, b) = (points[i], points[(i + 1) % n]);
        sum += a.x as f64 * b.y as f64 - b.x as f64 * a.y as f64;
    }
    sum as f32
}

/// The polygon's unit normal by Newell's method (robust for non-convex and slightly
/// non-planar polygons): Newell, via Sutherland et al. 1974. Summed and normalised
/// in f64, since the sum is ≈ twice the area: rounded to f32 first, a polygon
/// smaller than ~1e-10 would have a subnormal squared length (too few bits to
/// normalise by). Zero for a degenerate polygon.
pub(crate) fn newell_normal(vertices: &[Vec3]) -> Vec3 {
    let n = vertices.len();
    let mut sum = glam::DVec3::ZERO;
    for i in 0..n {
        let a = vertices[i].as_dvec3();
        let b = vertices[(i + 1) % n].as_dvec3();
        sum += glam::DVec3::new((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    sum.normalize_or_zero().as_vec3()
}
