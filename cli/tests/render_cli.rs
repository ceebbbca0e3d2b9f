//! `lancer render` and `lancer demo`: the image does not depend on the number of
//! threads (each pixel's samples come from its own random stream, tiles are
//! independent), the summary counts the rays by kind, and the PNG is what was asked for.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures").join(name)
}

fn render(scene: &Path, threads: u32, out: &Path) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_lancer"))
        .args(["render", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--width", "48"])
        .args(["--threads", &threads.to_string(), "--json", "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(String::from_utf8_lossy(&o.stdout).trim()).unwrap()
}

#[test]
fn one_and_two_threads_render_the_same_image() {
    let dir = common::scratch_dir("render-test");
    for scene in ["cornell_box.toml", "glass_and_mirror.toml", "soft_shadows.toml"] {
        let (a, b) = (dir.join("one.png"), dir.join("two.png"));
        let s1 = render(&fixture(scene), 1, &a);
        let s2 = render(&fixture(scene), 2, &b);
        assert_eq!(s1["threads"], 1);
        assert_eq!(s2["threads"], 2);
        assert!(s1["rays"].as_u64().unwrap() > 0);
        for key in ["rays", "camera", "reflection", "refraction", "shadow_point", "shadow_area", "shadow_occluded"] {
            assert_eq!(s1[key], s2[key], "{scene}: {key} differs between 1 and 2 threads");
        }
        let (pa, pb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
        assert!(pa.starts_with(b"\x89PNG\r\n\x1a\n"));
        assert_eq!(pa, pb, "{scene}: the PNGs differ between 1 and 2 threads");
        assert_eq!(s1["width"], 48);
    }
    std::fs::remove_dir_all(&dir).ok();
}
