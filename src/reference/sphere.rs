//! The sphere's reference: hit/miss from the perpendicular distance, roots by the
//! q-form, all in f64 with running error bounds.

use super::{Reference, U64};
use crate::Ray;
use crate::float::sqrt_f64;
use glam::{DVec3, Vec3};

/// The reference closest hit of `ray` with the sphere (`center`, `radius`), from
/// the f32 inputs.
///
/// With f = o − c (f64, ≤ u₆₄|f| off), the line's distance from the centre is
/// l = |f × d| / |d|, computed within 9.5u₆₄·|f| (the rounding of f moves f × d by
/// ≤ u₆₄|f||d|, the products and differences by ≤ 3.5u₆₄|f||d|, the norm and the
/// division by ≤ 5u₆₄·max(l, |f||d|/|d|)); the bound used is 16u₆₄·|f|. A ray with
/// |l − r| within it is [`Verdict::TooClose`](super::Verdict::TooClose) (tangent
/// within the reference's resolution). Otherwise the roots come from the q-form
/// with √Δ = |d|·√((r − l)(r + l)) and c₀ = (|f| − r)(|f| + r), each with its
/// running first-order bound, doubled for the second-order terms; and
/// [`Reference::first_in_interval`] picks the first root in (t_min, t_max).
///
/// ```
/// use lancer::reference::{Verdict, sphere};
/// use lancer::{Ray, glam::Vec3};
/// let r = sphere(Vec3::ZERO, 1.0, &Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z));
/// assert_eq!((r.verdict, r.t), (Verdict::Hit, 4.0));
/// assert!(r.t_err < 1e-13); // ~2·10⁻⁷ of an f32 ulp at t = 4
/// // Tangent exactly: too close to call.
/// let r = sphere(Vec3::ZERO, 1.0, &Ray::new(Vec3::new(1.0, 0.0, 5.0), -Vec3::Z));
/// assert_eq!(r.verdict, Verdict::TooClose);
/// ```
pub fn sphere(center: Vec3, radius: f32, ray: &Ray) -> Reference {
    if !(ray.is_valid() && center.is_finite() && radius > 0.0 && radius.is_finite()) {
        return Reference::MISS;
    }
    let f = ray.origin.as_dvec3() - center.as_dvec3();
    sphere_f64(f, ray.dir.as_dvec3(), radius as f64, 0.0, ray.t_min as f64, ray.t_max as f64)
}

/// The sphere reference from the offset f = o − c and the direction d in f64,
/// radius r, interval (t_min, t_max). The bounds of [`sphere`] take f within
/// u₆₄|f| (one rounding of o − c) and d exact; `extra` is any further relative
/// error of f and d, per component, in units of u₆₄ (the ellipsoid's map to its
/// unit frame: 2). It widens the bounds to first order: l by 3·extra·u₆₄|f|
/// (f moves by extra·u₆₄|f|, d's direction turns by ≤ 2·extra·u₆₄), h = f·d by
/// 2·extra·u₆₄|f||d|, |f| and |d| by extra·u₆₄ relative — each constant below
/// rounded up.
pub(super) fn sphere_f64(f: DVec3, d: DVec3, r: f64, extra: f64, t_min: f64, t_max: f64) -> Reference {
    let f_len = f.length();
    let d_len = d.length();
    let l = f.cross(d).length() / d_len;
    let l_err = (16.0 + 4.0 * extra) * U64 * f_len;
    let gap = r - l;
    if gap.abs() <= l_err {
        return Reference::TOO_CLOSE;
    }
    if gap < 0.0 {
        return Reference::MISS;
    }
    // h = f·d: the rounding of f and a three-term dot product.
    let h = f.dot(d);
    let h_err = (4.0 + 3.0 * extra) * U64 * f_len * d_len;
    // s = √(r² − l²): d(gap·(r + l)) ≈ l_err·2r, halved by the square root.
    let s = sqrt_f64(gap * (r + l));
    let s_err = l_err * r / s + 2.0 * U64 * s;
    let sq = d_len * s; // √Δ / 1 with a = |d|²: Δ = a·s²
    let sq_err = d_len * s_err + (3.0 + 2.0 * extra) * U64 * sq;
    // q = −(h + sign(h)·√Δ): same signs, no cancellation.
    let q = -(h + sq.copysign(h));
    let q_err = h_err + sq_err + U64 * q.abs();
    // c₀ = |f|² − r² = (|f| − r)(|f| + r); |f| is within (4 + extra)u₆₄|f|.
    let c0 = (f_len - r) * (f_len + r);
    let c0_err = (8.0 + 3.0 * extra) * U64 * f_len * (f_len + r) + 3.0 * U64 * c0.abs();
    let a = d_len * d_len;
    let t_a = c0 / q;
    let t_a_err = c0_err / q.abs() + t_a.abs() * (q_err / q.abs() + U64);
    let t_b = q / a;
    let t_b_err = q_err / a + (4.0 + 3.0 * extra) * U64 * t_b.abs();
    let mut roots = [(t_a, 2.0 * t_a_err), (t_b, 2.0 * t_b_err)];
    if roots[0].0 > roots[1].0 {
        roots.swap(0, 1);
    }
    Reference::first_in_interval(&roots, t_min, t_max)
}

#[cfg(test)]
mod tests {
    use super::super::Verdict;
    use super::*;

    #[test]
    fn roots_and_intervals() {
        let s = |o: Vec3, d: Vec3, t_min: f32, t_max: f32| {
            sphere(Vec3::new(0.0, 0.0, -5.0), 1.0, &Ray::with_interval(o, d, t_min, t_max))
        };
        let r = s(Vec3::ZERO, -Vec3::Z, 0.0, f32::INFINITY);
        assert_eq!((r.verdict, r.t), (Verdict::Hit, 4.0));
        let r = s(Vec3::ZERO, -Vec3::Z, 5.0, f32::INFINITY);
        assert_eq!((r.verdict, r.t), (Verdict::Hit, 6.0));
        assert_eq!(s(Vec3::ZERO, -Vec3::Z, 0.0, 3.0).verdict, Verdict::Miss);
        assert_eq!(s(Vec3::ZERO, -Vec3::Z, 0.0, 4.0).verdict, Verdict::TooClose); // root at t_max
        assert_eq!(s(Vec3::ZERO, Vec3::Z, 0.0, f32::INFINITY).verdict, Verdict::Miss); // behind
        assert_eq!(s(Vec3::new(2.0, 0.0, 0.0), -Vec3::Z, 0.0, f32::INFINITY).verdict, Verdict::Miss);
        // From the centre, direction of length 2: t = 0.5.
        let r = s(Vec3::new(0.0, 0.0, -5.0), Vec3::new(0.0, 2.0, 0.0), 0.0, f32::INFINITY);
        assert_eq!((r.verdict, r.t), (Verdict::Hit, 0.5));
        assert_eq!(s(Vec3::NAN, Vec3::Z, 0.0, 1.0).verdict, Verdict::Miss);
    }

    #[test]
    fn a_far_grazing_ray_is_decided_and_its_bound_is_far_below_an_f32_ulp() {
        // |f|/r = 1e5, l ≈ r(1 − 1e-6): the f32 forms' own decision band is
        // 2u·|f| ≈ 1.2e-2·r; the reference's is 16u₆₄·|f| ≈ 1.8e-10·r.
        let c = Vec3::new(1.0, 2.0, 3.0);
        let o = c + Vec3::new(0.0, 0.0, 1e5);
        let ray = Ray::new(o, Vec3::new(1.0 - 1e-6, 0.0, -1e5));
        let r = sphere(c, 1.0, &ray);
        assert_eq!(r.verdict, Verdict::Hit);
        // Grazing (sin α ≈ 1.4e-3) amplifies the bound by 1/sin α: still ~2e-5 ulp.
        assert!(r.t_err / r.t < 1e-10, "{r:?}");
        // Just outside by 1e-6·r: a certain miss.
        let r = sphere(c, 1.0, &Ray::new(o, Vec3::new(1.0 + 1e-6, 0.0, -1e5)));
        assert_eq!(r.verdict, Verdict::Miss);
    }
}
