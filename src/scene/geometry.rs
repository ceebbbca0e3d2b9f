//! The closed set of shapes a scene holds, dispatched by `match` (no vtable in the
//! inner loop, and `Clone` for free).

use crate::accel::{AccelKind, Accelerated, AnyAccel};
use crate::{
    Aabb, Cone, ConvexPolygon, Cylinder, Disk, Ellipsoid, Hit, Hyperboloid, Instance, Paraboloid, Plane, Polygon,
    Quadric, Ray, Shape, Sphere, Torus, Triangle, TriangleMesh,
};
use alloc::boxed::Box;
use alloc::sync::Arc;
use glam::Vec3;

/// Any shape of the kernel, or one of them under a transform.
#[derive(Clone, Debug)]
pub enum Geometry {
    /// A sphere.
    Sphere(Sphere),
    /// An infinite plane.
    Plane(Plane),
    /// A disk.
    Disk(Disk),
    /// A single triangle.
    Triangle(Triangle),
    /// A convex polygon.
    ConvexPolygon(ConvexPolygon),
    /// A general polygon.
    Polygon(Polygon),
    /// An ellipsoid.
    Ellipsoid(Ellipsoid),
    /// A cylinder (infinite or clipped, open or capped).
    Cylinder(Cylinder),
    /// A cone.
    Cone(Cone),
    /// A paraboloid.
    Paraboloid(Paraboloid),
    /// A hyperboloid of one or two sheets.
    Hyperboloid(Hyperboloid),
    /// The general quadric.
    Quadric(Quadric),
    /// A torus.
    Torus(Torus),
    /// A triangle mesh with its own accelerator, shared: instancing the same mesh
    /// costs neither a copy nor a second build.
    Mesh(Arc<AccelMesh>),
    /// A shape placed by a transform.
    Instance(Box<Instance<Geometry>>),
}

/// A triangle mesh with the accelerator chosen for it.
pub type AccelMesh = Accelerated<TriangleMesh, AnyAccel>;

impl Geometry {
    /// A mesh object, accelerated by `kind`.
    pub fn mesh(mesh: TriangleMesh, kind: AccelKind) -> Geometry {
        Geometry::Mesh(Arc::new(Accelerated::with_config(mesh, &kind)))
    }
}

macro_rules! dispatch {
    ($self:ident, $s:ident => $e:expr) => {
        match $self {
            Geometry::Sphere($s) => $e,
            Geometry::Plane($s) => $e,
            Geometry::Disk($s) => $e,
            Geometry::Triangle($s) => $e,
            Geometry::ConvexPolygon($s) => $e,
            Geometry::Polygon($s) => $e,
            Geometry::Ellipsoid($s) => $e,
            Geometry::Cylinder($s) => $e,
            Geometry::Cone($s) => $e,
            Geometry::Paraboloid($s) => $e,
            Geometry::Hyperboloid($s) => $e,
            Geometry::Quadric($s) => $e,
            Geometry::Torus($s) => $e,
            Geometry::Mesh($s) => $e,
            Geometry::Instance($s) => $e,
        }
    };
}

impl Shape for Geometry {
    fn bounds(&self) -> Aabb {
        dispatch!(self, s => s.bounds())
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        dispatch!(self, s => s.intersect(ray))
    }

    fn occluded(&self, ray: &Ray) -> bool {
        dispatch!(self, s => s.occluded(ray))
    }

    fn shading_normal(&self, hit: &Hit) -> Vec3 {
        dispatch!(self, s => s.shading_normal(hit))
    }

    fn primitive_count(&self) -> u32 {
        dispatch!(self, s => s.primitive_count())
    }

    fn spawn_error(&self, p: Vec3, hit: &Hit) -> Option<f32> {
        match self {
            // The accelerated mesh's triangles state the bound.
            Geometry::Mesh(m) => m.primitives().spawn_error(p, hit),
            g => dispatch!(g, s => s.spawn_error(p, hit)),
        }
    }
}
