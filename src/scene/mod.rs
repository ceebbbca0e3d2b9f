//! Scenes: objects in order, each taking a contiguous range of primitive ids.
//!
//! Primitive ids follow the objects in file order; a mesh takes as many ids as it
//! has triangles, in its own order (design.md). The scene answers queries by brute
//! force over its objects; the accelerators answer the same queries faster.

#[cfg(feature = "scene")]
mod file;
mod geometry;
#[cfg(feature = "scene")]
mod world_file;

#[cfg(feature = "scene")]
pub use file::{load_scene, load_scene_or_mesh, parse_scene};
pub use geometry::{AccelMesh, Geometry};
#[cfg(feature = "scene")]
pub use world_file::{load_world, parse_world};

use crate::accel::{Accel, AccelKind, AccelStats, AnyAccel};
use crate::{Aabb, Hit, Ray, Shape};
use alloc::vec::Vec;
use glam::Vec3;

/// Objects with their primitive-id ranges, and optionally a top-level accelerator
/// over the objects (each mesh object carries its own: the two-level structure).
#[derive(Clone, Debug, Default)]
pub struct Scene {
    objects: Vec<Geometry>,
    /// `first_prim[k]` is object k's first id; one more entry holds the total.
    first_prim: Vec<u32>,
    bounds: Aabb,
    accel: Option<AnyAccel>,
}

impl Scene {
    /// The empty scene.
    pub fn new() -> Scene {
        Scene { objects: Vec::new(), first_prim: alloc::vec![0], bounds: Aabb::EMPTY, accel: None }
    }

    /// Builds the top-level accelerator over the objects (replacing any). Until
    /// then, and after any [`Scene::push`], queries visit every object.
    pub fn accelerate(&mut self, kind: AccelKind) {
        self.accel = None;
        self.accel = Some(AnyAccel::build(self, &kind));
    }

    /// The statistics of all the scene's accelerators together: the top level and
    /// every distinct mesh's (a mesh instanced many times counts once). Sizes and
    /// build times add up; depth is the top level's plus the deepest mesh's.
    pub fn accel_stats(&self) -> AccelStats {
        let mut total = self.accel.as_ref().map(Accel::<Scene>::stats).unwrap_or_default();
        let mut seen: Vec<*const AccelMesh> = Vec::new();
        let mut deepest = 0;
        let mut stack: Vec<&Geometry> = self.objects.iter().collect();
        while let Some(g) = stack.pop() {
            match g {
                Geometry::Instance(i) => stack.push(i.shape()),
                Geometry::Mesh(m) if !seen.contains(&alloc::sync::Arc::as_ptr(m)) => {
                    seen.push(alloc::sync::Arc::as_ptr(m));
                    let s = Accel::<crate::TriangleMesh>::stats(m.accel());
                    if total.name.is_empty() || total.name == "brute" {
                        total.name = s.name;
                    }
                    total.nodes += s.nodes;
                    total.leaves += s.leaves;
                    total.references += s.references;
                    total.primitives += s.primitives;
                    total.max_leaf = total.max_leaf.max(s.max_leaf);
                    total.bytes += s.bytes;
                    total.build_seconds += s.build_seconds;
                    deepest = deepest.max(s.depth);
                }
                _ => {}
            }
        }
        total.depth += deepest;
        total.primitives = self.primitive_count() as usize;
        total
    }

    /// Appends an object; its ids follow those already in the scene. Drops the
    /// top-level accelerator (call [`Scene::accelerate`] again).
    pub fn push(&mut self, object: Geometry) {
        self.accel = None;
        if self.first_prim.is_empty() {
            self.first_prim.push(0);
        }
        let next = self.primitive_count().saturating_add(object.primitive_count());
        self.bounds = self.bounds.union(object.bounds());
        self.objects.push(object);
        self.first_prim.push(next);
    }

    /// The objects, in order.
    pub fn objects(&self) -> &[Geometry] {
        &self.objects
    }

    /// The first primitive id of object `k`.
    pub fn first_prim(&self, k: usize) -> u32 {
        self.first_prim[k]
    }

    /// The object holding primitive `prim` and the primitive's number within it.
    pub fn locate(&self, prim: u32) -> Option<(usize, u32)> {
        if prim >= self.primitive_count() {
            return None;
        }
        // The last object whose first id is ≤ prim (objects with no ids are skipped).
        let k = self.first_prim.partition_point(|&f| f <= prim) - 1;
        Some((k, prim - self.first_prim[k]))
    }
}

/// A scene is a primitive set of its objects (element k = object k), reporting
/// scene-wide primitive ids: the top level of the two-level structure.
impl crate::accel::Primitives for Scene {
    type Prepared = Ray;

    fn len(&self) -> usize {
        self.objects.len()
    }

    fn prim_bounds(&self, i: usize) -> Aabb {
        self.objects[i].bounds()
    }

    fn total_bounds(&self) -> Aabb {
        self.bounds
    }

    fn prepare(&self, ray: &Ray) -> Option<Ray> {
        ray.is_valid().then_some(*ray)
    }

    #[inline]
    fn prim_intersect(&self, i: usize, ray: &Ray, t_max: f32) -> Option<Hit> {
        let mut h = self.objects[i].intersect(&Ray { t_max, ..*ray })?;
        h.prim += self.first_prim[i];
        Some(h)
    }

    #[inline]
    fn prim_occluded(&self, i: usize, ray: &Ray, t_max: f32) -> bool {
        self.objects[i].occluded(&Ray { t_max, ..*ray })
    }

    fn primitive_ids(&self) -> u32 {
        self.primitive_count()
    }

    fn prim_shading_normal(&self, hit: &Hit) -> Vec3 {
        Shape::shading_normal(self, hit)
    }
}

impl Shape for Scene {
    fn bounds(&self) -> Aabb {
        self.bounds
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        if let Some(a) = &self.accel {
            return a.intersect(self, ray);
        }
        let mut r = *ray;
        let mut best = None;
        for (k, object) in self.objects.iter().enumerate() {
            if let Some(mut h) = object.intersect(&r) {
                h.prim += self.first_prim[k];
                r.t_max = h.t;
                best = Some(h);
            }
        }
        best
    }

    fn occluded(&self, ray: &Ray) -> bool {
        if let Some(a) = &self.accel {
            return a.occluded(self, ray);
        }
        self.objects.iter().any(|o| o.occluded(ray))
    }

    fn spawn_error(&self, p: Vec3, hit: &Hit) -> Option<f32> {
        let (k, local) = self.locate(hit.prim)?;
        self.objects[k].spawn_error(p, &Hit { prim: local, ..*hit })
    }

    fn shading_normal(&self, hit: &Hit) -> Vec3 {
        match self.locate(hit.prim) {
            Some((k, local)) => self.objects[k].shading_normal(&Hit { prim: local, ..*hit }),
            None => hit.normal,
        }
    }

    fn primitive_count(&self) -> u32 {
        self.first_prim.last().copied().unwrap_or(0)
    }
}
