//! `lancer render`: a scene file through the Whitted tracer, in parallel tiles
//! (rayon), with a progress bar, to an sRGB PNG, and the rays per second by kind.

use crate::error::CliError;
use indicatif::{ProgressBar, ProgressStyle};
use lancer::accel::AccelKind;
use lancer::glam::Vec3;
use lancer::render::{AreaSampling, Image, RayStats, RenderSettings, Whitted, World};
use lancer::{Camera, scene::load_world};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Side of the square tiles the threads take one at a time.
pub const TILE: u32 = 16;

#[derive(clap::Args)]
pub struct RenderArgs {
    /// The scene file (.toml with camera, lights, materials and objects).
    pub scene: PathBuf,
    /// The PNG to write (8-bit sRGB).
    #[arg(long)]
    pub out: PathBuf,
    /// Image width (alone: the height keeps the scene's aspect ratio).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height (alone: the width keeps the scene's aspect ratio).
    #[arg(long)]
    pub height: Option<u32>,
    /// Samples per pixel (a perfect square jitters on a grid).
    #[arg(long)]
    pub spp: Option<u32>,
    /// Deepest reflection/refraction (camera rays are depth 0).
    #[arg(long)]
    pub max_depth: Option<u32>,
    /// Area-light strategy: grid, stratified or monte-carlo.
    #[arg(long)]
    pub area: Option<String>,
    /// n for the n x n strategies, N for monte-carlo.
    #[arg(long)]
    pub area_samples: Option<u32>,
    /// Rendering threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Accelerator for every mesh and the top level.
    #[arg(long, default_value = "auto")]
    pub accel: String,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Print the summary as one JSON line instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The CLI's overrides of a scene's settings.
pub fn settings_with(
    base: RenderSettings,
    spp: Option<u32>,
    max_depth: Option<u32>,
    area: Option<&str>,
    area_samples: Option<u32>,
) -> Result<RenderSettings, CliError> {
    let mut s = base;
    if let Some(spp) = spp {
        s.spp = spp;
    }
    if let Some(d) = max_depth {
        s.max_depth = d;
    }
    let (name, n) = (area.unwrap_or(s.area.name()), area_samples);
    let current = match s.area {
        AreaSampling::Grid { n } | AreaSampling::Stratified { n } => n,
        AreaSampling::MonteCarlo { samples } => samples,
    };
    s.area = match name {
        "grid" => AreaSampling::Grid { n: n.unwrap_or(current) },
        "stratified" => AreaSampling::Stratified { n: n.unwrap_or(current) },
        "monte-carlo" => AreaSampling::MonteCarlo { samples: n.unwrap_or(current) },
        other => return Err(CliError::usage(format!("--area {other}: expected grid, stratified or monte-carlo"))),
    };
    s.validate().map_err(CliError::usage)?;
    Ok(s)
}

/// A rendered image and what it cost.
pub struct Rendered {
    pub image: Image,
    pub stats: RayStats,
    pub elapsed: Duration,
    pub threads: usize,
}

/// Renders `world` seen by `camera` with `settings` on `threads` threads (None: all),
/// tile by tile, with a progress bar unless `quiet`.
pub fn render_tiles(
    world: &World,
    camera: &Camera,
    settings: RenderSettings,
    threads: Option<usize>,
    quiet: bool,
) -> Result<Rendered, CliError> {
    let mut image = Image::new(camera.nx, camera.ny)
        .ok_or_else(|| CliError::usage(format!("{} x {} exceeds the image limits", camera.nx, camera.ny)))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::usage(format!("thread pool: {e}")))?;
    let whitted = Whitted::with_settings(world, settings);
    let (w, h) = (camera.nx, camera.ny);
    let tiles: Vec<(u32, u32, u32, u32)> = (0..h.div_ceil(TILE))
        .flat_map(|ty| (0..w.div_ceil(TILE)).map(move |tx| (tx * TILE, ty * TILE)))
        .map(|(x, y)| (x, y, TILE.min(w - x), TILE.min(h - y)))
        .collect();
    let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new(tiles.len() as u64) };
    bar.set_style(
        ProgressStyle::with_template("{spinner} rendering [{bar:40}] {pos}/{len} tiles, {elapsed} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let start = Instant::now();
    let done: Vec<(usize, Vec<Vec3>, RayStats)> = pool.install(|| {
        tiles
            .par_iter()
            .enumerate()
            .map(|(k, &tile)| {
                let mut px = vec![Vec3::ZERO; (tile.2 * tile.3) as usize];
                let mut stats = RayStats::default();
                whitted.render_block(camera, tile, &mut px, &mut stats);
                bar.inc(1);
                (k, px, stats)
            })
            .collect()
    });
    let elapsed = start.elapsed();
    bar.finish_and_clear();
    let mut stats = RayStats::default();
    for (k, px, s) in done {
        let (x0, y0, tw, th) = tiles[k];
        for dy in 0..th {
            for dx in 0..tw {
                image.set(x0 + dx, y0 + dy, px[(dy * tw + dx) as usize]);
            }
        }
        stats += s;
    }
    Ok(Rendered { image, stats, elapsed, threads: pool.current_num_threads() })
}

/// Writes `image` as an 8-bit sRGB PNG (with the sRGB chunk).
pub fn write_png(image: &Image, path: &Path) -> Result<(), CliError> {
    let file = std::fs::File::create(path).map_err(|e| CliError::file(path, e))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), image.width(), image.height());
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut writer = enc.write_header().map_err(|e| CliError::file(path, e))?;
    writer.write_image_data(&image.to_srgb8()).map_err(|e| CliError::file(path, e))?;
    writer.finish().map_err(|e| CliError::file(path, e))
}

/// The summary: rays by kind and per second, and the rays saved.
pub fn summary(r: &Rendered) -> String {
    let s = &r.stats;
    let secs = r.elapsed.as_secs_f64().max(1e-9);
    let rate = |n: u64| n as f64 / secs / 1e6;
    let mut out = format!(
        "{} x {} in {:.3} s on {} threads: {:.2} Mrays/s ({} rays)\n",
        r.image.width(),
        r.image.height(),
        secs,
        r.threads,
        rate(s.traced()),
        s.traced()
    );
    for (name, n) in [
        ("camera", s.camera),
        ("reflection", s.reflection),
        ("refraction", s.refraction),
        ("shadow (point, spot, directional)", s.shadow_point),
        ("shadow (area samples)", s.shadow_area),
    ] {
        out += &format!("  {name:<34} {n:>12}  {:>8.2} Mrays/s\n", rate(n));
    }
    out += &format!(
        "  saved {} rays: {} shadow (light behind), {} shadow (no local term), {} refraction (opaque), {} reflection (no mirror), {} weight cut, {} depth cut; {} TIR, {} occluded shadow rays",
        s.saved(),
        s.skipped_shadow_behind,
        s.skipped_shadow_no_local,
        s.skipped_refraction_opaque,
        s.skipped_reflection_none,
        s.cut_weight,
        s.cut_depth,
        s.total_internal_reflection,
        s.shadow_occluded
    );
    out
}

/// The summary as one JSON object.
pub fn summary_json(r: &Rendered) -> serde_json::Value {
    let s = &r.stats;
    let secs = r.elapsed.as_secs_f64();
    serde_json::json!({
        "width": r.image.width(), "height": r.image.height(), "seconds": secs, "threads": r.threads,
        "rays": s.traced(), "mrays_per_s": s.traced() as f64 / secs.max(1e-9) / 1e6,
        "camera": s.camera, "reflection": s.reflection, "refraction": s.refraction,
        "shadow_point": s.shadow_point, "shadow_area": s.shadow_area, "shadow_occluded": s.shadow_occluded,
        "saved": s.saved(), "skipped_shadow_behind": s.skipped_shadow_behind,
        "skipped_shadow_no_local": s.skipped_shadow_no_local, "skipped_refraction_opaque": s.skipped_refraction_opaque,
        "skipped_reflection_none": s.skipped_reflection_none, "cut_weight": s.cut_weight, "cut_depth": s.cut_depth,
        "total_internal_reflection": s.total_internal_reflection, "emitter_tests": s.emitter_tests,
    })
}

pub fn parse_accel(name: &str) -> Result<AccelKind, CliError> {
    AccelKind::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = AccelKind::ALL.iter().map(|k| k.name()).collect();
        CliError::usage(format!("--accel {name}: expected auto or one of {}", names.join(", ")))
    })
}

pub fn run(args: &RenderArgs) -> Result<(), CliError> {
    let accel = parse_accel(&args.accel)?;
    let world = load_world(&args.scene, accel)?;
    let settings = settings_with(world.settings, args.spp, args.max_depth, args.area.as_deref(), args.area_samples)?;
    let (nx, ny) = world.camera.resolution_with(args.width, args.height);
    let camera = world.camera.camera(nx, ny).map_err(|e| CliError::file(&args.scene, format!("camera: {e}")))?;
    if args.threads == Some(0) {
        return Err(CliError::usage("--threads must be at least 1"));
    }
    let r = render_tiles(&world, &camera, settings, args.threads, args.quiet || args.json)?;
    write_png(&r.image, &args.out)?;
    if args.json {
        println!("{}", summary_json(&r));
    } else {
        println!("{}", summary(&r));
        println!("wrote {}", args.out.display());
    }
    Ok(())
}
