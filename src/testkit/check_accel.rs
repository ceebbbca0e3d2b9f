//! [`check_accel_against_brute`]: an acceleration structure must answer exactly as
//! brute force over the same primitive tests (lifted from lancer's
//! `tests/accel_differential.rs`).

use super::report::{Report, Tally};
use crate::accel::{Accel, BruteForce, Primitives};
use crate::reference::{is_primitive_hit, tie_tolerance};
use crate::{Hit, Ray};
use std::format;

/// Checks the user's structure `A` over `prims` on `rays` ([`check_intersector_against_brute`]
/// with its `intersect` and `occluded`).
///
/// ```
/// use lancer::accel::{Accel, AccelKind, AnyAccel};
/// use lancer::procedural::triangle_soup;
/// use lancer::testkit::{Rng, check_accel_against_brute};
/// use lancer::{Ray, glam::Vec3};
/// let soup = triangle_soup(500, 0.01, 0.2, 3);
/// let bvh = AnyAccel::build(&soup, &AccelKind::Bvh);
/// let mut rng = Rng(9);
/// let rays: Vec<Ray> = (0..500).map(|_| Ray::new(rng.in_cube(2.0), rng.unit().as_vec3())).collect();
/// check_accel_against_brute(&soup, &bvh, &rays).assert_passed();
/// ```
pub fn check_accel_against_brute<P: Primitives, A: Accel<P>>(prims: &P, accel: &A, rays: &[Ray]) -> Report {
    check_intersector_against_brute(
        prims,
        |r| accel.intersect(prims, r),
        Some(|r: &Ray| accel.occluded(prims, r)),
        rays,
    )
}

/// Checks any closest-hit routine over `prims` (and, if given, its occlusion query)
/// against [`BruteForce`] over the same primitive tests, so the answers must be the
/// same bit for bit except for ties. Failures by kind:
/// - `"missed hit"` / `"extra hit"`: hit/miss differs (severity ∞);
/// - `"wrong hit"`: another t, and not a tie: a tie is another primitive, itself hit
///   at the reported t, beyond brute force's t by at most the two primitives' t
///   error bounds ([`crate::reference::tie_tolerance`]: the watertight test's
///   16·u·R/(|d| cos θ), R the farthest vertex from the origin, plus its sliver term) —
///   coplanar or identical primitives round their t differently, and a node whose
///   entry t rounds one ulp past the best hit is rightly culled. Severity: the t
///   difference in units of that tolerance (negative differences too: a closer hit
///   than brute force's means the structure reported a t its primitive does not
///   give);
/// - `"occluded disagrees"`: `occluded` ≠ "brute force has a hit" (severity ∞).
pub fn check_intersector_against_brute<P, F, G>(prims: &P, intersect: F, occluded: Option<G>, rays: &[Ray]) -> Report
where
    P: Primitives,
    F: Fn(&Ray) -> Option<Hit>,
    G: Fn(&Ray) -> bool,
{
    let brute = BruteForce::build(prims, &());
    let mut tally = Tally::new("check_accel_against_brute");
    for (k, ray) in rays.iter().enumerate() {
        let want = brute.intersect(prims, ray);
        let got = intersect(ray);
        let detail = || format!("ray {k}: returned {got:?}, brute force {want:?}");
        match (want, got) {
            (None, None) => {}
            (Some(w), Some(g)) => {
                let same = w.t.to_bits() == g.t.to_bits() && w.prim == g.prim;
                let tol = tie_tolerance(prims, ray, &w, &g);
                let tie = g.t >= w.t && (g.t - w.t) as f64 <= tol && is_primitive_hit(prims, ray, &g);
                if !same && !tie {
                    tally.fail("wrong hit", (g.t - w.t).abs() as f64 / tol, Some(*ray), detail);
                    continue;
                }
            }
            (None, Some(_)) => {
                tally.fail("extra hit", f64::INFINITY, Some(*ray), detail);
                continue;
            }
            (Some(_), None) => {
                tally.fail("missed hit", f64::INFINITY, Some(*ray), detail);
                continue;
            }
        }
        if let Some(occ) = &occluded
            && occ(ray) != want.is_some()
        {
            tally.fail("occluded disagrees", f64::INFINITY, Some(*ray), || {
                format!("ray {k}: occluded {} but brute force {want:?}", want.is_none())
            });
            continue;
        }
        tally.pass();
    }
    tally.finish()
}
