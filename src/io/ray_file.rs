//! Ray files: flat little-endian records of 8 × f32, `ox oy oz t_min dx dy dz t_max`
//! (design.md). The direction need not be unit; t is in units of it.

use crate::Ray;
use alloc::vec::Vec;
use glam::Vec3;

/// Bytes per ray record.
pub const RAY_RECORD_BYTES: usize = 32;

/// A ray file that is not a whole number of records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RayFileError {
    /// The file's length in bytes.
    pub len: usize,
}

impl core::fmt::Display for RayFileError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "length {} bytes is not a multiple of the {RAY_RECORD_BYTES}-byte ray record ({} whole records and {} bytes left over)",
            self.len,
            self.len / RAY_RECORD_BYTES,
            self.len % RAY_RECORD_BYTES
        )
    }
}

#[cfg(feature = "std")]
impl std::error::Error for RayFileError {}

/// Decodes a ray file. Any bit patterns are accepted (NaN rays simply miss); only a
/// length that is not a multiple of 32 is an error.
///
/// ```
/// use lancer::{Ray, glam::Vec3, io::{decode_rays, encode_rays}};
/// let rays = vec![Ray::with_interval(Vec3::ONE, Vec3::Z, 0.5, 9.0)];
/// assert_eq!(decode_rays(&encode_rays(&rays)).unwrap(), rays);
/// assert!(decode_rays(&[0u8; 33]).is_err());
/// ```
pub fn decode_rays(bytes: &[u8]) -> Result<Vec<Ray>, RayFileError> {
    if !bytes.len().is_multiple_of(RAY_RECORD_BYTES) {
        return Err(RayFileError { len: bytes.len() });
    }
    Ok(bytes
        .chunks_exact(RAY_RECORD_BYTES)
        .map(|r| {
            let f = |i: usize| f32::from_le_bytes([r[4 * i], r[4 * i + 1], r[4 * i + 2], r[4 * i + 3]]);
            Ray { origin: Vec3::new(f(0), f(1), f(2)), t_min: f(3), dir: Vec3::new(f(4), f(5), f(6)), t_max: f(7) }
        })
        .collect())
}

/// Encodes rays as a ray file.
pub fn encode_rays(rays: &[Ray]) -> Vec<u8> {
    let mut out = Vec::with_capacity(rays.len() * RAY_RECORD_BYTES);
    for r in rays {
        for x in [r.origin.x, r.origin.y, r.origin.z, r.t_min, r.dir.x, r.dir.y, r.dir.z, r.t_max] {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    out
}
