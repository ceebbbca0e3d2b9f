//! `lancer accuracy`: every intersection routine and variant, over the stress
//! distributions, against the f64 references of `lancer::reference`.
//!
//! For each routine × variant × distribution it reports false misses and false
//! hits (against the reference's certain answers; cases within the reference's
//! own error bound of the boundary are counted as unscored), the max and p99
//! error of t in f32 ulps, of the hit point in units of u·S (S = distance from
//! the ray origin to the shape plus its size: the scene's scale), and ns per call
//! (median over short timed chunks of several passes, single thread; run it
//! in release). Output: a
//! table on the terminal, optionally Markdown (`--md`), CSV (`--csv`) and an SVG
//! chart of time against error with the Pareto front (`--svg`).
//!
//! The routines: `sphere`, `quadric` (an ellipsoid as ten textbook
//! coefficients, the kernel's general quadric and its ellipsoid), `quadratic` (the solver alone), `discriminant` (b² −
//! 4ac alone; its "t error" is Δ's error in ulps of the exact Δ), `triangle`,
//! `torus` (the three quartic solvers).
//! `--list` prints every routine's variants and distributions.

mod dist;
mod metrics;
mod quadratic;
mod quadric;
mod report;
mod rng;
mod sphere;
mod svg;
mod timing;
mod torus;
mod triangle;

use crate::error::CliError;
use clap::Args;
use dist::Dist;
use metrics::Tally;
use rng::Rng;
use std::path::PathBuf;
use std::time::Instant;

/// One variant's result on one distribution.
pub struct VariantRun {
    /// The variant's name.
    pub variant: &'static str,
    /// Whether it is the kernel's own routine.
    pub kernel: bool,
    /// Its scores.
    pub tally: Tally,
    /// Median ns per call.
    pub ns: f64,
}

/// A routine the harness measures.
pub trait Routine {
    /// Its name on the command line and in tables.
    fn name(&self) -> &'static str;
    /// The distributions that apply to it.
    fn dists(&self) -> Vec<Dist>;
    /// Its variants, the kernel's last.
    fn variants(&self) -> Vec<&'static str>;
    /// Draws `samples` cases of `dist` from `rng` and scores and times every
    /// variant on them (the same cases for all).
    fn run(&self, dist: Dist, samples: usize, rng: &mut Rng, batches: usize) -> Vec<VariantRun>;
}

/// Every routine, in table order.
pub fn routines() -> Vec<Box<dyn Routine>> {
    vec![
        Box::new(sphere::SphereRoutine),
        Box::new(quadric::QuadricRoutine),
        Box::new(quadratic::QuadraticRoutine),
        Box::new(quadratic::DiscriminantRoutine),
        Box::new(triangle::TriangleRoutine),
        Box::new(torus::TorusRoutine),
    ]
}

/// One row of the table.
pub struct Row {
    /// The routine.
    pub routine: &'static str,
    /// The distribution.
    pub dist: Dist,
    /// The variant's result.
    pub run: VariantRun,
}

fn parse_routine(name: &str) -> Result<String, String> {
    let names: Vec<&str> = routines().iter().map(|r| r.name()).collect();
    if names.contains(&name) {
        Ok(name.to_string())
    } else {
        Err(format!("unknown routine `{name}` (expected one of: {})", names.join(", ")))
    }
}

fn parse_dist(name: &str) -> Result<Dist, String> {
    Dist::from_name(name).ok_or_else(|| {
        let names: Vec<String> = Dist::all().iter().map(|d| d.name()).collect();
        format!("unknown distribution `{name}` (expected one of: {})", names.join(", "))
    })
}

/// Arguments of `lancer accuracy`.
#[derive(Args)]
pub struct AccuracyArgs {
    /// Routines to measure, comma-separated (default: all; see --list).
    #[arg(long, value_delimiter = ',', value_parser = parse_routine)]
    routines: Vec<String>,
    /// Distributions, comma-separated (default: every one that applies; see --list).
    #[arg(long, value_delimiter = ',', value_parser = parse_dist)]
    dists: Vec<Dist>,
    /// Cases per routine and distribution.
    #[arg(long, default_value_t = 20_000, value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    samples: u64,
    /// Seed of the case generator (the same seed gives the same cases on every machine).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Timed passes over each row's cases (in chunks of 256 calls); ns/call is the median over all chunks.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1001))]
    batches: u32,
    /// Write the table as CSV.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Write the table, the per-variant summary and the figures as Markdown.
    #[arg(long)]
    md: Option<PathBuf>,
    /// Write the chart of time against error (SVG).
    #[arg(long)]
    svg: Option<PathBuf>,
    /// List the routines, their variants and distributions, and exit.
    #[arg(long)]
    list: bool,
}

/// Runs `lancer accuracy`.
pub fn run(args: &AccuracyArgs) -> Result<(), CliError> {
    let all = routines();
    if args.list {
        for r in &all {
            let dists: Vec<String> = r.dists().iter().map(|d| d.name()).collect();
            println!(
                "{}: variants {} (kernel last); distributions {}",
                r.name(),
                r.variants().join(", "),
                dists.join(", ")
            );
        }
        return Ok(());
    }
    let selected: Vec<&dyn Routine> = all
        .iter()
        .map(|r| r.as_ref())
        .filter(|r| args.routines.is_empty() || args.routines.iter().any(|n| n == r.name()))
        .collect();
    for d in &args.dists {
        if !selected.iter().any(|r| r.dists().contains(d)) {
            return Err(CliError::usage(format!("distribution `{d}` applies to none of the selected routines")));
        }
    }
    let start = Instant::now();
    let mut rows = Vec::new();
    for r in &selected {
        for dist in r.dists().into_iter().filter(|d| args.dists.is_empty() || args.dists.contains(d)) {
            let mut rng = Rng::new(args.seed, &format!("{}/{}", r.name(), dist));
            for run in r.run(dist, args.samples as usize, &mut rng, args.batches as usize) {
                rows.push(Row { routine: r.name(), dist, run });
            }
        }
    }
    let meta = report::Meta::new(args.samples, args.seed, args.batches, start.elapsed().as_secs_f64());
    print!("{}", report::terminal(&rows, &meta));
    if let Some(path) = &args.csv {
        std::fs::write(path, report::csv(&rows)).map_err(|e| CliError::file(path, e))?;
    }
    if let Some(path) = &args.md {
        std::fs::write(path, report::markdown(&rows, &meta)).map_err(|e| CliError::file(path, e))?;
    }
    if let Some(path) = &args.svg {
        std::fs::write(path, report::chart(&rows, &meta)).map_err(|e| CliError::file(path, e))?;
    }
    Ok(())
}
