//! [`check_sphere_intersector`]: a user's ray/sphere test against the f64
//! reference ([`reference::sphere`]).

use super::report::{Report, Tally};
use crate::Ray;
use crate::reference::{self, Verdict, ulps};
use glam::Vec3;
use std::format;

/// f32 unit roundoff 2⁻²⁴.
const U: f64 = 1.0 / (1u64 << 24) as f64;

/// Checks `first_hit(center, radius, ray) → Option<t>` (the first root in the open
/// interval) on `(center, radius, ray)` cases. Failures by kind:
/// - `"false miss"` / `"false hit"`: the reference is certain and the line's
///   distance l from the centre is farther from r than 4u·|o − c| (an f32 routine
///   forms the perpendicular offset with an error ≲ u|o − c|, lancer's `tests/sphere.rs`
///   measures ≤ 1.14; the textbook quadratic's blur is u|o − c|²/r, which this
///   catches from |o − c|/r ≈ 10 on); severity ∞;
/// - `"t error"`: |t − t_ref| > 16u·(|t_ref| + |o − c|·r/(|d|·√(r² − l²))) + t_err,
///   the first term the rounding of t itself, the second the conditioning of the
///   root near tangency (the error of l, u|o − c|, moved by r/√(r² − l²)).
///
/// ```
/// use lancer::testkit::{Rng, check_sphere_intersector};
/// use lancer::variants::SphereVariant;
/// use lancer::{Ray, Sphere, glam::Vec3};
/// let mut rng = Rng(5);
/// let cases: Vec<_> = (0..2000)
///     .map(|_| {
///         let far = rng.log_uniform(1.0, 1e5) as f32; // distance over radius
///         let o = (rng.unit() * far as f64).as_vec3();
///         let aim = rng.in_cube(1.0);
///         (Vec3::ZERO, 1.0f32, Ray::new(o, aim - o))
///     })
///     .collect();
/// let with = |v: SphereVariant| {
///     check_sphere_intersector(|c, r, ray| v.first_hit(&Sphere::new(c, r).unwrap(), ray), cases.iter().copied())
/// };
/// with(SphereVariant::Kernel).assert_passed();
/// assert!(with(SphereVariant::Textbook).count("false miss") > 0); // far away it loses the sphere
/// ```
pub fn check_sphere_intersector<F, I>(first_hit: F, cases: I) -> Report
where
    F: Fn(Vec3, f32, &Ray) -> Option<f32>,
    I: IntoIterator<Item = (Vec3, f32, Ray)>,
{
    let mut tally = Tally::new("check_sphere_intersector");
    for (center, radius, ray) in cases {
        let got = first_hit(center, radius, &ray);
        let detail = || format!("sphere {center:?} r {radius}: returned {got:?}");
        if let Some(t) = got
            && !(t.is_finite() && t > ray.t_min && t < ray.t_max)
        {
            tally.fail("invalid hit", f64::INFINITY, Some(ray), detail);
            continue;
        }
        let r = reference::sphere(center, radius, &ray);
        let (c, o, d) = (center.as_dvec3(), ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let f = o - c;
        let (f_len, d_len, rr) = (f.length(), d.length(), radius as f64);
        let l = f.cross(d).length() / d_len;
        let blurred = (l - rr).abs() <= 4.0 * U * f_len;
        let s = ((rr - l) * (rr + l)).max(0.0).sqrt();
        match (r.verdict, got) {
            (Verdict::TooClose, _) => tally.unscored(),
            (Verdict::Miss, None) => tally.pass(),
            (Verdict::Hit, None) | (Verdict::Miss, Some(_)) if blurred => tally.unscored(),
            (Verdict::Hit, None) => tally.fail("false miss", f64::INFINITY, Some(ray), detail),
            (Verdict::Miss, Some(t)) => {
                // Only the interval made it a miss, with a root at an end?
                let tol = 16.0 * U * (t.abs() as f64 + f_len * rr / (d_len * s.max(1e-300)));
                if (t as f64 - ray.t_min as f64).abs() <= tol || (t as f64 - ray.t_max as f64).abs() <= tol {
                    tally.unscored()
                } else {
                    tally.fail("false hit", f64::INFINITY, Some(ray), detail)
                }
            }
            (Verdict::Hit, Some(t)) => {
                let tol = 16.0 * U * (r.t.abs() + f_len * rr / (d_len * s.max(1e-300))) + r.t_err;
                let err = (t as f64 - r.t).abs();
                if err > tol {
                    // The other root, chosen because one is at t_min?
                    if (r.t - ray.t_min as f64).abs() <= tol || (t as f64 - ray.t_min as f64).abs() <= tol {
                        tally.unscored();
                    } else {
                        tally.fail("t error", err / tol, Some(ray), detail);
                    }
                } else {
                    tally.pass();
                    tally.ulps(ulps(t, r.t));
                }
            }
        }
    }
    tally.finish()
}
