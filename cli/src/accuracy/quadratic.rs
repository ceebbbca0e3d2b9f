//! The quadratic and discriminant rows: [`QuadraticVariant`]s and
//! [`DiscriminantVariant`]s against [`reference::quadratic`] (exact discriminant
//! sign, roots within 4u₆₄).
//!
//! Coefficients: for the sphere's distributions, those of the ray–sphere
//! quadratic as the textbook forms them in f32 (a = d·d, b = 2f·d, c = f·f − r²),
//! so these rows measure the solver on what a far-away or grazing ray produces
//! (the coefficients' own rounding is *not* an error of the solver: the reference
//! solves the same f32 coefficients); plus two distributions of the quadratic's
//! own: widely spread roots and near-double roots.

use super::dist::Dist;
use super::metrics::Tally;
use super::rng::Rng;
use super::timing::median_ns;
use super::{Routine, VariantRun, sphere};
use lancer::numeric::solve_quadratic;
use lancer::reference;
use lancer::variants::quadratic::{discriminant_kahan, discriminant_one_fma, discriminant_plain, textbook};
use lancer::variants::{DiscriminantVariant, QuadraticVariant};

/// f32 coefficients (a, b, c).
pub type Coefficients = (f32, f32, f32);

/// The distributions of both rows.
pub fn dists() -> Vec<Dist> {
    let mut v = sphere::dists();
    v.extend([Dist::Spread, Dist::NearDouble]);
    v
}

/// Draws one quadratic of `dist`.
pub fn draw(dist: Dist, rng: &mut Rng) -> Option<Coefficients> {
    let from_roots = |a: f64, t0: f64, t1: f64| (a as f32, (-a * (t0 + t1)) as f32, (a * t0 * t1) as f32);
    match dist {
        Dist::Spread => {
            let a = rng.log_uniform(-2.0, 2.0);
            let t0 = rng.sign() * rng.log_uniform(-4.0, 4.0);
            let t1 = rng.sign() * rng.log_uniform(-4.0, 4.0);
            Some(from_roots(a, t0, t1))
        }
        Dist::NearDouble => {
            let a = rng.log_uniform(-2.0, 2.0);
            let t0 = rng.sign() * rng.log_uniform(-2.0, 2.0);
            let t1 = t0 * (1.0 + rng.sign() * rng.log_uniform(-7.0, -1.0));
            Some(from_roots(a, t0, t1))
        }
        _ => {
            let (s, ray) = sphere::draw(dist, rng)?;
            let f = ray.origin - s.center;
            Some((ray.dir.dot(ray.dir), 2.0 * f.dot(ray.dir), f.dot(f) - s.radius * s.radius))
        }
    }
}

/// One case: the coefficients and the reference (`None`: degenerate, skipped).
pub struct QuadraticCase {
    /// The f32 coefficients.
    pub coefficients: Coefficients,
    /// The reference.
    pub reference: reference::QuadraticReference,
}

/// `n` cases of `dist`.
pub fn cases(dist: Dist, n: usize, rng: &mut Rng) -> Vec<QuadraticCase> {
    (0..n)
        .filter_map(|_| {
            let k = draw(dist, rng)?;
            let reference = reference::quadratic(k.0, k.1, k.2)?;
            Some(QuadraticCase { coefficients: k, reference })
        })
        .collect()
}

/// Scores a solver on `cases`.
pub fn score_roots(cases: &[QuadraticCase], solve: impl Fn(f32, f32, f32) -> Option<(f32, f32)>) -> Tally {
    let mut tally = Tally::default();
    for c in cases {
        let (a, b, k) = c.coefficients;
        let exact = c.reference.roots.map(|r| (r, c.reference.root_err));
        tally.record_roots(exact, solve(a, b, k));
    }
    tally
}

/// Scores a discriminant on `cases`.
pub fn score_discriminant(cases: &[QuadraticCase], eval: impl Fn(f32, f32, f32) -> f32) -> Tally {
    let mut tally = Tally::default();
    for c in cases {
        let (a, b, k) = c.coefficients;
        tally.record_value(c.reference.discriminant, eval(a, b, k));
    }
    tally
}

/// The quadratic-solver routine.
pub struct QuadraticRoutine;

impl Routine for QuadraticRoutine {
    fn name(&self) -> &'static str {
        "quadratic"
    }

    fn dists(&self) -> Vec<Dist> {
        dists()
    }

    fn variants(&self) -> Vec<&'static str> {
        QuadraticVariant::ALL.iter().map(|v| v.name()).collect()
    }

    fn run(&self, dist: Dist, samples: usize, rng: &mut Rng, batches: usize) -> Vec<VariantRun> {
        let cases = cases(dist, samples, rng);
        let inputs: Vec<Coefficients> = cases.iter().map(|c| c.coefficients).collect();
        QuadraticVariant::ALL
            .iter()
            .map(|&v| {
                let tally = score_roots(&cases, |a, b, c| v.solve(a, b, c));
                let ns = match v {
                    QuadraticVariant::Textbook => median_ns(&inputs, batches, |&(a, b, c)| textbook(a, b, c)),
                    QuadraticVariant::QformPlain => {
                        median_ns(&inputs, batches, |&(a, b, c)| QuadraticVariant::QformPlain.solve(a, b, c))
                    }
                    QuadraticVariant::QformOneFma => {
                        median_ns(&inputs, batches, |&(a, b, c)| QuadraticVariant::QformOneFma.solve(a, b, c))
                    }
                    QuadraticVariant::Kernel => median_ns(&inputs, batches, |&(a, b, c)| solve_quadratic(a, b, c)),
                };
                VariantRun { variant: v.name(), kernel: v == QuadraticVariant::Kernel, tally, ns }
            })
            .collect()
    }
}

/// The discriminant routine (b² − 4ac alone): its "t error" is the value's
/// error in ulps of the exact Δ, a false miss a negative Δ where the exact one
/// is ≥ 0.
pub struct DiscriminantRoutine;

impl Routine for DiscriminantRoutine {
    fn name(&self) -> &'static str {
        "discriminant"
    }

    fn dists(&self) -> Vec<Dist> {
        dists()
    }

    fn variants(&self) -> Vec<&'static str> {
        DiscriminantVariant::ALL.iter().map(|v| v.name()).collect()
    }

    fn run(&self, dist: Dist, samples: usize, rng: &mut Rng, batches: usize) -> Vec<VariantRun> {
        let cases = cases(dist, samples, rng);
        let inputs: Vec<Coefficients> = cases.iter().map(|c| c.coefficients).collect();
        DiscriminantVariant::ALL
            .iter()
            .map(|&v| {
                let tally = score_discriminant(&cases, |a, b, c| v.eval(a, b, c));
                let ns = match v {
                    DiscriminantVariant::Plain => median_ns(&inputs, batches, |&(a, b, c)| discriminant_plain(a, b, c)),
                    DiscriminantVariant::OneFma => {
                        median_ns(&inputs, batches, |&(a, b, c)| discriminant_one_fma(a, b, c))
                    }
                    DiscriminantVariant::Kahan => median_ns(&inputs, batches, |&(a, b, c)| discriminant_kahan(a, b, c)),
                };
                VariantRun { variant: v.name(), kernel: v == DiscriminantVariant::Kahan, tally, ns }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kahan_discriminant_is_within_its_bound_and_plain_is_not() {
        // Jeannerod et al.: ≤ 1.5 ulp (relative 2u) for Kahan's algorithm; the
        // plain form cancels near double roots.
        let cs = cases(Dist::NearDouble, 5000, &mut Rng::new(5, "test"));
        let kahan = score_discriminant(&cs, discriminant_kahan).summary();
        let plain = score_discriminant(&cs, discriminant_plain).summary();
        assert!(kahan.t_max <= 1.5, "{kahan:?}");
        assert_eq!((kahan.false_misses, kahan.false_hits), (0, 0));
        assert!(plain.t_p99 > 100.0, "{plain:?}");
        assert!(plain.false_misses + plain.false_hits > 0, "{plain:?}");
    }

    #[test]
    fn the_qform_keeps_the_small_root_of_spread_roots() {
        let cs = cases(Dist::Spread, 5000, &mut Rng::new(6, "test"));
        let kernel = score_roots(&cs, solve_quadratic).summary();
        let tb = score_roots(&cs, textbook).summary();
        assert!(kernel.t_max < 8.0, "{kernel:?}");
        assert!(tb.t_p99 > 1e3, "{tb:?}");
    }

    #[test]
    fn an_injected_root_error_is_reported() {
        // Three f32 steps added to the kernel's larger root: the harness must see
        // ~3 ulps on top of the kernel's own error (1.5 where a negative root
        // steps down into the binade below, by at most the kernel's error off).
        let cs = cases(Dist::Spread, 2000, &mut Rng::new(7, "test"));
        let kernel = score_roots(&cs, solve_quadratic);
        let skewed =
            score_roots(&cs, |a, b, c| solve_quadratic(a, b, c).map(|(t0, t1)| (t0, t1.next_up().next_up().next_up())));
        let own = kernel.summary().t_max;
        let s = skewed.summary();
        assert!(s.t_max <= 3.0 + own, "{s:?}");
        assert!(super::super::metrics::quantile(&skewed.t_ulps, 0.5) >= 1.5 - own, "{s:?}");
        assert!(super::super::metrics::quantile(&skewed.t_ulps, 0.01) >= 1.5 - own, "{s:?}");
    }
}
