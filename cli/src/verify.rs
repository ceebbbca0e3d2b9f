//! `lancer verify --engine 'COMMAND {mesh} {rays} {out}' [--query closest|occluded]
//! [--suite NAME,...] [--report FILE.md] [--json]`
//!
//! Generates each adversarial suite (`lancer::testkit::suite`), runs the engine on
//! it — any program that reads an OBJ mesh and a ray file and writes a hit file (or
//! an occlusion file), in the formats of design.md — and scores its answers against
//! the f64 reference: leaks on closed meshes, false misses and false hits, hits on
//! the wrong surface, self-hits, the t error in ulps, and how often it disagrees
//! with lancer. `--engine self` scores lancer itself (in-process, the same
//! structure `lancer trace` builds).
//!
//! Output: a scorecard table on stdout (or one JSON line per suite with `--json`),
//! and the same table as Markdown with `--report`. Exit status: 0 when every defect
//! count is zero, 1 when one is not, 2 on a usage or engine error.

use crate::error::CliError;
use crate::trace::Query;
use clap::{Args, ValueEnum};
use lancer::Shape;
use lancer::accel::{AccelKind, Accelerated, AnyAccel};
use lancer::io::{HitRecord, decode_hits, decode_occlusion, load_obj};
use lancer::testkit::suite::{SUITES, SpawnOffset, Suite, SuiteScore, generate, score_closest, score_occluded};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Exit status when the engine has a defect.
pub const EXIT_DEFECTS: u8 = 1;

/// Arguments of `lancer verify`.
#[derive(Args)]
pub struct VerifyArgs {
    /// The engine: a shell command with `{mesh}`, `{rays}` and `{out}` placeholders
    /// (replaced by quoted paths), or `self` for lancer itself.
    #[arg(long)]
    engine: String,
    /// Which query the engine answers: `closest` (a hit file) or `occluded` (an
    /// occlusion file).
    #[arg(long, value_enum, default_value_t = QueryArg::Closest)]
    query: QueryArg,
    /// Comma-separated suites (default: all).
    #[arg(long, value_delimiter = ',')]
    suite: Vec<String>,
    /// Also write the scorecard as Markdown to this file.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Print one JSON line per suite instead of the table.
    #[arg(long)]
    json: bool,
    /// Rays per suite.
    #[arg(long, default_value_t = 4096, value_parser = clap::value_parser!(u64).range(8..=10_000_000))]
    rays: u64,
    /// Seed of the suites' random streams.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Keep the suite files (mesh, rays, reference, engine output) in this directory.
    #[arg(long)]
    keep: Option<PathBuf>,
    /// On an engine error, record it in the scorecard and go on with the next
    /// suite (the exit status is still 2).
    #[arg(long)]
    keep_going: bool,
    /// A name for the engine in the scorecard (default: the command).
    #[arg(long)]
    name: Option<String>,
    /// How the self-hit suite moves origins off the surface (`epsilon`: a fixed
    /// 1e-4, the weakened form the suite must catch).
    #[arg(long, value_enum, default_value_t = OffsetArg::Conservative, hide = true)]
    spawn_offset: OffsetArg,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum QueryArg {
    Closest,
    Occluded,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum OffsetArg {
    Conservative,
    Epsilon,
}

/// Runs `lancer verify`; `Ok(true)` when a defect was found.
pub fn run(args: &VerifyArgs) -> Result<bool, CliError> {
    let names: Vec<&'static str> = if args.suite.is_empty() {
        SUITES.to_vec()
    } else {
        args.suite
            .iter()
            .map(|s| {
                SUITES.iter().copied().find(|n| n == s).ok_or_else(|| {
                    CliError::Usage(format!("unknown suite `{s}` (expected one of: {})", SUITES.join(", ")))
                })
            })
            .collect::<Result<_, _>>()?
    };
    if args.engine != "self" {
        for p in ["{mesh}", "{rays}", "{out}"] {
            if !args.engine.contains(p) {
                return Err(CliError::Usage(format!("--engine command has no {p} placeholder: `{}`", args.engine)));
            }
        }
    }
    let query = match args.query {
        QueryArg::Closest => Query::Closest,
        QueryArg::Occluded => Query::Occluded,
    };
    let offset = match args.spawn_offset {
        OffsetArg::Conservative => SpawnOffset::Conservative,
        OffsetArg::Epsilon => SpawnOffset::FixedEpsilon(1e-4),
    };
    let engine_name = args.name.clone().unwrap_or_else(|| args.engine.clone());
    let (dir, temporary) = match &args.keep {
        Some(d) => {
            std::fs::create_dir_all(d).map_err(|e| CliError::file(d, e))?;
            (d.clone(), false)
        }
        None => {
            let d = std::env::temp_dir().join(format!("lancer-verify-{}-{}", std::process::id(), args.seed));
            std::fs::create_dir_all(&d).map_err(|e| CliError::file(&d, e))?;
            (d, true)
        }
    };
    let result = run_suites(args, &names, query, offset, &engine_name, &dir);
    if temporary {
        let _ = std::fs::remove_dir_all(&dir);
    }
    let outcomes = result?;
    let table = markdown(&outcomes, &engine_name, query, args);
    if !args.json {
        print!("{table}");
    }
    if let Some(path) = &args.report {
        std::fs::write(path, &table).map_err(|e| CliError::file(path, e))?;
    }
    let failed: Vec<&str> = outcomes
        .iter()
        .filter_map(|o| match o {
            Outcome::Failed { suite, .. } => Some(*suite),
            Outcome::Scored(_) => None,
        })
        .collect();
    if !failed.is_empty() {
        return Err(CliError::Engine(format!(
            "engine `{engine_name}` failed on {} of {} suites ({}): see the scorecard",
            failed.len(),
            outcomes.len(),
            failed.join(", ")
        )));
    }
    Ok(outcomes.iter().any(|o| matches!(o, Outcome::Scored(s) if s.defects() > 0)))
}

/// One suite's result: its score, or the engine's failure on it (`--keep-going`).
enum Outcome {
    Scored(SuiteScore),
    Failed { suite: &'static str, error: String },
}

fn run_suites(
    args: &VerifyArgs,
    names: &[&'static str],
    query: Query,
    offset: SpawnOffset,
    engine_name: &str,
    dir: &Path,
) -> Result<Vec<Outcome>, CliError> {
    let mut outcomes = Vec::new();
    for &name in names {
        let start = Instant::now();
        let suite = generate(name, args.rays as usize, args.seed, offset).expect("a listed suite");
        let (mesh_path, rays_path) = suite.write(dir).map_err(|e| CliError::file(dir, e))?;
        let out = dir.join(format!("{name}.out"));
        let scored = match query {
            Query::Closest => {
                let lancer = lancer_closest(&suite, &mesh_path)?;
                let hits = if args.engine == "self" {
                    Ok(lancer.clone())
                } else {
                    engine_hits(args, engine_name, name, &mesh_path, &rays_path, &out, suite.rays.len())
                };
                hits.map(|hits| score_closest(&suite, &hits, &lancer))
            }
            Query::Occluded => {
                let lancer = lancer_occluded(&suite, &mesh_path)?;
                let occ = if args.engine == "self" {
                    Ok(lancer.clone())
                } else {
                    engine_occlusion(args, engine_name, name, &mesh_path, &rays_path, &out, suite.rays.len())
                };
                occ.map(|occ| score_occluded(&suite, &occ, &lancer))
            }
        };
        let outcome = match scored {
            Ok(score) => Outcome::Scored(score),
            Err(CliError::Engine(error)) if args.keep_going => Outcome::Failed { suite: name, error },
            Err(e) => return Err(e),
        };
        if args.json {
            // One line per suite as soon as it is scored: an engine error in a
            // later suite keeps the lines of the earlier ones.
            let mut stdout = std::io::stdout().lock();
            let _ = writeln!(stdout, "{}", json_line(&outcome, engine_name, query));
            let _ = stdout.flush();
        } else {
            match &outcome {
                Outcome::Scored(score) => eprintln!(
                    "{name}: {} rays, {} scored, {} defects ({:.1} s)",
                    score.rays,
                    score.scored,
                    score.defects(),
                    start.elapsed().as_secs_f64()
                ),
                Outcome::Failed { error, .. } => eprintln!("{name}: engine error: {error}"),
            }
        }
        outcomes.push(outcome);
    }
    Ok(outcomes)
}

/// Runs the engine on one suite and reads its hit file.
fn engine_hits(
    args: &VerifyArgs,
    engine_name: &str,
    suite: &str,
    mesh: &Path,
    rays: &Path,
    out: &Path,
    n: usize,
) -> Result<Vec<HitRecord>, CliError> {
    run_engine(&args.engine, suite, mesh, rays, out)?;
    let bytes = std::fs::read(out).map_err(|e| engine_error(engine_name, out, e))?;
    let hits = decode_hits(&bytes).ok_or_else(|| {
        engine_error(engine_name, out, format!("{} bytes: not a whole number of 16-byte hit records", bytes.len()))
    })?;
    check_len(engine_name, out, hits.len(), n)?;
    Ok(hits)
}

/// Runs the engine on one suite and reads its occlusion file.
fn engine_occlusion(
    args: &VerifyArgs,
    engine_name: &str,
    suite: &str,
    mesh: &Path,
    rays: &Path,
    out: &Path,
    n: usize,
) -> Result<Vec<bool>, CliError> {
    run_engine(&args.engine, suite, mesh, rays, out)?;
    let bytes = std::fs::read(out).map_err(|e| engine_error(engine_name, out, e))?;
    check_len(engine_name, out, bytes.len(), n)?;
    if let Some(b) = bytes.iter().find(|&&b| b > 1) {
        return Err(engine_error(engine_name, out, format!("occlusion byte {b}: expected 0 or 1")));
    }
    Ok(decode_occlusion(&bytes))
}

fn engine_error(engine: &str, out: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::Engine(format!("engine `{engine}`: {}: {e}", out.display()))
}

fn check_len(engine: &str, out: &Path, got: usize, want: usize) -> Result<(), CliError> {
    if got == want { Ok(()) } else { Err(engine_error(engine, out, format!("{got} answers for {want} rays"))) }
}

/// Single-quotes a path for `sh`.
fn quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', r"'\''"))
}

fn run_engine(command: &str, suite: &str, mesh: &Path, rays: &Path, out: &Path) -> Result<(), CliError> {
    let _ = std::fs::remove_file(out);
    let cmd = command.replace("{mesh}", &quote(mesh)).replace("{rays}", &quote(rays)).replace("{out}", &quote(out));
    let output = Command::new("sh")
        .arg("-c")
        .arg(&cmd)
        .stdin(std::process::Stdio::null())
        .output()
        .map_err(|e| CliError::Engine(format!("cannot run `sh -c {cmd}`: {e}")))?;
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let last = stderr.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("(nothing on stderr)");
        return Err(CliError::Engine(format!(
            "engine `{cmd}` failed on suite `{suite}` ({}): {}",
            describe(output.status),
            last.trim()
        )));
    }
    Ok(())
}

/// An exit status in words; a crash is named (the shell reports a command killed
/// by signal n as status 128 + n).
fn describe(status: std::process::ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    let signal = |n: i32| format!("killed by signal {n}{}", if n == 11 { ", SIGSEGV" } else { "" });
    match (status.code(), status.signal()) {
        (Some(c), _) if (129..=192).contains(&c) => format!("exit status {c}: {}", signal(c - 128)),
        (Some(c), _) => format!("exit status {c}"),
        (None, Some(n)) => signal(n),
        _ => status.to_string(),
    }
}

/// Lancer's answers, through the same path as `lancer trace` (the OBJ as written,
/// the automatic accelerator).
fn lancer_mesh(mesh_path: &Path) -> Result<Accelerated<lancer::TriangleMesh, AnyAccel>, CliError> {
    let mesh = load_obj(mesh_path)?;
    Ok(Accelerated::with_config(mesh, &AccelKind::Auto))
}

fn lancer_closest(suite: &Suite, mesh_path: &Path) -> Result<Vec<HitRecord>, CliError> {
    let m = lancer_mesh(mesh_path)?;
    Ok(suite.rays.iter().map(|r| HitRecord::from(m.intersect(r))).collect())
}

fn lancer_occluded(suite: &Suite, mesh_path: &Path) -> Result<Vec<bool>, CliError> {
    let m = lancer_mesh(mesh_path)?;
    Ok(suite.rays.iter().map(|r| m.occluded(r)).collect())
}

fn opt_u(x: Option<u64>) -> String {
    x.map_or_else(|| "–".into(), |n| n.to_string())
}

fn opt_f(x: Option<f64>) -> String {
    x.map_or_else(|| "–".into(), |v| format!("{v:.2}"))
}

fn markdown(outcomes: &[Outcome], engine: &str, query: Query, args: &VerifyArgs) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "engine `{engine}`, query {}, {} rays per suite, seed {}\n",
        if query == Query::Closest { "closest" } else { "occluded" },
        args.rays,
        args.seed
    );
    let _ = writeln!(
        s,
        "| suite | rays | scored | leaks | false misses | false hits | wrong hits | self-hits | t p99 (ulps) | t max (ulps) | ≠ lancer |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for o in outcomes {
        let c = match o {
            Outcome::Scored(c) => c,
            Outcome::Failed { suite, .. } => {
                let _ = writeln!(s, "| {suite} | engine error | | | | | | | | | |");
                continue;
            }
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.suite,
            c.rays,
            c.scored,
            opt_u(c.leaks),
            c.false_misses,
            c.false_hits,
            c.wrong_hits,
            opt_u(c.self_hits),
            opt_f(c.p99_ulps),
            opt_f(c.max_ulps),
            c.lancer_disagreements
        );
    }
    let total: u64 =
        outcomes.iter().filter_map(|o| if let Outcome::Scored(c) = o { Some(c.defects()) } else { None }).sum();
    let _ = writeln!(s, "\ndefects: {total}");
    for o in outcomes {
        match o {
            Outcome::Scored(SuiteScore { suite, first_defect: Some(d), .. }) => {
                let _ = writeln!(s, "- {suite}: first defect: {d}");
            }
            Outcome::Failed { suite, error } => {
                let _ = writeln!(s, "- {suite}: engine error: {error}");
            }
            Outcome::Scored(_) => {}
        }
    }
    s
}

fn json_line(o: &Outcome, engine: &str, query: Query) -> serde_json::Value {
    let query = if query == Query::Closest { "closest" } else { "occluded" };
    let s = match o {
        Outcome::Scored(s) => s,
        Outcome::Failed { suite, error } => {
            return serde_json::json!({ "suite": suite, "engine": engine, "query": query, "error": error });
        }
    };
    serde_json::json!({
        "suite": s.suite,
        "engine": engine,
        "query": query,
        "rays": s.rays,
        "scored": s.scored,
        "leaks": s.leaks,
        "false_misses": s.false_misses,
        "false_hits": s.false_hits,
        "wrong_hits": s.wrong_hits,
        "self_hits": s.self_hits,
        "p99_ulps": s.p99_ulps,
        "max_ulps": s.max_ulps,
        "lancer_disagreements": s.lancer_disagreements,
        "defects": s.defects(),
        "first_defect": s.first_defect,
    })
}
