//! Target `rays`: ray and hit files as arbitrary bytes.
//!
//! A ray file is accepted exactly when its length is a multiple of 32, and then
//! re-encodes to the same bytes (every bit pattern is a ray: NaN payloads
//! included); a hit file likewise with 16-byte records; an occlusion file is any
//! bytes. Every decoded ray, traced through `fixtures/shapes.toml` (one object of
//! every scene shape, meshes instanced), keeps the `Shape` contract, and the hit
//! records it produces round-trip.

use crate::contract::{Expect, check_query};
use lancer::accel::AccelKind;
use lancer::io::{
    HIT_RECORD_BYTES, HitRecord, RAY_RECORD_BYTES, decode_hits, decode_occlusion, decode_rays, encode_hits,
    encode_occlusion, encode_rays,
};
use lancer::scene::{Scene, parse_scene};
use std::sync::OnceLock;

/// The fixture scene, loaded once per process.
fn scene() -> &'static Scene {
    static SCENE: OnceLock<Scene> = OnceLock::new();
    SCENE.get_or_init(|| {
        let text = include_str!("../../fixtures/shapes.toml");
        parse_scene(text, &crate::scene::scene_path(), AccelKind::Auto).expect("the fixture scene loads")
    })
}

/// Panics if the file codecs or the traced rays break their contract on `data`.
pub fn check(data: &[u8]) {
    match decode_rays(data) {
        Ok(rays) => {
            assert!(data.len().is_multiple_of(RAY_RECORD_BYTES), "accepted a ray file of {} bytes", data.len());
            assert_eq!(rays.len(), data.len() / RAY_RECORD_BYTES);
            assert_eq!(encode_rays(&rays), data, "ray file does not round-trip");
            let scene = scene();
            let records: Vec<HitRecord> = rays
                .iter()
                .take(64)
                .map(|r| HitRecord::from(check_query(scene, r, Expect::default(), &"fixtures/shapes.toml")))
                .collect();
            let bytes = encode_hits(&records);
            let back = decode_hits(&bytes).expect("encoded hits decode");
            assert_eq!(encode_hits(&back), bytes, "hit records do not round-trip");
        }
        Err(e) => {
            assert!(!data.len().is_multiple_of(RAY_RECORD_BYTES), "refused a ray file of {} bytes", data.len());
            assert!(!e.to_string().contains('\n'));
        }
    }
    match decode_hits(data) {
        Some(hits) => {
            assert!(data.len().is_multiple_of(HIT_RECORD_BYTES));
            assert_eq!(encode_hits(&hits), data, "hit file does not round-trip");
        }
        None => assert!(!data.len().is_multiple_of(HIT_RECORD_BYTES), "refused a hit file of {} bytes", data.len()),
    }
    let occ = decode_occlusion(data);
    assert_eq!(occ.len(), data.len());
    let canonical: Vec<u8> = data.iter().map(|&b| (b != 0) as u8).collect();
    assert_eq!(encode_occlusion(&occ), canonical, "occlusion bytes are not 0/1 after a round trip");
}
