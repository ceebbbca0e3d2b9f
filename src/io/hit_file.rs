//! Hit files (16-byte records `f32 t, u32 prim, f32 u, f32 v`; a miss is
//! `t = +∞, prim = 0xFFFFFFFF`) and occlusion files (one byte per ray, 1 = occluded
//! within (t_min, t_max)), as design.md fixes them.

use crate::Hit;
use alloc::vec::Vec;

/// Bytes per hit record.
pub const HIT_RECORD_BYTES: usize = 16;

/// One closest-hit record as stored in a hit file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HitRecord {
    /// Ray parameter, `+∞` for a miss.
    pub t: f32,
    /// Primitive id, `0xFFFFFFFF` for a miss.
    pub prim: u32,
    /// Barycentric of v1 (0 for a miss).
    pub u: f32,
    /// Barycentric of v2 (0 for a miss).
    pub v: f32,
}

impl HitRecord {
    /// The miss record.
    pub const MISS: HitRecord = HitRecord { t: f32::INFINITY, prim: Hit::MISS_PRIM, u: 0.0, v: 0.0 };

    /// Whether this record is a hit.
    pub fn is_hit(&self) -> bool {
        self.prim != Hit::MISS_PRIM
    }
}

impl From<Option<Hit>> for HitRecord {
    fn from(h: Option<Hit>) -> HitRecord {
        match h {
            Some(h) => HitRecord { t: h.t, prim: h.prim, u: h.u, v: h.v },
            None => HitRecord::MISS,
        }
    }
}

/// Encodes hit records.
pub fn encode_hits(hits: &[HitRecord]) -> Vec<u8> {
    let mut out = Vec::with_capacity(hits.len() * HIT_RECORD_BYTES);
    for h in hits {
        out.extend_from_slice(&h.t.to_le_bytes());
        out.extend_from_slice(&h.prim.to_le_bytes());
        out.extend_from_slice(&h.u.to_le_bytes());
        out.extend_from_slice(&h.v.to_le_bytes());
    }
    out
}

/// Decodes a hit file; `None` if its length is not a multiple of 16.
pub fn decode_hits(bytes: &[u8]) -> Option<Vec<HitRecord>> {
    if !bytes.len().is_multiple_of(HIT_RECORD_BYTES) {
        return None;
    }
    Some(
        bytes
            .chunks_exact(HIT_RECORD_BYTES)
            .map(|r| {
                let w = |i: usize| [r[4 * i], r[4 * i + 1], r[4 * i + 2], r[4 * i + 3]];
                HitRecord {
                    t: f32::from_le_bytes(w(0)),
                    prim: u32::from_le_bytes(w(1)),
                    u: f32::from_le_bytes(w(2)),
                    v: f32::from_le_bytes(w(3)),
                }
            })
            .collect(),
    )
}

/// Encodes occlusion answers, one byte each.
pub fn encode_occlusion(occluded: &[bool]) -> Vec<u8> {
    occluded.iter().map(|&o| o as u8).collect()
}

/// Decodes an occlusion file (any non-zero byte is "occluded").
pub fn decode_occlusion(bytes: &[u8]) -> Vec<bool> {
    bytes.iter().map(|&b| b != 0).collect()
}
