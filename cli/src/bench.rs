//! `lancer bench [MESH...] [--accel LIST] [--rays primary,diffuse,shadow] [--n N]`:
//! every accelerator on every mesh and ray kind, one table.
//!
//! For each mesh the three usual ray sets are generated once (camera rays;
//! cosine-weighted bounces from primary hits; shadow rays from primary hits to a
//! point light — the same sets as `lancer gen` and `etrace gen`) and shared by all
//! accelerators; `--rays-dir` saves them (or reuses saved ones) so that Embree's
//! `etrace` can trace the very same files. Each cell is the best of `--repeat`
//! single-threaded passes, alternated between the structures (so the machine's
//! drift during a run falls on all alike); shadow rays use the any-hit query. Without meshes the
//! bench runs on procedural ones (sphere, torus knot, soup, small object in a big
//! room), so it works on a fresh machine.
//!
//! Node visits and primitive tests per ray need the `counters` feature
//! (`--features counters`); they are printed as "-" without it, because counting
//! is compiled out of the fast path.

use crate::engine::{Engine, parse_engine};
use crate::error::CliError;
use crate::raygen::{RayKind, generate};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use lancer::accel::{Accel, AccelKind, Accelerated, AnyAccel, counters};
use lancer::glam::Vec3;
use lancer::io::{decode_rays, encode_rays, load_obj};
use lancer::procedural::{icosphere, small_object_in_room, torus_knot, triangle_soup};
use lancer::scene::{Geometry, Scene};
use lancer::{Ray, Shape, TriangleMesh};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `lancer bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// OBJ meshes (default: the procedural set).
    meshes: Vec<PathBuf>,
    /// Accelerators to compare, comma-separated (default: every structure but brute
    /// force, which is slow on big meshes: name it to include it). `embree` and
    /// `embree-fast` add Embree on the same rays (needs the `embree` feature).
    #[arg(long, value_delimiter = ',', value_parser = parse_engine)]
    accel: Vec<Engine>,
    /// Ray kinds, comma-separated: primary, diffuse, shadow (any-hit), random.
    #[arg(long, value_delimiter = ',', value_enum, default_values_t = [RayKind::Primary, RayKind::Diffuse, RayKind::Shadow])]
    rays: Vec<RayKind>,
    /// Rays per kind and mesh.
    #[arg(long, default_value_t = 100_000, value_parser = clap::value_parser!(u64).range(1..=50_000_000))]
    n: u64,
    /// Passes per cell, and builds per engine and mesh; the best of each is
    /// reported.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=100))]
    repeat: u32,
    /// Seed of the ray generator.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Directory for the ray files `MESH.KIND.rays`: reused when present, else written.
    #[arg(long)]
    rays_dir: Option<PathBuf>,
    /// Print one JSON line per cell instead of the table.
    #[arg(long)]
    json: bool,
    /// Also write the table as markdown.
    #[arg(long)]
    md: Option<PathBuf>,
    /// Also write a bar chart of Mrays/s (SVG).
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Build threads of every engine: lancer's (a rayon pool of this size) and
    /// Embree's (its device's `threads`). 1, the default, compares single-thread
    /// builds; tracing is one thread, one ray at a time, either way.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: u32,
}

fn default_accels() -> Vec<Engine> {
    AccelKind::ALL.into_iter().filter(|&k| k != AccelKind::Brute).map(Engine::Lancer).collect()
}

/// One measured cell of the table.
#[derive(Clone, Debug)]
pub struct Cell {
    pub mesh: String,
    pub triangles: usize,
    pub accel: &'static str,
    pub kind: RayKind,
    pub build_ms: f64,
    /// Heap MiB of the structure (unknown for Embree).
    pub mib: Option<f64>,
    pub mrays_per_s: f64,
    pub hits: usize,
    pub visits_per_ray: Option<f64>,
    pub tests_per_ray: Option<f64>,
}

/// The procedural meshes of a fresh machine.
fn procedural() -> Vec<(String, TriangleMesh)> {
    vec![
        ("sphere".into(), icosphere(Vec3::ZERO, 1.0, 6)),
        ("torus_knot".into(), torus_knot(2, 3, 1.0, 0.12, 1024, 24)),
        ("soup".into(), triangle_soup(50_000, 0.002, 0.1, 1)),
        ("room".into(), small_object_in_room(100.0, 1.0, 6)),
    ]
}

/// Runs `lancer bench`.
pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    let meshes: Vec<(String, TriangleMesh)> = if args.meshes.is_empty() {
        procedural()
    } else {
        args.meshes.iter().map(|p| Ok((stem(p), load_obj(p)?))).collect::<Result<_, CliError>>()?
    };
    let accels = if args.accel.is_empty() { default_accels() } else { args.accel.clone() };
    let steps = (meshes.len() * accels.len() * args.rays.len()) as u64;
    let bar = ProgressBar::new(steps).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} {msg} [{elapsed_precise}]").expect("valid template"),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads as usize)
        .build()
        .map_err(|e| CliError::Usage(format!("--threads {}: {e}", args.threads)))?;
    let mut cells = Vec::new();
    for (name, mesh) in &meshes {
        bar.set_message(format!("{name}: generating rays"));
        let sets = ray_sets(name, mesh, args)?;
        // Each engine built `repeat` times, alternated as the passes are (see
        // `measure`); the fastest build is reported, the last one traced.
        let mut built: Vec<Option<Contender>> = accels.iter().map(|_| None).collect();
        let mut fastest = vec![f64::INFINITY; accels.len()];
        for pass in 0..args.repeat as usize {
            for k in 0..accels.len() {
                let i = (pass + k) % accels.len();
                bar.set_message(format!("{name}: building {}", accels[i].name()));
                let c = Contender::build(accels[i], name, mesh, &pool)?;
                fastest[i] = fastest[i].min(c.build_ms);
                built[i] = Some(c);
            }
        }
        let engines: Vec<Contender> = built
            .into_iter()
            .zip(fastest)
            .map(|(c, ms)| Contender { build_ms: ms, ..c.expect("repeat >= 1") })
            .collect();
        measure(&engines, name, mesh, &sets, args, &bar, &mut cells);
    }
    bar.finish_and_clear();
    if args.json {
        for c in &cells {
            println!("{}", json(c, vs_embree(&cells, c)));
        }
    } else {
        print!("{}", table(&cells, false));
    }
    if let Some(p) = &args.md {
        std::fs::write(p, table(&cells, true)).map_err(|e| CliError::file(p, e))?;
    }
    if let Some(p) = &args.svg {
        std::fs::write(p, svg(&cells)).map_err(|e| CliError::file(p, e))?;
    }
    Ok(())
}

const MIB: f64 = 1024.0 * 1024.0;

/// One timed pass over a ray set (`true`: any-hit): seconds and hit count.
type Pass = Box<dyn Fn(&[Ray], bool) -> (f64, usize)>;

/// One built structure of the run, and what its cells share.
struct Contender {
    label: &'static str,
    build_ms: f64,
    /// Heap MiB (unknown for Embree); also whether the counters apply.
    mib: Option<f64>,
    /// One pass over a ray set (`true`: any-hit), statically dispatched inside.
    pass: Pass,
}

impl Contender {
    /// Builds `engine` over `mesh`; lancer's builders run on `pool`'s threads.
    fn build(engine: Engine, name: &str, mesh: &TriangleMesh, pool: &rayon::ThreadPool) -> Result<Contender, CliError> {
        match engine {
            Engine::Lancer(kind) => {
                let accel = pool.install(|| Accelerated::<TriangleMesh, AnyAccel>::with_config(mesh.clone(), &kind));
                let stats = Accel::<TriangleMesh>::stats(accel.accel());
                Ok(Contender {
                    label: if kind == AccelKind::Auto { "auto" } else { stats.name },
                    build_ms: stats.build_seconds * 1e3,
                    mib: Some(stats.bytes as f64 / MIB),
                    pass: passes(accel),
                })
            }
            #[cfg(not(feature = "embree"))]
            Engine::Embree(_) => {
                let _ = name;
                unreachable!("parse_engine refuses embree without the feature")
            }
            #[cfg(feature = "embree")]
            Engine::Embree(mode) => {
                let accel = crate::embree::EmbreeMesh::build(mesh.clone(), mode, pool.current_num_threads())
                    .map_err(|e| CliError::file(Path::new(name), e))?;
                Ok(Contender {
                    label: engine.name(),
                    build_ms: accel.build_seconds() * 1e3,
                    mib: None,
                    pass: passes(accel),
                })
            }
        }
    }
}

/// The pass of a structure: the loop over rays is compiled for `S`, so that the
/// one indirect call is per pass, not per ray.
fn passes<S: Shape + 'static>(shape: S) -> Pass {
    Box::new(move |rays, any_hit| trace_pass(&shape, rays, any_hit))
}

/// Traces every ray set against every built structure, one cell per pair.
///
/// The passes alternate between the structures (pass 1 of each, then pass 2 of
/// each, ...) so that a drift of the machine's speed during the run (these VMs
/// drift by 1.5x within minutes) falls on all of them alike: the ratios between
/// structures are then those of one moment, not of two. All structures of a
/// mesh are built and held at once for that (peak memory: their sum, and while
/// one is rebuilt, two of it).
fn measure(
    engines: &[Contender],
    name: &str,
    mesh: &TriangleMesh,
    sets: &[(RayKind, Vec<Ray>)],
    args: &BenchArgs,
    bar: &ProgressBar,
    cells: &mut Vec<Cell>,
) {
    let mut by_engine: Vec<Vec<Cell>> = engines.iter().map(|_| Vec::new()).collect();
    for (ray_kind, rays) in sets {
        bar.set_message(format!("{name}: {ray_kind:?} rays"));
        let any_hit = *ray_kind == RayKind::Shadow;
        let mut best = vec![f64::INFINITY; engines.len()];
        let mut hits = vec![0; engines.len()];
        for pass in 0..args.repeat as usize {
            // The order rotates from pass to pass, so that no structure always runs
            // first (after another's data has left the caches) or last.
            for k in 0..engines.len() {
                let i = (pass + k) % engines.len();
                let (secs, h) = (engines[i].pass)(rays, any_hit);
                best[i] = best[i].min(secs);
                hits[i] = h;
            }
        }
        for (i, e) in engines.iter().enumerate() {
            let (visits, tests) = if e.mib.is_some() { count(&e.pass, rays, any_hit) } else { (None, None) };
            by_engine[i].push(Cell {
                mesh: name.to_string(),
                triangles: mesh.triangle_count(),
                accel: e.label,
                kind: *ray_kind,
                build_ms: e.build_ms,
                mib: e.mib,
                mrays_per_s: rays.len() as f64 / best[i].max(1e-9) / 1e6,
                hits: hits[i],
                visits_per_ray: visits,
                tests_per_ray: tests,
            });
            bar.inc(1);
        }
    }
    // Rows as before: per structure, its ray kinds.
    cells.extend(by_engine.into_iter().flatten());
}

fn stem(p: &Path) -> String {
    p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "mesh".into())
}

/// The ray sets of one mesh, generated against a BVH of it (or read from
/// `--rays-dir`).
fn ray_sets(name: &str, mesh: &TriangleMesh, args: &BenchArgs) -> Result<Vec<(RayKind, Vec<Ray>)>, CliError> {
    let mut scene = Scene::new();
    scene.push(Geometry::mesh(mesh.clone(), AccelKind::Bvh));
    let mut out = Vec::new();
    for &kind in &args.rays {
        let file = args.rays_dir.as_ref().map(|d| d.join(format!("{name}.{}.rays", kind_name(kind))));
        let rays = match &file {
            Some(f) if f.exists() => {
                let bytes = std::fs::read(f).map_err(|e| CliError::file(f, e))?;
                decode_rays(&bytes).map_err(|e| CliError::file(f, e))?
            }
            _ => {
                let rays = generate(&scene, kind, args.n as usize, args.seed);
                if let Some(f) = &file {
                    std::fs::create_dir_all(f.parent().unwrap_or(Path::new("."))).map_err(|e| CliError::file(f, e))?;
                    std::fs::write(f, encode_rays(&rays)).map_err(|e| CliError::file(f, e))?;
                }
                rays
            }
        };
        out.push((kind, rays));
    }
    Ok(out)
}

fn kind_name(k: RayKind) -> &'static str {
    match k {
        RayKind::Primary => "primary",
        RayKind::Random => "random",
        RayKind::Diffuse => "diffuse",
        RayKind::Shadow => "shadow",
    }
}

/// Seconds of one pass over all rays, and the hit (or occluded) count.
fn trace_pass(shape: &impl Shape, rays: &[Ray], any_hit: bool) -> (f64, usize) {
    let start = Instant::now();
    let hits = if any_hit {
        rays.iter().filter(|r| shape.occluded(std::hint::black_box(r))).count()
    } else {
        rays.iter().filter(|r| shape.intersect(std::hint::black_box(r)).is_some()).count()
    };
    (start.elapsed().as_secs_f64(), hits)
}

/// Node visits and primitive tests per ray, if the counters are compiled in.
fn count(pass: &Pass, rays: &[Ray], any_hit: bool) -> (Option<f64>, Option<f64>) {
    if !counters::ENABLED || rays.is_empty() {
        return (None, None);
    }
    counters::reset();
    pass(rays, any_hit);
    let c = counters::get();
    let n = rays.len() as f64;
    (Some(c.node_visits as f64 / n), Some(c.prim_tests as f64 / n))
}

fn opt(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.1}"))
}

/// Mrays/s relative to Embree robust (`embree`) on the same mesh and rays, when
/// the run includes it: the ratio the performance goals are stated in.
fn vs_embree(cells: &[Cell], c: &Cell) -> Option<f64> {
    let e = cells.iter().find(|e| e.accel == "embree" && e.mesh == c.mesh && e.kind == c.kind)?;
    (e.mrays_per_s > 0.0).then(|| c.mrays_per_s / e.mrays_per_s)
}

fn table(cells: &[Cell], markdown: bool) -> String {
    let header =
        ["mesh", "tris", "accel", "rays", "build ms", "MiB", "Mrays/s", "vs embree", "visits/ray", "tests/ray", "hits"];
    let rows: Vec<[String; 11]> = cells
        .iter()
        .map(|c| {
            [
                c.mesh.clone(),
                c.triangles.to_string(),
                c.accel.to_string(),
                kind_name(c.kind).to_string(),
                format!("{:.1}", c.build_ms),
                c.mib.map_or("-".into(), |m| format!("{m:.2}")),
                format!("{:.3}", c.mrays_per_s),
                vs_embree(cells, c).map_or("-".into(), |r| format!("{r:.2}×")),
                opt(c.visits_per_ray),
                opt(c.tests_per_ray),
                c.hits.to_string(),
            ]
        })
        .collect();
    let mut out = String::new();
    if markdown {
        let _ = writeln!(out, "| {} |", header.join(" | "));
        let _ = writeln!(out, "|{}", "---|".repeat(header.len()));
        for r in &rows {
            let _ = writeln!(out, "| {} |", r.join(" | "));
        }
        return out;
    }
    let mut width = header.map(str::len);
    for r in &rows {
        for (w, s) in width.iter_mut().zip(r) {
            *w = (*w).max(s.len());
        }
    }
    let line = |cols: &[String]| cols.iter().zip(width).map(|(s, w)| format!("{s:>w$}")).collect::<Vec<_>>().join("  ");
    let _ = writeln!(out, "{}", line(&header.map(String::from)));
    for r in &rows {
        let _ = writeln!(out, "{}", line(r));
    }
    out
}

fn json(c: &Cell, vs_embree: Option<f64>) -> String {
    serde_json::json!({
        "mesh": c.mesh, "triangles": c.triangles, "accel": c.accel, "rays": kind_name(c.kind),
        "build_ms": c.build_ms, "mib": c.mib, "mrays_per_s": c.mrays_per_s, "vs_embree": vs_embree, "hits": c.hits,
        "node_visits_per_ray": c.visits_per_ray, "prim_tests_per_ray": c.tests_per_ray,
    })
    .to_string()
}

/// A grouped bar chart: one group per (mesh, ray kind), one bar per accelerator,
/// Mrays/s on a linear axis shared by all groups.
fn svg(cells: &[Cell]) -> String {
    let mut groups: Vec<(String, Vec<&Cell>)> = Vec::new();
    for c in cells {
        let key = format!("{} {}", c.mesh, kind_name(c.kind));
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(c),
            None => groups.push((key, vec![c])),
        }
    }
    let accels: Vec<&str> = {
        let mut a: Vec<&str> = cells.iter().map(|c| c.accel).collect();
        a.dedup();
        a.sort_unstable();
        a.dedup();
        a
    };
    let max = cells.iter().map(|c| c.mrays_per_s).fold(0.0, f64::max).max(1e-9);
    let (bar_w, gap, h, top, left) = (14.0, 18.0, 260.0, 30.0, 50.0);
    let group_w = bar_w * accels.len() as f64 + gap;
    let width = left + group_w * groups.len() as f64 + 150.0;
    let colors = ["#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#ff9da7"];
    let mut s = format!(
        "<svg xmlns='http://www.w3.org/2000/svg' width='{width:.0}' height='{:.0}' font-family='sans-serif' font-size='11'>\n",
        h + top + 110.0
    );
    let _ = writeln!(
        s,
        "<text x='{left}' y='18' font-size='13'>lancer bench: Mrays/s, one thread (higher is better)</text>"
    );
    for k in 0..=4 {
        let v = max * k as f64 / 4.0;
        let y = top + h - h * k as f64 / 4.0;
        let _ = writeln!(s, "<line x1='{left}' x2='{:.0}' y1='{y:.1}' y2='{y:.1}' stroke='#ddd'/>", width - 150.0);
        let _ = writeln!(s, "<text x='{:.0}' y='{:.1}' text-anchor='end'>{v:.1}</text>", left - 4.0, y + 4.0);
    }
    for (g, (name, cs)) in groups.iter().enumerate() {
        let x0 = left + gap / 2.0 + g as f64 * group_w;
        for c in cs {
            let a = accels.iter().position(|&a| a == c.accel).unwrap_or(0);
            let bh = h * c.mrays_per_s / max;
            let _ = writeln!(
                s,
                "<rect x='{:.1}' y='{:.1}' width='{bar_w}' height='{bh:.1}' fill='{}'><title>{} {}: {:.3} Mrays/s</title></rect>",
                x0 + a as f64 * bar_w,
                top + h - bh,
                colors[a % colors.len()],
                name,
                c.accel,
                c.mrays_per_s
            );
        }
        let _ =
            writeln!(s, "<text transform='translate({:.1},{:.1}) rotate(40)'>{name}</text>", x0 + 2.0, top + h + 14.0);
    }
    for (a, name) in accels.iter().enumerate() {
        let y = top + 14.0 * a as f64;
        let x = width - 140.0;
        let _ = writeln!(s, "<rect x='{x}' y='{y}' width='10' height='10' fill='{}'/>", colors[a % colors.len()]);
        let _ = writeln!(s, "<text x='{}' y='{}'>{name}</text>", x + 14.0, y + 9.0);
    }
    s.push_str("</svg>\n");
    s
}
