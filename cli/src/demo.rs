//! `lancer demo`: everything the lecture names in one built-in scene — mirror and
//! glass spheres (refraction, Fresnel, a water ball inside the glass one), a torus,
//! a quadric (a hyperboloid of one sheet), a smooth-shaded mesh (a torus knot with
//! averaged vertex normals), a non-convex polygon, point and area lights with soft
//! shadows — rendered to a PNG, then a short accelerator comparison on a built-in
//! mesh. Needs no file.

use crate::error::CliError;
use crate::render::{render_tiles, summary, write_png};
use lancer::accel::AccelKind;
use lancer::glam::Vec3;
use lancer::procedural::torus_knot;
use lancer::render::{AreaSampling, CameraSpec, Light, Material, World};
use lancer::scene::Geometry;
use lancer::{
    Camera, Hyperboloid, Instance, Plane, Polygon, Ray, Shape, Sheets, Sphere, Torus, Transform, TriangleMesh,
};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct DemoArgs {
    /// The PNG to write.
    #[arg(long, default_value = "demo.png")]
    pub out: PathBuf,
    /// Image width.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Image height.
    #[arg(long, default_value_t = 400)]
    pub height: u32,
    /// Samples per pixel.
    #[arg(long, default_value_t = 4)]
    pub spp: u32,
    /// Rendering threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Skip the accelerator comparison.
    #[arg(long)]
    pub no_bench: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Per-vertex normals as the area-weighted mean of the faces around each vertex
/// (the cross product's length is twice the area).
pub fn smooth(mesh: TriangleMesh) -> TriangleMesh {
    let mut n = vec![Vec3::ZERO; mesh.positions().len()];
    for (k, &[a, b, c]) in mesh.indices().iter().enumerate() {
        let [p, q, r] = mesh.triangle(k);
        let f = (q - p).cross(r - p);
        for i in [a, b, c] {
            n[i as usize] += f;
        }
    }
    let flat = mesh.clone();
    let n: Vec<Vec3> = n.iter().map(|v| v.try_normalize().unwrap_or(Vec3::Y)).collect();
    mesh.with_normals(n).unwrap_or(flat)
}

fn place(g: Geometry, t: Option<Transform>) -> Geometry {
    match t {
        Some(t) => Geometry::Instance(Box::new(Instance::new(g, t))),
        None => g,
    }
}

fn srt(scale: f32, axis: Vec3, degrees: f64, translate: Vec3) -> Option<Transform> {
    Transform::scale(Vec3::splat(scale))?
        .then(&Transform::rotate(axis, degrees)?)?
        .then(&Transform::translate(translate)?)
}

/// The demo scene (the camera at `width × height`).
pub fn demo_world(width: u32, height: u32, accel: AccelKind) -> Result<World, String> {
    let camera = CameraSpec::LookAt {
        eye: Vec3::new(0.0, 2.6, 8.5),
        target: Vec3::new(0.0, 1.0, 0.0),
        up: Vec3::Y,
        vfov: 38.0,
        nx: width,
        ny: height,
    };
    let mut w = World::new(camera);
    let m = |w: &mut World, m: Material| w.add_material(m);
    let floor = m(&mut w, Material::lambert(Vec3::new(0.72, 0.7, 0.66)))?;
    let wall = m(&mut w, Material::lambert(Vec3::new(0.45, 0.55, 0.7)))?;
    let glass = m(&mut w, Material::glass(1.5))?;
    let water = m(&mut w, Material::glass(1.33))?;
    let mirror = m(&mut w, Material { mirror: Vec3::splat(0.85), ..Material::lambert(Vec3::splat(0.05)) })?;
    let gold = m(
        &mut w,
        Material {
            specular: Vec3::new(0.6, 0.5, 0.3),
            shininess: 60.0,
            highlight: lancer::render::Highlight::BlinnPhong,
            ..Material::lambert(Vec3::new(0.75, 0.5, 0.12))
        },
    )?;
    let teal = m(
        &mut w,
        Material { specular: Vec3::splat(0.3), shininess: 40.0, ..Material::lambert(Vec3::new(0.1, 0.55, 0.5)) },
    )?;
    let red = m(&mut w, Material::lambert(Vec3::new(0.75, 0.15, 0.12)))?;
    let bad = |what: &str| format!("demo: {what}");

    w.add_object(Geometry::Plane(Plane::new(Vec3::ZERO, Vec3::Y).ok_or_else(|| bad("floor"))?), floor);
    w.add_object(Geometry::Plane(Plane::new(Vec3::new(0.0, 0.0, -4.0), Vec3::Z).ok_or_else(|| bad("wall"))?), wall);
    // Glass ball with a water ball inside (nested dielectrics), a mirror ball.
    let gc = Vec3::new(-1.1, 1.0, 1.2);
    w.add_object(Geometry::Sphere(Sphere::new(gc, 1.0).ok_or_else(|| bad("glass"))?), glass);
    w.add_object(Geometry::Sphere(Sphere::new(gc, 0.45).ok_or_else(|| bad("water"))?), water);
    w.add_object(Geometry::Sphere(Sphere::new(Vec3::new(1.6, 1.0, -0.6), 1.0).ok_or_else(|| bad("mirror"))?), mirror);
    // A torus standing tilted.
    let torus = Torus::new(0.7, 0.25).ok_or_else(|| bad("torus"))?;
    let t = srt(1.0, Vec3::X, 70.0, Vec3::new(-3.0, 0.95, -1.2)).ok_or_else(|| bad("torus transform"))?;
    w.add_object(place(Geometry::Torus(torus), Some(t)), gold);
    // A quadric: a hyperboloid of one sheet (a cooling tower).
    let tower = Hyperboloid::new(Sheets::One, 0.35, 0.6, -0.9, 0.9, true).ok_or_else(|| bad("hyperboloid"))?;
    let t = Transform::translate(Vec3::new(3.3, 0.9, 0.9)).ok_or_else(|| bad("tower transform"))?;
    w.add_object(place(Geometry::Hyperboloid(tower), Some(t)), teal);
    // A smooth-shaded mesh: a (2, 3) torus knot with averaged vertex normals.
    let knot = smooth(torus_knot(2, 3, 0.55, 0.16, 160, 16));
    let t = srt(1.0, Vec3::Y, 20.0, Vec3::new(0.3, 0.75, 1.9)).ok_or_else(|| bad("knot transform"))?;
    w.add_object(place(Geometry::mesh(knot, accel), Some(t)), red);
    // A polygon: a non-convex five-pointed star standing on the floor (nonzero rule).
    let star: Vec<Vec3> = (0..10)
        .map(|k| {
            let a = std::f32::consts::FRAC_PI_2 + k as f32 * std::f32::consts::PI / 5.0;
            let r = if k % 2 == 0 { 0.8 } else { 0.33 };
            Vec3::new(-0.6 + r * a.cos(), 1.2 + r * a.sin(), -2.6)
        })
        .collect();
    let star = Polygon::new(&star).map_err(|e| bad(&e.to_string()))?;
    w.add_object(Geometry::Polygon(star), gold);

    w.add_light(Light::point(Vec3::new(4.0, 6.0, 5.0), Vec3::splat(40.0)).ok_or_else(|| bad("point light"))?);
    let area = Light::parallelogram(
        Vec3::new(-2.5, 5.0, -0.5),
        Vec3::new(0.0, 0.0, 1.5),
        Vec3::new(1.5, 0.0, 0.0),
        Vec3::new(5.0, 4.6, 4.0),
        false,
    )
    .ok_or_else(|| bad("area light"))?;
    w.add_light(area);
    w.settings.spp = 4;
    w.settings.max_depth = 8;
    w.settings.area = AreaSampling::Stratified { n: 3 };
    w.settings.background = Vec3::new(0.02, 0.02, 0.03);
    w.settings.ambient = Vec3::splat(0.04);
    w.accelerate(accel);
    Ok(w)
}

pub fn run(args: &DemoArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    let world = demo_world(args.width, args.height, AccelKind::Auto).map_err(CliError::usage)?;
    let camera = world.camera.camera(args.width, args.height).map_err(|e| CliError::usage(e.to_string()))?;
    let mut settings = world.settings;
    settings.spp = args.spp;
    settings.validate().map_err(CliError::usage)?;
    let r = render_tiles(&world, &camera, settings, args.threads, args.quiet)?;
    write_png(&r.image, &args.out)?;
    println!("lancer demo: the lecture's scene (mirror and glass spheres, a water ball inside the glass one, a torus,");
    println!(
        "a hyperboloid, a smooth torus-knot mesh, a star polygon; a point light and an area light with soft shadows)"
    );
    println!("{}", summary(&r));
    println!("wrote {}", args.out.display());
    if !args.no_bench {
        accel_comparison();
    }
    println!("total {:.1} s", t0.elapsed().as_secs_f64());
    Ok(())
}

/// Build time and camera-ray throughput of every accelerator on a built-in mesh.
fn accel_comparison() {
    let mesh = torus_knot(3, 7, 1.0, 0.22, 1200, 40);
    let cam = Camera::look_at(Vec3::new(0.0, 0.5, 4.0), Vec3::ZERO, Vec3::Y, 45.0, 256, 256).expect("fixed camera");
    let rays: Vec<Ray> = (0..cam.ny).flat_map(|j| (0..cam.nx).map(move |i| cam.ray(i, j))).collect();
    println!();
    println!(
        "accelerators on a (3, 7) torus knot, {} triangles, {} camera rays (brute force: the first 1024):",
        mesh.triangle_count(),
        rays.len()
    );
    println!("  {:<8} {:>10} {:>10} {:>10}", "accel", "build ms", "Mrays/s", "hits");
    for kind in AccelKind::ALL {
        let t = Instant::now();
        let g = Geometry::mesh(mesh.clone(), kind);
        let build = t.elapsed().as_secs_f64();
        let set = if kind == AccelKind::Brute { &rays[..1024] } else { &rays[..] };
        let t = Instant::now();
        let hits = set.iter().filter(|r| g.intersect(r).is_some()).count();
        let secs = t.elapsed().as_secs_f64().max(1e-9);
        println!("  {:<8} {:>10.1} {:>10.2} {:>10}", kind.name(), build * 1e3, set.len() as f64 / secs / 1e6, hits);
    }
}
