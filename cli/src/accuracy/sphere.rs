//! The sphere rows: [`SphereVariant`]s against [`reference::sphere`].
//!
//! Geometry of a case (f64, then rounded to the f32 inputs once): radius r = the
//! scale, centre 10^U(−1, 1)·r from the world origin (scales: 10^U(−1, 3)·r);
//! origin o = c + ρ·r·w, w uniform on the sphere; the direction leaves o at the
//! angle β from −w with sin β = k/ρ, so the line passes at exactly k·r from the
//! centre before rounding (k > 1: a miss). k per distribution: area-uniform
//! within 1.25 (distances, near-surface, scales), 1 − sin²α/2-ish for grazing hits (k = cos α,
//! sin α log-uniform 10⁻³..10⁻¹), 1 ± δ near the silhouette. |d| = 10^U(−1, 1)
//! (scales: 10^U(−3, 3)): directions are not unit.

use super::dist::Dist;
use super::metrics::{Tally, U};
use super::rng::Rng;
use super::timing::median_ns;
use super::{Routine, VariantRun};
use lancer::glam::DVec3;
use lancer::reference::{self, Reference};
use lancer::variants::SphereVariant;
use lancer::variants::sphere::{
    coefficient_qform_roots, f64_offset_roots, first_in_interval, perpendicular_qform_f32_roots,
    perpendicular_textbook_roots, textbook_roots,
};
use lancer::{Ray, Sphere};

/// One scored sphere case.
pub struct SphereCase {
    /// The sphere (f32).
    pub sphere: Sphere,
    /// The ray (f32).
    pub ray: Ray,
    /// The reference answer.
    pub reference: Reference,
    /// |d| / (u·S) with S = |o − c| + r: converts a t error into the point error.
    pub point_per_t: f64,
    /// The line passes farther than 2u·|o − c| from tangency: the margin of
    /// the perpendicular form in f32 (no false miss beyond it; the kernel,
    /// in f64, has none even inside it).
    pub clear: bool,
}

/// The no-false-miss margin of the perpendicular form in f32, in units of
/// u·|o − c| (`variants::sphere::perpendicular_qform_f32_roots`; the kernel's
/// f64 form is within ~6u₆₄·|o − c|, `tests/sphere.rs`).
pub const KERNEL_MARGIN: f64 = 2.0;

/// The distributions the sphere rows use.
pub fn dists() -> Vec<Dist> {
    let mut v = super::dist::DISTANCES.to_vec();
    v.extend([Dist::Grazing, Dist::Silhouette, Dist::NearSurface, Dist::Scales]);
    v
}

/// A drawn case before rounding, in the sphere's frame: the scale r, the
/// centre c, the origin's offset (o − c)/r and the direction d.
pub struct UnitCase {
    /// The radius (the scale), f64.
    pub r: f64,
    /// The centre, f64.
    pub center: DVec3,
    /// (o − c)/r.
    pub offset: DVec3,
    /// The direction (not unit).
    pub dir: DVec3,
}

/// Draws one case of `dist` in the sphere's frame, or `None` for a
/// distribution that is not the sphere's.
pub fn draw_unit(dist: Dist, rng: &mut Rng) -> Option<UnitCase> {
    let scales = dist == Dist::Scales;
    let r = if scales { rng.log_uniform(-4.0, 4.0) } else { 1.0 };
    let offset = if scales { rng.log_uniform(-1.0, 3.0) } else { rng.log_uniform(-1.0, 1.0) };
    let len = if scales { rng.log_uniform(-3.0, 3.0) } else { rng.log_uniform(-1.0, 1.0) };
    let near = |rng: &mut Rng| rng.log_uniform(1.1f64.log10(), 3.0);
    let (rho, k) = match dist {
        Dist::Distance(e) => ((10f64.powi(e)).max(1.1) * rng.log_uniform(0.0, 0.1), 1.25 * rng.unit_f64().sqrt()),
        Dist::Grazing => {
            let rho = near(rng);
            let sin_alpha = rng.log_uniform(-3.0, -1.0);
            (rho, (1.0 - sin_alpha * sin_alpha).sqrt())
        }
        Dist::Silhouette => {
            let rho = near(rng);
            (rho, 1.0 + rng.sign() * rng.log_uniform((2.0 * U).log10(), -3.0))
        }
        Dist::NearSurface => (1.0 + rng.log_uniform(-6.0, -1.0), 1.25 * rng.unit_f64().sqrt()),
        Dist::Scales => (near(rng), 1.25 * rng.unit_f64().sqrt()),
        _ => return None,
    };
    let center = rng.unit_vector() * r * offset;
    let w = rng.unit_vector();
    let e = rng.perpendicular(w);
    let sin_beta = (k / rho).min(1.0);
    let cos_beta = (1.0 - sin_beta * sin_beta).sqrt();
    let dir = (-w * cos_beta + e * sin_beta) * len;
    Some(UnitCase { r, center, offset: w * rho, dir })
}

/// Draws one sphere and ray of `dist` (f32), or `None` for a distribution that
/// is not the sphere's.
pub fn draw(dist: Dist, rng: &mut Rng) -> Option<(Sphere, Ray)> {
    let UnitCase { r, center, offset, dir } = draw_unit(dist, rng)?;
    let (c, r32) = (center.as_vec3(), r as f32);
    let o = c.as_dvec3() + offset * r32 as f64;
    Some((Sphere::new(c, r32)?, Ray::new(o.as_vec3(), dir.as_vec3())))
}

/// `n` cases of `dist` with their references.
pub fn cases(dist: Dist, n: usize, rng: &mut Rng) -> Vec<SphereCase> {
    (0..n)
        .filter_map(|_| {
            let (sphere, ray) = draw(dist, rng)?;
            let reference = reference::sphere(sphere.center, sphere.radius, &ray);
            let f: DVec3 = ray.origin.as_dvec3() - sphere.center.as_dvec3();
            let d = ray.dir.as_dvec3();
            let scale = f.length() + sphere.radius as f64;
            let l = f.cross(d).length() / d.length();
            let clear = (l - sphere.radius as f64).abs() > KERNEL_MARGIN * U * f.length();
            Some(SphereCase { sphere, ray, reference, point_per_t: d.length() / (U * scale), clear })
        })
        .collect()
}

/// Scores `first_hit` (the closest hit's t, or `None`) on `cases`.
pub fn score(cases: &[SphereCase], first_hit: impl Fn(&Sphere, &Ray) -> Option<f32>) -> Tally {
    let mut tally = Tally::default();
    for c in cases {
        tally.record(&c.reference, first_hit(&c.sphere, &c.ray), c.point_per_t, c.clear);
    }
    tally
}

/// The sphere routine.
pub struct SphereRoutine;

impl Routine for SphereRoutine {
    fn name(&self) -> &'static str {
        "sphere"
    }

    fn dists(&self) -> Vec<Dist> {
        dists()
    }

    fn variants(&self) -> Vec<&'static str> {
        SphereVariant::ALL.iter().map(|v| v.name()).collect()
    }

    fn run(&self, dist: Dist, samples: usize, rng: &mut Rng, batches: usize) -> Vec<VariantRun> {
        let cases = cases(dist, samples, rng);
        let inputs: Vec<(Sphere, Ray)> = cases.iter().map(|c| (c.sphere, c.ray)).collect();
        SphereVariant::ALL
            .iter()
            .map(|&v| {
                let tally = score(&cases, |s, r| v.first_hit(s, r));
                // One monomorphic loop per variant (no dispatch inside the timing).
                let ns = match v {
                    SphereVariant::Textbook => {
                        median_ns(&inputs, batches, |(s, r)| first_in_interval(textbook_roots(s, r), r))
                    }
                    SphereVariant::CoefficientQform => {
                        median_ns(&inputs, batches, |(s, r)| first_in_interval(coefficient_qform_roots(s, r), r))
                    }
                    SphereVariant::PerpendicularTextbook => {
                        median_ns(&inputs, batches, |(s, r)| first_in_interval(perpendicular_textbook_roots(s, r), r))
                    }
                    SphereVariant::F64Offset => {
                        median_ns(&inputs, batches, |(s, r)| first_in_interval(f64_offset_roots(s, r), r))
                    }
                    SphereVariant::PerpendicularQformF32 => {
                        median_ns(&inputs, batches, |(s, r)| first_in_interval(perpendicular_qform_f32_roots(s, r), r))
                    }
                    SphereVariant::Kernel => median_ns(&inputs, batches, |(s, r)| first_in_interval(s.roots(r), r)),
                };
                VariantRun { variant: v.name(), kernel: v == SphereVariant::Kernel, tally, ns }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lancer::reference::Verdict;

    #[test]
    fn distributions_hit_what_they_aim_at() {
        // Before rounding the line passes at k·r: grazing rays hit (but for the
        // ~3% that rounding to f32 moves past tangency), distance rays
        // hit about 1/1.25² = 64% of the time, silhouettes half and half.
        for (dist, lo, hi) in
            [(Dist::Distance(2), 0.55, 0.72), (Dist::Grazing, 0.95, 1.0), (Dist::Silhouette, 0.4, 0.6)]
        {
            let cs = cases(dist, 4000, &mut Rng::new(1, "test"));
            let hits = cs.iter().filter(|c| c.reference.verdict == Verdict::Hit).count() as f64 / cs.len() as f64;
            assert!((lo..=hi).contains(&hits), "{dist}: {hits}");
        }
    }

    #[test]
    fn an_injected_t_error_is_reported_as_that_error() {
        // The kernel's t times (1 + 2⁻²⁰): 8..16 ulps more, depending on where t
        // lies in its binade.
        let cs = cases(Dist::Distance(1), 4000, &mut Rng::new(2, "test"));
        let exact = score(&cs, |s, r| first_in_interval(s.roots(r), r)).summary();
        let skewed = score(&cs, |s, r| first_in_interval(s.roots(r), r).map(|t| t * (1.0 + 2f32.powi(-20)))).summary();
        assert!(exact.t_p99 < 4.0, "{exact:?}");
        assert!(skewed.t_max > 15.0 && skewed.t_max <= 16.0 + exact.t_max, "{skewed:?}");
        assert!(skewed.t_p99 >= 8.0 - exact.t_p99 && skewed.t_p99 <= 16.0 + exact.t_p99, "{skewed:?}");
        assert_eq!(skewed.false_misses, 0);
    }

    #[test]
    fn an_injected_false_miss_rate_is_reported() {
        // Drop every hit whose t has an even last bit: about half.
        let cs = cases(Dist::Distance(2), 4000, &mut Rng::new(3, "test"));
        let s = score(&cs, |s, r| first_in_interval(s.roots(r), r).filter(|t| t.to_bits() & 1 == 1)).summary();
        assert!((0.45..0.55).contains(&s.false_miss_rate()), "{s:?}");
        assert_eq!(s.false_hits, 0);
    }

    #[test]
    fn textbook_misses_at_1e4_and_the_kernel_does_not() {
        // The figure: at D/r = 1e4 the textbook form misses a large share
        // of the hits (c = |f|² − r² has lost r² to rounding); the kernel none.
        let cs = cases(Dist::Distance(4), 5000, &mut Rng::new(4, "test"));
        let textbook = score(&cs, |s, r| SphereVariant::Textbook.first_hit(s, r)).summary();
        let kernel = score(&cs, |s, r| SphereVariant::Kernel.first_hit(s, r)).summary();
        assert!(textbook.false_miss_rate() > 0.05, "{textbook:?}");
        assert_eq!((kernel.clear_false_misses, kernel.clear_false_hits), (0, 0), "{kernel:?}");
        // In f64 the kernel resolves tangency as finely as the reference: no
        // false miss at all (its f32 form misses the few within ~2u|f|).
        assert_eq!((kernel.false_misses, kernel.false_hits), (0, 0), "{kernel:?}");
        assert!(kernel.ref_hits > 2500);
    }
}
