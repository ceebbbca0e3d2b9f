//! `lancer soft-shadows`: the time-vs-error curve of soft shadows. A disk light
//! (radius 0.5, height 2, facing down, L = 1) behind the straight edge of a large
//! opaque square at height 1 casts a penumbra on a white floor; for each area-light
//! strategy (regular n × n grid, stratified n × n, Monte Carlo N) and sample count
//! the direct-light estimator runs at a grid of floor points across the penumbra,
//! and its RMSE against the f64 reference (`lancer::render::penumbra`) and its time
//! per shading point are reported: a table (terminal and Markdown), an SVG chart
//! (RMSE against time, log–log) and an image of the penumbra by each strategy at 16
//! samples, where the grid's bands show.

use crate::error::CliError;
use crate::render::write_png;
use lancer::accel::AccelKind;
use lancer::glam::Vec3;
use lancer::render::penumbra::{DiskOccluder, disk_irradiance};
use lancer::render::{AreaSampling, CameraSpec, Image, Light, Material, Pcg32, RayStats, Whitted, World};
use lancer::scene::Geometry;
use lancer::{Camera, ConvexPolygon, Plane};
use std::fmt::Write;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct SoftShadowArgs {
    /// Where to write soft_shadows.md, soft_shadows.svg and soft_shadow_bands.png.
    #[arg(long, default_value = "docs")]
    pub out_dir: PathBuf,
    /// Floor points per side of the measured patch (points = side²).
    #[arg(long, default_value_t = 48)]
    pub points: u32,
    /// Repeats of each timing (the fastest is kept).
    #[arg(long, default_value_t = 3)]
    pub repeat: u32,
}

const HEIGHT: f64 = 2.0;
const RADIUS: f64 = 0.5;
const OCCLUDER: f64 = 1.0;

fn world() -> Result<World, CliError> {
    let cam = Camera::look_at(Vec3::new(0.0, 5.0, 5.0), Vec3::ZERO, Vec3::Y, 40.0, 8, 8).map_err(CliError::usage)?;
    let mut w = World::new(CameraSpec::Lecture(cam));
    let white = w.add_material(Material::lambert(Vec3::ONE)).map_err(CliError::usage)?;
    w.add_object(Geometry::Plane(Plane::new(Vec3::ZERO, Vec3::Y).expect("floor")), white);
    let sq = [
        Vec3::new(-20.0, OCCLUDER as f32, -20.0),
        Vec3::new(0.0, OCCLUDER as f32, -20.0),
        Vec3::new(0.0, OCCLUDER as f32, 20.0),
        Vec3::new(-20.0, OCCLUDER as f32, 20.0),
    ];
    w.add_object(Geometry::ConvexPolygon(ConvexPolygon::new(&sq).expect("occluder")), white);
    let light = Light::disk(Vec3::new(0.0, HEIGHT as f32, 0.0), -Vec3::Y, RADIUS as f32, Vec3::ONE, false);
    w.add_light(light.expect("light"));
    w.accelerate(AccelKind::Auto);
    Ok(w)
}

/// E/L at the floor point (x, 0, z): the visible part of the disk.
fn reference(x: f64, z: f64) -> f64 {
    let occ = [[-20.0 - x, -20.0 - z], [-x, -20.0 - z], [-x, 20.0 - z], [-20.0 - x, 20.0 - z]];
    DiskOccluder {
        light_height: HEIGHT,
        light_center: [-x, -z],
        radius: RADIUS,
        occluder_height: OCCLUDER,
        occluder: &occ,
    }
    .irradiance()
}

/// The estimator's E at (x, 0, z) (white Lambert: f = 1/π).
fn estimate(w: &Whitted<'_>, x: f32, z: f32, rng: &mut Pcg32, stats: &mut RayStats) -> f64 {
    let white = Material::lambert(Vec3::ONE);
    let p = Vec3::new(x, 0.0, z);
    let sp = lancer::SurfacePoint { p, error: 1e-6, normal: Vec3::Y };
    let f = w.direct(&sp, Vec3::Y, Vec3::Y, Vec3::Y, &white, rng, stats);
    f.x as f64 * std::f64::consts::PI
}

struct Row {
    strategy: &'static str,
    samples: u32,
    rmse: f64,
    max_err: f64,
    ns_per_point: f64,
}

pub fn run(args: &SoftShadowArgs) -> Result<(), CliError> {
    std::fs::create_dir_all(&args.out_dir).map_err(|e| CliError::file(&args.out_dir, e))?;
    let world = world()?;
    // The penumbra spans x in (−R·h/(H−h)... ) = (−0.5, 0.5) for this configuration.
    let side = args.points.max(2);
    let pts: Vec<(f32, f32)> = (0..side)
        .flat_map(|j| (0..side).map(move |i| (i, j)))
        .map(|(i, j)| (-0.55 + 1.1 * (i as f32 + 0.5) / side as f32, -0.5 + (j as f32 + 0.5) / side as f32))
        .collect();
    let refs: Vec<f64> = pts.iter().map(|&(x, z)| reference(x as f64, z as f64)).collect();
    let full = disk_irradiance(HEIGHT, RADIUS, 0.0);
    let mut rows = Vec::new();
    for n in [1u32, 2, 3, 4, 6, 8, 12, 16, 24, 32] {
        for strategy in
            [AreaSampling::Grid { n }, AreaSampling::Stratified { n }, AreaSampling::MonteCarlo { samples: n * n }]
        {
            let settings = lancer::render::RenderSettings { area: strategy, ..Default::default() };
            let w = Whitted::with_settings(&world, settings);
            let mut best = f64::INFINITY;
            let mut errs = Vec::new();
            for _ in 0..args.repeat.max(1) {
                let mut stats = RayStats::default();
                let t = Instant::now();
                let est: Vec<f64> = pts
                    .iter()
                    .enumerate()
                    .map(|(k, &(x, z))| estimate(&w, x, z, &mut Pcg32::new(k as u64, 11), &mut stats))
                    .collect();
                best = best.min(t.elapsed().as_secs_f64());
                errs = est.iter().zip(&refs).map(|(e, r)| e - r).collect();
            }
            let rmse = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
            let max_err = errs.iter().fold(0.0f64, |m, e| m.max(e.abs()));
            rows.push(Row {
                strategy: strategy.name(),
                samples: strategy.count(),
                rmse: rmse / full,
                max_err: max_err / full,
                ns_per_point: best / pts.len() as f64 * 1e9,
            });
        }
    }
    let md = table(&rows, pts.len());
    print!("{md}");
    std::fs::write(args.out_dir.join("soft_shadows.md"), &md).map_err(|e| CliError::file(&args.out_dir, e))?;
    let svg_path = args.out_dir.join("soft_shadows.svg");
    std::fs::write(&svg_path, svg(&rows)).map_err(|e| CliError::file(&svg_path, e))?;
    let png_path = args.out_dir.join("soft_shadow_bands.png");
    write_png(&bands(&world)?, &png_path)?;
    println!(
        "wrote {}, {} and {}",
        args.out_dir.join("soft_shadows.md").display(),
        svg_path.display(),
        png_path.display()
    );
    Ok(())
}

fn table(rows: &[Row], points: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Penumbra of a disk light (R = 0.5, H = 2) behind an edge at h = 1, {points} floor points across it; \
         errors relative to the unoccluded irradiance E₀ = {:.5}·L, against the f64 reference.\n",
        disk_irradiance(HEIGHT, RADIUS, 0.0)
    );
    let _ = writeln!(s, "| strategy | shadow rays | RMSE / E₀ | max error / E₀ | ns per point |");
    let _ = writeln!(s, "|---|---:|---:|---:|---:|");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {:.2e} | {:.2e} | {:.0} |",
            r.strategy, r.samples, r.rmse, r.max_err, r.ns_per_point
        );
    }
    s
}

/// RMSE against time per point, log–log, one polyline per strategy.
fn svg(rows: &[Row]) -> String {
    let (w, h, m) = (640.0, 420.0, 60.0);
    let lx = |t: f64| t.log10();
    let ly = |e: f64| e.max(1e-7).log10();
    let (x0, x1) = rows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| (a.min(lx(r.ns_per_point)), b.max(lx(r.ns_per_point))));
    let (y0, y1) =
        rows.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| (a.min(ly(r.rmse)), b.max(ly(r.rmse))));
    let (x0, x1, y0, y1) = (x0.floor(), x1.ceil(), y0.floor(), y1.ceil());
    let px = |t: f64| m + (lx(t) - x0) / (x1 - x0).max(1e-9) * (w - 2.0 * m);
    let py = |e: f64| h - m - (ly(e) - y0) / (y1 - y0).max(1e-9) * (h - 2.0 * m);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">Soft shadows: penumbra RMSE against time per shading point</text>\n",
        w / 2.0
    );
    for d in (x0 as i32)..=(x1 as i32) {
        let x = px(10f64.powi(d));
        let _ = writeln!(
            s,
            "<line x1=\"{x:.1}\" y1=\"{m}\" x2=\"{x:.1}\" y2=\"{}\" stroke=\"#ddd\"/><text x=\"{x:.1}\" y=\"{}\" text-anchor=\"middle\">1e{d}</text>",
            h - m,
            h - m + 16.0
        );
    }
    for d in (y0 as i32)..=(y1 as i32) {
        let y = py(10f64.powi(d));
        let _ = writeln!(
            s,
            "<line x1=\"{m}\" y1=\"{y:.1}\" x2=\"{}\" y2=\"{y:.1}\" stroke=\"#ddd\"/><text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">1e{d}</text>",
            w - m,
            m - 6.0,
            y + 4.0
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">ns per shading point</text>\
         <text x=\"16\" y=\"{}\" transform=\"rotate(-90 16 {})\" text-anchor=\"middle\">RMSE / E₀</text>",
        w / 2.0,
        h - 12.0,
        h / 2.0,
        h / 2.0
    );
    for (k, (name, colour)) in
        [("grid", "#d62728"), ("stratified", "#2ca02c"), ("monte-carlo", "#1f77b4")].iter().enumerate()
    {
        let pts: Vec<String> = rows
            .iter()
            .filter(|r| r.strategy == *name)
            .map(|r| format!("{:.1},{:.1}", px(r.ns_per_point), py(r.rmse)))
            .collect();
        let _ = writeln!(
            s,
            "<polyline fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\" points=\"{}\"/>",
            pts.join(" ")
        );
        for r in rows.iter().filter(|r| r.strategy == *name) {
            let _ = writeln!(
                s,
                "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"{colour}\"><title>{name} {} rays: RMSE {:.2e}, {:.0} ns</title></circle>",
                px(r.ns_per_point),
                py(r.rmse),
                r.samples,
                r.rmse,
                r.ns_per_point
            );
        }
        let ly = m + 16.0 * k as f64;
        let _ = writeln!(
            s,
            "<line x1=\"{}\" y1=\"{ly}\" x2=\"{}\" y2=\"{ly}\" stroke=\"{colour}\" stroke-width=\"2\"/><text x=\"{}\" y=\"{}\">{name}</text>",
            w - m - 120.0,
            w - m - 100.0,
            w - m - 95.0,
            ly + 4.0
        );
    }
    s.push_str("</svg>\n");
    s
}

/// The floor's irradiance across the penumbra (x in [−0.7, 0.7], z in ±0.35) by
/// the grid, stratified and Monte Carlo strategies at 16 samples, and the
/// reference, side by side (each panel 200 × 100, scaled so E₀ is white).
fn bands(world: &World) -> Result<Image, CliError> {
    let (pw, ph, gap) = (200u32, 100u32, 4u32);
    let mut img = Image::new(4 * pw + 3 * gap, ph).ok_or_else(|| CliError::usage("image size"))?;
    let full = disk_irradiance(HEIGHT, RADIUS, 0.0);
    for x in 0..img.width() {
        for y in 0..ph {
            img.set(x, y, Vec3::ONE);
        }
    }
    let strategies = [
        Some(AreaSampling::Grid { n: 4 }),
        Some(AreaSampling::Stratified { n: 4 }),
        Some(AreaSampling::MonteCarlo { samples: 16 }),
        None,
    ];
    for (panel, strategy) in strategies.into_iter().enumerate() {
        let settings = lancer::render::RenderSettings { area: strategy.unwrap_or_default(), ..Default::default() };
        let w = Whitted::with_settings(world, settings);
        let mut stats = RayStats::default();
        for py in 0..ph {
            for px in 0..pw {
                let x = -0.7 + 1.4 * (px as f32 + 0.5) / pw as f32;
                let z = -0.35 + 0.7 * (py as f32 + 0.5) / ph as f32;
                let e = match strategy {
                    Some(_) => estimate(&w, x, z, &mut Pcg32::for_pixel(3, px, py), &mut stats),
                    None => reference(x as f64, z as f64),
                };
                img.set(panel as u32 * (pw + gap) + px, py, Vec3::splat((e / full) as f32));
            }
        }
    }
    Ok(img)
}
