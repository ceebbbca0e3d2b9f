//! Target `whitted`: the Whitted tracer on a tiny arbitrary world — up to four
//! objects (spheres, planes, disks, triangles, tori, an instanced sphere) with
//! arbitrary valid materials (mirror, glass with or without Fresnel, thin, emissive,
//! Phong lobes of any exponent), up to three lights of every kind, any settings
//! the renderer accepts — traced for at most 4×4 pixels.
//!
//! Checked: every sample's radiance is finite and non-negative in every channel;
//! every traced ray (seen by a [`RayObserver`]) has a depth ≤ `max_depth`, a
//! finite path weight in [0, 1] per channel (a product of k_r, k_t ≤ 1), and a
//! valid (or deliberately empty) query; and the number of rays per camera sample
//! is within the recursion's bound: at most 2^(D+1) − 1 surface visits for depth
//! D (one reflection and one refraction per visit), each casting at most one
//! shadow ray per delta light and n per area light.
//!
//! The integrator replaces a non-finite sample by 0 as a last line of defence
//! (`Whitted::trace`); the path weights, which every secondary ray carries, are
//! checked before that.

use crate::input::{finite_f32, magnitude, moderate, moderate_vec3, wild_f32};
use arbitrary::{Result, Unstructured};
use lancer::accel::AccelKind;
use lancer::glam::Vec3;
use lancer::render::{
    AreaSampling, CameraSpec, FresnelMode, Highlight, Light, Material, Pcg32, RayEvent, RayObserver, RayStats,
    RenderSettings, Whitted, World,
};
use lancer::scene::Geometry;
use lancer::{Disk, Instance, Plane, Sphere, Torus, Transform, Triangle};

/// Panics if a render of the world decoded from `data` breaks the contract.
pub fn check(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(Some((world, nx, ny))) = world(&mut u) else { return };
    let Ok(camera) = world.camera.camera(nx, ny) else { return };
    let s = world.settings;
    let tracer = Whitted::new(&world);
    let area = world.area_lights().len() as u64;
    let delta = world.lights().len() as u64 - area;
    let shadow_per_visit = delta + area * s.area.count() as u64;
    let visits = (1u64 << (s.max_depth + 1)) - 1;
    let bound = visits * (1 + shadow_per_visit);
    for j in 0..ny {
        for i in 0..nx {
            let mut rng = Pcg32::for_pixel(s.seed, i, j);
            let mut stats = RayStats::default();
            for k in 0..s.spp {
                let ray = camera.ray_through(i as f32 + 0.5, j as f32 + (k as f32 + 0.5) / s.spp as f32);
                let mut seen = Seen { max_depth: s.max_depth, rays: 0, what: (i, j, k) };
                let c = tracer.trace_observed(&ray, &mut rng, &mut stats, &mut seen);
                assert!(
                    c.is_finite() && c.cmpge(Vec3::ZERO).all(),
                    "radiance {c} at pixel ({i}, {j}) sample {k}: {world:?}"
                );
                assert!(seen.rays <= bound, "{} rays for one sample, bound {bound}: {world:?}", seen.rays);
            }
        }
    }
}

/// The observer: per-ray checks and a count.
struct Seen {
    max_depth: u32,
    rays: u64,
    what: (u32, u32, u32),
}

impl RayObserver for Seen {
    fn traced(&mut self, e: &RayEvent) {
        self.rays += 1;
        assert!(e.depth <= self.max_depth, "depth {} > {} at {:?}: {e:?}", e.depth, self.max_depth, self.what);
        let w = e.weight;
        assert!(
            w.is_finite() && w.cmpge(Vec3::ZERO).all() && w.cmple(Vec3::splat(1.0 + 1e-5)).all(),
            "path weight {w} at {:?}: {e:?}",
            self.what
        );
    }
}

/// A colour in [0, 1]³ (often exactly 0 or 1).
fn unit3(u: &mut Unstructured) -> Result<Vec3> {
    let c = |u: &mut Unstructured| -> Result<f32> {
        Ok(match u.int_in_range(0u8..=3)? {
            0 => 0.0,
            1 => 1.0,
            _ => moderate(u)?.abs() / 8.0,
        })
    };
    Ok(Vec3::new(c(u)?, c(u)?, c(u)?))
}

/// A non-negative colour of any magnitude (lobes, emission, light power).
fn power3(u: &mut Unstructured) -> Result<Vec3> {
    Ok(unit3(u)? * if u.ratio(1u8, 8u8)? { magnitude(u, 30)? } else { magnitude(u, 2)? })
}

fn material(u: &mut Unstructured) -> Result<Material> {
    let mirror = unit3(u)?;
    // mirror + transparency ≤ 1 per channel.
    let transparency = (Vec3::ONE - mirror) * unit3(u)?;
    Ok(Material {
        diffuse: unit3(u)?,
        specular: power3(u)?,
        shininess: if u.ratio(1u8, 8u8)? { finite_f32(u)?.abs() } else { moderate(u)?.abs() * 100.0 },
        highlight: if u.arbitrary()? { Highlight::Phong } else { Highlight::BlinnPhong },
        mirror,
        transparency,
        ior: if u.ratio(1u8, 8u8)? { wild_f32(u)?.abs() } else { 0.25 + moderate(u)?.abs() / 2.0 },
        fresnel: match u.int_in_range(0u8..=2)? {
            0 => FresnelMode::Off,
            1 => FresnelMode::Schlick,
            _ => FresnelMode::Exact,
        },
        emission: if u.ratio(1u8, 4u8)? { power3(u)? } else { Vec3::ZERO },
        thin: u.ratio(1u8, 4u8)?,
    })
}

fn object(u: &mut Unstructured) -> Result<Option<Geometry>> {
    let c = moderate_vec3(u)?;
    let r = 0.05 + moderate(u)?.abs() / 4.0;
    Ok(match u.int_in_range(0u8..=6)? {
        0 | 1 => Sphere::new(c, r).map(Geometry::Sphere),
        2 => Plane::new(c, moderate_vec3(u)?).map(Geometry::Plane),
        3 => Disk::new(c, moderate_vec3(u)?, r).map(Geometry::Disk),
        4 => Some(Geometry::Triangle(Triangle::new(c, c + moderate_vec3(u)?, c + moderate_vec3(u)?))),
        5 => Torus::new(r * 2.0, r * (0.1 + moderate(u)?.abs() / 9.0)).and_then(|t| {
            let xf = Transform::translate(c)?;
            Some(Geometry::Instance(Box::new(Instance::new(Geometry::Torus(t), xf))))
        }),
        _ => {
            let xf = Transform::scale(Vec3::new(magnitude(u, 1)?, magnitude(u, 1)?, magnitude(u, 1)?))
                .and_then(|x| Transform::translate(c).and_then(|t| x.then(&t)));
            match (Sphere::new(Vec3::ZERO, r), xf) {
                (Some(s), Some(xf)) => Some(Geometry::Instance(Box::new(Instance::new(Geometry::Sphere(s), xf)))),
                _ => None,
            }
        }
    })
}

fn light(u: &mut Unstructured) -> Result<Option<Light>> {
    let p = moderate_vec3(u)?;
    let power = power3(u)?;
    Ok(match u.int_in_range(0u8..=5)? {
        0 => Light::point(p, power),
        1 => Light::directional(moderate_vec3(u)?, power),
        2 => Light::spot(p, moderate_vec3(u)?, power, moderate(u)?.abs() * 20.0, moderate(u)?.abs() * 20.0),
        3 => Light::parallelogram(p, moderate_vec3(u)?, moderate_vec3(u)?, power, u.arbitrary()?),
        4 => Light::disk(p, moderate_vec3(u)?, moderate(u)?.abs() / 4.0, power, u.arbitrary()?),
        _ => Light::sphere(p, moderate(u)?.abs() / 4.0, power),
    })
}

/// A world and its resolution (`None`: the decoded settings were refused).
fn world(u: &mut Unstructured) -> Result<Option<(World, u32, u32)>> {
    let (nx, ny) = (u.int_in_range(1u32..=4)?, u.int_in_range(1u32..=4)?);
    let eye = moderate_vec3(u)? * 2.0;
    let target = if u.ratio(1u8, 4u8)? { moderate_vec3(u)? } else { Vec3::ZERO };
    let up = if u.ratio(1u8, 4u8)? { moderate_vec3(u)? } else { Vec3::Y };
    let vfov = if u.ratio(1u8, 8u8)? { wild_f32(u)? } else { 1.0 + moderate(u)?.abs() * 22.0 };
    let mut w = World::new(CameraSpec::LookAt { eye, target, up, vfov, nx, ny });
    for _ in 0..u.int_in_range(1usize..=4)? {
        let m = w.add_material(material(u)?).unwrap_or(0);
        if let Some(g) = object(u)? {
            w.add_object(g, m);
        }
    }
    for _ in 0..u.int_in_range(0usize..=3)? {
        if let Some(l) = light(u)? {
            w.add_light(l);
        }
    }
    let settings = RenderSettings {
        max_depth: u.int_in_range(0u32..=6)?,
        min_weight: if u.arbitrary()? { 0.0 } else { 1.0 / 512.0 },
        spp: u.int_in_range(1u32..=2)?,
        area: match u.int_in_range(0u8..=2)? {
            0 => AreaSampling::Grid { n: u.int_in_range(1u32..=2)? },
            1 => AreaSampling::Stratified { n: u.int_in_range(1u32..=2)? },
            _ => AreaSampling::MonteCarlo { samples: u.int_in_range(1u32..=4)? },
        },
        seed: u.arbitrary()?,
        background: unit3(u)?,
        ambient: unit3(u)?,
        ambient_ior: if u.ratio(1u8, 8u8)? { wild_f32(u)?.abs() } else { 0.5 + moderate(u)?.abs() / 4.0 },
    };
    if settings.validate().is_err() {
        return Ok(None);
    }
    w.settings = settings;
    let kinds = AccelKind::ALL;
    w.accelerate(kinds[u.choose_index(kinds.len())?]);
    Ok(Some((w, nx, ny)))
}
