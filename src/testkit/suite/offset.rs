//! Where a secondary ray starts: the hit point moved off the surface by a
//! conservative bound of its own rounding (the kernel's
//! [`offset_ray_origin`](crate::offset_ray_origin), pbrt-v4's
//! `OffsetRayOrigin`) with the triangle's own point bound, or — the weakened form a suite must catch —
//! by a fixed epsilon.

use crate::offset_ray_origin;
use glam::Vec3;

/// f32 unit roundoff 2⁻²⁴.
const U: f32 = 1.0 / (1u32 << 24) as f32;

/// How a suite moves origins off the surface they start on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpawnOffset {
    /// By the hit point's rounding bound along the normal, rounded away
    /// ([`crate::offset_ray_origin`]).
    Conservative,
    /// By a fixed distance along the normal, whatever the coordinates' magnitude
    /// (the textbook "1e-4" shadow-acne fix): lost in rounding once the ulp of the
    /// coordinates exceeds it.
    FixedEpsilon(f32),
}

/// γₙ = n·u / (1 − n·u).
fn gamma(n: f32) -> f32 {
    n * U / (1.0 - n * U)
}

/// The rounding bound of p = b₀v₀ + b₁v₁ + b₂v₂ evaluated in f32: γ₇·Σ|bᵢvᵢ| per
/// component (pbrt-v4, "Bounding Intersection Point Error", triangles).
pub fn barycentric_point_error(v: [Vec3; 3], b: [f32; 3]) -> Vec3 {
    (v[0] * b[0]).abs() * gamma(7.0) + (v[1] * b[1]).abs() * gamma(7.0) + (v[2] * b[2]).abs() * gamma(7.0)
}

impl SpawnOffset {
    /// The origin of a ray leaving `p` along `dir` (unit normal `n`, point error
    /// `error`).
    pub fn origin(self, p: Vec3, error: Vec3, n: Vec3, dir: Vec3) -> Vec3 {
        match self {
            // The per-component bound's extent along n, |n|·error, which
            // offset_ray_origin doubles (for the normal's own rounding).
            SpawnOffset::Conservative => offset_ray_origin(p, n.abs().dot(error), n, dir),
            SpawnOffset::FixedEpsilon(eps) => p + n * eps * dir.dot(n).signum(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_offset_moves_at_least_the_bound_and_epsilon_can_vanish() {
        let v = [Vec3::new(1e5, 0.0, 0.0), Vec3::new(1e5, 1.0, 0.0), Vec3::new(1e5, 0.0, 1.0)];
        let b = [0.2, 0.3, 0.5];
        let p = v[0] * b[0] + v[1] * b[1] + v[2] * b[2];
        let err = barycentric_point_error(v, b);
        let o = SpawnOffset::Conservative.origin(p, err, Vec3::X, Vec3::X);
        assert!(o.x - p.x >= err.x, "{o:?} vs {p:?}, err {err:?}");
        // At 1e5 the f32 spacing is 2^-7 ≈ 0.0078: an offset of 1e-4 is rounded away.
        assert_eq!(SpawnOffset::FixedEpsilon(1e-4).origin(p, err, Vec3::X, Vec3::X), p);
    }
}
