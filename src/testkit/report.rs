//! What every checker returns: how many cases it ran, how many it could score,
//! how many failed (by kind), the t error distribution where it measures one, and
//! the worst failing case, with enough detail to reproduce it.

use crate::Ray;
use std::fmt;
use std::string::String;
use std::vec::Vec;

/// One failing case: the worst a checker saw.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    /// The kind of failure (`"leak"`, `"false miss"`, `"t error"`, ...).
    pub kind: &'static str,
    /// How bad it is, in the checker's own unit (documented with each checker):
    /// larger is worse, `+∞` for an answer that is wrong whatever the tolerance.
    pub severity: f64,
    /// The ray of the case, if the case has one.
    pub ray: Option<Ray>,
    /// The inputs and both answers, for a reproduction.
    pub detail: String,
}

/// The outcome of a checker.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// The checker's name.
    pub check: &'static str,
    /// Cases run.
    pub cases: u64,
    /// Cases the reference could decide (the rest are too close to call, or inside
    /// the band where no f32 routine can be held to an answer): only these count.
    pub scored: u64,
    /// Failing cases, all kinds.
    pub failures: u64,
    /// Failing cases by kind, in the order the kinds first appeared.
    pub by_kind: Vec<(&'static str, u64)>,
    /// The 99th percentile of the t error in f32 ulps of the reference t, over the
    /// hits whose t the reference bounds (`None` if the checker measures none).
    pub p99_ulps: Option<f64>,
    /// The largest such t error.
    pub max_ulps: Option<f64>,
    /// The worst failure: the largest severity, the first one on ties.
    pub worst: Option<Failure>,
}

impl Report {
    /// Whether no scored case failed.
    pub fn passed(&self) -> bool {
        self.failures == 0
    }

    /// How many failures of `kind`.
    pub fn count(&self, kind: &str) -> u64 {
        self.by_kind.iter().find(|(k, _)| *k == kind).map_or(0, |&(_, n)| n)
    }

    /// Panics with the whole report unless it passed: the one-line assertion of a
    /// downstream property test.
    #[track_caller]
    pub fn assert_passed(&self) {
        assert!(self.passed(), "{self}");
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} cases, {} scored, {} unscored; {} failures",
            self.check,
            self.cases,
            self.scored,
            self.cases - self.scored,
            self.failures
        )?;
        if !self.by_kind.is_empty() {
            let kinds: Vec<String> = self.by_kind.iter().map(|(k, n)| std::format!("{k} {n}")).collect();
            write!(f, " ({})", kinds.join(", "))?;
        }
        if let (Some(p99), Some(max)) = (self.p99_ulps, self.max_ulps) {
            write!(f, "; t error p99 {p99:.3} ulps, max {max:.3} ulps")?;
        }
        if let Some(w) = &self.worst {
            write!(f, "; worst: {} (severity {:.3e}): {}", w.kind, w.severity, w.detail)?;
            if let Some(r) = &w.ray {
                write!(f, "; ray {r:?}")?;
            }
        }
        Ok(())
    }
}

/// Accumulates a [`Report`].
#[derive(Clone, Debug)]
pub(crate) struct Tally {
    report: Report,
    ulps: Vec<f64>,
}

impl Tally {
    pub(crate) fn new(check: &'static str) -> Tally {
        Tally {
            report: Report {
                check,
                cases: 0,
                scored: 0,
                failures: 0,
                by_kind: Vec::new(),
                p99_ulps: None,
                max_ulps: None,
                worst: None,
            },
            ulps: Vec::new(),
        }
    }

    /// A case the reference could not decide.
    pub(crate) fn unscored(&mut self) {
        self.report.cases += 1;
    }

    /// A scored case that passed.
    pub(crate) fn pass(&mut self) {
        self.report.cases += 1;
        self.report.scored += 1;
    }

    /// A scored case that failed.
    pub(crate) fn fail(
        &mut self,
        kind: &'static str,
        severity: f64,
        ray: Option<Ray>,
        detail: impl FnOnce() -> String,
    ) {
        self.report.cases += 1;
        self.report.scored += 1;
        self.report.failures += 1;
        match self.report.by_kind.iter_mut().find(|(k, _)| *k == kind) {
            Some((_, n)) => *n += 1,
            None => self.report.by_kind.push((kind, 1)),
        }
        let severity = if severity.is_nan() { f64::INFINITY } else { severity };
        if self.report.worst.as_ref().is_none_or(|w| severity > w.severity) {
            self.report.worst = Some(Failure { kind, severity, ray, detail: detail() });
        }
    }

    /// Records a t error (ulps) of a scored hit.
    pub(crate) fn ulps(&mut self, e: f64) {
        self.ulps.push(e);
    }

    pub(crate) fn finish(mut self) -> Report {
        if !self.ulps.is_empty() {
            self.ulps.sort_by(f64::total_cmp);
            self.report.p99_ulps = Some(percentile(&self.ulps, 0.99));
            self.report.max_ulps = self.ulps.last().copied();
        }
        self.report
    }
}

/// The `q` quantile of ascending `sorted` (nearest rank: the smallest value with at
/// least a fraction `q` of the values at or below it).
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = (q * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::string::ToString;

    #[test]
    fn the_worst_is_the_most_severe_and_counts_by_kind() {
        let mut t = Tally::new("demo");
        t.pass();
        t.unscored();
        t.fail("t error", 2.0, None, || "a".into());
        t.fail("leak", f64::INFINITY, None, || "b".into());
        t.fail("t error", 3.0, None, || "c".into());
        t.ulps(1.0);
        t.ulps(0.5);
        let r = t.finish();
        assert_eq!((r.cases, r.scored, r.failures), (5, 4, 3));
        assert_eq!(r.count("t error"), 2);
        assert_eq!(r.worst.as_ref().unwrap().detail, "b");
        assert_eq!((r.p99_ulps, r.max_ulps), (Some(1.0), Some(1.0)));
        assert!(!r.passed());
        assert!(r.to_string().contains("worst: leak"), "{r}");
    }

    #[test]
    fn nearest_rank_percentile() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(percentile(&v, 0.99), 99.0);
        assert_eq!(percentile(&v, 1.0), 100.0);
        assert_eq!(percentile(&[7.0], 0.99), 7.0);
    }
}
