//! Scoring one variant on one distribution against the reference: the counts of
//! false misses and false hits, and the error samples of t (f32 ulps) and of the
//! hit point (units of u·S, S the scene's scale).

use lancer::reference::{Reference, Verdict, ulp_f32, ulps};

/// f32 unit roundoff u = 2⁻²⁴.
pub const U: f64 = 1.0 / (1u64 << 24) as f64;

/// A t error is scored only when the reference's own bound is below this fraction
/// of an f32 ulp of t, so that the reference adds at most 1/64 ulp to any error
/// reported.
pub const REF_ULP_FRACTION: f64 = 1.0 / 64.0;

/// The running counts and error samples of one (routine, variant, distribution).
#[derive(Clone, Debug, Default)]
pub struct Tally {
    /// Cases generated.
    pub cases: usize,
    /// Too close to call (by the reference's own bound): not scored.
    pub unscored: usize,
    /// Certain hits of the reference.
    pub ref_hits: usize,
    /// Reference hits the variant missed.
    pub false_misses: usize,
    /// Certain misses of the reference.
    pub ref_misses: usize,
    /// Reference misses the variant hit.
    pub false_hits: usize,
    /// False misses of cases farther from the hit/miss boundary than the kernel's
    /// stated margin (the kernel's documentation promises none).
    pub clear_false_misses: usize,
    /// False hits beyond the kernel's stated margin.
    pub clear_false_hits: usize,
    /// Hits both agree on whose t the reference could not bound within
    /// [`REF_ULP_FRACTION`] ulp (t not scored).
    pub t_unscored: usize,
    /// |t − t_ref| in f32 ulps of t_ref, per scored hit.
    pub t_ulps: Vec<f64>,
    /// |p − p_ref| / (u·S), p = o + t·d exactly, per scored hit.
    pub point: Vec<f64>,
}

impl Tally {
    /// Scores a closest-hit answer `got` against `r`. `point_per_t` converts a t
    /// difference into the point error: |d| / (u·S). `clear`: the case lies
    /// beyond the kernel's stated margin from the hit/miss boundary.
    pub fn record(&mut self, r: &Reference, got: Option<f32>, point_per_t: f64, clear: bool) {
        self.cases += 1;
        match r.verdict {
            Verdict::TooClose => self.unscored += 1,
            Verdict::Miss => {
                self.ref_misses += 1;
                self.false_hits += got.is_some() as usize;
                self.clear_false_hits += (clear && got.is_some()) as usize;
            }
            Verdict::Hit => {
                self.ref_hits += 1;
                match got {
                    None => {
                        self.false_misses += 1;
                        self.clear_false_misses += clear as usize;
                    }
                    Some(t) => {
                        if r.t_err <= REF_ULP_FRACTION * ulp_f32(r.t) {
                            self.t_ulps.push(ulps(t, r.t));
                            self.point.push((t as f64 - r.t).abs() * point_per_t);
                        } else {
                            self.t_unscored += 1;
                        }
                    }
                }
            }
        }
    }

    /// Scores a value with an exactly known sign (a discriminant): `got < 0` (or
    /// NaN) is the variant's "no roots"; the error is in ulps of `exact`. The
    /// kernel's margin is 0 (its sign is exact), so every error is clear.
    pub fn record_value(&mut self, exact: f64, got: f32) {
        self.cases += 1;
        let says_roots = got >= 0.0;
        if exact >= 0.0 {
            self.ref_hits += 1;
            self.false_misses += !says_roots as usize;
            self.clear_false_misses += !says_roots as usize;
        } else {
            self.ref_misses += 1;
            self.false_hits += says_roots as usize;
            self.clear_false_hits += says_roots as usize;
        }
        self.t_ulps.push(ulps(got, exact));
    }

    /// Scores a pair of roots against the reference's (both real), the error
    /// being the larger of the two roots' ulps; `None` from either side counts
    /// as "no real roots". Margin 0, as for [`Tally::record_value`].
    pub fn record_roots(&mut self, exact: Option<((f64, f64), (f64, f64))>, got: Option<(f32, f32)>) {
        self.cases += 1;
        match exact {
            None => {
                self.ref_misses += 1;
                self.false_hits += got.is_some() as usize;
                self.clear_false_hits += got.is_some() as usize;
            }
            Some(((t0, t1), (e0, e1))) => {
                self.ref_hits += 1;
                let Some((g0, g1)) = got else {
                    self.false_misses += 1;
                    self.clear_false_misses += 1;
                    return;
                };
                if e0 <= REF_ULP_FRACTION * ulp_f32(t0) && e1 <= REF_ULP_FRACTION * ulp_f32(t1) {
                    self.t_ulps.push(ulps(g0, t0).max(ulps(g1, t1)));
                } else {
                    self.t_unscored += 1;
                }
            }
        }
    }

    /// Adds another tally (pooling distributions).
    pub fn merge(&mut self, other: &Tally) {
        self.cases += other.cases;
        self.unscored += other.unscored;
        self.ref_hits += other.ref_hits;
        self.false_misses += other.false_misses;
        self.ref_misses += other.ref_misses;
        self.false_hits += other.false_hits;
        self.clear_false_misses += other.clear_false_misses;
        self.clear_false_hits += other.clear_false_hits;
        self.t_unscored += other.t_unscored;
        self.t_ulps.extend_from_slice(&other.t_ulps);
        self.point.extend_from_slice(&other.point);
    }

    /// The summary statistics.
    pub fn summary(&self) -> Summary {
        Summary {
            cases: self.cases,
            unscored: self.unscored,
            ref_hits: self.ref_hits,
            false_misses: self.false_misses,
            ref_misses: self.ref_misses,
            false_hits: self.false_hits,
            clear_false_misses: self.clear_false_misses,
            clear_false_hits: self.clear_false_hits,
            t_unscored: self.t_unscored,
            t_scored: self.t_ulps.len(),
            t_max: quantile(&self.t_ulps, 1.0),
            t_p99: quantile(&self.t_ulps, 0.99),
            point_max: quantile(&self.point, 1.0),
            point_p99: quantile(&self.point, 0.99),
        }
    }
}

/// The statistics of a [`Tally`]. Error statistics are NaN when nothing was
/// scored (printed as "–").
#[derive(Clone, Copy, Debug)]
pub struct Summary {
    /// Cases generated.
    pub cases: usize,
    /// Too close to call.
    pub unscored: usize,
    /// Certain reference hits.
    pub ref_hits: usize,
    /// Of those, missed.
    pub false_misses: usize,
    /// Certain reference misses.
    pub ref_misses: usize,
    /// Of those, hit.
    pub false_hits: usize,
    /// False misses beyond the kernel's stated margin.
    pub clear_false_misses: usize,
    /// False hits beyond the kernel's stated margin.
    pub clear_false_hits: usize,
    /// Agreed hits with t not scored (reference bound too wide).
    pub t_unscored: usize,
    /// Agreed hits with t scored.
    pub t_scored: usize,
    /// Max t error, f32 ulps.
    pub t_max: f64,
    /// 99th percentile t error, f32 ulps.
    pub t_p99: f64,
    /// Max point error, u·S.
    pub point_max: f64,
    /// 99th percentile point error, u·S.
    pub point_p99: f64,
}

impl Summary {
    /// false misses / certain reference hits (NaN if none).
    pub fn false_miss_rate(&self) -> f64 {
        ratio(self.false_misses, self.ref_hits)
    }

    /// false hits / certain reference misses (NaN if none).
    pub fn false_hit_rate(&self) -> f64 {
        ratio(self.false_hits, self.ref_misses)
    }

    /// (false misses + false hits) / scored cases (NaN if none).
    pub fn wrong_decision_rate(&self) -> f64 {
        ratio(self.false_misses + self.false_hits, self.ref_hits + self.ref_misses)
    }
}

fn ratio(a: usize, b: usize) -> f64 {
    if b == 0 { f64::NAN } else { a as f64 / b as f64 }
}

/// The `p`-quantile (nearest rank: the smallest sample with at least p·n samples
/// at or below it) of `xs`; NaN when empty. p = 1 is the maximum.
pub fn quantile(xs: &[f64], p: f64) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[rank - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_by_nearest_rank() {
        let xs: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(quantile(&xs, 1.0), 100.0);
        assert_eq!(quantile(&xs, 0.99), 99.0);
        assert_eq!(quantile(&xs, 0.5), 50.0);
        assert_eq!(quantile(&[3.0], 0.99), 3.0);
        assert!(quantile(&[], 0.5).is_nan());
    }

    #[test]
    fn record_counts_every_outcome() {
        let mut t = Tally::default();
        let hit = Reference::hit(2.0, 0.0);
        t.record(&hit, Some(2.0 + 2.0 * f32::EPSILON), 1.0, true); // 1 ulp at 2
        t.record(&hit, None, 1.0, false); // a false miss within the margin
        t.record(&Reference::MISS, Some(1.0), 1.0, true); // a false hit beyond it
        t.record(&Reference::MISS, None, 1.0, true);
        t.record(&Reference::TOO_CLOSE, None, 1.0, true);
        t.record(&Reference::hit(2.0, 1e-3), Some(2.0), 1.0, true); // bound too wide: t unscored
        let s = t.summary();
        assert_eq!((s.cases, s.unscored, s.ref_hits, s.false_misses, s.ref_misses, s.false_hits), (6, 1, 3, 1, 2, 1));
        assert_eq!((s.clear_false_misses, s.clear_false_hits), (0, 1));
        assert_eq!((s.t_scored, s.t_unscored, s.t_max), (1, 1, 1.0));
        assert_eq!(s.false_miss_rate(), 1.0 / 3.0);
        assert_eq!(s.point_max, 2.0 * f32::EPSILON as f64);
    }

    #[test]
    fn values_and_roots() {
        let mut t = Tally::default();
        t.record_value(1.0, 1.0);
        t.record_value(1.0, -1e-30); // wrong sign: a false miss
        t.record_value(-1.0, 0.0); // a false hit
        let s = t.summary();
        assert_eq!((s.false_misses, s.false_hits, s.ref_hits, s.ref_misses), (1, 1, 2, 1));
        let mut t = Tally::default();
        t.record_roots(Some(((1.0, 2.0), (0.0, 0.0))), Some((1.0, 2.0 + 4.0 * f32::EPSILON)));
        t.record_roots(None, Some((1.0, 1.0)));
        t.record_roots(Some(((1.0, 2.0), (0.0, 0.0))), None);
        let s = t.summary();
        assert_eq!((s.t_max, s.false_hits, s.false_misses), (2.0, 1, 1));
    }
}
