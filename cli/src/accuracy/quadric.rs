//! The quadric rows: an ellipsoid given as a general quadric, the textbook way
//! ([`QuadricVariant`]: ten f32 coefficients about the world origin) against the
//! kernel's general [`Quadric`] (centred expansion, origin moved near the shape)
//! and the specialised [`Ellipsoid`] placed by a translation ([`Instance`]), all
//! scored by [`reference::ellipsoid`].
//!
//! Geometry: the sphere rows' cases drawn in the ellipsoid's unit frame and
//! mapped by its semi-axes r·(1, 10^U(−½, ½), 10^U(−½, ½)) (axis ratios up to
//! ~3, in a random order), so that distance ratios, grazing angles and
//! silhouette offsets are the unit sphere's (tangency is affine-invariant);
//! the centre lies 10^U(−1, 1)·r from the world origin (scales: 10^U(−1, 3)·r),
//! which is what the textbook coefficients pay for.

use super::dist::Dist;
use super::metrics::{Tally, U};
use super::rng::Rng;
use super::sphere::{self, UnitCase};
use super::timing::median_ns;
use super::{Routine, VariantRun};
use lancer::glam::DVec3;
use lancer::reference::{self, Reference};
use lancer::variants::quadric::{coefficient_qform_roots, ellipsoid_coefficients, textbook_roots};
use lancer::variants::sphere::first_in_interval;
use lancer::variants::{QuadricVariant, TextbookQuadric};
use lancer::{Ellipsoid, Instance, Quadric, Ray, Shape, Transform};

/// One scored case: the same ellipsoid in the three representations.
pub struct QuadricCase {
    /// Ten f32 coefficients about the world origin.
    pub textbook: TextbookQuadric,
    /// The kernel's general quadric of the same (f64) coefficients.
    pub general: Quadric,
    /// The kernel's ellipsoid, translated to the centre.
    pub ellipsoid: Instance<Ellipsoid>,
    /// The ray.
    pub ray: Ray,
    /// The reference.
    pub reference: Reference,
    /// |d| / (u·S), S = |o − c| + max semi-axis.
    pub point_per_t: f64,
    /// Farther from tangency than the kernel's stated margin: the line's depth
    /// inside (or clearance outside), at least (1 − l′)·a_min in world units
    /// (l′ the unit-frame distance of the line from the centre), exceeds
    /// 4u·(|o − c| + a_max) (`Quadric`, `Ellipsoid`: a ray that dips that deep
    /// is never missed).
    pub clear: bool,
}

/// The kernel's stated margin, in units of u·(|o − c| + a_max).
pub const KERNEL_MARGIN: f64 = 4.0;

/// The variants in table order: the textbook two, then the kernel's general
/// quadric and its ellipsoid.
pub const VARIANTS: [&str; 4] = ["textbook", "coeff-kahan-qform", "kernel-quadric", "kernel-ellipsoid"];

fn draw(dist: Dist, rng: &mut Rng) -> Option<QuadricCase> {
    let UnitCase { r, center, offset, dir } = sphere::draw_unit(dist, rng)?;
    let mut ratios = [1.0, rng.log_uniform(-0.5, 0.5), rng.log_uniform(-0.5, 0.5)];
    let k = rng.int(0, 2);
    ratios.swap(0, k);
    let axes = (DVec3::from_array(ratios) * r).as_vec3();
    let c = center.as_vec3();
    let a = axes.as_dvec3();
    let o = (c.as_dvec3() + offset * a).as_vec3();
    let d = (dir * a).as_vec3();
    let ray = Ray::new(o, d);
    let k = ellipsoid_coefficients(c, axes);
    let textbook = TextbookQuadric::new(k.map(|x| x as f32));
    let general = Quadric::new(k, None)?;
    let ellipsoid = Instance::new(Ellipsoid::new(axes)?, Transform::translate(c)?);
    let reference = reference::ellipsoid(c, axes, &ray);
    let f = ray.origin.as_dvec3() - c.as_dvec3();
    let (fu, du) = (f / a, ray.dir.as_dvec3() / a);
    let l = fu.cross(du).length() / du.length();
    let (a_min, a_max) = (a.min_element(), a.max_element());
    let clear = (1.0 - l).abs() * a_min > KERNEL_MARGIN * U * (f.length() + a_max);
    let point_per_t = ray.dir.as_dvec3().length() / (U * (f.length() + a_max));
    Some(QuadricCase { textbook, general, ellipsoid, ray, reference, point_per_t, clear })
}

/// `n` cases of `dist`.
pub fn cases(dist: Dist, n: usize, rng: &mut Rng) -> Vec<QuadricCase> {
    (0..n).filter_map(|_| draw(dist, rng)).collect()
}

/// The closest hit's t of variant `v` (an index into [`VARIANTS`]).
pub fn first_hit(v: usize, c: &QuadricCase) -> Option<f32> {
    match v {
        0 => QuadricVariant::Textbook.first_hit(&c.textbook, &c.ray),
        1 => QuadricVariant::CoefficientQform.first_hit(&c.textbook, &c.ray),
        2 => c.general.intersect(&c.ray).map(|h| h.t),
        _ => c.ellipsoid.intersect(&c.ray).map(|h| h.t),
    }
}

/// Scores variant `v` on `cases`.
pub fn score(cases: &[QuadricCase], v: usize) -> Tally {
    let mut tally = Tally::default();
    for c in cases {
        tally.record(&c.reference, first_hit(v, c), c.point_per_t, c.clear);
    }
    tally
}

/// The quadric routine.
pub struct QuadricRoutine;

impl Routine for QuadricRoutine {
    fn name(&self) -> &'static str {
        "quadric"
    }

    fn dists(&self) -> Vec<Dist> {
        sphere::dists()
    }

    fn variants(&self) -> Vec<&'static str> {
        VARIANTS.to_vec()
    }

    fn run(&self, dist: Dist, samples: usize, rng: &mut Rng, batches: usize) -> Vec<VariantRun> {
        let cases = cases(dist, samples, rng);
        (0..VARIANTS.len())
            .map(|v| {
                let tally = score(&cases, v);
                // Timed without the hit record (normal, uv): the kernel shapes by
                // their any-hit query, which finds the same first root.
                let ns = match v {
                    0 => median_ns(&cases, batches, |c| first_in_interval(textbook_roots(&c.textbook, &c.ray), &c.ray)),
                    1 => median_ns(&cases, batches, |c| {
                        first_in_interval(coefficient_qform_roots(&c.textbook, &c.ray), &c.ray)
                    }),
                    2 => median_ns(&cases, batches, |c| c.general.occluded(&c.ray)),
                    _ => median_ns(&cases, batches, |c| c.ellipsoid.occluded(&c.ray)),
                };
                VariantRun { variant: VARIANTS[v], kernel: v >= 2, tally, ns }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn far_from_the_world_origin_the_textbook_quadric_misses_and_the_kernel_does_not() {
        // Scales: centres up to 10³ sizes from the world origin, where the
        // world-origin coefficients keep a few bits of the shape.
        let cs = cases(Dist::Scales, 4000, &mut Rng::new(21, "test"));
        let textbook = score(&cs, 0).summary();
        assert!(textbook.clear_false_misses + textbook.clear_false_hits > 40, "{textbook:?}");
        for v in [2, 3] {
            let s = score(&cs, v).summary();
            assert_eq!((s.clear_false_misses, s.clear_false_hits), (0, 0), "{}: {s:?}", VARIANTS[v]);
            assert!(s.t_p99 < 16.0, "{}: {s:?}", VARIANTS[v]);
        }
    }

    #[test]
    fn no_kernel_false_miss_beyond_the_margin_at_any_distance() {
        for dist in super::super::dist::DISTANCES {
            let cs = cases(dist, 2000, &mut Rng::new(22, "test"));
            for v in [2, 3] {
                let s = score(&cs, v).summary();
                assert_eq!((s.clear_false_misses, s.clear_false_hits), (0, 0), "{dist} {}: {s:?}", VARIANTS[v]);
                assert!(s.ref_hits > 1000, "{dist}: {s:?}");
            }
        }
    }
}
