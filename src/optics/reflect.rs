//! Mirror reflection.

use glam::Vec3;

/// The mirror direction r = i − 2(i·n)n of `incident` about `normal` (either side).
/// Unit when both inputs are; the angle of reflection equals the angle of incidence.
///
/// ```
/// use lancer::{optics::reflect, glam::Vec3};
/// let r = reflect(Vec3::new(1.0, -1.0, 0.0).normalize(), Vec3::Y);
/// assert!((r - Vec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-6);
/// ```
#[inline]
pub fn reflect(incident: Vec3, normal: Vec3) -> Vec3 {
    incident - normal * (2.0 * incident.dot(normal))
}
