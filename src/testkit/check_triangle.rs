//! [`check_triangle_intersector`]: a user's ray/triangle test against the f64
//! reference, one triangle at a time.

use super::report::{Report, Tally};
use crate::Ray;
use crate::reference::{self, Verdict, ulps};
use glam::Vec3;
use std::format;

/// f32 unit roundoff 2⁻²⁴.
const U: f64 = 1.0 / (1u64 << 24) as f64;

/// Checks `intersect(v0, v1, v2, ray) → Option<(t, u, v)>` (both faces, open
/// interval (t_min, t_max), p = (1−u−v)·v0 + u·v1 + v·v2) on each case.
///
/// Scored against [`reference::triangle`], failures by kind:
/// - `"false miss"` / `"false hit"`: the reference is certain and the line is
///   farther from every edge than any f32 test can blur (|w_k| > 64u·|d||vᵢ−o||vⱼ−o|,
///   the edge functions' f32 rounding, ~9u, with a margin), and t farther from the
///   interval's ends than the t tolerance. Inside that band no f32 routine can be held
///   to an answer on one triangle — whether edges *leak* is a property of meshes,
///   [`check_watertight`](super::check_watertight)'s job.
/// - `"t error"`: |t − t_ref| > 16·u·R/(|d|·cos θ) + b_tol·Δz + t_err, R the farthest
///   vertex from the origin, θ the angle of incidence (the watertight test's t error
///   is a few u·R/(|d| cos θ); lancer's is ≤ 1.01 of that, `tests/triangle.rs`), Δz the
///   spread of the vertices' depths along the ray (t interpolates them with the
///   barycentrics, whose own tolerance b_tol dominates for slivers).
/// - `"barycentric error"`: |u − u_ref| or |v − v_ref| > b_tol = 64u·|d|·R²/|Σw|
///   (the edge functions' f32 rounding over their sum, twice the triangle's
///   projected area).
/// - `"invalid hit"`: a non-finite t, u or v, or a t outside the interval.
///
/// Severity: ∞ for a wrong hit/miss or an invalid hit; the error over its tolerance
/// otherwise. t errors of scored hits are collected in ulps of the reference t.
///
/// ```
/// use lancer::testkit::check_triangle_intersector;
/// use lancer::{Ray, WatertightRay, glam::Vec3};
/// let cases = (0..100).map(|i| {
///     let x = i as f32 / 100.0;
///     ([Vec3::ZERO, Vec3::X, Vec3::Y], Ray::new(Vec3::new(x, 0.3, 1.0), -Vec3::Z))
/// });
/// let report = check_triangle_intersector(|a, b, c, r| WatertightRay::new(r)?.intersect(a, b, c), cases);
/// report.assert_passed();
/// assert!(report.scored >= 95);
/// ```
pub fn check_triangle_intersector<F, I>(intersect: F, cases: I) -> Report
where
    F: Fn(Vec3, Vec3, Vec3, &Ray) -> Option<(f32, f32, f32)>,
    I: IntoIterator<Item = ([Vec3; 3], Ray)>,
{
    let mut tally = Tally::new("check_triangle_intersector");
    for ([a, b, c], ray) in cases {
        let got = intersect(a, b, c, &ray);
        if let Some((t, u, v)) = got
            && !(t.is_finite() && u.is_finite() && v.is_finite() && t > ray.t_min && t < ray.t_max)
        {
            tally.fail("invalid hit", f64::INFINITY, Some(ray), || {
                format!("triangle {:?}: returned {got:?}", [a, b, c])
            });
            continue;
        }
        let r = reference::triangle(a, b, c, &ray);
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let vs = [a, b, c].map(|p| p.as_dvec3() - o);
        let reach = vs.iter().map(|p| p.length()).fold(0.0, f64::max);
        let d_len = d.length();
        // The barycentrics' tolerance: the edge functions' f32 rounding over their sum.
        let sum = (r.w[0] + r.w[1] + r.w[2]).abs();
        let b_tol = 64.0 * U * d_len * reach * reach / sum;
        let t_bound = reference::watertight_t_bound([a, b, c], &ray);
        let t_tol = |t_err: f64| t_bound + t_err;
        // Within the f32 blur of an edge?
        let near_edge = (0..3).any(|k| {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            r.w[k].abs() <= 64.0 * U * d_len * vs[i].length() * vs[j].length()
        });
        let detail = || format!("triangle {:?}: returned {got:?}, reference {:?}", [a, b, c], r.reference);
        match r.reference.verdict {
            Verdict::TooClose => tally.unscored(),
            Verdict::Hit => {
                let t_ref = r.reference.t;
                let tol = t_tol(r.reference.t_err);
                let near_end = t_ref - tol <= ray.t_min as f64 || t_ref + tol >= ray.t_max as f64;
                match got {
                    None if near_edge || near_end => tally.unscored(),
                    None => tally.fail("false miss", f64::INFINITY, Some(ray), detail),
                    Some((t, u, v)) => {
                        let err = (t as f64 - t_ref).abs();
                        let (u_ref, v_ref) = r.barycentrics();
                        let b_err = (u as f64 - u_ref).abs().max((v as f64 - v_ref).abs());
                        if err > tol {
                            tally.fail("t error", err / tol, Some(ray), detail);
                        } else if b_err > b_tol {
                            tally.fail("barycentric error", b_err / b_tol, Some(ray), detail);
                        } else {
                            tally.pass();
                            tally.ulps(ulps(t, t_ref));
                        }
                    }
                }
            }
            Verdict::Miss => match got {
                None => tally.pass(),
                Some(_) if near_edge => tally.unscored(),
                Some((t, ..)) => {
                    // A miss only because of the interval, at its end within the t
                    // tolerance, is not scored either.
                    let plane = plane_t(a, b, c, &ray);
                    let tol = t_tol(0.0);
                    let near_end = plane
                        .is_some_and(|p| (p - ray.t_min as f64).abs() <= tol || (p - ray.t_max as f64).abs() <= tol);
                    if near_end || (t as f64 - ray.t_min as f64).abs() <= tol {
                        tally.unscored()
                    } else {
                        tally.fail("false hit", f64::INFINITY, Some(ray), detail)
                    }
                }
            },
        }
    }
    tally.finish()
}

/// The plane's t in f64 (`None` for a ray parallel to it or a zero-area triangle).
fn plane_t(a: Vec3, b: Vec3, c: Vec3, ray: &Ray) -> Option<f64> {
    let (p, q, r) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    let n = (q - p).cross(r - p);
    let den = n.dot(ray.dir.as_dvec3());
    (den != 0.0).then(|| n.dot(p - ray.origin.as_dvec3()) / den)
}
