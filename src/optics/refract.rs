//! Refraction by the Snell–Descartes law n₁ sin θ₁ = n₂ sin θ₂.

use crate::float::sqrt;
use glam::Vec3;

/// sin²θ₂ = (n₁/n₂)²·(1 − cos²θ₁): the one quantity every function here uses to
/// decide total internal reflection (TIR when it exceeds 1). `cos_i` may have
/// either sign; only its magnitude matters. NaN inputs give NaN (no TIR, no light).
#[inline]
pub fn sin2_transmitted(cos_i: f32, n1: f32, n2: f32) -> f32 {
    let eta = n1 / n2;
    let sin2_i = 1.0 - cos_i * cos_i;
    // Clamp |cos_i| slightly above 1 to sin²θ₁ = 0, but let NaN through: `max(0.0)`
    // would turn a NaN cosine into normal incidence.
    eta * eta * if sin2_i < 0.0 { 0.0 } else { sin2_i }
}

/// Whether light arriving at `cos_i` is totally reflected (needs n₁ > n₂).
#[inline]
pub fn total_internal_reflection(cos_i: f32, n1: f32, n2: f32) -> bool {
    sin2_transmitted(cos_i, n1, n2) > 1.0
}

/// The refracted direction of unit `incident` through a surface of unit `normal`
/// (either side), from index `n1` into `n2`; `None` on total internal reflection,
/// for non-positive or non-finite indices, and for non-finite directions (never a
/// NaN or infinite result).
///
/// t = η·(i + cos θ₁·n) − cos θ₂·n with η = n₁/n₂ and n facing the incident
/// side (pbrt-v4 §9.3, its terms regrouped). The result is unit and coplanar
/// with `incident` and `normal`.
///
/// ```
/// use lancer::{optics::refract, glam::Vec3};
/// // Normal incidence goes straight through.
/// let t = refract(-Vec3::Y, Vec3::Y, 1.0, 1.5).unwrap();
/// assert!((t + Vec3::Y).length() < 1e-6);
/// // Grazing from glass into air: total internal reflection.
/// let grazing = Vec3::new(1.0, -0.1, 0.0).normalize();
/// assert!(refract(grazing, Vec3::Y, 1.5, 1.0).is_none());
/// ```
#[inline]
pub fn refract(incident: Vec3, normal: Vec3, n1: f32, n2: f32) -> Option<Vec3> {
    if !(n1 > 0.0 && n2 > 0.0 && n1.is_finite() && n2.is_finite()) {
        return None;
    }
    let mut cos_i = -incident.dot(normal);
    let mut n = normal;
    if cos_i < 0.0 {
        // The normal faces away from the incident side: flip it.
        cos_i = -cos_i;
        n = -n;
    }
    let sin2_t = sin2_transmitted(cos_i, n1, n2);
    if !(sin2_t <= 1.0) {
        return None;
    }
    let cos_t = sqrt(1.0 - sin2_t);
    let eta = n1 / n2;
    // η·(i + cos θ₁·n) − cos θ₂·n: the tangential part i + cos θ₁·n (of length
    // sin θ₁) formed before it is scaled by η. The textbook η·i + (η·cos θ₁ −
    // cos θ₂)·n adds two terms of size η that cancel to one of size 1 (fuzzed:
    // η = 4.9·10⁸ at normal incidence gave the zero vector).
    let t = (incident + n * cos_i) * eta - n * cos_t;
    // An infinite direction gets past the NaN checks as cos θ₁ = ∞ (sin²θ₂ = 0).
    t.is_finite().then_some(t)
}
