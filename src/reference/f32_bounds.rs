//! Bounds on the error of lancer's f32 triangle test, for checkers that must tell
//! a rounding difference from a wrong answer: the t tolerance of one triangle and
//! the tie tolerance between two primitives an accelerator and brute force report
//! for the same ray (`testkit`'s checkers and `tests/accel_differential.rs`).

use crate::accel::Primitives;
use crate::{Hit, Ray};
use glam::Vec3;

/// f32 unit roundoff 2⁻²⁴.
const U: f64 = 1.0 / (1u64 << 24) as f64;

/// A bound on |t − t_exact| of the watertight f32 test (Woop, Benthin & Wald 2013)
/// for the triangle `v` on `ray`, in units of t:
///
/// 16·u·R/(|d|·cos θ) + min(b_tol, 1)·Δz, with b_tol = 64u·|d|·R²/|d·n|,
///
/// R the farthest vertex from the origin, θ the angle of incidence, n = (v₁ − v₀) ×
/// (v₂ − v₀) (so |d·n| is the sum of the three edge functions) and Δz the spread of
/// the vertices' depths (vᵢ − o)·d/|d|². The first term is the test's t error on a
/// well-shaped triangle (a few u·R/(|d| cos θ); lancer's is ≤ 1.01 of that,
/// `tests/triangle.rs`); the second is t = Σ bᵢ·zᵢ moved by the barycentrics'
/// error b_tol (the edge functions' rounding over their sum), which dominates for
/// slivers: a 3000-long, 18-wide triangle seen at 53° gives 26u·R/|d| (measured on a
/// coplanar soup in `tests/accel_differential.rs`). Infinite for a degenerate
/// triangle or a ray in its plane.
pub fn watertight_t_bound(v: [Vec3; 3], ray: &Ray) -> f64 {
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let vs = v.map(|p| p.as_dvec3() - o);
    let reach = vs.iter().map(|p| p.length()).fold(0.0, f64::max);
    let d_len = d.length();
    let n = (vs[1] - vs[0]).cross(vs[2] - vs[0]);
    let dn = n.dot(d).abs();
    if !(dn > 0.0 && d_len > 0.0) {
        return f64::INFINITY;
    }
    let cos = dn / (n.length() * d_len);
    let b_tol = 64.0 * U * d_len * reach * reach / dn;
    let z = vs.map(|p| p.dot(d) / (d_len * d_len));
    let spread = z.iter().copied().fold(f64::NEG_INFINITY, f64::max) - z.iter().copied().fold(f64::INFINITY, f64::min);
    16.0 * U * reach / (d_len * cos.max(1e-12)) + b_tol.min(1.0) * spread
}

/// How far an accelerator's t for `b` may lie beyond brute force's t for `a` when
/// they are different primitives (a tie): both are rounded values of nearly the
/// same exact distance, so the sum of the two primitives' t bounds —
/// [`watertight_t_bound`] for triangles, 16·u·R/(|d|·cos θ) over the primitive's
/// box corners otherwise (cos θ from the hit's normal, at least 10⁻³).
pub fn tie_tolerance<P: Primitives + ?Sized>(prims: &P, ray: &Ray, a: &Hit, b: &Hit) -> f64 {
    let bound = |h: &Hit| -> f64 {
        if let Some(v) = prims.polygon(h.prim as usize) {
            return watertight_t_bound(v, ray);
        }
        let bb = prims.prim_bounds(h.prim as usize);
        let reach = (0..8)
            .map(|k| {
                let c = Vec3::new(
                    if k & 1 == 0 { bb.min.x } else { bb.max.x },
                    if k & 2 == 0 { bb.min.y } else { bb.max.y },
                    if k & 4 == 0 { bb.min.z } else { bb.max.z },
                );
                (c - ray.origin).as_dvec3().length()
            })
            .fold(0.0, f64::max);
        let d = ray.dir.as_dvec3();
        let cos = if h.normal == Vec3::ZERO { 1.0 } else { h.normal.as_dvec3().normalize().dot(d.normalize()).abs() };
        16.0 * U * reach / (d.length() * cos.max(1e-3))
    };
    bound(a) + bound(b)
}

/// Whether `hit` is what its primitive itself returns for `ray`, bit for bit (a
/// reported tie must be a real hit of its primitive). Every primitive is asked:
/// a set's reported ids need not be its indices (a scene offsets them per object).
pub fn is_primitive_hit<P: Primitives + ?Sized>(prims: &P, ray: &Ray, hit: &Hit) -> bool {
    let Some(prep) = prims.prepare(ray) else { return false };
    (0..prims.len()).any(|i| {
        prims
            .prim_intersect(i, &prep, f32::INFINITY)
            .is_some_and(|h| h.prim == hit.prim && h.t.to_bits() == hit.t.to_bits())
    })
}
