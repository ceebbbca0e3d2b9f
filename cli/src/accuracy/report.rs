//! The harness's outputs: the table (terminal, Markdown, CSV), the per-variant
//! summary over all distributions, the figures, and the chart.

use super::Row;
use super::dist::Dist;
use super::metrics::{Summary, Tally};
use super::svg::{Panel, Point, chart as svg_chart};
use std::fmt::Write;

/// What a run was: printed at the head of every output.
pub struct Meta {
    /// The command line (for reproduction).
    pub command: String,
    /// Cases per row.
    pub samples: u64,
    /// The seed.
    pub seed: u64,
    /// Timed passes per row.
    pub batches: u32,
    /// Wall time of the measurement.
    pub seconds: f64,
    /// CPU model (Linux /proc/cpuinfo) or "unknown".
    pub cpu: String,
    /// Logical CPUs available to the process.
    pub cores: usize,
    /// The compiler that built this binary.
    pub rustc: &'static str,
    /// `release` or `debug` (timings of a debug build mean little).
    pub profile: &'static str,
    /// [`lancer::variants::MUL_ADD_BACKEND`].
    pub mul_add: &'static str,
}

impl Meta {
    /// The metadata of this process's run.
    pub fn new(samples: u64, seed: u64, batches: u32, seconds: f64) -> Meta {
        let args: Vec<String> = std::env::args().skip(1).collect();
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split(':').nth(1))
                    .map(|m| m.trim().to_string())
            })
            .unwrap_or_else(|| "unknown".into());
        Meta {
            command: format!("lancer {}", args.join(" ")),
            samples,
            seed,
            batches,
            seconds,
            cpu,
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            rustc: env!("LANCER_RUSTC_VERSION"),
            profile: if cfg!(debug_assertions) { "debug" } else { "release" },
            mul_add: lancer::variants::MUL_ADD_BACKEND,
        }
    }

    fn line(&self) -> String {
        format!(
            "{} cases per row, seed {}, ns/call = median over 256-call chunks of {} timed passes (one thread); \
             {} build by {}, mul_add = {}; cpu: {} ({} logical cores); {:.1} s",
            self.samples,
            self.seed,
            self.batches,
            self.profile,
            self.rustc,
            self.mul_add,
            self.cpu,
            self.cores,
            self.seconds
        )
    }
}

/// A number with 3 significant digits; "–" for NaN, "inf", "0".
pub fn num(x: f64) -> String {
    if x.is_nan() {
        "–".into()
    } else if x.is_infinite() {
        "inf".into()
    } else if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1e5 || x.abs() < 1e-2 {
        format!("{x:.2e}")
    } else {
        let digits = (2 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    }
}

/// A rate as a percentage with 3 significant digits ("0" exactly when none).
pub fn rate(x: f64) -> String {
    if x.is_nan() {
        "–".into()
    } else if x == 0.0 {
        "0".into()
    } else {
        format!("{}%", num(100.0 * x))
    }
}

const HEADER: [&str; 17] = [
    "routine",
    "variant",
    "dist",
    "cases",
    "unscored",
    "ref hits",
    "false miss",
    "FM rate",
    "ref miss",
    "false hit",
    "FH rate",
    "FM/FH > margin",
    "t max ulp",
    "t p99 ulp",
    "pt max u·S",
    "pt p99 u·S",
    "ns/call",
];

fn cells(r: &Row) -> Vec<String> {
    let s = r.run.tally.summary();
    let variant = if r.run.kernel { format!("**{}**", r.run.variant) } else { r.run.variant.to_string() };
    vec![
        r.routine.to_string(),
        variant,
        r.dist.name(),
        s.cases.to_string(),
        s.unscored.to_string(),
        s.ref_hits.to_string(),
        s.false_misses.to_string(),
        rate(s.false_miss_rate()),
        s.ref_misses.to_string(),
        s.false_hits.to_string(),
        rate(s.false_hit_rate()),
        format!("{}/{}", s.clear_false_misses, s.clear_false_hits),
        num(s.t_max),
        num(s.t_p99),
        num(s.point_max),
        num(s.point_p99),
        num(r.run.ns),
    ]
}

/// A Markdown table, columns padded to align (readable on a terminal too).
fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let width =
        |i: usize| rows.iter().map(|r| r[i].chars().count()).chain([header[i].chars().count()]).max().unwrap_or(0);
    let widths: Vec<usize> = (0..header.len()).map(width).collect();
    let line = |cells: Vec<String>| {
        let padded: Vec<String> = cells.iter().zip(&widths).map(|(c, &w)| format!("{c:<w$}")).collect();
        format!("| {} |\n", padded.join(" | "))
    };
    let mut out = line(header.iter().map(|h| h.to_string()).collect());
    out += &line(widths.iter().map(|&w| "-".repeat(w)).collect());
    for r in rows {
        out += &line(r.clone());
    }
    out
}

/// One variant pooled over the distributions it ran on.
pub struct Pooled {
    /// Routine.
    pub routine: &'static str,
    /// Variant.
    pub variant: &'static str,
    /// Kernel's own.
    pub kernel: bool,
    /// How many distributions.
    pub dists: usize,
    /// The pooled tally's summary.
    pub summary: Summary,
    /// Mean of the per-distribution median ns (the same number of cases each).
    pub ns: f64,
}

/// Every (routine, variant) pooled over its distributions, in table order.
pub fn pooled(rows: &[Row]) -> Vec<Pooled> {
    let mut keys: Vec<(&'static str, &'static str, bool)> = Vec::new();
    for r in rows {
        let k = (r.routine, r.run.variant, r.run.kernel);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.into_iter()
        .map(|(routine, variant, kernel)| {
            let mine: Vec<&Row> = rows.iter().filter(|r| r.routine == routine && r.run.variant == variant).collect();
            let mut tally = Tally::default();
            for r in &mine {
                tally.merge(&r.run.tally);
            }
            let ns = mine.iter().map(|r| r.run.ns).sum::<f64>() / mine.len() as f64;
            Pooled { routine, variant, kernel, dists: mine.len(), summary: tally.summary(), ns }
        })
        .collect()
}

const POOLED_HEADER: [&str; 11] = [
    "routine",
    "variant",
    "dists",
    "ns/call",
    "FM rate",
    "FH rate",
    "FM/FH > margin",
    "t p99 ulp",
    "t max ulp",
    "pt p99 u·S",
    "unscored",
];

fn pooled_table(rows: &[Row]) -> String {
    let cells: Vec<Vec<String>> = pooled(rows)
        .iter()
        .map(|p| {
            let s = &p.summary;
            vec![
                p.routine.to_string(),
                if p.kernel { format!("**{}**", p.variant) } else { p.variant.to_string() },
                p.dists.to_string(),
                num(p.ns),
                rate(s.false_miss_rate()),
                rate(s.false_hit_rate()),
                format!("{}/{}", s.clear_false_misses, s.clear_false_hits),
                num(s.t_p99),
                num(s.t_max),
                num(s.point_p99),
                s.unscored.to_string(),
            ]
        })
        .collect();
    table(&POOLED_HEADER, &cells)
}

fn find<'a>(rows: &'a [Row], routine: &str, dist: Dist) -> Vec<&'a Row> {
    rows.iter().filter(|r| r.routine == routine && r.dist == dist).collect()
}

/// The figures the issue asks for, from the rows that were run.
pub fn figures(rows: &[Row]) -> String {
    let mut out = String::new();
    for (routine, what, margin) in [
        ("sphere", "sphere false misses at D/r = 1e4 (goal: 0 for the stable form)", "2u·|o−c|"),
        ("quadric", "ellipsoid-as-quadric false misses at D/r = 1e4", "4u·(|o−c| + a_max)"),
    ] {
        let found = find(rows, routine, Dist::Distance(4));
        if found.is_empty() {
            continue;
        }
        let _ = write!(out, "- {what}:");
        for r in &found {
            let s = r.run.tally.summary();
            let _ = write!(
                out,
                " {} {} of {} ({}, {} beyond the {margin} margin);",
                r.run.variant,
                s.false_misses,
                s.ref_hits,
                rate(s.false_miss_rate()),
                s.clear_false_misses
            );
        }
        out.pop();
        out += "\n";
    }
    let disc: Vec<Pooled> = pooled(rows).into_iter().filter(|p| p.routine == "discriminant").collect();
    if !disc.is_empty() {
        out += "- quadratic discriminant error over all its distributions (goal: ≤ 2 ulp with FMA):";
        for p in &disc {
            let _ = write!(out, " {} max {} / p99 {} ulp;", p.variant, num(p.summary.t_max), num(p.summary.t_p99));
        }
        out.pop();
        out += "\n";
    }
    for k in [3, 100] {
        let found = find(rows, "torus", Dist::Camera(k));
        if found.is_empty() {
            continue;
        }
        let _ = write!(out, "- torus, camera at {k}R (goals: false-miss rate ≤ 1e-5, p99 t error ≤ 32 ulp):");
        for r in &found {
            let s = r.run.tally.summary();
            let _ = write!(
                out,
                " {} false misses {} of {} ({}), p99 {} / max {} ulp;",
                r.run.variant,
                s.false_misses,
                s.ref_hits,
                rate(s.false_miss_rate()),
                num(s.t_p99),
                num(s.t_max)
            );
        }
        out.pop();
        out += "\n";
    }
    let tri: Vec<Pooled> = pooled(rows).into_iter().filter(|p| p.routine == "triangle").collect();
    if !tri.is_empty() {
        let leaks = |variant: &str| {
            let mut t = Tally::default();
            for r in rows.iter().filter(|r| {
                r.routine == "triangle" && r.run.variant == variant && matches!(r.dist, Dist::Edges | Dist::Vertices)
            }) {
                t.merge(&r.run.tally);
            }
            t.summary()
        };
        out += "- triangle, Möller–Trumbore vs watertight (leaks through shared edges and vertices; t p99 over all distributions):";
        for p in &tri {
            let l = leaks(p.variant);
            let _ = write!(
                out,
                " {} leaks {} of {} ({}), t p99 {} ulp, {} ns;",
                p.variant,
                l.false_misses,
                l.ref_hits,
                rate(l.false_miss_rate()),
                num(p.summary.t_p99),
                num(p.ns)
            );
        }
        out.pop();
        out += "\n";
    }
    out
}

/// The terminal report: the run line, the table, the pooled summary, the figures.
pub fn terminal(rows: &[Row], meta: &Meta) -> String {
    let cells: Vec<Vec<String>> = rows.iter().map(cells).collect();
    format!(
        "lancer accuracy: {}\n\n{}\nper variant, all distributions pooled:\n\n{}\n{}",
        meta.line(),
        table(&HEADER, &cells),
        pooled_table(rows),
        figures(rows)
    )
}

/// The Markdown report.
pub fn markdown(rows: &[Row], meta: &Meta) -> String {
    let cells: Vec<Vec<String>> = rows.iter().map(cells).collect();
    format!(
        "# lancer accuracy\n\n`{}`\n\n{}\n\n\
         Columns: *unscored* = within the reference's own error bound of the hit/miss boundary (not counted); \
         *FM rate* = false misses / certain reference hits; *FH rate* = false hits / certain reference misses; \
         *FM/FH > margin* = those of them farther from the boundary than the routine's stated margin \
         (sphere 2u·|o − c|, the f32 perpendicular form's — the kernel, in f64, resolves tangency to ~6u₆₄·|o − c|; triangle 2× the barycentric error scale of tests/triangle.rs, every leak of a patch; \
         quadratic and discriminant 0, their sign being exact) — the kernel promises none; \
         *t* errors in f32 ulps of the reference t; *pt* = |p − p_ref| for the exact points at the two t, \
         in units of u·S (u = 2⁻²⁴, S = |origin − shape| + size); *ns/call* = median over 256-call chunks of the timed passes, one thread. \
         The kernel's own routine is in bold. For `discriminant` the t columns are Δ's error in ulps of the exact Δ.\n\n\
         ## The issue's figures\n\n{}\n## Per variant, all distributions pooled\n\n{}\n## Every row\n\n{}",
        meta.command,
        meta.line(),
        figures(rows),
        pooled_table(rows),
        table(&HEADER, &cells)
    )
}

/// The CSV table: one line per row, full precision, empty for "none".
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from(
        "routine,variant,kernel,dist,cases,unscored,ref_hits,false_misses,false_miss_rate,ref_misses,false_hits,\
         false_hit_rate,clear_false_misses,clear_false_hits,t_scored,t_unscored,t_max_ulp,t_p99_ulp,point_max_uS,point_p99_uS,ns_per_call\n",
    );
    let f = |x: f64| if x.is_nan() { String::new() } else { format!("{x}") };
    for r in rows {
        let s = r.run.tally.summary();
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.routine,
            r.run.variant,
            r.run.kernel,
            r.dist,
            s.cases,
            s.unscored,
            s.ref_hits,
            s.false_misses,
            f(s.false_miss_rate()),
            s.ref_misses,
            s.false_hits,
            f(s.false_hit_rate()),
            s.clear_false_misses,
            s.clear_false_hits,
            s.t_scored,
            s.t_unscored,
            f(s.t_max),
            f(s.t_p99),
            f(s.point_max),
            f(s.point_p99),
            f(r.run.ns),
        );
    }
    out
}

/// The chart: per routine, p99 error against ns/call (top row) and the rate of
/// wrong hit/miss decisions, (false misses + false hits) / scored cases, against
/// ns/call (bottom row), all distributions pooled; Pareto fronts drawn.
pub fn chart(rows: &[Row], meta: &Meta) -> String {
    let pooled = pooled(rows);
    let mut routines: Vec<&'static str> = Vec::new();
    for p in &pooled {
        if !routines.contains(&p.routine) {
            routines.push(p.routine);
        }
    }
    let panel = |routine: &str, error: bool| {
        let points = pooled
            .iter()
            .filter(|p| p.routine == routine)
            .map(|p| Point {
                label: p.variant.to_string(),
                kernel: p.kernel,
                x: p.ns,
                y: if error { p.summary.t_p99 } else { p.summary.wrong_decision_rate() },
            })
            .collect();
        let y_label = match (error, routine) {
            (true, "discriminant") => "p99 error of Δ (ulps, log)",
            (true, _) => "p99 error of t (ulps, log)",
            (false, "triangle") => "wrong hit/miss (FM+FH)/scored, leaks incl. (log)",
            (false, _) => "wrong hit/miss (FM+FH)/scored (log)",
        };
        Panel { title: routine.to_string(), x_label: "ns per call".into(), y_label: y_label.into(), points }
    };
    let mut panels: Vec<Panel> = routines.iter().map(|r| panel(r, true)).collect();
    panels.extend(routines.iter().map(|r| panel(r, false)));
    let title = format!(
        "lancer accuracy — time against error, all distributions pooled ({} cases/row, seed {}, mul_add: {}, {} build)",
        meta.samples, meta.seed, meta.mul_add, meta.profile
    );
    svg_chart(&title, &panels, routines.len().max(1))
}
