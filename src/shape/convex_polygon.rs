//! The convex polygon, tested as the lecture says: hit the supporting plane, then
//! check that the point lies on the inner side of every edge.

use super::Shape;
use super::planar::{Projection, newell_normal, planar_spawn_error, ray_plane_t, signed_area2, t_in_box};
use crate::{Aabb, Hit, Ray};
use alloc::vec::Vec;
use glam::{Vec2, Vec3};

/// A planar, convex polygon (vertices in order, either winding).
///
/// The inside test runs in the projection onto the dominant coordinate plane:
/// for each edge (aᵢ, aᵢ₊₁), the 2D cross product (aᵢ₊₁ − aᵢ) × (p − aᵢ) must have the
/// polygon's orientation sign or be zero (points on the boundary are inside).
///
/// Surface parameters: `(u, v)` = the projected 2D coordinates of the hit point.
/// The normal follows the vertex order (right-hand rule, Newell's method).
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexPolygon {
    vertices: Vec<Vec3>,
    projected: Vec<Vec2>,
    normal: Vec3,
    projection: Projection,
    /// +1 for counter-clockwise in the projection, −1 for clockwise.
    orientation: f32,
    bounds: Aabb,
}

/// Why a polygon was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PolygonError {
    /// Fewer than three vertices.
    TooFewVertices,
    /// A vertex is NaN or infinite.
    NonFinite,
    /// All vertices are collinear or coincide: no plane.
    Degenerate,
    /// A vertex lies off the plane of the others by more than 1e-4 of the size.
    NotPlanar,
    /// The polygon turns both ways (only for [`ConvexPolygon`]).
    NotConvex,
}

impl core::fmt::Display for PolygonError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            PolygonError::TooFewVertices => "a polygon needs at least 3 vertices",
            PolygonError::NonFinite => "a polygon vertex is not finite",
            PolygonError::Degenerate => "the polygon's vertices are collinear",
            PolygonError::NotPlanar => "the polygon's vertices are not in one plane",
            PolygonError::NotConvex => "the polygon is not convex",
        })
    }
}

#[cfg(feature = "std")]
impl std::error::Error for PolygonError {}

/// What both polygon kinds validate and precompute.
pub(crate) struct PlanarPolygon {
    pub(crate) normal: Vec3,
    pub(crate) projection: Projection,
    pub(crate) projected: Vec<Vec2>,
}

pub(crate) fn validate_planar(vertices: &[Vec3]) -> Result<PlanarPolygon, PolygonError> {
    if vertices.len() < 3 {
        return Err(PolygonError::TooFewVertices);
    }
    if !vertices.iter().all(|v| v.is_finite()) {
        return Err(PolygonError::NonFinite);
    }
    let normal = newell_normal(vertices).try_normalize().ok_or(PolygonError::Degenerate)?;
    let size = Aabb::from_points(vertices.iter().copied()).extent().max_element();
    let d0 = normal.dot(vertices[0]);
    if vertices.iter().any(|v| (normal.dot(*v) - d0).abs() > 1e-4 * size) {
        return Err(PolygonError::NotPlanar);
    }
    let projection = Projection::for_normal(normal);
    let projected: Vec<Vec2> = vertices.iter().map(|v| projection.apply(*v)).collect();
    Ok(PlanarPolygon { normal, projection, projected })
}

/// Whether the 2D polygon turns one way only (collinear vertices allowed).
fn is_convex(points: &[Vec2], orientation: f32) -> bool {
    let n = points.len();
    let mut winding = 0.0f64;
    for i in 0..n {
        let (a, b, c) = (points[i], points[(i + 1) % n], points[(i + 2) % n]);
        let cross = (b - a).as_dvec2().perp_dot((c - b).as_dvec2());
        if cross * (orientation as f64) < 0.0 {
            return false;
        }
        // Total turning must be one revolution: reject star-shaped self-overlaps.
        winding += (b - a).as_dvec2().angle_to((c - b).as_dvec2());
    }
    (winding.abs() - core::f64::consts::TAU).abs() < 1e-3
}

impl ConvexPolygon {
    /// A convex polygon from its vertices in order.
    ///
    /// ```
    /// use lancer::{ConvexPolygon, Ray, Shape, glam::Vec3};
    /// let square = ConvexPolygon::new(&[
    ///     Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0),
    ///     Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.0, 1.0, 0.0),
    /// ]).unwrap();
    /// let r = Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z);
    /// assert_eq!(square.intersect(&r).unwrap().t, 1.0);
    /// ```
    pub fn new(vertices: &[Vec3]) -> Result<ConvexPolygon, PolygonError> {
        let PlanarPolygon { normal, projection, projected } = validate_planar(vertices)?;
        let orientation = signed_area2(&projected).signum();
        if !is_convex(&projected, orientation) {
            return Err(PolygonError::NotConvex);
        }
        let bounds = pad(Aabb::from_points(vertices.iter().copied()));
        Ok(ConvexPolygon { vertices: vertices.to_vec(), projected, normal, projection, orientation, bounds })
    }

    /// The vertices, in order.
    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices
    }

    /// The lecture's test: inside when `p` is on the inner side of every edge. The
    /// 2D cross products are formed in f64, where they cannot overflow (in f32 they
    /// do for coordinates beyond ~1e19).
    #[inline]
    pub fn contains_projected(&self, p: Vec2) -> bool {
        let n = self.projected.len();
        let p = p.as_dvec2();
        (0..n).all(|i| {
            let (a, b) = (self.projected[i].as_dvec2(), self.projected[(i + 1) % n].as_dvec2());
            (b - a).perp_dot(p - a) * self.orientation as f64 >= 0.0
        })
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

/// Pads a box of a planar shape by a few ulps so that rounded hit points stay in.
pub(crate) fn pad(b: Aabb) -> Aabb {
    let e = b.extent() * (4.0 * f32::EPSILON) + b.min.abs().max(b.max.abs()) * (4.0 * f32::EPSILON);
    Aabb { min: b.min - e, max: b.max + e }
}

impl Shape for ConvexPolygon {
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
