//! The general (possibly non-convex) simple polygon: the plane hit, then a 2D
//! point-in-polygon test in the dominant projection — the crossing-number (even–odd)
//! test of Shimrat / Franklin's `pnpoly`, or Sunday's winding number (nonzero).

use super::Shape;
use super::convex_polygon::{PlanarPolygon, PolygonError, pad, validate_planar};
use super::planar::{Projection, planar_spawn_error, ray_plane_t, t_in_box};
use crate::{Aabb, Hit, Ray};
use alloc::vec::Vec;
use glam::{Vec2, Vec3};

/// Which points count as inside a polygon. For a simple (non-self-intersecting)
/// polygon both rules agree; they differ for self-overlapping outlines.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FillRule {
    /// Inside when a ray from the point crosses the outline an odd number of times.
    #[default]
    EvenOdd,
    /// Inside when the outline winds around the point a non-zero number of times.
    NonZero,
}

/// A planar polygon of any shape (vertices in order, either winding).
///
/// Surface parameters: `(u, v)` = the projected 2D coordinates of the hit point;
/// the normal follows the vertex order (Newell's method).
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    vertices: Vec<Vec3>,
    projected: Vec<Vec2>,
    normal: Vec3,
    projection: Projection,
    rule: FillRule,
    bounds: Aabb,
}

impl Polygon {
    /// A polygon with the even–odd rule.
    ///
    /// ```
    /// use lancer::{Polygon, Ray, Shape, glam::Vec3};
    /// // An L shape: the notch at (1.5, 1.5) is outside.
    /// let l = Polygon::new(&[
    ///     Vec3::new(0.0, 0.0, 0.0), Vec3::new(2.0, 0.0, 0.0), Vec3::new(2.0, 1.0, 0.0),
    ///     Vec3::new(1.0, 1.0, 0.0), Vec3::new(1.0, 2.0, 0.0), Vec3::new(0.0, 2.0, 0.0),
    /// ]).unwrap();
    /// assert!(l.intersect(&Ray::new(Vec3::new(0.5, 1.5, 1.0), -Vec3::Z)).is_some());
    /// assert!(l.intersect(&Ray::new(Vec3::new(1.5, 1.5, 1.0), -Vec3::Z)).is_none());
    /// ```
    pub fn new(vertices: &[Vec3]) -> Result<Polygon, PolygonError> {
        Polygon::with_rule(vertices, FillRule::EvenOdd)
    }

    /// A polygon with the given fill rule.
    pub fn with_rule(vertices: &[Vec3], rule: FillRule) -> Result<Polygon, PolygonError> {
        let PlanarPolygon { normal, projection, projected } = validate_planar(vertices)?;
        let bounds = pad(Aabb::from_points(vertices.iter().copied()));
        Ok(Polygon { vertices: vertices.to_vec(), projected, normal, projection, rule, bounds })
    }

    /// The vertices, in order.
    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices
    }

    /// The fill rule.
    pub fn rule(&self) -> FillRule {
        self.rule
    }

    /// The 2D inside test on a projected point.
    #[inline]
    pub fn contains_projected(&self, p: Vec2) -> bool {
        match self.rule {
            FillRule::EvenOdd => crossing_number_odd(&self.projected, p),
            FillRule::NonZero => winding_number(&self.projected, p) != 0,
        }
    }

    fn hit_t(&self, ray: &Ray) -> Option<(f32, Vec2)> {
        let t = ray_plane_t(ray, self.vertices[0], self.normal)?;
        let p = self.projection.apply(ray.at(t));
        if !self.contains_projected(p) {
            return None;
        }
        Some((t_in_box(ray, t, &self.bounds)?, p))
    }
}

/// Crossing test: count edges crossing the horizontal half-line from `p` towards +x.
/// The half-open rule `(a.y > p.y) != (b.y > p.y)` counts a vertex on the line once.
/// The intercept is formed in f64, where its product of two coordinate differences
/// cannot overflow (in f32 it does for coordinates beyond ~1e19).
pub(crate) fn crossing_number_odd(points: &[Vec2], p: Vec2) -> bool {
    let n = points.len();
    let mut inside = false;
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (points[i], points[j]);
        if (a.y > p.y) != (b.y > p.y) {
            let (a, b, p) = (a.as_dvec2(), b.as_dvec2(), p.as_dvec2());
            let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
            if p.x < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Sunday's winding number ("Fast Winding Number Inclusion of a Point in a
/// Polygon", 2001): signed upward/downward crossings to the right of `p`. The side
/// test is formed in f64, like the crossing test's intercept.
pub(crate) fn winding_number(points: &[Vec2], p: Vec2) -> i32 {
    let n = points.len();
    let mut wn = 0;
    for i in 0..n {
        let (a, b) = (points[i], points[(i + 1) % n]);
        let side = (b.as_dvec2() - a.as_dvec2()).perp_dot(p.as_dvec2() - a.as_dvec2());
        if a.y <= p.y {
            if b.y > p.y && side > 0.0 {
                wn += 1;
            }
        } else if b.y <= p.y && side < 0.0 {
            wn -= 1;
        }
    }
    wn
}

impl Shape for Polygon {
    fn spawn_error(&self, p: Vec3, _hit: &Hit) -> Option<f32> {
        planar_spawn_error(self.vertices[0], self.normal, p)
    }

    fn bounds(&self) -> Aabb {
        self.bounds
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let (t, p) = self.hit_t(ray)?;
        Some(Hit { t, prim: 0, u: p.x, v: p.y, normal: self.normal })
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.hit_t(ray).is_some()
    }
}
