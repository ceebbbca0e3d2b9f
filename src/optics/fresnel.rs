//! Fresnel reflectance of a smooth dielectric interface.

use super::refract::sin2_transmitted;
use crate::float::{powf, sqrt};

/// The exact unpolarised Fresnel reflectance (the mean of the s and p terms) for
/// light arriving at `cos_i` (either sign) from index `n1` into `n2`: 1 on total
/// internal reflection, by the same predicate as [`refract`](super::refract).
///
/// R_s = ((n₁cosθ₁ − n₂cosθ₂)/(n₁cosθ₁ + n₂cosθ₂))², R_p likewise with the cosines
/// exchanged (Born & Wolf §1.5.2).
///
/// ```
/// use lancer::optics::fresnel_dielectric;
/// // Normal incidence on glass: ((1.5 − 1)/(1.5 + 1))² = 0.04.
/// assert!((fresnel_dielectric(1.0, 1.0, 1.5) - 0.04).abs() < 1e-6);
/// ```
#[inline]
pub fn fresnel_dielectric(cos_i: f32, n1: f32, n2: f32) -> f32 {
    if !valid_indices(n1, n2) {
        return 1.0;
    }
    let cos_i = cos_i.abs().min(1.0);
    let sin2_t = sin2_transmitted(cos_i, n1, n2);
    if sin2_t > 1.0 {
        return 1.0;
    }
    let cos_t = sqrt(1.0 - sin2_t);
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
    let r = 0.5 * (rs * rs + rp * rp);
    if r.is_nan() { 1.0 } else { r.min(1.0) }
}

/// Positive finite indices: for any others [`refract`](super::refract) gives no
/// transmitted ray, so both reflectances are 1 (all light reflected), never a
/// value that would send energy into a ray that does not exist. (Found by the
/// `optics` fuzz target: negative indices with n₁ < n₂ made the TIR predicate
/// true while Schlick's form, which only tests it for n₁ > n₂, returned < 1.)
#[inline]
fn valid_indices(n1: f32, n2: f32) -> bool {
    n1 > 0.0 && n2 > 0.0 && n1.is_finite() && n2.is_finite()
}

/// Schlick's approximation R₀ + (1 − R₀)(1 − cos θ)⁵, R₀ = ((n₁−n₂)/(n₁+n₂))².
///
/// θ is the *larger* of the two angles: the transmitted one when leaving a denser
/// medium (n₁ > n₂), without which Schlick's form is badly wrong near TIR. Returns 1
/// on total internal reflection, by the same predicate as the exact form.
#[inline]
pub fn fresnel_schlick(cos_i: f32, n1: f32, n2: f32) -> f32 {
    if !valid_indices(n1, n2) {
        return 1.0;
    }
    let cos_i = cos_i.abs().min(1.0);
    let r0 = (n1 - n2) / (n1 + n2);
    let r0 = r0 * r0;
    let cos = if n1 > n2 {
        let sin2_t = sin2_transmitted(cos_i, n1, n2);
        if sin2_t > 1.0 {
            return 1.0;
        }
        sqrt(1.0 - sin2_t)
    } else {
        cos_i
    };
    let r = r0 + (1.0 - r0) * powf(1.0 - cos, 5.0);
    if r.is_nan() { 1.0 } else { r.min(1.0) }
}
