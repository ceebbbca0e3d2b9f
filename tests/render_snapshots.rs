//! insta snapshots of tiny renders (32 × 24) of every fixture scene, so that any
//! change of shading shows up in review as a picture diff.
//!
//! Each pixel is printed as three hex digits, the sRGB 8-bit code of each channel
//! divided by 16 (a level 0–f), i.e. a tolerance of one sixteenth of the code
//! range: a change of shading smaller than that passes, a larger one fails. A
//! channel whose code lies within 1 of a level boundary (code mod 16 = 0 or 15) is
//! printed `.`, so that ulp-level differences between platforms (libm, FMA) cannot
//! flip a level. The random streams are integer PCG32 (platform-independent).
//!
//! Accept a changed snapshot with `INSTA_UPDATE=always cargo test --test
//! render_snapshots` after reading the diff.

use lancer::accel::AccelKind;
use lancer::render::render;
use lancer::scene::load_world;
use std::fmt::Write;
use std::path::Path;

fn picture(scene: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures").join(scene);
    let world = load_world(&path, AccelKind::Auto).unwrap();
    let cam = world.camera.camera(32, 24).unwrap();
    let (image, stats) = render(&world, &cam).unwrap();
    let codes = image.to_srgb8();
    let mut out = String::new();
    let mut guarded = 0;
    for y in 0..24 {
        for x in 0..32 {
            for c in 0..3 {
                let code = codes[(y * 32 + x) * 3 + c];
                if code % 16 == 0 || code % 16 == 15 {
                    out.push('.');
                    guarded += 1;
                } else {
                    write!(out, "{:x}", code / 16).unwrap();
                }
            }
            out.push(if x == 31 { '\n' } else { ' ' });
        }
    }
    eprintln!("{scene}: {} rays, {guarded} of {} channels guarded", stats.traced(), 32 * 24 * 3);
    out
}

#[test]
fn cornell_box() {
    insta::assert_snapshot!(picture("cornell_box.toml"));
}

#[test]
fn glass_and_mirror() {
    insta::assert_snapshot!(picture("glass_and_mirror.toml"));
}

#[test]
fn soft_shadows() {
    insta::assert_snapshot!(picture("soft_shadows.toml"));
}
