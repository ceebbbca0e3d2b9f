//! `lancer accuracy` run as a user runs it: the outputs it writes, the figures it
//! prints, determinism of a seed, and one-line errors with exit status 2.

mod common;

use std::path::PathBuf;
use std::process::{Command, Output};

fn lancer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lancer")).args(args).output().expect("run lancer")
}

fn tmp(name: &str) -> PathBuf {
    common::scratch_dir("accuracy-test").join(name)
}

fn assert_one_line_error(out: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(needle), "{err} should mention {needle}");
}

/// The CSV as header → values, one map per row.
fn parse_csv(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), header.len(), "{l}");
            header.iter().zip(cells).map(|(h, c)| (h.to_string(), c.to_string())).collect()
        })
        .collect()
}

#[test]
fn sphere_at_1e4_writes_every_output_and_shows_the_textbook_misses() {
    let (csv, md, svg) = (tmp("s.csv"), tmp("s.md"), tmp("s.svg"));
    let out = lancer(&[
        "accuracy",
        "--routines",
        "sphere",
        "--dists",
        "dist-1e4",
        "--samples",
        "4000",
        "--batches",
        "1",
        "--csv",
        csv.to_str().unwrap(),
        "--md",
        md.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(stdout.contains("| routine") && stdout.contains("sphere false misses at D/r = 1e4"), "{stdout}");

    let rows = parse_csv(&std::fs::read_to_string(&csv).unwrap());
    let names: Vec<&str> = rows.iter().map(|r| r["variant"].as_str()).collect();
    assert_eq!(names, ["textbook", "coeff-kahan-qform", "perp-textbook", "f64-offset", "perp-qform-f32", "kernel"]);
    let get = |r: &std::collections::HashMap<String, String>, k: &str| r[k].parse::<f64>().unwrap();
    for r in &rows {
        assert_eq!(r["dist"], "dist-1e4");
        assert_eq!(get(r, "cases"), 4000.0);
        assert!(get(r, "ns_per_call") > 0.0);
    }
    // The textbook form misses a large share at 1e4; the kernel (f64 forms) none at all.
    assert!(get(&rows[0], "false_miss_rate") > 0.1, "{:?}", rows[0]);
    assert_eq!(rows[5]["kernel"], "true");
    assert_eq!(get(&rows[5], "false_misses"), 0.0, "{:?}", rows[5]);
    assert!(get(&rows[5], "t_p99_ulp") < 1.0, "{:?}", rows[5]);

    let md = std::fs::read_to_string(&md).unwrap();
    assert!(md.starts_with("# lancer accuracy") && md.contains("## The issue's figures") && md.contains("**kernel**"));
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    // Two panels (error, wrong decisions) of six variants each.
    assert_eq!(svg.matches(r#"class="variant""#).count(), 12);
    assert_eq!(svg.matches(r#"class="pareto""#).count(), 2);
}

#[test]
fn a_seed_names_the_cases() {
    let run = |seed: &str, file: &str| {
        let path = tmp(file);
        let out = lancer(&[
            "accuracy",
            "--routines",
            "triangle",
            "--dists",
            "edges",
            "--samples",
            "500",
            "--batches",
            "1",
            "--seed",
            seed,
            "--csv",
            path.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        // Everything but the timing.
        std::fs::read_to_string(path)
            .unwrap()
            .lines()
            .map(|l| l.rsplit_once(',').unwrap().0.to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(run("7", "a.csv"), run("7", "b.csv"));
    assert_ne!(run("7", "a.csv"), run("8", "c.csv"));
}

#[test]
fn list_names_every_routine() {
    let out = lancer(&["accuracy", "--list"]);
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    for r in [
        "sphere:",
        "quadric:",
        "quadratic:",
        "discriminant:",
        "triangle:",
        "torus:",
        "watertight",
        "edges",
        "camera-100R",
    ] {
        assert!(s.contains(r), "{s}");
    }
}

#[test]
fn bad_arguments_are_one_line_errors() {
    assert_one_line_error(&lancer(&["accuracy", "--routines", "cube"]), "unknown routine `cube`");
    assert_one_line_error(&lancer(&["accuracy", "--dists", "dist-1e9"]), "unknown distribution");
    let out = lancer(&["accuracy", "--routines", "quadratic", "--dists", "edges"]);
    assert_one_line_error(&out, "applies to none");
    assert_eq!(String::from_utf8_lossy(&out.stderr).trim_end().lines().count(), 1);
    let out = lancer(&[
        "accuracy",
        "--routines",
        "discriminant",
        "--dists",
        "spread",
        "--samples",
        "10",
        "--csv",
        "/nonexistent/dir/x.csv",
    ]);
    assert_one_line_error(&out, "/nonexistent/dir/x.csv");
    assert_eq!(String::from_utf8_lossy(&out.stderr).trim_end().lines().count(), 1);
}
