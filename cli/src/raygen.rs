//! `lancer gen SCENE KIND N SEED OUT`: the usual ray sets, as `etrace gen` makes them
//! (same kinds, same camera placement, same t ranges; a different random stream).
//!
//! - `primary`: a pinhole camera at centre + (0.4, 0.3, 1.6)·extent looking at the
//!   centre of the scene's box, ⌈√N⌉² pixels over a ±0.4 square field.
//! - `random`: segments between random points of the box grown by 10%.
//! - `diffuse`: from the hit point of a random primary ray, a cosine-weighted
//!   direction about the face normal turned towards the camera; t_min = 1e-4·extent.
//! - `shadow`: from such a hit point to a point light above and beside the box;
//!   t in (1e-4·extent, 1).

use crate::error::CliError;
use clap::{Args, ValueEnum};
use lancer::accel::AccelKind;
use lancer::glam::Vec3;
use lancer::scene::{Scene, load_scene_or_mesh};
use lancer::{Aabb, Ray, Shape, orthonormal_basis};
use std::path::PathBuf;

/// Arguments of `lancer gen`.
#[derive(Args)]
pub struct GenArgs {
    /// An .obj mesh or a .toml scene file.
    scene: PathBuf,
    /// Which ray set.
    #[arg(value_enum)]
    kind: RayKind,
    /// How many rays.
    #[arg(value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    n: u64,
    /// Seed of the random stream.
    seed: u64,
    /// The ray file to write.
    out: PathBuf,
}

/// The ray sets of `lancer gen` (and of `lancer bench`).
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum, Debug)]
pub enum RayKind {
    /// Camera rays.
    Primary,
    /// Random segments through the scene's box.
    Random,
    /// Cosine-weighted bounces from primary hits.
    Diffuse,
    /// Rays from primary hits to a point light.
    Shadow,
}

/// Runs `lancer gen`.
pub fn run(args: &GenArgs) -> Result<(), CliError> {
    let scene = load_scene_or_mesh(&args.scene, AccelKind::Auto)?;
    let rays = generate(&scene, args.kind, args.n as usize, args.seed);
    std::fs::write(&args.out, lancer::io::encode_rays(&rays)).map_err(|e| CliError::file(&args.out, e))?;
    eprintln!("wrote {} {:?} rays for {} primitives", rays.len(), args.kind, scene.primitive_count());
    Ok(())
}

/// A small xorshift stream (the generator of etrace), floats in [0, 1).
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(2654435761).wrapping_add(88172645463325252) | 1)
    }
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 * (1.0 / 16777216.0)
    }
}

/// The box of the scene's finite objects (infinite planes would make it useless).
fn finite_bounds(scene: &Scene) -> Aabb {
    let b = scene.objects().iter().map(|o| o.bounds()).filter(Aabb::is_finite).fold(Aabb::EMPTY, Aabb::union);
    if b.is_empty() { Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0)) } else { b }
}

struct View {
    eye: Vec3,
    w: Vec3,
    u: Vec3,
    v: Vec3,
    side: usize,
}

impl View {
    fn new(b: &Aabb, n: usize) -> View {
        let c = b.center();
        let ext = b.extent().max_element();
        let eye = c + Vec3::new(0.4, 0.3, 1.6) * ext;
        let w = (c - eye).normalize();
        let u = w.cross(Vec3::Y).normalize();
        let v = u.cross(w);
        View { eye, w, u, v, side: (n as f64).sqrt().ceil() as usize }
    }

    fn ray(&self, i: usize) -> Ray {
        let (px, py) = (i % self.side, i / self.side);
        let s = |p: usize| ((p as f32 + 0.5) / self.side as f32 - 0.5) * 0.8;
        Ray::new(self.eye, self.w + self.u * s(px) + self.v * s(py))
    }
}

/// Generates `n` rays of `kind` for `scene`.
pub fn generate(scene: &Scene, kind: RayKind, n: usize, seed: u64) -> Vec<Ray> {
    let mut rng = Rng::new(seed);
    let b = finite_bounds(scene);
    let view = View::new(&b, n);
    let ext = b.extent().max_element();
    let light = Vec3::new(b.center().x + ext, b.max.y + ext, b.center().z + 0.5 * ext);
    (0..n)
        .map(|i| match kind {
            RayKind::Primary => view.ray(i),
            RayKind::Random => {
                let grown = Aabb { min: b.min - b.extent() * 0.1, max: b.max + b.extent() * 0.1 };
                let mut point = || grown.min + Vec3::new(rng.next(), rng.next(), rng.next()) * (grown.max - grown.min);
                let (p, q) = (point(), point());
                Ray::new(p, q - p)
            }
            RayKind::Diffuse | RayKind::Shadow => secondary(scene, &view, kind, n, ext, light, &mut rng),
        })
        .collect()
}

/// A secondary ray from the hit of a random primary ray; after 64 misses, a ray
/// that cannot hit anything (empty interval), as etrace leaves such slots zeroed.
fn secondary(scene: &Scene, view: &View, kind: RayKind, n: usize, ext: f32, light: Vec3, rng: &mut Rng) -> Ray {
    for _ in 0..64 {
        let primary = view.ray(((rng.next() * n as f32) as usize) % n);
        let Some(hit) = scene.intersect(&primary) else { continue };
        let p = primary.at(hit.t);
        let nrm = if hit.normal.dot(primary.dir) > 0.0 { -hit.normal } else { hit.normal };
        let t_min = 1e-4 * ext;
        return match kind {
            RayKind::Diffuse => {
                let (t, bt) = orthonormal_basis(nrm);
                let (u1, u2) = (rng.next(), rng.next());
                let (r, phi) = (u1.sqrt(), std::f32::consts::TAU * u2);
                let d = t * (r * phi.cos()) + bt * (r * phi.sin()) + nrm * (1.0 - u1).max(0.0).sqrt();
                Ray::with_interval(p, d, t_min, f32::INFINITY)
            }
            _ => Ray::with_interval(p, light - p, t_min, 1.0),
        };
    }
    Ray::with_interval(Vec3::ZERO, Vec3::ZERO, 0.0, 0.0)
}
