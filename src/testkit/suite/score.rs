//! Scoring an engine's answers to a suite.

use super::Suite;
use crate::io::HitRecord;
use crate::reference::{Verdict, ulps};
use crate::testkit::report::percentile;
use std::format;
use std::string::String;
use std::vec::Vec;

/// An engine's score on one suite. Defect counts are `None` where the suite does
/// not measure them (leaks only on closed meshes, self-hits only in `self-hit`,
/// t errors only for the closest-hit query).
#[derive(Clone, Debug, PartialEq)]
pub struct SuiteScore {
    /// The suite.
    pub suite: &'static str,
    /// Rays in it.
    pub rays: usize,
    /// Rays the reference decides for the query scored (the rest are too close to
    /// call): for occlusion, also a ray whose closest hit is undecided but some
    /// hit is certain ([`super::Expected::occluded`]).
    pub scored: usize,
    /// Closed meshes: a certain crossing answered by a miss (closest: or by a hit
    /// beyond the crossing, by more than the f32 allowance, on another triangle).
    pub leaks: Option<u64>,
    /// A certain hit answered by a miss (open geometry).
    pub false_misses: u64,
    /// A certain miss answered by a hit.
    pub false_hits: u64,
    /// Closest query: a hit on another surface than the reference's — another
    /// triangle than the one the reference names (if it names one), farther from
    /// the reference t than the f32 allowance: before it, or (open geometry)
    /// beyond it.
    pub wrong_hits: u64,
    /// A ray starting on a face reported hitting that face (closest), or occluded
    /// where nothing is hit (occluded).
    pub self_hits: Option<u64>,
    /// t error of the hits at the reference surface (the reference's triangle, or
    /// within the f32 allowance of its t), in f32 ulps of the reference t (only
    /// where the reference bounds its t: not for hits of a patch's union).
    pub p99_ulps: Option<f64>,
    /// The largest such error.
    pub max_ulps: Option<f64>,
    /// Rays where the engine and lancer's own answer differ (hit/miss, or t beyond
    /// the allowance): informational, lancer is not the reference.
    pub lancer_disagreements: u64,
    /// The first defect, described.
    pub first_defect: Option<String>,
    /// The number ([`Suite::numbers`]) of the ray of [`first_defect`](Self::first_defect).
    pub first_defect_ray: Option<usize>,
}

impl SuiteScore {
    /// The sum of the defect counts.
    pub fn defects(&self) -> u64 {
        self.leaks.unwrap_or(0) + self.false_misses + self.false_hits + self.wrong_hits + self.self_hits.unwrap_or(0)
    }

    fn new(suite: &Suite, occluded: bool) -> SuiteScore {
        let scored = if occluded {
            suite.expected.iter().filter(|e| e.occluded() != Verdict::TooClose).count()
        } else {
            suite.scored()
        };
        SuiteScore {
            suite: suite.name,
            rays: suite.rays.len(),
            scored,
            leaks: suite.closed.then_some(0),
            false_misses: 0,
            false_hits: 0,
            wrong_hits: 0,
            self_hits: suite.expected.iter().any(|e| e.origin_prim.is_some()).then_some(0),
            p99_ulps: None,
            max_ulps: None,
            lancer_disagreements: 0,
            first_defect: None,
            first_defect_ray: None,
        }
    }

    fn defect(&mut self, what: &str, k: usize, suite: &Suite, got: impl core::fmt::Debug) {
        if self.first_defect.is_none() {
            let number = suite.numbers[k];
            self.first_defect_ray = Some(number);
            let e = &suite.expected[k];
            self.first_defect = Some(format!(
                "{what}: ray {number} {:?}: engine {got:?}, reference {:?} t {} (prim {:?})",
                suite.rays[k], e.reference.reference.verdict, e.reference.reference.t, e.reference.prim
            ));
        }
    }
}

/// Scores closest-hit answers `hits` (one per ray) against the suite's reference;
/// `lancer` is lancer's own answer for the disagreement count.
pub fn score_closest(suite: &Suite, hits: &[HitRecord], lancer: &[HitRecord]) -> SuiteScore {
    let mut s = SuiteScore::new(suite, false);
    let mut errors = Vec::new();
    for (k, (e, h)) in suite.expected.iter().zip(hits).enumerate() {
        if let Some(l) = lancer.get(k)
            && (l.is_hit() != h.is_hit()
                || (h.is_hit() && ((h.t - l.t).abs() as f64) > e.allowance.max(f64::MIN_POSITIVE)))
        {
            s.lancer_disagreements += 1;
        }
        let r = e.reference.reference;
        if r.verdict == Verdict::TooClose {
            continue;
        }
        if let Some(o) = e.origin_prim
            && h.is_hit()
            && h.prim == o
        {
            *s.self_hits.get_or_insert(0) += 1;
            s.defect("self-hit", k, suite, h);
            continue;
        }
        match (r.verdict, h.is_hit()) {
            (Verdict::Miss, false) => {}
            (Verdict::Miss, true) => {
                s.false_hits += 1;
                s.defect("false hit", k, suite, h);
            }
            (_, false) => {
                if suite.closed {
                    *s.leaks.get_or_insert(0) += 1;
                    s.defect("leak (no hit)", k, suite, h);
                } else {
                    s.false_misses += 1;
                    s.defect("false miss", k, suite, h);
                }
            }
            (_, true) => {
                let dt = h.t as f64 - r.t;
                // The reference's own triangle (a line crosses it once) within its
                // t conditioning, or any triangle within the allowance, is the
                // reference surface: the t error is measured.
                let same_prim = e.reference.prim == Some(h.prim) && dt.abs() <= e.allowance * e.conditioning;
                if same_prim || (h.t.is_finite() && dt.abs() <= e.allowance) {
                    if r.t_err.is_finite() {
                        errors.push(ulps(h.t, r.t));
                    }
                } else if !h.t.is_finite() || dt > e.allowance {
                    if suite.closed {
                        *s.leaks.get_or_insert(0) += 1;
                        s.defect("leak (hit beyond the surface)", k, suite, h);
                    } else {
                        s.wrong_hits += 1;
                        s.defect("wrong hit (beyond)", k, suite, h);
                    }
                } else {
                    s.wrong_hits += 1;
                    s.defect("wrong hit (before)", k, suite, h);
                }
            }
        }
    }
    if !errors.is_empty() {
        errors.sort_by(f64::total_cmp);
        s.p99_ulps = Some(percentile(&errors, 0.99));
        s.max_ulps = errors.last().copied();
    }
    s
}

/// Scores occlusion answers against the suite's reference ([`super::Expected::occluded`]).
pub fn score_occluded(suite: &Suite, occluded: &[bool], lancer: &[bool]) -> SuiteScore {
    let mut s = SuiteScore::new(suite, true);
    for (k, (e, &o)) in suite.expected.iter().zip(occluded).enumerate() {
        if lancer.get(k).is_some_and(|&l| l != o) {
            s.lancer_disagreements += 1;
        }
        match (e.occluded(), o) {
            (Verdict::TooClose, _) | (Verdict::Hit, true) | (Verdict::Miss, false) => {}
            (Verdict::Hit, false) => {
                if suite.closed {
                    *s.leaks.get_or_insert(0) += 1;
                    s.defect("leak (not occluded)", k, suite, o);
                } else {
                    s.false_misses += 1;
                    s.defect("false miss (not occluded)", k, suite, o);
                }
            }
            (Verdict::Miss, true) => {
                if e.origin_prim.is_some() {
                    *s.self_hits.get_or_insert(0) += 1;
                    s.defect("self-hit (occluded by nothing)", k, suite, o);
                } else {
                    s.false_hits += 1;
                    s.defect("false hit (occluded)", k, suite, o);
                }
            }
        }
    }
    s
}
