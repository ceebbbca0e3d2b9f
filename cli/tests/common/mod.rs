//! What the CLI's integration tests share.

use std::path::PathBuf;

/// The scratch directory `lancer-{name}-{pid}` of one test file, created.
/// It lies under Cargo's directory for integration tests (`CARGO_TARGET_TMPDIR`,
/// in target/), so that runs leave nothing in the system's temporary directory.
pub fn scratch_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("lancer-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
