//! What the planar shapes share: the ray–plane parameter and the projection of a
//! plane onto its dominant coordinate plane for 2D inside tests.

use super::box_clamp::{box_interval, clamp_into};
use crate::{Aabb, Ray};
use glam::{Vec2, Vec3};

/// The ray parameter where `ray` meets the plane through `point` with normal
/// `normal` (any length), if it lies in the ray's interval. A ray parallel to the
/// plane (n·d = 0) misses, even when it lies in it: a plane seen edge-on has no area.
///
/// t = n·(p₀ − o) / n·d. In f32 (p₀ − o formed first: exact by Sterbenz's
/// lemma when the origin is close to p₀, which is where the relative error of t
/// matters) whenever both dot products come out in [2⁻¹⁰⁰, f32::MAX]: each
/// product that underflows loses at most 2⁻¹⁵⁰ (three: under 2⁻²⁴u of such a sum), so
/// the usual γ(3)-relative bound of the dot products holds. Otherwise (a
/// subnormal-sized direction or offset, or an overflow) in f64, where the
/// products of f32 factors are exact and neither overflow nor underflow, rounded
/// once to f32. In f32 alone a direction of subnormal size made n·d subnormal,
/// with few or no significant bits: d = (0, 0, −10⁻⁴⁵) against n_z = −0.985 gave
/// n·d = 1.4·10⁻⁴⁵ (1.5% off), so t = 6.2·10²⁹ put a polygon of size 10⁻¹⁹'s hit
/// point 10⁻¹⁷ off its plane (found by the `shapes` fuzz target).
#[inline(always)]
pub(crate) fn ray_plane_t(ray: &Ray, point: Vec3, normal: Vec3) -> Option<f32> {
    if !ray.is_valid() {
        return None;
    }
    // 2⁻¹⁰⁰: see above.
    const SAFE: core::ops::RangeInclusive<f32> = 7.888_609e-31..=f32::MAX;
    let denom = normal.dot(ray.dir);
    let num = normal.dot(point - ray.origin);
    let t = if SAFE.contains(&denom.abs()) && SAFE.contains(&num.abs()) {
        num / denom
    } else {
        let n = normal.as_dvec3();
        let denom = n.dot(ray.dir.as_dvec3());
        if denom == 0.0 {
            return None;
        }
        (n.dot(point.as_dvec3() - ray.origin.as_dvec3()) / denom) as f32
    };
    ray.contains(t).then_some(t)
}

/// A bounded planar shape's hit t, `t` (from [`ray_plane_t`], its plane point
/// accepted by the shape's inside test), clamped to the ray's slab interval with
/// the shape's box ([`clamp_t_to_box`]); `None` if that moves it out of the ray's
/// interval. The plane through one vertex with the f32 unit normal leaves the
/// vertices' box by the normal's rounding times the shape's extent, and further
/// for a polygon not planar to f32 (fuzzed: a polygon 4·10⁵ long, its hit 6
/// tolerances beside its box; a ray from the origin, 58). The inside test must
/// see the plane point, not the clamped one: a ray that meets the plane beside the
/// shape can cross its box elsewhere, above a point of the outline.
///
/// A ray that passes beside the box altogether misses: every point of the shape
/// is in its box, so a plane point that the inside test accepted there is one of
/// the plane through a vertex, not of the shape (fuzzed: a polygon far from
/// planar, one vertex 3·10⁴ off the others' plane, met by a ray 0.023 beside its
/// box; the nearest point beside it was reported as the hit).
#[inline]
pub(crate) fn t_in_box(ray: &Ray, t: f32, bounds: &Aabb) -> Option<f32> {
    let o = ray.origin.as_dvec3();
    let (lo, hi, inv_d) = (bounds.min.as_dvec3() - o, bounds.max.as_dvec3() - o, ray.dir.as_dvec3().recip());
    let interval = box_interval(lo, hi, inv_d);
    if interval.0 > interval.1 {
        return None;
    }
    let t = clamp_into(interval, lo, hi, inv_d, t as f64) as f32;
    ray.contains(t).then_some(t)
}

/// [`Shape::spawn_error`](super::Shape::spawn_error) of a planar shape through
/// `point` with normal `normal` (unit up to rounding) at the point `p` near a hit:
/// p's distance to the plane, in f64, plus the band [`ray_plane_t`] needs to see
/// a ray from p on the right side — its numerator n·(p₀ − o) carries at most
/// γ(4)·|p₀ − o| (the subtraction and the dot product) and forming o from p at
/// most γ(2)·|p|; γ(8) and γ(4) keep a factor 2 for the offset's own rounding.
pub(crate) fn planar_spawn_error(point: Vec3, normal: Vec3, p: Vec3) -> Option<f32> {
    let n = normal.as_dvec3();
    let len = n.length();
    if !(len > 0.0) || !len.is_finite() {
        return None;
    }
    let rel = point.as_dvec3() - p.as_dvec3();
    let dist = (rel.dot(n) / len).abs();
    let band =
        crate::numeric::gamma(8) as f64 * rel.length() + crate::numeric::gamma(4) as f64 * p.abs().max_element() as f64;
    super::bound_f32(dist + band)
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

#[cfg(test)]
mod tests {
    use crate::render::Pcg32;
    use crate::{ConvexPolygon, Disk, Plane, Ray, Shape, SurfacePoint};
    use alloc::boxed::Box;
    use glam::Vec3;

    /// Rays spawned from hits on planes, disks and convex polygons of sizes
    /// 1e-3..1e4 placed up to 1e5 sizes from the origin, seen from up to 1e4
    /// sizes away, start on the side they go to (f64 signed distance to the
    /// stored plane) and never re-hit the shape: reflected rays leave it, rays
    /// continuing through it do not meet it again.
    #[test]
    fn spawned_rays_leave_planar_shapes() {
        let mut rng = Pcg32::new(11, 3);
        let mut f = move || rng.next_f32();
        let (mut tested, mut offsets) = (0, 0.0f64);
        for k in 0..30_000 {
            let size = 10f32.powf(f() * 7.0 - 3.0);
            let unit = |f: &mut dyn FnMut() -> f32| {
                Vec3::new(f() - 0.5, f() - 0.5, f() - 0.5).try_normalize().unwrap_or(Vec3::Y)
            };
            let center = unit(&mut f) * size * 10f32.powf(f() * 5.0);
            let n = unit(&mut f);
            let shape: Box<dyn Shape> = match k % 3 {
                0 => Box::new(Plane::new(center, n).unwrap()),
                1 => Box::new(Disk::new(center, n, size).unwrap()),
                _ => {
                    let (t, b) = crate::orthonormal_basis(n);
                    let v = [(1.0, 0.0), (0.0, 1.0), (-1.0, -0.5)].map(|(x, y)| center + (t * x + b * y) * size);
                    // Far from the origin a small triangle can round to a sliver
                    // the constructor refuses.
                    let Ok(p) = ConvexPolygon::new(&v) else { continue };
                    Box::new(p)
                }
            };
            let target = center + (unit(&mut f) * 0.5 * size);
            let dist = size * 10f32.powf(f() * 4.0);
            let origin = target + unit(&mut f) * dist;
            let ray = Ray::new(origin, target - origin);
            let Some(hit) = shape.intersect(&ray) else { continue };
            let sp = SurfacePoint::new(&*shape, &ray, &hit);
            let side = |o: Vec3| (o.as_dvec3() - center.as_dvec3()).dot(n.as_dvec3());
            let d = ray.dir;
            let reflected = crate::optics::reflect(d, hit.normal);
            for (dir, sign) in [(reflected, -1.0), (d, 1.0)] {
                if dir.dot(hit.normal).abs() < 1e-3 * dir.length() {
                    continue; // grazing: the side is not decided by the offset
                }
                let out = sp.spawn_ray(dir);
                // The origin's side is the one the direction goes to.
                let want = dir.as_dvec3().dot(n.as_dvec3()).signum();
                assert!(side(out.origin) * want > 0.0, "wrong side: {ray:?} dir {dir} shape {k}");
                assert!(shape.intersect(&out).is_none(), "re-hit: {ray:?} {sign} shape {k}");
                offsets = offsets.max((out.origin.as_dvec3() - sp.p.as_dvec3()).length() / size as f64);
            }
            tested += 1;
        }
        assert!(tested > 10_000, "{tested}");
        // The offset stays a few ulps of the magnitudes (here ≤ 1e5 sizes): < 1e-1 sizes.
        assert!(offsets < 0.1, "largest offset {offsets} sizes");
    }
}
