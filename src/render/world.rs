//! The world a render sees: the scene's geometry (primitive ids as `lancer trace`
//! numbers them), a material for every primitive, the lights, the camera and the
//! render settings.

use super::{AreaLight, AreaSampling, Light, Material};
use crate::accel::AccelKind;
use crate::scene::{Geometry, Scene};
use crate::{Camera, CameraError, Shape};
use alloc::sync::Arc;
use alloc::vec::Vec;
use glam::Vec3;

/// Deepest recursion the renderer accepts (camera ray = depth 0).
pub const MAX_DEPTH_LIMIT: u32 = 64;
/// Most samples per pixel the renderer accepts.
pub const MAX_SPP: u32 = 4096;

/// Which material each primitive of an object has.
#[derive(Clone, Debug, PartialEq)]
pub enum MaterialBinding {
    /// One material for the whole object.
    Uniform(u32),
    /// One per primitive (an OBJ mesh's `usemtl` groups), by the object's own
    /// primitive number; shared by every instance of the mesh.
    PerPrimitive(Arc<[u32]>),
}

/// The camera as the scene gives it, so that a new resolution keeps its intent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraSpec {
    /// The lecture's parameters: a new resolution keeps the image plane l, r, b, t.
    Lecture(Camera),
    /// Look-at with a vertical field of view: a new resolution keeps the fov and
    /// takes its aspect ratio from the pixels.
    LookAt {
        /// Eye position.
        eye: Vec3,
        /// Point looked at.
        target: Vec3,
        /// Up vector.
        up: Vec3,
        /// Vertical field of view in degrees.
        vfov: f32,
        /// Default horizontal resolution.
        nx: u32,
        /// Default vertical resolution.
        ny: u32,
    },
}

impl CameraSpec {
    /// The resolution the scene asks for.
    pub fn resolution(&self) -> (u32, u32) {
        match *self {
            CameraSpec::Lecture(c) => (c.nx, c.ny),
            CameraSpec::LookAt { nx, ny, .. } => (nx, ny),
        }
    }

    /// The resolution with a width and/or height override: one given alone keeps
    /// the scene's aspect ratio (rounded, at least 1).
    pub fn resolution_with(&self, width: Option<u32>, height: Option<u32>) -> (u32, u32) {
        let (nx, ny) = self.resolution();
        match (width, height) {
            (Some(w), Some(h)) => (w, h),
            (Some(w), None) => (w, (libm::round(w as f64 * ny as f64 / nx as f64) as u32).max(1)),
            (None, Some(h)) => ((libm::round(h as f64 * nx as f64 / ny as f64) as u32).max(1), h),
            (None, None) => (nx, ny),
        }
    }

    /// The camera at resolution `nx × ny`.
    pub fn camera(&self, nx: u32, ny: u32) -> Result<Camera, CameraError> {
        match *self {
            CameraSpec::Lecture(c) => {
                if nx == 0 || ny == 0 {
                    return Err(CameraError::ZeroResolution);
                }
                Ok(Camera { nx, ny, ..c })
            }
            CameraSpec::LookAt { eye, target, up, vfov, .. } => Camera::look_at(eye, target, up, vfov, nx, ny),
        }
    }
}

/// Settings of the Whitted integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Deepest secondary ray (camera rays are depth 0; a ray at this depth spawns
    /// none). At most [`MAX_DEPTH_LIMIT`].
    pub max_depth: u32,
    /// A secondary ray whose weight (the largest channel of the product of the
    /// k_r / k_t along its path) falls under this is not cast.
    pub min_weight: f32,
    /// Samples per pixel (at most [`MAX_SPP`]).
    pub spp: u32,
    /// The area-light strategy.
    pub area: AreaSampling,
    /// Seed of the per-pixel random streams.
    pub seed: u64,
    /// Radiance of rays that hit nothing.
    pub background: Vec3,
    /// Uniform ambient radiance: adds albedo·ambient (the lecture's k_a·I_a).
    pub ambient: Vec3,
    /// Index of refraction of the medium around everything (1 for air).
    pub ambient_ior: f32,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            max_depth: 8,
            min_weight: 1.0 / 512.0,
            spp: 1,
            area: AreaSampling::default(),
            seed: 0,
            background: Vec3::ZERO,
            ambient: Vec3::ZERO,
            ambient_ior: 1.0,
        }
    }
}

impl RenderSettings {
    /// Why the settings are refused, if they are.
    pub fn validate(&self) -> Result<(), &'static str> {
        if self.max_depth > MAX_DEPTH_LIMIT {
            return Err("max depth must be at most 64");
        }
        if !(self.spp >= 1 && self.spp <= MAX_SPP) {
            return Err("samples per pixel must be in 1..=4096");
        }
        if !(self.min_weight.is_finite() && self.min_weight >= 0.0) {
            return Err("the minimum weight must be finite and non-negative");
        }
        if self.area.checked().is_none() {
            return Err("area-light samples must be in 1..=4096 (n in 1..=64 for n x n)");
        }
        let color = |c: Vec3| c.is_finite() && c.cmpge(Vec3::ZERO).all();
        if !color(self.background) || !color(self.ambient) {
            return Err("background and ambient must be finite and non-negative");
        }
        if !(self.ambient_ior.is_finite() && self.ambient_ior > 0.0) {
            return Err("the ambient index of refraction must be finite and positive");
        }
        Ok(())
    }
}

/// Geometry, materials, lights, camera and settings.
///
/// ```
/// use lancer::render::{CameraSpec, Light, Material, World, render};
/// use lancer::scene::Geometry;
/// use lancer::{Camera, Sphere, glam::Vec3};
/// let cam = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 40.0, 16, 12).unwrap();
/// let mut world = World::new(CameraSpec::Lecture(cam));
/// let red = world.add_material(Material::lambert(Vec3::new(0.8, 0.1, 0.1))).unwrap();
/// world.add_object(Geometry::Sphere(Sphere::new(Vec3::ZERO, 1.0).unwrap()), red);
/// world.add_light(Light::point(Vec3::new(0.0, 0.0, 4.0), Vec3::splat(10.0)).unwrap());
/// world.accelerate(Default::default());
/// let (image, stats) = render(&world, &cam).unwrap();
/// assert!(image.get(8, 6).x > 0.1 && image.get(0, 0) == Vec3::ZERO);
/// assert!(stats.shadow_point > 0);
/// ```
#[derive(Clone, Debug)]
pub struct World {
    scene: Scene,
    materials: Vec<Material>,
    bindings: Vec<MaterialBinding>,
    lights: Vec<Light>,
    area_lights: Vec<AreaLight>,
    /// The camera.
    pub camera: CameraSpec,
    /// The integrator's settings.
    pub settings: RenderSettings,
}

impl World {
    /// An empty world seen by `camera`, with material 0 the default
    /// ([`Material::default`]) and default settings.
    pub fn new(camera: CameraSpec) -> World {
        World {
            scene: Scene::new(),
            materials: alloc::vec![Material::default()],
            bindings: Vec::new(),
            lights: Vec::new(),
            area_lights: Vec::new(),
            camera,
            settings: RenderSettings::default(),
        }
    }

    /// Adds a material; its id, or why it is refused ([`Material::validate`]).
    pub fn add_material(&mut self, m: Material) -> Result<u32, &'static str> {
        m.validate()?;
        self.materials.push(m);
        Ok(self.materials.len() as u32 - 1)
    }

    /// Appends an object with one material (ids beyond the materials fall back to
    /// material 0). Drops the accelerator: call [`World::accelerate`] when done.
    pub fn add_object(&mut self, object: Geometry, material: u32) {
        self.add_object_with(object, MaterialBinding::Uniform(material));
    }

    /// Appends an object with per-primitive materials.
    pub fn add_object_with(&mut self, object: Geometry, binding: MaterialBinding) {
        self.scene.push(object);
        self.bindings.push(binding);
    }

    /// Adds a light.
    pub fn add_light(&mut self, light: Light) {
        if let Light::Area(a) = light {
            self.area_lights.push(a);
        }
        self.lights.push(light);
    }

    /// Builds the scene's accelerators (every mesh's and the top level).
    pub fn accelerate(&mut self, kind: AccelKind) {
        self.scene.accelerate(kind);
    }

    /// The geometry.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The lights, in order.
    pub fn lights(&self) -> &[Light] {
        &self.lights
    }

    /// The area lights alone (the ones camera and mirror rays can see).
    pub fn area_lights(&self) -> &[AreaLight] {
        &self.area_lights
    }

    /// The materials; id 0 is the default.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// The object holding primitive `prim` and that primitive's material.
    #[inline]
    pub fn material_at(&self, prim: u32) -> (usize, &Material) {
        let Some((k, local)) = self.scene.locate(prim) else { return (usize::MAX, &self.materials[0]) };
        let id = match self.bindings.get(k) {
            Some(MaterialBinding::Uniform(m)) => *m,
            Some(MaterialBinding::PerPrimitive(ids)) => ids.get(local as usize).copied().unwrap_or(0),
            None => 0,
        };
        (k, self.materials.get(id as usize).unwrap_or(&self.materials[0]))
    }

    /// Total primitive ids of the geometry.
    pub fn primitive_count(&self) -> u32 {
        self.scene.primitive_count()
    }
}
