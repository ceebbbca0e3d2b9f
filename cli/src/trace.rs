//! `lancer trace SCENE RAYS --out HITS [--query closest|occluded] [--repeat N] [--json]`
//!
//! A fixed contract that outside tools rely on: it reads a ray file and writes a hit
//! file (or an occlusion file) in the formats of design.md, single-threaded, and
//! with `--json` prints exactly one line:
//! `{"accel":..,"query":..,"primitives":N,"rays":N,"hits":N,"build_ms":x,"best_trace_s":x,"mrays_per_s":x}`
//! where `hits` counts hits (closest) or occluded rays, `build_ms` is the time from
//! the loaded scene to a structure ready to trace, and `best_trace_s` the best of
//! `--repeat` passes over all rays.

use crate::error::CliError;
use clap::{Args, ValueEnum};
use lancer::accel::AccelKind;
use lancer::io::{HitRecord, encode_hits, encode_occlusion, read_rays};
use lancer::scene::load_scene_or_mesh;
use lancer::{Ray, Shape};
use std::path::PathBuf;
use std::time::Instant;

/// Parses an `--accel` name.
pub fn parse_accel(name: &str) -> Result<AccelKind, String> {
    AccelKind::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = AccelKind::ALL.iter().map(|k| k.name()).chain(["auto"]).collect();
        format!("unknown accelerator `{name}` (expected one of: {})", names.join(", "))
    })
}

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
    /// The accelerator for every mesh and for the scene's top level.
    #[arg(long, default_value = "auto", value_parser = parse_accel)]
    accel: AccelKind,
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
    let scene = load_scene_or_mesh(&args.scene, args.accel)?;
    let rays = read_rays(&args.rays)?;
    // The loader built every accelerator; its clock covers exactly that.
    let stats = scene.accel_stats();
    let build_ms = stats.build_seconds * 1e3;
    let accel = &scene;

    let (bytes, hits, best) = match args.query {
        Query::Closest => {
            let mut out = vec![HitRecord::MISS; rays.len()];
            let best = best_of(args.repeat, || trace_closest(accel, &rays, &mut out));
            let hits = out.iter().filter(|h| h.is_hit()).count();
            (encode_hits(&out), hits, best)
        }
        Query::Occluded => {
            let mut out = vec![false; rays.len()];
            let best = best_of(args.repeat, || trace_occluded(accel, &rays, &mut out));
            let hits = out.iter().filter(|&&o| o).count();
            (encode_occlusion(&out), hits, best)
        }
    };
    std::fs::write(&args.out, bytes).map_err(|e| CliError::file(&args.out, e))?;

    let mrays = if best > 0.0 { rays.len() as f64 / best / 1e6 } else { 0.0 };
    if args.json {
        let line = serde_json::json!({
            "accel": args.accel.name(),
            "query": args.query.name(),
            "primitives": scene.primitive_count(),
            "rays": rays.len(),
            "hits": hits,
            "build_ms": round(build_ms, 3),
            "best_trace_s": round(best, 6),
            "mrays_per_s": round(mrays, 4),
            "structure": stats.name,
            "nodes": stats.nodes,
            "leaves": stats.leaves,
            "depth": stats.depth,
            "references": stats.references,
            "refs_per_prim": round(stats.refs_per_prim(), 4),
            "max_leaf": stats.max_leaf,
            "bytes": stats.bytes,
        });
        println!("{line}");
    } else {
        println!(
            "{} ({}) {} rays against {} primitives: {hits} {}, best pass {best:.4} s ({mrays:.3} Mrays/s), wrote {}",
            args.query.name(),
            stats.name,
            rays.len(),
            scene.primitive_count(),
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
