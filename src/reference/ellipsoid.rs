//! The ellipsoid's reference: the sphere's, in the frame where the ellipsoid is
//! the unit sphere.

use super::Reference;
use super::sphere::sphere_f64;
use crate::Ray;
use glam::Vec3;

/// The reference closest hit of `ray` with the axis-aligned ellipsoid of centre
/// `center` and semi-axes `axes` (Σ ((xᵢ − cᵢ)/aᵢ)² = 1), from the f32 inputs.
///
/// The affine map x ↦ (x − c) ⊘ axes takes the ellipsoid to the unit sphere and
/// keeps t (the ray o + t·d maps to f + t·e, f = (o − c) ⊘ axes, e = d ⊘ axes).
/// In f64, f carries two roundings per component (the difference and the
/// division) and e one: one more than [`sphere`](super::sphere) assumes for
/// each, so its bounds are widened by `extra` = 2 u₆₄ (see `sphere_f64`).
/// Tangency, hence [`Verdict::TooClose`](super::Verdict::TooClose), is preserved by
/// the map.
///
/// ```
/// use lancer::reference::{Verdict, ellipsoid};
/// use lancer::{Ray, glam::Vec3};
/// let axes = Vec3::new(2.0, 1.0, 4.0);
/// let r = ellipsoid(Vec3::new(1.0, 2.0, 3.0), axes, &Ray::new(Vec3::new(1.0, 2.0, 13.0), -Vec3::Z));
/// assert_eq!((r.verdict, r.t), (Verdict::Hit, 6.0));
/// // Tangent to the x extreme: too close to call.
/// let r = ellipsoid(Vec3::ZERO, axes, &Ray::new(Vec3::new(2.0, 0.0, 9.0), -Vec3::Z));
/// assert_eq!(r.verdict, Verdict::TooClose);
/// ```
pub fn ellipsoid(center: Vec3, axes: Vec3, ray: &Ray) -> Reference {
    if !(ray.is_valid() && center.is_finite() && axes.is_finite() && axes.min_element() > 0.0) {
        return Reference::MISS;
    }
    let a = axes.as_dvec3();
    let f = (ray.origin.as_dvec3() - center.as_dvec3()) / a;
    let e = ray.dir.as_dvec3() / a;
    sphere_f64(f, e, 1.0, 2.0, ray.t_min as f64, ray.t_max as f64)
}

#[cfg(test)]
mod tests {
    use super::super::{Verdict, sphere};
    use super::*;

    #[test]
    fn a_round_ellipsoid_is_the_sphere_and_a_stretched_one_keeps_t() {
        let c = Vec3::new(0.5, -1.0, 2.0);
        let ray = Ray::new(Vec3::new(3.0, 1.0, 10.0), Vec3::new(-0.3, -0.2, -1.0));
        let (e, s) = (ellipsoid(c, Vec3::splat(1.5), &ray), sphere(c, 1.5, &ray));
        assert_eq!(e.verdict, s.verdict);
        assert!((e.t - s.t).abs() <= e.t_err + s.t_err, "{e:?} {s:?}");
        // Along z through the centre: t = |o_z − c_z| − a_z exactly.
        let ray = Ray::new(c + Vec3::new(0.0, 0.0, 10.0), -Vec3::Z);
        let r = ellipsoid(c, Vec3::new(3.0, 0.5, 4.0), &ray);
        assert_eq!((r.verdict, r.t), (Verdict::Hit, 6.0));
        // Past the x semi-axis by 1e-6: a certain miss.
        let ray = Ray::new(c + Vec3::new(3.0 + 1e-6, 0.0, 10.0), -Vec3::Z);
        assert_eq!(ellipsoid(c, Vec3::new(3.0, 0.5, 4.0), &ray).verdict, Verdict::Miss);
    }
}
