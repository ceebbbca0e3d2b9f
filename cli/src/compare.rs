//! `lancer compare MESH RAYS [NAME=]FILE... [--query closest|occluded] [--judge N]
//! [--list K] [--json]`
//!
//! Compares the answers of several engines (hit files, or occlusion files) to one
//! ray file, ray by ray, and judges the rays on which they disagree by the f64
//! reference of `lancer verify` (`Suite::from_rays`: every triangle's reference
//! with error bounds; rays within the f32 blur of an open edge, or that the
//! reference cannot decide, are too close to call and not scored). This is how the
//! disagreements with Embree are reported (issue 4): who is wrong on each, not
//! only how many.
//!
//! Two closest hits disagree when one is a hit and the other not, or when their t
//! differ by more than 10⁻⁴ of max(1, |t|) (the rule of `etrace cmp`); the same t
//! on another triangle is counted apart, not judged (an equally close hit). Two
//! occlusion answers disagree when they differ.
//!
//! Output: a summary and one row per engine (judged rays scored, false hits, false
//! misses, hits on the wrong surface, t error in f32 ulps at the reference
//! surface), or one JSON line with `--json`. Exit status 0, or 2 on bad input.

use crate::error::CliError;
use clap::{Args, ValueEnum};
use lancer::io::{HitRecord, decode_hits, decode_occlusion, load_obj, read_input, read_rays};
use lancer::testkit::suite::{Suite, SuiteScore, score_closest, score_occluded};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The relative t difference beyond which two hits disagree (`etrace cmp`'s).
const T_TOLERANCE: f32 = 1e-4;

/// Arguments of `lancer compare`.
#[derive(Args)]
pub struct CompareArgs {
    /// The mesh the engines traced (.obj).
    mesh: PathBuf,
    /// The ray file they traced.
    rays: PathBuf,
    /// Two or more answer files, each `NAME=PATH` or `PATH` (named by its file
    /// name): hit files for `--query closest`, occlusion files for `occluded`.
    #[arg(required = true, num_args = 2..)]
    answers: Vec<String>,
    /// Which query the files answer.
    #[arg(long, value_enum, default_value_t = QueryArg::Closest)]
    query: QueryArg,
    /// Judge at most this many disagreeing rays (evenly spaced over the file when
    /// there are more): each reference is a pass over every triangle.
    #[arg(long, default_value_t = 50_000)]
    judge: usize,
    /// Also print the first K judged rays: each engine's answer and the reference.
    #[arg(long, default_value_t = 0)]
    list: usize,
    /// Print one JSON line instead of the table.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum QueryArg {
    Closest,
    Occluded,
}

/// One engine's answers to every ray.
enum Answers {
    Closest(Vec<HitRecord>),
    Occluded(Vec<bool>),
}

/// Whether two closest hits disagree: hit against miss, or t beyond the
/// tolerance. A hit whose t is not finite disagrees with every answer (it would
/// compare equal to nothing, or to anything), so that it is judged.
fn hits_disagree(a: &HitRecord, b: &HitRecord) -> bool {
    if a.is_hit() != b.is_hit() {
        return true;
    }
    if !a.is_hit() {
        return false;
    }
    !(a.t.is_finite() && b.t.is_finite()) || (a.t - b.t).abs() > T_TOLERANCE * a.t.abs().max(b.t.abs()).max(1.0)
}

/// Counts of the comparison, before judging.
#[derive(Default)]
struct Tally {
    /// Rays on which some pair of engines disagrees (indices).
    disagreeing: Vec<usize>,
    /// Of those, the rays with a hit against a miss.
    hit_miss: usize,
    /// Rays where all agree but some pair names another triangle at the same t.
    other_prim: usize,
}

fn tally(answers: &[(String, Answers)], n: usize) -> Tally {
    let mut t = Tally::default();
    for i in 0..n {
        let (mut differ, mut hit_miss, mut other_prim) = (false, false, false);
        for (j, (_, a)) in answers.iter().enumerate() {
            for (_, b) in &answers[j + 1..] {
                match (a, b) {
                    (Answers::Closest(a), Answers::Closest(b)) => {
                        let (a, b) = (&a[i], &b[i]);
                        differ |= hits_disagree(a, b);
                        hit_miss |= a.is_hit() != b.is_hit();
                        other_prim |= a.is_hit() && b.is_hit() && a.prim != b.prim;
                    }
                    (Answers::Occluded(a), Answers::Occluded(b)) => {
                        differ |= a[i] != b[i];
                        hit_miss |= a[i] != b[i];
                    }
                    _ => unreachable!("all answers are of one query"),
                }
            }
        }
        if differ {
            t.disagreeing.push(i);
            t.hit_miss += usize::from(hit_miss);
        } else if other_prim {
            t.other_prim += 1;
        }
    }
    t
}

/// At most `k` of `all`, evenly spaced (the middle of each of k equal runs), in
/// order: a judged subset that is not only the start of the file.
fn sample(all: &[usize], k: usize) -> Vec<usize> {
    if all.len() <= k {
        return all.to_vec();
    }
    (0..k).map(|j| all[(2 * j + 1) * all.len() / (2 * k)]).collect()
}

/// `NAME=PATH` or `PATH` (named by its file name); an existing file whose name
/// holds `=` is a path.
fn name_and_path(arg: &str) -> (String, PathBuf) {
    let split = if Path::new(arg).exists() { None } else { arg.split_once('=') };
    match split {
        Some((name, path)) if !name.is_empty() && !path.is_empty() => (name.to_string(), PathBuf::from(path)),
        _ => {
            let p = PathBuf::from(arg);
            let name = p.file_name().map_or_else(|| arg.to_string(), |f| f.to_string_lossy().into_owned());
            (name, p)
        }
    }
}

fn read_answers(path: &Path, query: QueryArg, n: usize, triangles: usize) -> Result<Answers, CliError> {
    let bytes = read_input(path)?;
    let answers = match query {
        QueryArg::Closest => {
            let hits = decode_hits(&bytes)
                .ok_or_else(|| CliError::file(path, "not a hit file (length not a multiple of 16 bytes)"))?;
            Answers::Closest(hits)
        }
        QueryArg::Occluded => Answers::Occluded(decode_occlusion(&bytes)),
    };
    let len = match &answers {
        Answers::Closest(h) => h.len(),
        Answers::Occluded(o) => o.len(),
    };
    if len != n {
        // A file of the other query has 16 times (or a 16th of) the length.
        let hint = match query {
            QueryArg::Occluded if len == 16 * n => " (a hit file? it is read with --query closest)",
            QueryArg::Closest if 16 * len == n => " (an occlusion file? it is read with --query occluded)",
            _ => "",
        };
        return Err(CliError::file(path, format!("{len} answers for {n} rays{hint}")));
    }
    if let Answers::Closest(hits) = &answers
        && let Some((i, h)) = hits.iter().enumerate().find(|(_, h)| h.is_hit() && h.prim as usize >= triangles)
    {
        return Err(CliError::file(path, format!("ray {i}: a hit on triangle {} of {triangles}", h.prim)));
    }
    Ok(answers)
}

/// Runs `lancer compare`.
pub fn run(args: &CompareArgs) -> Result<(), CliError> {
    let mesh = load_obj(&args.mesh)?;
    let rays = read_rays(&args.rays)?;
    let answers = args
        .answers
        .iter()
        .map(|a| {
            let (name, path) = name_and_path(a);
            Ok((name, read_answers(&path, args.query, rays.len(), mesh.triangle_count())?))
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    let t = tally(&answers, rays.len());
    let judged = sample(&t.disagreeing, args.judge);
    let judged_rays: Vec<(usize, lancer::Ray)> = judged.iter().map(|&i| (i, rays[i])).collect();
    let suite = Suite::from_rays("disagreements", "the rays on which the engines disagree", mesh, &judged_rays);
    let scores: Vec<(&str, SuiteScore)> = answers
        .iter()
        .map(|(name, a)| {
            let s = match a {
                Answers::Closest(h) => score_closest(&suite, &judged.iter().map(|&i| h[i]).collect::<Vec<_>>(), &[]),
                Answers::Occluded(o) => score_occluded(&suite, &judged.iter().map(|&i| o[i]).collect::<Vec<_>>(), &[]),
            };
            (name.as_str(), s)
        })
        .collect();
    if args.json {
        println!("{}", json(args, rays.len(), &t, &judged, &scores));
    } else {
        print!("{}", table(args, rays.len(), &t, &judged, &scores));
        if args.list > 0 {
            print!("{}", listing(&answers, &judged, &suite, args.list));
        }
    }
    Ok(())
}

fn query_name(q: QueryArg) -> &'static str {
    match q {
        QueryArg::Closest => "closest",
        QueryArg::Occluded => "occluded",
    }
}

/// `part` of `whole` in percent, rounded down to 10⁻⁴ (so that one ray in
/// millions does not print as 100%).
fn percent(part: usize, whole: usize) -> f64 {
    if whole == 0 { 100.0 } else { (1e6 * part as f64 / whole as f64).floor() / 1e4 }
}

/// Judged rays that the reference decides for the query (the same for every
/// engine: it depends on the rays only).
fn decided(scores: &[(&str, SuiteScore)]) -> usize {
    scores.first().map_or(0, |(_, c)| c.scored)
}

fn table(args: &CompareArgs, n: usize, t: &Tally, judged: &[usize], scores: &[(&str, SuiteScore)]) -> String {
    let mut s = String::new();
    let d = t.disagreeing.len();
    let _ =
        writeln!(s, "{} on {}: {n} rays, query {}", args.rays.display(), args.mesh.display(), query_name(args.query));
    let _ = writeln!(s, "agree on {} ({:.4}%)", n - d, percent(n - d, n));
    let closest = args.query == QueryArg::Closest;
    if closest {
        let _ = writeln!(s, "  of them {} with another triangle at the same t", t.other_prim);
        let _ =
            writeln!(s, "disagree on {d}: {} hit against miss, {} t beyond 1e-4 relative", t.hit_miss, d - t.hit_miss);
    } else {
        let _ = writeln!(s, "disagree on {d}");
    }
    let scored = decided(scores);
    let _ = writeln!(
        s,
        "judged {} by the f64 reference{}: {} too close to call, {scored} scored",
        judged.len(),
        if judged.len() < d { format!(" (evenly spaced; --judge {})", args.judge) } else { String::new() },
        judged.len() - scored,
    );
    if closest {
        let _ = writeln!(
            s,
            "\n| engine | scored | right | false hits | false misses | wrong hits | t p99 (ulps) | t max (ulps) |"
        );
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
    } else {
        let _ = writeln!(s, "\n| engine | scored | right | false hits | false misses |");
        let _ = writeln!(s, "|---|---:|---:|---:|---:|");
    }
    let f = |x: Option<f64>| x.map_or_else(|| "–".to_string(), |v| format!("{v:.1}"));
    for (name, c) in scores {
        let right = (c.scored as u64).saturating_sub(c.defects());
        let _ = write!(s, "| {name} | {} | {right} | {} | {} |", c.scored, c.false_hits, c.false_misses);
        if closest {
            let _ = write!(s, " {} | {} | {} |", c.wrong_hits, f(c.p99_ulps), f(c.max_ulps));
        }
        s.push('\n');
    }
    for (name, c) in scores {
        if let Some(d) = &c.first_defect {
            let _ = writeln!(s, "- {name}: first defect: {d}");
        }
    }
    s
}

/// The first `k` judged rays: index, each engine's answer, the reference.
fn listing(answers: &[(String, Answers)], judged: &[usize], suite: &Suite, k: usize) -> String {
    let mut s = String::from("\n");
    for (j, &i) in judged.iter().enumerate().take(k) {
        let e = &suite.expected[j];
        let r = e.reference.reference;
        let _ = write!(s, "ray {i}: reference {:?} t {} prim {:?};", r.verdict, r.t, e.reference.prim);
        for (name, a) in answers {
            match a {
                Answers::Closest(h) if h[i].is_hit() => {
                    let _ = write!(s, " {name} t {} prim {};", h[i].t, h[i].prim);
                }
                Answers::Closest(_) => {
                    let _ = write!(s, " {name} miss;");
                }
                Answers::Occluded(o) => {
                    let _ = write!(s, " {name} {};", if o[i] { "occluded" } else { "not occluded" });
                }
            }
        }
        s.push('\n');
    }
    s
}

fn json(args: &CompareArgs, n: usize, t: &Tally, judged: &[usize], scores: &[(&str, SuiteScore)]) -> serde_json::Value {
    let engines: Vec<serde_json::Value> = scores
        .iter()
        .map(|(name, c)| {
            serde_json::json!({
                "engine": name,
                "scored": c.scored,
                "false_hits": c.false_hits,
                "false_misses": c.false_misses,
                "wrong_hits": c.wrong_hits,
                "defects": c.defects(),
                "p99_ulps": c.p99_ulps,
                "max_ulps": c.max_ulps,
                "first_defect": c.first_defect,
                "first_defect_ray": c.first_defect_ray,
            })
        })
        .collect();
    serde_json::json!({
        "mesh": args.mesh.display().to_string(),
        "rays_file": args.rays.display().to_string(),
        "query": query_name(args.query),
        "rays": n,
        "agree": n - t.disagreeing.len(),
        "disagree": t.disagreeing.len(),
        "hit_miss": t.hit_miss,
        "same_t_other_prim": t.other_prim,
        "judged": judged.len(),
        "too_close": judged.len() - decided(scores),
        "engines": engines,
    })
}
