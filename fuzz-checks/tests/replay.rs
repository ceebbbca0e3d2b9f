//! Replays every committed fuzz corpus file (`fuzz/corpus/<target>/*`) through its
//! target's check on the stable toolchain: `cargo test` guards every fuzz
//! finding (the minimised crash inputs are kept in the corpora) without nightly.

use lancer_fuzz_checks::TARGETS;
use std::path::Path;

#[test]
fn every_corpus_file_passes_its_check() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus");
    let mut failures = Vec::new();
    for target in TARGETS {
        let dir = root.join(target.name);
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e} (every target has a committed corpus)", dir.display()))
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        assert!(!files.is_empty(), "{}: empty corpus", dir.display());
        for f in &files {
            let data = std::fs::read(f).unwrap();
            if let Err(e) = std::panic::catch_unwind(|| (target.check)(&data)) {
                let msg =
                    e.downcast_ref::<String>().cloned().or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()));
                failures.push(format!("{}: {}", f.display(), msg.unwrap_or_default()));
            }
        }
        println!("{}: {} corpus files replayed", target.name, files.len());
    }
    assert!(failures.is_empty(), "{} corpus files fail:\n{}", failures.len(), failures.join("\n"));
}

/// Every target has a fuzz_targets file naming its check (keeps the two lists in
/// step).
#[test]
fn every_target_has_a_fuzz_target_file() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/fuzz_targets");
    for target in TARGETS {
        let src = std::fs::read_to_string(dir.join(format!("{}.rs", target.name)))
            .unwrap_or_else(|e| panic!("fuzz/fuzz_targets/{}.rs: {e}", target.name));
        assert!(
            src.contains(&format!("{}::check", target.name)),
            "fuzz/fuzz_targets/{}.rs does not call its check",
            target.name
        );
    }
}

/// A stable-toolchain stand-in for the fuzzer: random byte strings (SplitMix64,
/// lengths 0..4096) through every check. No coverage guidance, so far weaker than
/// libFuzzer; for machines without nightly:
/// `cargo test --release -p lancer-fuzz-checks -- --ignored random_bytes`
/// (`LANCER_FUZZ_CASES` per target, default 20000).
#[test]
#[ignore = "a long run: release, --ignored"]
fn random_bytes_through_every_check() {
    let cases: u64 = std::env::var("LANCER_FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(20_000);
    let mut state = 0x1234_5678_9ABC_DEF0u64;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    for target in TARGETS {
        let start = std::time::Instant::now();
        for case in 0..cases {
            let len = (next() % 4096) as usize;
            let data: Vec<u8> = (0..len).map(|_| next() as u8).collect();
            if let Err(e) = std::panic::catch_unwind(|| (target.check)(&data)) {
                let path = std::env::temp_dir().join(format!("lancer-fuzz-{}-{case}", target.name));
                std::fs::write(&path, &data).unwrap();
                std::panic::resume_unwind(Box::new(format!(
                    "{}: case {case} saved to {}: {e:?}",
                    target.name,
                    path.display()
                )));
            }
        }
        println!("{}: {cases} random inputs in {:.1} s", target.name, start.elapsed().as_secs_f64());
    }
}
