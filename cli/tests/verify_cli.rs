//! `lancer verify`: lancer scores zero defects on every suite, the weakened engines
//! are caught, engine and usage errors exit 2.

mod common;

use std::process::{Command, Output};

fn lancer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lancer")).args(args).output().expect("run lancer")
}

/// The JSON lines of a `--json` run.
fn lines(out: &Output) -> Vec<serde_json::Value> {
    String::from_utf8_lossy(&out.stdout).lines().map(|l| serde_json::from_str(l).expect("a JSON line")).collect()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A `lancer trace` command line as an external engine, with extra arguments.
fn trace_engine(extra: &str) -> String {
    format!("'{}' trace {{mesh}} {{rays}} --out {{out}} {extra}", env!("CARGO_BIN_EXE_lancer"))
}

fn sum(lines: &[serde_json::Value], key: &str) -> u64 {
    lines.iter().map(|l| l[key].as_u64().unwrap_or(0)).sum()
}

#[test]
fn lancer_itself_scores_zero_defects_on_every_suite() {
    for query in ["closest", "occluded"] {
        let out = lancer(&["verify", "--engine", "self", "--rays", "256", "--query", query, "--json"]);
        let ls = lines(&out);
        assert_eq!(out.status.code(), Some(0), "{query}: {}\n{}", String::from_utf8_lossy(&out.stdout), stderr(&out));
        assert_eq!(ls.len(), 11);
        for l in &ls {
            for key in [
                "suite",
                "engine",
                "rays",
                "scored",
                "leaks",
                "false_misses",
                "false_hits",
                "self_hits",
                "p99_ulps",
                "max_ulps",
            ] {
                assert!(l.get(key).is_some(), "{key} missing in {l}");
            }
            assert_eq!(l["engine"], "self");
            assert_eq!(l["defects"], 0, "{l}");
            // Rays near silhouette, needle and tiny-object edges fall inside the f32
            // blur and are not scored; the rest of the suites are decided in full.
            let blurred = ["silhouettes", "thin", "tiny-far"].contains(&l["suite"].as_str().unwrap());
            let (scored, rays) = (l["scored"].as_u64().unwrap(), l["rays"].as_u64().unwrap());
            assert!(if blurred { scored * 10 >= rays * 3 } else { scored * 100 >= rays * 99 }, "rays scored: {l}");
            if query == "occluded" {
                assert!(l["p99_ulps"].is_null());
            }
        }
        let by = |name: &str| ls.iter().find(|l| l["suite"] == name).unwrap().clone();
        assert!(by("edges")["leaks"].is_u64() && by("thin")["leaks"].is_null());
        assert!(by("self-hit")["self_hits"].is_u64() && by("edges")["self_hits"].is_null());
        if query == "closest" {
            assert!(by("thin")["p99_ulps"].is_f64(), "{}", by("thin"));
        }
    }
}

#[test]
fn the_same_lancer_through_the_external_engine_path_agrees() {
    let out =
        lancer(&["verify", "--engine", &trace_engine(""), "--rays", "128", "--suite", "edges,thin,self-hit", "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let ls = lines(&out);
    assert_eq!(ls.len(), 3);
    assert_eq!(sum(&ls, "defects"), 0);
    assert_eq!(sum(&ls, "lancer_disagreements"), 0, "{ls:?}");
}

#[test]
fn moller_trumbore_leaks_and_is_caught() {
    for variant in ["mt-exclusive", "mt-inclusive", "mt-fma"] {
        for query in ["closest", "occluded"] {
            let engine = trace_engine(&format!("--variant {variant} --query {query}"));
            let out = lancer(&[
                "verify",
                "--engine",
                &engine,
                "--query",
                query,
                "--rays",
                "512",
                "--suite",
                "edges,vertices,far-edges,far-vertices",
                "--json",
            ]);
            assert_eq!(out.status.code(), Some(1), "{variant} {query}: {}", stderr(&out));
            let ls = lines(&out);
            assert!(sum(&ls, "leaks") > 0, "{variant} {query}: {ls:?}");
        }
    }
}

#[test]
fn the_lectures_bsp_traversal_is_caught() {
    let out = lancer(&[
        "verify",
        "--engine",
        &trace_engine("--variant bsp-naive"),
        "--rays",
        "512",
        "--suite",
        "far-edges,far-vertices,self-hit",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let ls = lines(&out);
    // It returns the near child's hit beyond the splitting plane: through the surface.
    assert!(sum(&ls, "leaks") > 0, "{ls:?}");
    let first = ls.iter().find_map(|l| l["first_defect"].as_str()).unwrap();
    assert!(first.starts_with("leak (hit beyond the surface)"), "{first}");
    // The fixed traversal of the same tree: nothing.
    let out = lancer(&[
        "verify",
        "--engine",
        &trace_engine("--accel bsp"),
        "--rays",
        "512",
        "--suite",
        "far-edges,far-vertices,self-hit",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn a_fixed_epsilon_origin_offset_self_hits() {
    let out = lancer(&[
        "verify",
        "--engine",
        "self",
        "--suite",
        "self-hit",
        "--spawn-offset",
        "epsilon",
        "--rays",
        "512",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let ls = lines(&out);
    assert!(ls[0]["self_hits"].as_u64().unwrap() > 0, "{ls:?}");
    assert!(ls[0]["first_defect"].as_str().unwrap().starts_with("self-hit"), "{ls:?}");
}

#[test]
fn the_markdown_report_and_the_table() {
    let path = common::scratch_dir("verify-report").join("report.md");
    let out = lancer(&[
        "verify",
        "--engine",
        "self",
        "--suite",
        "coplanar",
        "--rays",
        "64",
        "--report",
        path.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let md = std::fs::read_to_string(&path).unwrap();
    assert!(md.contains("| suite | rays | scored | leaks |"), "{md}");
    assert!(md.contains("| coplanar | 64 |"), "{md}");
    assert_eq!(String::from_utf8_lossy(&out.stdout), md);
    let _ = std::fs::remove_file(path);
}

#[test]
fn engine_and_usage_errors_exit_2_in_one_line() {
    let cases: [(&[&str], &str); 8] = [
        (
            &["verify", "--engine", "false {mesh} {rays} {out}", "--suite", "edges", "--rays", "16"],
            "failed on suite `edges` (exit status 1)",
        ),
        (&["verify", "--engine", "true {mesh} {rays} {out}", "--suite", "edges", "--rays", "16"], "edges.out"), // nothing
        (
            &["verify", "--engine", "printf abc > {out} # {mesh} {rays}", "--suite", "edges", "--rays", "16"],
            "not a whole number of 16-byte hit records",
        ),
        // Whole records, too few of them (2 for 16 rays), closest and occluded.
        (
            &["verify", "--engine", "head -c 32 /dev/zero > {out} # {mesh} {rays}", "--suite", "edges", "--rays", "16"],
            "2 answers for 16 rays",
        ),
        (
            &[
                "verify",
                "--engine",
                "head -c 3 /dev/zero > {out} # {mesh} {rays}",
                "--query",
                "occluded",
                "--suite",
                "edges",
                "--rays",
                "16",
            ],
            "3 answers for 16 rays",
        ),
        (
            &["verify", "--engine", "sh -c 'kill -SEGV $$' {mesh} {rays} {out}", "--suite", "edges", "--rays", "16"],
            "signal 11",
        ),
        (&["verify", "--engine", "cat {mesh}", "--suite", "edges"], "no {rays} placeholder"),
        (&["verify", "--engine", "self", "--suite", "edges,nonsense"], "unknown suite `nonsense`"),
    ];
    for (args, says) in cases {
        let out = lancer(args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("lancer: error: "), "{err}");
        assert!(err.contains(says), "{args:?}: {err} should say {says}");
        assert!(out.stdout.is_empty(), "{args:?}: nothing on stdout on an error");
    }
}

#[test]
fn keep_going_scores_the_other_suites_and_still_exits_2() {
    // An engine that crashes on one suite only (as Embree's assertions did on rays
    // beyond its range): the JSON lines of the suites before it are kept without
    // --keep-going; with it the failure is a row and the rest is scored.
    let engine = format!("case {{mesh}} in *thin*) kill -SEGV $$;; esac; {}", trace_engine(""));
    let args = |keep: bool| {
        let mut a = vec!["verify", "--engine", &engine, "--rays", "64", "--suite", "edges,thin,coplanar", "--json"];
        if keep {
            a.push("--keep-going");
        }
        lancer(&a)
    };
    let out = args(false);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let ls = lines(&out);
    assert_eq!(ls.len(), 1, "{ls:?}");
    assert_eq!((ls[0]["suite"].as_str(), ls[0]["defects"].as_u64()), (Some("edges"), Some(0)));
    assert!(stderr(&out).contains("failed on suite `thin`") && stderr(&out).contains("SIGSEGV"), "{}", stderr(&out));
    let out = args(true);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let ls = lines(&out);
    assert_eq!(ls.len(), 3, "{ls:?}");
    assert!(ls[1]["error"].as_str().unwrap().contains("SIGSEGV"), "{ls:?}");
    assert_eq!(ls[2]["defects"], 0, "{ls:?}");
    let err = stderr(&out);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("failed on 1 of 3 suites (thin)"), "{err}");
}
