//! `lancer trace SCENE RAYS --out HITS [--query closest|occluded] [--repeat N] [--json]`
//!
//! A fixed contract that outside tools rely on: it reads a ray file and writes a hit
//! file (or an occlusion file) in the formats of design.md, single-threaded, and
//! with `--json` prints exactly one line:
//! `{"accel":..,"query":..,"primitives":N,"rays":N,"hits":N,"build_ms":x,"best_trace_s":x,"mrays_per_s":x}`
//! where `hits` counts hits (closest) or occluded rays, `build_ms` is the time from
//! the loaded scene to a structure ready to trace, and `best_trace_s` the best of
//! `--repeat` passes over all rays.

use crate::engine::{Engine, parse_engine};
use crate::error::CliError;
use clap::{Args, ValueEnum};
use lancer::accel::{AccelStats, Accelerated, BspConfig, BspNaive};
use lancer::glam::Vec3;
use lancer::io::{HitRecord, encode_hits, encode_occlusion, load_obj, read_rays};
use lancer::scene::load_scene_or_mesh;
use lancer::variants::TriangleVariant;
use lancer::{Hit, Ray, Shape, TriangleMesh};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `lancer trace`.
#[derive(Args)]
pub struct TraceArgs {
    /// An .obj mesh or a .toml scene file.
    scene: PathBuf,
    /// The ray file (32-byte records, design.md).
    rays: PathBuf,
    /// Where to write the hit file (closest) or occlusion file (occluded).
    #[arg(long)]
    out: PathBuf,
    /// Which query to answer.
    #[arg(long, value_enum, default_value_t = Query::Closest)]
    query: Query,
    /// Trace all rays this many times and report the best pass.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    repeat: u32,
    /// Print one JSON line of figures instead of a sentence.
    #[arg(long)]
    json: bool,
    /// The accelerator for every mesh and for the scene's top level, or `embree` /
    /// `embree-fast` (an .obj mesh only; needs the `embree` feature).
    #[arg(long, default_value = "auto", value_parser = parse_engine)]
    accel: Engine,
    /// A deliberately weakened engine over an OBJ mesh — brute force with a weaker
    /// triangle test (mt-exclusive, mt-inclusive, mt-fma, ...), or `bsp-naive` (the
    /// BSP with the lecture's unfixed traversal): what `lancer verify` must catch.
    #[arg(long, hide = true, value_parser = parse_variant)]
    variant: Option<Weakened>,
}

/// A weakened engine for `lancer trace --variant`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Weakened {
    /// Brute force with this triangle test.
    Triangle(TriangleVariant),
    /// [`BspNaive`]: the lecture's BSP traversal, which returns the near child's hit
    /// even when it lies beyond the splitting plane.
    BspNaive,
}

impl Weakened {
    fn name(self) -> &'static str {
        match self {
            Weakened::Triangle(v) => v.name(),
            Weakened::BspNaive => "bsp-naive",
        }
    }
}

fn parse_variant(name: &str) -> Result<Weakened, String> {
    if name == "bsp-naive" {
        return Ok(Weakened::BspNaive);
    }
    TriangleVariant::ALL.into_iter().find(|v| v.name() == name).map(Weakened::Triangle).ok_or_else(|| {
        let names: Vec<&str> = TriangleVariant::ALL.iter().map(|v| v.name()).chain(["bsp-naive"]).collect();
        format!("unknown variant `{name}` (expected one of: {})", names.join(", "))
    })
}

/// The query `lancer trace` answers.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Query {
    /// The closest hit: a hit file.
    Closest,
    /// Any hit in (t_min, t_max): an occlusion file.
    Occluded,
}

impl Query {
    fn name(self) -> &'static str {
        match self {
            Query::Closest => "closest",
            Query::Occluded => "occluded",
        }
    }
}

/// Runs `lancer trace`.
pub fn run(args: &TraceArgs) -> Result<(), CliError> {
    if let Some(variant) = args.variant {
        return run_variant(args, variant);
    }
    match args.accel {
        Engine::Lancer(kind) => {
            // Single-threaded, as the contract says (the kernel's `parallel`
            // build would take every core): build_ms compares with etrace's.
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .map_err(|e| CliError::Engine(format!("a one-thread pool: {e}")))?;
            let scene = pool.install(|| load_scene_or_mesh(&args.scene, kind))?;
            // The loader built every accelerator; its clock covers exactly that.
            let stats = scene.accel_stats();
            trace_with(args, &scene, Some(&stats), stats.build_seconds)
        }
        Engine::Embree(mode) => embree(args, mode),
    }
}

/// `lancer trace --variant V`: a weakened engine, same output formats (no JSON
/// figures: it is not a benchmark).
fn run_variant(args: &TraceArgs, variant: Weakened) -> Result<(), CliError> {
    let mesh = load_obj(&args.scene)?;
    let rays = read_rays(&args.rays)?;
    let triangles = mesh.triangle_count();
    let answers: Vec<Option<Hit>> = match variant {
        Weakened::Triangle(v) => rays.iter().map(|ray| brute_force(&mesh, v, ray)).collect(),
        Weakened::BspNaive => {
            let bsp: Accelerated<_, BspNaive> = Accelerated::with_config(mesh, &BspConfig::default());
            match args.query {
                Query::Closest => rays.iter().map(|r| bsp.intersect(r)).collect(),
                // The naive search's occlusion answer, as BspNaive gives it.
                Query::Occluded => rays
                    .iter()
                    .map(|r| bsp.occluded(r).then_some(Hit { t: 0.0, prim: 0, u: 0.0, v: 0.0, normal: Vec3::Z }))
                    .collect(),
            }
        }
    };
    let bytes = match args.query {
        Query::Closest => encode_hits(&answers.iter().map(|h| HitRecord::from(*h)).collect::<Vec<_>>()),
        Query::Occluded => encode_occlusion(&answers.iter().map(Option::is_some).collect::<Vec<_>>()),
    };
    std::fs::write(&args.out, bytes).map_err(|e| CliError::file(&args.out, e))?;
    println!(
        "{} ({}) {} rays against {} triangles, wrote {}",
        args.query.name(),
        variant.name(),
        rays.len(),
        triangles,
        args.out.display()
    );
    Ok(())
}

/// The closest hit over all triangles with a (weaker) triangle test.
fn brute_force(mesh: &TriangleMesh, variant: TriangleVariant, ray: &Ray) -> Option<Hit> {
    let mut best: Option<(f32, u32, f32, f32)> = None;
    for i in 0..mesh.triangle_count() {
        let [a, b, c] = mesh.triangle(i);
        if let Some((t, u, v)) = variant.intersect(a, b, c, ray)
            && best.is_none_or(|h| t < h.0)
        {
            best = Some((t, i as u32, u, v));
        }
    }
    best.map(|(t, prim, u, v)| Hit { t, prim, u, v, normal: Vec3::Z })
}

#[cfg(feature = "embree")]
fn embree(args: &TraceArgs, mode: crate::engine::EmbreeMode) -> Result<(), CliError> {
    if !args.scene.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")) {
        return Err(CliError::file(&args.scene, "the embree engine traces .obj meshes only"));
    }
    let mesh = lancer::io::load_obj(&args.scene)?;
    let shape = crate::embree::EmbreeMesh::build(mesh, mode, 1).map_err(|e| CliError::file(&args.scene, e))?;
    trace_with(args, &shape, None, shape.build_seconds())
}

#[cfg(not(feature = "embree"))]
fn embree(_: &TraceArgs, _: crate::engine::EmbreeMode) -> Result<(), CliError> {
    unreachable!("parse_engine refuses embree without the feature")
}

/// Traces the ray file against `shape` and writes the output and the summary.
fn trace_with(args: &TraceArgs, shape: &impl Shape, stats: Option<&AccelStats>, build_s: f64) -> Result<(), CliError> {
    let rays = read_rays(&args.rays)?;
    let build_ms = build_s * 1e3;
    let (bytes, hits, best) = match args.query {
        Query::Closest => {
            let mut out = vec![HitRecord::MISS; rays.len()];
            let best = best_of(args.repeat, || trace_closest(shape, &rays, &mut out));
            let hits = out.iter().filter(|h| h.is_hit()).count();
            (encode_hits(&out), hits, best)
        }
        Query::Occluded => {
            let mut out = vec![false; rays.len()];
            let best = best_of(args.repeat, || trace_occluded(shape, &rays, &mut out));
            let hits = out.iter().filter(|&&o| o).count();
            (encode_occlusion(&out), hits, best)
        }
    };
    std::fs::write(&args.out, bytes).map_err(|e| CliError::file(&args.out, e))?;

    let mrays = if best > 0.0 { rays.len() as f64 / best / 1e6 } else { 0.0 };
    let structure = stats.map_or(args.accel.name(), |s| s.name);
    if args.json {
        let mut line = serde_json::json!({
            "accel": args.accel.name(),
            "query": args.query.name(),
            "primitives": shape.primitive_count(),
            "rays": rays.len(),
            "hits": hits,
            "build_ms": round(build_ms, 3),
            "best_trace_s": round(best, 6),
            "mrays_per_s": round(mrays, 4),
            "structure": structure,
        });
        if let Some(stats) = stats {
            let extra = serde_json::json!({
                "nodes": stats.nodes,
                "leaves": stats.leaves,
                "depth": stats.depth,
                "references": stats.references,
                "refs_per_prim": round(stats.refs_per_prim(), 4),
                "max_leaf": stats.max_leaf,
                "bytes": stats.bytes,
            });
            if let (Some(l), serde_json::Value::Object(e)) = (line.as_object_mut(), extra) {
                l.extend(e);
            }
        }
        println!("{line}");
    } else {
        println!(
            "{} ({structure}) {} rays against {} primitives: {hits} {}, best pass {best:.4} s ({mrays:.3} Mrays/s), wrote {}",
            args.query.name(),
            rays.len(),
            shape.primitive_count(),
            if args.query == Query::Closest { "hits" } else { "occluded" },
            args.out.display()
        );
    }
    Ok(())
}

/// Seconds of the fastest of `n` runs of `f`.
fn best_of(n: u32, mut f: impl FnMut()) -> f64 {
    (0..n)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn trace_closest(scene: &impl Shape, rays: &[Ray], out: &mut [HitRecord]) {
    for (ray, slot) in rays.iter().zip(out.iter_mut()) {
        *slot = HitRecord::from(scene.intersect(ray));
    }
}

fn trace_occluded(scene: &impl Shape, rays: &[Ray], out: &mut [bool]) {
    for (ray, slot) in rays.iter().zip(out.iter_mut()) {
        *slot = scene.occluded(ray);
    }
}

fn round(x: f64, digits: i32) -> f64 {
    let k = 10f64.powi(digits);
    (x * k).round() / k
}
