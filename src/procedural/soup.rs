//! Random triangle soups: no structure, no shared vertices — the accelerators'
//! stress case (overlap everywhere, sizes over decades).

use crate::TriangleMesh;
use alloc::vec::Vec;
use glam::Vec3;

/// `n` triangles with centres uniform in the cube [-1, 1]³ and sizes log-uniform
/// in [`min_size`, `max_size`] (each vertex within that distance of the centre per
/// axis), from a deterministic xorshift stream of `seed`.
///
/// ```
/// use lancer::procedural::triangle_soup;
/// let a = triangle_soup(1000, 0.01, 0.2, 7);
/// assert_eq!(a.triangle_count(), 1000);
/// assert_eq!(a, triangle_soup(1000, 0.01, 0.2, 7)); // deterministic
/// ```
pub fn triangle_soup(n: usize, min_size: f32, max_size: f32, seed: u64) -> TriangleMesh {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32
    };
    let (lo, hi) = (crate::float::ln(min_size.max(f32::MIN_POSITIVE)), crate::float::ln(max_size.max(min_size)));
    let mut positions = Vec::with_capacity(3 * n);
    for _ in 0..n {
        let c = Vec3::new(next(), next(), next()) * 2.0 - Vec3::ONE;
        let size = crate::float::exp(lo + (hi - lo) * next());
        for _ in 0..3 {
            positions.push(c + (Vec3::new(next(), next(), next()) * 2.0 - Vec3::ONE) * size);
        }
    }
    let indices = (0..n as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    TriangleMesh::new(positions, indices).expect("finite soup")
}
