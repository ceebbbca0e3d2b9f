//! [`check_refraction`]: a user's refraction against Snell–Descartes in f64, with
//! the bounds of lancer's own `tests/optics.rs`.

use super::report::{Report, Tally};
use glam::{DVec3, Vec3};
use std::format;

/// f32 unit roundoff 2⁻²⁴.
const U: f64 = 1.0 / (1u64 << 24) as f64;

/// One refraction query: unit `incident` (along the light's travel) at a surface of
/// unit `normal` (either side), index `n1` on the incident side, `n2` beyond.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefractionCase {
    /// Unit incident direction.
    pub incident: Vec3,
    /// Unit normal, either side.
    pub normal: Vec3,
    /// Index of the incident side.
    pub n1: f32,
    /// Index of the far side.
    pub n2: f32,
}

/// Checks `refract(incident, normal, n1, n2) → Option<direction>` (`None` on total
/// internal reflection). Failures by kind, with the bounds derived in lancer's
/// `tests/optics.rs` (η = n₁/n₂):
/// - `"tir disagrees"`: TIR (or not) where the f64 sin²θ₂ is farther than 6η²u from
///   1 on the other side (severity ∞);
/// - `"invalid direction"`: a non-finite result (severity ∞);
/// - `"snell"`: |n₁ sin θ₁ − n₂ sin θ₂| > u(4n₁ + 2n₂) + n₁·(8η² + 4η + 4)u;
/// - `"not unit"`: ||t| − 1| > (8η² + 4η + 4)u;
/// - `"not coplanar"`: |(î × n̂)·t̂| > (2η + 3)u;
/// - `"wrong side"`: t leaves on the incident side by more than (2η + 4)u.
///
/// Severity: the error over its bound. Cases within 6η²u of the critical angle are
/// scored only for validity.
pub fn check_refraction<F, I>(refract: F, cases: I) -> Report
where
    F: Fn(Vec3, Vec3, f32, f32) -> Option<Vec3>,
    I: IntoIterator<Item = RefractionCase>,
{
    let mut tally = Tally::new("check_refraction");
    for c in cases {
        let got = refract(c.incident, c.normal, c.n1, c.n2);
        let detail = || format!("{c:?}: returned {got:?}");
        let (i, n) = (c.incident.as_dvec3(), c.normal.as_dvec3());
        let (n1, n2) = (c.n1 as f64, c.n2 as f64);
        let eta = n1 / n2;
        let cos = i.dot(n) / (i.length() * n.length());
        let s64 = eta * eta * (1.0 - cos * cos);
        if let Some(t) = got
            && !t.is_finite()
        {
            tally.fail("invalid direction", f64::INFINITY, None, detail);
            continue;
        }
        if (s64 - 1.0).abs() <= 6.0 * eta * eta * U {
            tally.unscored();
            continue;
        }
        let Some(t) = got else {
            if s64 > 1.0 {
                tally.pass();
            } else {
                tally.fail("tir disagrees", f64::INFINITY, None, detail);
            }
            continue;
        };
        if s64 > 1.0 {
            tally.fail("tir disagrees", f64::INFINITY, None, detail);
            continue;
        }
        let t = t.as_dvec3();
        let unit_bound = (8.0 * eta * eta + 4.0 * eta + 4.0) * U;
        let sin_to = |a: DVec3| a.cross(n).length() / (a.length() * n.length());
        let far = if cos <= 0.0 { -n } else { n } / n.length();
        let checks = [
            ("snell", (n1 * sin_to(i) - n2 * sin_to(t)).abs(), U * (4.0 * n1 + 2.0 * n2) + n1 * unit_bound),
            ("not unit", (t.length() - 1.0).abs(), unit_bound),
            ("not coplanar", i.cross(n).dot(t).abs() / (i.length() * n.length() * t.length()), U * (2.0 * eta + 3.0)),
            ("wrong side", (-t.dot(far)).max(0.0), U * (2.0 * eta + 4.0)),
        ];
        match checks.iter().find(|(_, e, b)| !(e <= b)) {
            Some(&(kind, e, b)) => tally.fail(kind, e / b, None, detail),
            None => tally.pass(),
        }
    }
    tally.finish()
}
