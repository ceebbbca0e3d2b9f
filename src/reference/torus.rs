//! The torus's reference: the signed distance to the tube along the line, its
//! first zero found by sphere tracing with a running error bound, in f64. It
//! never forms the quartic.

use super::{Reference, U64};
use crate::Ray;
use crate::float::sqrt_f64;
use glam::Vec3;

/// Step budget per ray: sphere tracing needs about ln(chord/err)/cos θ
/// (≈ 40/cos θ) steps toward a crossing at angle θ between the ray and the
/// surface normal; past the budget (cos θ ≲ 10⁻⁴) the case is too close.
const MAX_STEPS: u32 = 400_000;

/// The reference closest hit of `ray` with the ring torus of major radius
/// `major` and minor radius `minor` (0 < minor < major) about the y axis
/// through `center`: (|p − c|² + R² − r²)² = 4R²((x − c_x)² + (z − c_z)²),
/// from the f32 inputs.
///
/// # Method
///
/// φ(t) = D(o + t·d) − r, D(p) = √((ρ − R)² + y²) the distance from p to the
/// core circle (ρ = √(x² + z²), in the torus's frame), is the signed distance
/// to the tube: its zeros are the torus's, and φ is |d|-Lipschitz in t (D is
/// 1-Lipschitz). Its f64 value at t is within err(t) = 16u₆₄·(|o − c| +
/// |t|·|d| + R + r): o − c, one rounding, and the point, two more per
/// coordinate, move D by ≤ 5u₆₄·(|o − c| + |t||d|); ρ, ρ − R, the squares, the
/// sum and the roots add ≤ 7u₆₄·(|p| + R), and φ's subtraction u₆₄·(D + r);
/// to first order 12·(|o − c| + |t||d|) + 4·(R + r), rounded up.
///
/// Sphere tracing (Hart 1996) with that bound, on the bounding sphere's chord
/// (radius R + r, widened past its own rounding) clipped to (t_min, t_max):
/// where |φ(t)| > err(t), φ keeps its (certain) sign on the next
/// (|φ(t)| − err(t))/|d|, so the line is certified root-free up to there;
/// where the sign is uncertain the march steps by 4·err/|d|, doubling while it
/// stays uncertain. The first point whose certain sign is opposite to the
/// start's brackets the first root between it and the end of the certified
/// prefix: a hit at the bisection point, t_err = that bracket's width. Reaching
/// the end of the chord with everything certified: a miss; otherwise (the line
/// came within the bound of the surface and left, or a root lies within it of
/// t_min or t_max) [`Verdict::TooClose`](super::Verdict::TooClose).
///
/// ```
/// use lancer::reference::{Verdict, torus};
/// use lancer::{Ray, glam::Vec3};
/// // Down the y axis beside the hole: the tube's top at y = 1 (R = 2, r = 1).
/// let r = torus(Vec3::ZERO, 2.0, 1.0, &Ray::new(Vec3::new(2.0, 5.0, 0.0), -Vec3::Y));
/// assert_eq!(r.verdict, Verdict::Hit);
/// assert!((r.t - 4.0).abs() <= r.t_err && r.t_err < 1e-12);
/// // Through the hole: a miss; tangent to the inner equator: too close.
/// assert_eq!(torus(Vec3::ZERO, 2.0, 1.0, &Ray::new(Vec3::new(0.0, 5.0, 0.0), -Vec3::Y)).verdict, Verdict::Miss);
/// assert_eq!(torus(Vec3::ZERO, 2.0, 1.0, &Ray::new(Vec3::new(1.0, 5.0, 0.0), -Vec3::Y)).verdict, Verdict::TooClose);
/// ```
pub fn torus(center: Vec3, major: f32, minor: f32, ray: &Ray) -> Reference {
    if !(ray.is_valid() && center.is_finite() && major.is_finite() && minor > 0.0 && minor < major) {
        return Reference::MISS;
    }
    let (big, small) = (major as f64, minor as f64);
    let (o, d) = (ray.origin.as_dvec3() - center.as_dvec3(), ray.dir.as_dvec3());
    let d_len = d.length();
    // The chord of a sphere that contains the tube with room for the rounding
    // of this computation (≈ u₆₄·|o| in the point, far below 2⁻³⁰·(R + r)
    // for every |o| below 2²³·(R + r)).
    let rb = (big + small) * (1.0 + 1.0 / (1u64 << 30) as f64) + 64.0 * U64 * o.length();
    let a = d_len * d_len;
    let h = o.dot(d);
    let l = o - d * (h / a);
    let disc = rb * rb - l.length_squared();
    if !(disc > 0.0) {
        return Reference::MISS;
    }
    let half = sqrt_f64(disc) / d_len;
    let mid = -h / a;
    let lo = (mid - half).max(ray.t_min as f64);
    let hi = (mid + half).min(ray.t_max as f64);
    if !(lo < hi) {
        return Reference::MISS;
    }
    let o_len = o.length();
    let phi = |t: f64| {
        let p = o + d * t;
        let rho = sqrt_f64(p.x * p.x + p.z * p.z);
        let dr = rho - big;
        let v = sqrt_f64(dr * dr + p.y * p.y) - small;
        (v, 16.0 * U64 * (o_len + t.abs() * d_len + big + small))
    };
    let certain = |(v, e): (f64, f64)| {
        if v > e {
            1
        } else if v < -e {
            -1
        } else {
            0
        }
    };
    let start = certain(phi(lo));
    if start == 0 {
        return Reference::TOO_CLOSE; // a root within the bound of the start
    }
    // [lo, clean] is root-free with φ's sign `start`.
    let (mut t, mut clean) = (lo, lo);
    let mut uncertain_step = 0.0;
    for _ in 0..MAX_STEPS {
        let (v, e) = phi(t);
        let s = certain((v, e));
        if s == -start {
            // Bisect (clean, t) on the computed sign for the point estimate.
            let (mut x, mut y) = (clean, t);
            for _ in 0..80 {
                let m = 0.5 * (x + y);
                if m <= x || m >= y {
                    break;
                }
                if (phi(m).0 > 0.0) == (start > 0) {
                    x = m;
                } else {
                    y = m;
                }
            }
            return Reference::hit(0.5 * (x + y), t - clean);
        }
        let next = if s == start {
            uncertain_step = 0.0;
            let safe = t + (v.abs() - e) / d_len;
            if t <= clean {
                clean = clean.max(safe);
            }
            // At least the uncertain step's size, so that a march toward a
            // tangency ends (stepping past a zero is harmless: the bracket is
            // from `clean`).
            safe.max(t + 4.0 * e / d_len)
        } else {
            uncertain_step = if uncertain_step == 0.0 { 4.0 * e / d_len } else { 2.0 * uncertain_step };
            t + uncertain_step
        };
        if t >= hi {
            break;
        }
        t = next.min(hi);
    }
    if clean >= hi { Reference::MISS } else { Reference::TOO_CLOSE }
}

#[cfg(test)]
mod tests {
    use super::super::Verdict;
    use super::*;

    #[test]
    fn roots_along_the_axes_and_intervals() {
        // Along x through the tube: crossings at x = 3, 1, −1, −3 (R = 2, r = 1).
        let ray = Ray::new(Vec3::new(10.0, 0.0, 0.0), -Vec3::X);
        let r = torus(Vec3::ZERO, 2.0, 1.0, &ray);
        assert_eq!(r.verdict, Verdict::Hit);
        assert!((r.t - 7.0).abs() <= r.t_err && r.t_err < 1e-12, "{r:?}");
        let r = torus(Vec3::ZERO, 2.0, 1.0, &Ray { t_min: 7.5, ..ray });
        assert!((r.t - 9.0).abs() <= r.t_err, "{r:?}");
        // From inside the tube: the exit.
        let r = torus(Vec3::ZERO, 2.0, 1.0, &Ray::new(Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 0.5, 0.0)));
        assert!((r.t - 2.0).abs() <= r.t_err, "{r:?}");
        // The root exactly at t_max: too close; before it: a miss.
        assert_eq!(torus(Vec3::ZERO, 2.0, 1.0, &Ray { t_max: 7.0, ..ray }).verdict, Verdict::TooClose);
        assert_eq!(torus(Vec3::ZERO, 2.0, 1.0, &Ray { t_max: 6.0, ..ray }).verdict, Verdict::Miss);
        // Above the tube by 1e-9 and by 1e-6 (relative): too close / a miss
        // (err ≈ 16u₆₄·13 ≈ 2·10⁻¹⁴).
        let above = |dy: f32| torus(Vec3::ZERO, 2.0, 1.0, &Ray::new(Vec3::new(10.0, 1.0 + dy, 0.0), -Vec3::X)).verdict;
        assert_eq!(above(0.0), Verdict::TooClose);
        assert_eq!(above(1e-6), Verdict::Miss);
        assert_eq!(above(-1e-6), Verdict::Hit);
        assert_eq!(torus(Vec3::ZERO, 1.0, 2.0, &ray).verdict, Verdict::Miss); // not a ring torus: refused
    }

    #[test]
    fn a_far_camera_agrees_with_the_closed_form_on_the_equator() {
        // In the plane y = 0 the crossings of a line through the centre are at
        // distances R ± r from it: from 1e4 R away, t = 1e4·R − (R + r).
        let ray = Ray::new(Vec3::new(0.0, 0.0, 2e4), Vec3::new(0.0, 0.0, -3.0));
        let r = torus(Vec3::ZERO, 2.0, 0.5, &ray);
        assert_eq!(r.verdict, Verdict::Hit);
        let exact = (2e4 - 2.5) / 3.0;
        assert!((r.t - exact).abs() <= r.t_err && r.t_err < 1e-9 * exact, "{r:?}");
    }
}
