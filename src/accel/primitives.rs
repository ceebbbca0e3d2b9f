//! What an accelerator needs of the things it accelerates.

use super::clip::clip_triangle;
use crate::shape::WatertightRay;
use crate::{Aabb, Hit, Ray, Shape, TriangleMesh};
use alloc::vec::Vec;
use glam::Vec3;

/// A set of primitives numbered `0..len()`, each with bounds and an intersection.
///
/// Queries go through a ray prepared once ([`Primitives::prepare`]: the watertight
/// shear for triangles), and a closest-hit search may leave the expensive parts of
/// the hit (the normal) to [`Primitives::finish`], called once for the winner.
pub trait Primitives {
    /// The per-ray data every primitive test shares.
    type Prepared: Copy;

    /// How many primitives.
    fn len(&self) -> usize;

    /// Whether there are none.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A conservative box of primitive `i`: empty if it can never be hit, infinite
    /// in some axis if it is unbounded (a plane).
    fn prim_bounds(&self, i: usize) -> Aabb;

    /// The box of everything.
    fn total_bounds(&self) -> Aabb {
        (0..self.len()).fold(Aabb::EMPTY, |b, i| b.union(self.prim_bounds(i)))
    }

    /// Prepares a ray; `None` for an invalid ray ([`Ray::is_valid`]), which misses.
    fn prepare(&self, ray: &Ray) -> Option<Self::Prepared>;

    /// The closest hit of primitive `i` with t in (t_min, `t_max`). `Hit::prim` is
    /// the id the set reports for it (`i` for a mesh; offset ids for a scene) and
    /// the normal may be left for [`Primitives::finish`].
    fn prim_intersect(&self, i: usize, ray: &Self::Prepared, t_max: f32) -> Option<Hit>;

    /// Whether primitive `i` is hit with t in (t_min, `t_max`).
    fn prim_occluded(&self, i: usize, ray: &Self::Prepared, t_max: f32) -> bool {
        self.prim_intersect(i, ray, t_max).is_some()
    }

    /// Completes the winning hit (its normal) for the original ray.
    fn finish(&self, _ray: &Ray, hit: Hit) -> Hit {
        hit
    }

    /// The box of the part of primitive `i` inside `clip` (k-d tree split
    /// clipping); at least conservative: the default is `bounds(i) ∩ clip`.
    fn clipped_bounds(&self, i: usize, clip: &Aabb) -> Aabb {
        self.prim_bounds(i).intersection(*clip)
    }

    /// The supporting plane `(unit normal n, offset d)` with n·p = d for planar
    /// primitives (the BSP tree's candidate splitting planes).
    fn plane(&self, _i: usize) -> Option<(Vec3, f32)> {
        None
    }

    /// The vertices of a polygonal primitive, for exact plane classification by
    /// the BSP tree (`None`: classify by the bounding box).
    fn polygon(&self, _i: usize) -> Option<[Vec3; 3]> {
        None
    }

    /// The set as a triangle mesh, if it is one: lets structures use layouts
    /// specialised for triangles (e.g. [`WideBvh`](super::WideBvh)'s gathered
    /// leaves).
    fn triangles(&self) -> Option<&TriangleMesh> {
        None
    }

    /// How many primitive ids the set reports (≥ `len()` when an element, such as a
    /// mesh inside a scene, carries several).
    fn primitive_ids(&self) -> u32 {
        self.len() as u32
    }

    /// The shading normal at a hit the set reported.
    fn prim_shading_normal(&self, hit: &Hit) -> Vec3 {
        hit.normal
    }
}

impl Primitives for TriangleMesh {
    type Prepared = WatertightRay;

    fn len(&self) -> usize {
        self.triangle_count()
    }

    fn prim_bounds(&self, i: usize) -> Aabb {
        Aabb::from_points(self.triangle(i))
    }

    fn total_bounds(&self) -> Aabb {
        Shape::bounds(self)
    }

    fn prepare(&self, ray: &Ray) -> Option<WatertightRay> {
        WatertightRay::new(ray)
    }

    #[inline(always)]
    fn prim_intersect(&self, i: usize, ray: &WatertightRay, t_max: f32) -> Option<Hit> {
        let [a, b, c] = self.triangle(i);
        let mut r = *ray;
        r.t_max = t_max;
        let (t, u, v) = r.intersect(a, b, c)?;
        Some(Hit { t, prim: i as u32, u, v, normal: Vec3::ZERO })
    }

    fn finish(&self, ray: &Ray, mut hit: Hit) -> Hit {
        hit.normal = self.geometric_normal(hit.prim as usize, ray.dir);
        hit
    }

    fn clipped_bounds(&self, i: usize, clip: &Aabb) -> Aabb {
        clip_triangle(self.triangle(i), clip)
    }

    fn plane(&self, i: usize) -> Option<(Vec3, f32)> {
        // In f64: the f32 cross product of a needle can be subnormal or zero.
        let [a, b, c] = self.triangle(i).map(Vec3::as_dvec3);
        let n = (b - a).cross(c - a).try_normalize()?.as_vec3();
        Some((n, n.dot(a.as_vec3())))
    }

    fn polygon(&self, i: usize) -> Option<[Vec3; 3]> {
        Some(self.triangle(i))
    }

    fn triangles(&self) -> Option<&TriangleMesh> {
        Some(self)
    }

    fn prim_shading_normal(&self, hit: &Hit) -> Vec3 {
        Shape::shading_normal(self, hit)
    }
}

/// Any shapes as a primitive set: element `i` is primitive `i` (its own primitive
/// ids, if it has several, are not renumbered: use a [`Scene`](crate::scene::Scene)
/// for that).
#[derive(Clone, Debug, Default)]
pub struct ShapeList<S> {
    shapes: Vec<S>,
    bounds: Vec<Aabb>,
}

impl<S: Shape> ShapeList<S> {
    /// A set of `shapes`.
    pub fn new(shapes: Vec<S>) -> Self {
        let bounds = shapes.iter().map(|s| s.bounds()).collect();
        ShapeList { shapes, bounds }
    }

    /// The shapes.
    pub fn shapes(&self) -> &[S] {
        &self.shapes
    }
}

impl<S: Shape> Primitives for ShapeList<S> {
    type Prepared = Ray;

    fn len(&self) -> usize {
        self.shapes.len()
    }

    fn prim_bounds(&self, i: usize) -> Aabb {
        self.bounds[i]
    }

    fn prepare(&self, ray: &Ray) -> Option<Ray> {
        ray.is_valid().then_some(*ray)
    }

    fn prim_intersect(&self, i: usize, ray: &Ray, t_max: f32) -> Option<Hit> {
        let mut h = self.shapes[i].intersect(&Ray { t_max, ..*ray })?;
        h.prim = i as u32;
        Some(h)
    }

    fn prim_occluded(&self, i: usize, ray: &Ray, t_max: f32) -> bool {
        self.shapes[i].occluded(&Ray { t_max, ..*ray })
    }

    fn prim_shading_normal(&self, hit: &Hit) -> Vec3 {
        match self.shapes.get(hit.prim as usize) {
            Some(s) => s.shading_normal(&Hit { prim: 0, ..*hit }),
            None => hit.normal,
        }
    }
}
