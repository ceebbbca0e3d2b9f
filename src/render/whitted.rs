//! The lecture's recursive ray tracer (Whitted, "An Improved Illumination Model for
//! Shaded Display", CACM 1980):
//!
//! ```text
//! RayTrace(r): first intersection of r; the background if none; else
//!   Shade() = local model × shadow rays to each light
//!           + k_r · RayTrace(reflected) + k_t · RayTrace(refracted)
//! ```
//!
//! terminated when nothing is hit, when a ray's weight (the product of the k_r/k_t
//! on its path) falls under [`RenderSettings::min_weight`], or at
//! [`RenderSettings::max_depth`]. Shadow rays are any-hit queries
//! ([`Shape::occluded`]). Everything is in world space: hits of objects under
//! transforms come back with world-space normals, and shading normals come from
//! [`Shape::shading_normal`] (barycentric Phong normals for meshes, the gradient for
//! implicit surfaces). No allocation per ray: the recursion is bounded by the
//! maximum depth, and the media a ray is inside travel in a fixed-capacity
//! [`MediumStack`] copied with each refracted ray.
//!
//! What a scene does not need is skipped, and counted in [`RayStats`]: no shadow
//! ray toward a light (or light sample) behind the surface; none at all from a
//! surface without a local term; no refraction ray at opaque surfaces; no
//! reflection ray without a mirror term; no ray under the weight threshold; and a
//! scene without area lights never enters their code.

use super::sampling::pixel_sample;
use super::{Image, Light, Material, MediumStack, Pcg32, RayStats, RenderSettings, World};
use crate::optics::{reflect, refract};
use crate::{Camera, Hit, Ray, Shape, SurfacePoint};
use glam::Vec3;

/// What a ray was for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayKind {
    /// From the camera (depth 0).
    Camera,
    /// Mirror reflection.
    Reflection,
    /// Refraction through a dielectric interface.
    Refraction,
    /// Toward a light or a light sample (any-hit).
    Shadow,
}

/// What a traced ray found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// Nothing: the background.
    Miss,
    /// A surface.
    Surface {
        /// The hit point (world space).
        point: Vec3,
        /// The object hit (its index in the scene).
        object: usize,
        /// The hit record (world-space geometric normal).
        hit: Hit,
    },
    /// An area light, seen before any surface.
    Emitter {
        /// Its index among the world's area lights.
        light: usize,
        /// Where.
        point: Vec3,
    },
    /// A shadow ray: whether it found an occluder.
    Shadow {
        /// Occluded.
        occluded: bool,
    },
}

/// One traced ray, reported to a [`RayObserver`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayEvent {
    /// What the ray was for.
    pub kind: RayKind,
    /// The ray as traced (offset origin, interval).
    pub ray: Ray,
    /// Its depth (camera rays 0; shadow rays that of the surface they leave).
    pub depth: u32,
    /// Its weight: the product of the k_r and k_t on its path (1 for camera rays).
    pub weight: Vec3,
    /// What it found.
    pub outcome: Outcome,
}

/// Sees every ray the integrator traces, for tests and debugging (`()` sees
/// nothing and costs nothing).
pub trait RayObserver {
    /// Called once per traced ray, after its query.
    fn traced(&mut self, event: &RayEvent);
}

impl RayObserver for () {
    #[inline(always)]
    fn traced(&mut self, _: &RayEvent) {}
}

/// Per-sample state threaded through the recursion.
struct Ctx<'a, O> {
    rng: &'a mut Pcg32,
    stats: &'a mut RayStats,
    observer: &'a mut O,
}

/// The Whitted integrator over a [`World`].
#[derive(Clone, Copy, Debug)]
pub struct Whitted<'w> {
    world: &'w World,
    settings: RenderSettings,
    /// Shadow rays a naive tracer casts at every hit (for the skip counters).
    shadow_rays_per_hit: u64,
}

impl<'w> Whitted<'w> {
    /// The integrator with the world's own settings.
    pub fn new(world: &'w World) -> Whitted<'w> {
        Whitted::with_settings(world, world.settings)
    }

    /// The integrator with other settings (e.g. the CLI's overrides).
    pub fn with_settings(world: &'w World, settings: RenderSettings) -> Whitted<'w> {
        let area = world.area_lights().len() as u64;
        let delta = world.lights().len() as u64 - area;
        let shadow_rays_per_hit = delta + area * settings.area.count() as u64;
        Whitted { world, settings, shadow_rays_per_hit }
    }

    /// The settings in use.
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// The radiance arriving along a camera ray.
    pub fn trace(&self, ray: &Ray, rng: &mut Pcg32, stats: &mut RayStats) -> Vec3 {
        self.trace_observed(ray, rng, stats, &mut ())
    }

    /// [`trace`](Self::trace), reporting every ray to `observer`.
    pub fn trace_observed<O: RayObserver>(
        &self,
        ray: &Ray,
        rng: &mut Pcg32,
        stats: &mut RayStats,
        observer: &mut O,
    ) -> Vec3 {
        let mut ctx = Ctx { rng, stats, observer };
        let media = MediumStack::new(self.settings.ambient_ior);
        let c = self.radiance(ray, RayKind::Camera, 0, Vec3::ONE, &media, &mut ctx);
        // The integrator keeps every value finite; this is the last line of defence
        // for a pathological scene, so one bad sample cannot poison a pixel.
        if c.is_finite() { c } else { Vec3::ZERO }
    }

    /// The mean radiance of `spp` samples in pixel `(i, j)` of `camera` (camera
    /// coordinates: row j = 0 at the bottom). The random stream depends only on the
    /// seed and the pixel, so tiling and threads do not change the image.
    pub fn pixel(&self, camera: &Camera, i: u32, j: u32, stats: &mut RayStats) -> Vec3 {
        let mut rng = Pcg32::for_pixel(self.settings.seed, i, j);
        let spp = self.settings.spp.max(1);
        let mut sum = Vec3::ZERO;
        for k in 0..spp {
            let o = pixel_sample(spp, k, &mut rng);
            let ray = camera.ray_through(i as f32 + o.x, j as f32 + o.y);
            sum += self.trace(&ray, &mut rng, stats);
        }
        sum / spp as f32
    }

    /// Renders the `width × height` block of image pixels whose top-left corner is
    /// at column `x0`, row `y0` (rows from the top) into `out` (row-major).
    pub fn render_block(
        &self,
        camera: &Camera,
        (x0, y0, width, height): (u32, u32, u32, u32),
        out: &mut [Vec3],
        stats: &mut RayStats,
    ) {
        for dy in 0..height {
            let j = camera.ny - 1 - (y0 + dy);
            for dx in 0..width {
                out[(dy * width + dx) as usize] = self.pixel(camera, x0 + dx, j, stats);
            }
        }
    }

    fn radiance<O: RayObserver>(
        &self,
        ray: &Ray,
        kind: RayKind,
        depth: u32,
        weight: Vec3,
        media: &MediumStack,
        ctx: &mut Ctx<'_, O>,
    ) -> Vec3 {
        match kind {
            RayKind::Camera => ctx.stats.camera += 1,
            RayKind::Reflection => ctx.stats.reflection += 1,
            RayKind::Refraction => ctx.stats.refraction += 1,
            RayKind::Shadow => {}
        }
        let scene = self.world.scene();
        let hit = scene.intersect(ray);
        // Area lights in front of the surface (none: nothing to test).
        let lights = self.world.area_lights();
        let mut emitter = None;
        if !lights.is_empty() {
            ctx.stats.emitter_tests += 1;
            let mut nearer = Ray { t_max: hit.map_or(ray.t_max, |h| h.t), ..*ray };
            for (k, light) in lights.iter().enumerate() {
                if let Some(t) = light.intersect(&nearer) {
                    nearer.t_max = t;
                    emitter = Some((k, t));
                }
            }
        }
        let outcome = match (emitter, hit) {
            (Some((light, t)), _) => Outcome::Emitter { light, point: ray.at(t) },
            (None, Some(h)) => Outcome::Surface {
                point: ray.at(h.t),
                object: scene.locate(h.prim).map_or(usize::MAX, |l| l.0),
                hit: h,
            },
            (None, None) => Outcome::Miss,
        };
        ctx.observer.traced(&RayEvent { kind, ray: *ray, depth, weight, outcome });
        if let Some((k, _)) = emitter {
            return lights[k].radiance;
        }
        match hit {
            Some(h) => self.shade(ray, &h, depth, weight, media, ctx),
            None => self.settings.background,
        }
    }

    fn shade<O: RayObserver>(
        &self,
        ray: &Ray,
        h: &Hit,
        depth: u32,
        weight: Vec3,
        media: &MediumStack,
        ctx: &mut Ctx<'_, O>,
    ) -> Vec3 {
        let scene = self.world.scene();
        let (object, mat) = self.world.material_at(h.prim);
        let Some(d) = ray.dir.try_normalize() else { return self.settings.background };
        // The hit point with its shape's own error bound (`Shape::spawn_error`, through
        // instances and meshes): every secondary ray leaves from there.
        let sp = SurfacePoint::new(scene, ray, h);
        let wo = -d;
        let ng = h.normal;
        // Normals are not flipped toward rays by the kernel; the side the ray comes
        // from decides whether a refraction enters or leaves the object.
        let entering = d.dot(ng) < 0.0;
        let nf = if entering { ng } else { -ng };
        let ns = {
            let s = scene.shading_normal(h);
            if s.dot(nf) < 0.0 { -s } else { s }
        };

        let mut color = mat.emission + mat.diffuse * self.settings.ambient;
        if mat.has_local() {
            color += self.direct_observed(&sp, nf, ns, wo, mat, depth, ctx);
        } else {
            ctx.stats.skipped_shadow_no_local += self.shadow_rays_per_hit;
        }

        // The dielectric interface: indices on both sides, the transmitted direction
        // (about the shading normal, unless that would not cross the geometric
        // surface), and the stack beyond it.
        let transparent = mat.is_transparent();
        let (mut n1, mut n2, mut beyond) = (1.0, 1.0, Some(*media));
        let mut transmitted = None;
        if transparent {
            if mat.thin {
                (n1, n2) = if entering { (media.current(), mat.ior) } else { (mat.ior, media.current()) };
                transmitted = Some(d);
            } else {
                (n1, n2, beyond) = media.crossing(object as u32, mat.ior, entering);
                transmitted = refract(d, ns, n1, n2).filter(|t| t.dot(nf) < 0.0).or_else(|| refract(d, nf, n1, n2));
            }
        } else {
            ctx.stats.skipped_refraction_opaque += 1;
        }
        let tir = transparent && transmitted.is_none();
        if tir {
            ctx.stats.total_internal_reflection += 1;
        }
        let cos_i = wo.dot(ns).clamp(0.0, 1.0);
        let (kr, kt) = mat.specular_weights(cos_i, n1, n2, tir);

        if kr != Vec3::ZERO {
            if self.admit(weight * kr, depth, ctx.stats) {
                let mut r = reflect(d, ns);
                if r.dot(nf) <= 0.0 {
                    // An interpolated normal can reflect below the surface.
                    r = reflect(d, nf);
                }
                let next = sp.spawn_ray(r);
                color += kr * self.radiance(&next, RayKind::Reflection, depth + 1, weight * kr, media, ctx);
            }
        } else {
            ctx.stats.skipped_reflection_none += 1;
        }
        if let Some(t) = transmitted.filter(|_| kt != Vec3::ZERO)
            && self.admit(weight * kt, depth, ctx.stats)
        {
            let beyond = beyond.unwrap_or_else(|| {
                ctx.stats.media_overflow += 1;
                *media
            });
            let next = sp.spawn_ray(t);
            color += kt * self.radiance(&next, RayKind::Refraction, depth + 1, weight * kt, &beyond, ctx);
        }
        color
    }

    /// Whether a secondary ray of weight `w` leaving a surface at `depth` is cast.
    #[inline]
    fn admit(&self, w: Vec3, depth: u32, stats: &mut RayStats) -> bool {
        if depth >= self.settings.max_depth {
            stats.cut_depth += 1;
            false
        } else if w.max_element() < self.settings.min_weight {
            stats.cut_weight += 1;
            false
        } else {
            true
        }
    }

    /// The light reflected toward `wo` by the local model at the surface point `sp`
    /// (its point, error bound and geometric normal; `nf` is that normal turned to the
    /// viewer's side, `ns` the shading normal on the same side): Σ over lights of f·E with shadow rays as any-hit queries,
    /// each area light estimated by the settings' strategy.
    #[allow(clippy::too_many_arguments)]
    pub fn direct(
        &self,
        sp: &SurfacePoint,
        nf: Vec3,
        ns: Vec3,
        wo: Vec3,
        mat: &Material,
        rng: &mut Pcg32,
        stats: &mut RayStats,
    ) -> Vec3 {
        let mut ctx = Ctx { rng, stats, observer: &mut () };
        self.direct_observed(sp, nf, ns, wo, mat, 0, &mut ctx)
    }

    #[allow(clippy::too_many_arguments)]
    fn direct_observed<O: RayObserver>(
        &self,
        sp: &SurfacePoint,
        nf: Vec3,
        ns: Vec3,
        wo: Vec3,
        mat: &Material,
        depth: u32,
        ctx: &mut Ctx<'_, O>,
    ) -> Vec3 {
        let scene = self.world.scene();
        // Every shadow ray leaves on the viewer's side of the surface.
        let (p, origin) = (sp.p, sp.spawn_origin(nf));
        let mut sum = Vec3::ZERO;
        let shadow = |ray: Ray, ctx: &mut Ctx<'_, O>| {
            let occluded = scene.occluded(&ray);
            ctx.stats.shadow_occluded += occluded as u64;
            ctx.observer.traced(&RayEvent {
                kind: RayKind::Shadow,
                ray,
                depth,
                weight: Vec3::ONE,
                outcome: Outcome::Shadow { occluded },
            });
            occluded
        };
        for light in self.world.lights() {
            match light {
                Light::Area(area) => {
                    let strategy = self.settings.area;
                    let n = strategy.count();
                    if area.culled(p, nf) {
                        ctx.stats.skipped_shadow_behind += n as u64;
                        continue;
                    }
                    let mut acc = Vec3::ZERO;
                    for k in 0..n {
                        let u = strategy.sample(k, ctx.rng);
                        let Some(s) = area.sample(p, u) else {
                            ctx.stats.skipped_shadow_behind += 1;
                            continue;
                        };
                        let cos = ns.dot(s.wi);
                        if !(cos > 0.0 && nf.dot(s.wi) > 0.0) {
                            ctx.stats.skipped_shadow_behind += 1;
                            continue;
                        }
                        ctx.stats.shadow_area += 1;
                        if !shadow(Ray::segment(origin, s.point), ctx) {
                            acc += mat.brdf(ns, wo, s.wi) * (s.weight * cos);
                        }
                    }
                    sum += acc * area.radiance / n as f32;
                }
                _ => {
                    let Some(s) = light.delta(p) else {
                        ctx.stats.skipped_shadow_behind += 1;
                        continue;
                    };
                    let cos = ns.dot(s.wi);
                    if !(cos > 0.0 && nf.dot(s.wi) > 0.0) {
                        ctx.stats.skipped_shadow_behind += 1;
                        continue;
                    }
                    ctx.stats.shadow_point += 1;
                    let ray = match s.position {
                        Some(q) => Ray::segment(origin, q),
                        None => Ray::new(origin, s.wi),
                    };
                    if !shadow(ray, ctx) {
                        sum += mat.brdf(ns, wo, s.wi) * s.irradiance * cos;
                    }
                }
            }
        }
        sum
    }
}

/// Renders the world seen by `camera` on one thread with the world's settings (the
/// CLI renders tiles in parallel with the same [`Whitted::render_block`]); `None`
/// if the resolution exceeds the image guards.
pub fn render(world: &World, camera: &Camera) -> Option<(Image, RayStats)> {
    let whitted = Whitted::new(world);
    let mut stats = RayStats::default();
    let mut image = Image::new(camera.nx, camera.ny)?;
    whitted.render_block(camera, (0, 0, camera.nx, camera.ny), image.pixels_mut(), &mut stats);
    Some((image, stats))
}
