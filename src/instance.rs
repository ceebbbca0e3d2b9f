//! An instance: any shape placed in the world by a transform.

use crate::{Aabb, Hit, Ray, Shape, Transform};
use glam::Vec3;

/// Direction magnitudes outside [2⁻⁶⁰, 2⁶⁰] are rescaled before the transform.
const EXTREME_LOW: f32 = 8.673617e-19;
const EXTREME_HIGH: f32 = 1.1529215e18;

/// A shape modelled in its own frame and placed by `transform` (object → world).
///
/// Intersection takes the ray into object space by the inverse transform without
/// renormalising its direction, so the hit's `t` needs no conversion; the normal
/// returns by the inverse transpose. Shading (the caller's) stays in world space.
///
/// ```
/// use lancer::{Instance, Ray, Shape, Sphere, Transform, glam::Vec3};
/// // A unit sphere stretched into an ellipsoid with semi-axes (2, 1, 1) at x = 10.
/// let t = Transform::scale(Vec3::new(2.0, 1.0, 1.0)).unwrap()
///     .then(&Transform::translate(Vec3::new(10.0, 0.0, 0.0)).unwrap()).unwrap();
/// let e = Instance::new(Sphere::new(Vec3::ZERO, 1.0).unwrap(), t);
/// let hit = e.intersect(&Ray::new(Vec3::ZERO, Vec3::X)).unwrap();
/// assert!((hit.t - 8.0).abs() < 1e-5);
/// assert!((hit.normal - -Vec3::X).length() < 1e-6);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Instance<S> {
    shape: S,
    transform: Transform,
    bounds: Aabb,
}

impl<S: Shape> Instance<S> {
    /// Places `shape` by `transform`.
    pub fn new(shape: S, transform: Transform) -> Instance<S> {
        let b = shape.bounds();
        let bounds = if b.is_finite() {
            b.transformed(transform.matrix())
        } else if b.is_empty() {
            Aabb::EMPTY
        } else {
            Aabb::INFINITE
        };
        Instance { shape, transform, bounds }
    }

    /// The shape in its own frame.
    pub fn shape(&self) -> &S {
        &self.shape
    }

    /// The object → world transform.
    pub fn transform(&self) -> &Transform {
        &self.transform
    }

    /// The object-space ray and the factor to multiply its hits' t by (1 unless
    /// the direction is extreme). A direction below 2⁻⁶⁰ or above 2⁶⁰ in
    /// magnitude is first multiplied by the power of two s that brings it near 1
    /// (its interval divided by s, so a hit at t' means t = s·t'): transformed as
    /// it is, a subnormal direction keeps only a few bits through the matrix
    /// product. Powers of two are exact, so no t changes otherwise.
    #[inline]
    fn local_ray(&self, ray: &Ray) -> (Ray, f32) {
        let m = ray.dir.abs().max_element();
        if (EXTREME_LOW..=EXTREME_HIGH).contains(&m) || !m.is_finite() {
            return (self.transform.ray_to_object(ray), 1.0);
        }
        let s = crate::numeric::Real::pow2_recip(m);
        let inv_s = 1.0 / s;
        let scaled = Ray { origin: ray.origin, t_min: ray.t_min * inv_s, dir: ray.dir * s, t_max: ray.t_max * inv_s };
        (self.transform.ray_to_object(&scaled), s)
    }

    /// An object-space hit brought to world space: only the normal changes.
    #[inline]
    fn to_world(&self, mut hit: Hit) -> Hit {
        hit.normal = self.transform.normal(hit.normal);
        hit
    }
}

impl<S: Shape> Shape for Instance<S> {
    fn bounds(&self) -> Aabb {
        self.bounds
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let (local, s) = self.local_ray(ray);
        let mut h = self.shape.intersect(&local)?;
        h.t *= s;
        // Only a rescaled ray can round out of its interval here (t' near the
        // ends of the f32 range).
        ray.contains(h.t).then(|| self.to_world(h))
    }

    fn occluded(&self, ray: &Ray) -> bool {
        match self.local_ray(ray) {
            (local, 1.0) => self.shape.occluded(&local),
            // Rescaled: the same interval check as `intersect`.
            _ => self.intersect(ray).is_some(),
        }
    }

    /// The object's bound at the object-space image of p, brought back by
    /// ‖L‖ (Frobenius norm, ≥ the largest stretch; L the linear part), plus
    /// the roundings of the maps, widened by 8κu for the inverse's own
    /// rounding (κ = ‖L‖·‖L⁻¹‖).
    ///
    /// p goes to the object frame in f64 ([`Transform::point_to_object_f64`])
    /// and is rounded once there, so the object sees p's own distance from the
    /// surface (the world rounding of the hit point, ~u·|p|, over the map),
    /// not the f32 map's cancellation (~u·‖L⁻¹‖·|p|: for a shape far from the
    /// world origin, many times its small features). The mapping terms: that
    /// rounding of po (measured), the spawned ray's origin mapped the same way
    /// by `intersect` (u·|o′|, o′ ≈ po, doubled for the offset), and the f64
    /// sums (γ₆₄(4) of the terms).
    fn spawn_error(&self, p: Vec3, hit: &Hit) -> Option<f32> {
        let inv = self.transform.inverse_matrix();
        let fwd = self.transform.matrix();
        let frob = |m: &glam::Mat3A| {
            (m.x_axis.length_squared() + m.y_axis.length_squared() + m.z_axis.length_squared()) as f64
        };
        let (n_inv, n_fwd) = (crate::float::sqrt_f64(frob(&inv.matrix3)), crate::float::sqrt_f64(frob(&fwd.matrix3)));
        let po64 = self.transform.point_to_object_f64(p);
        let po = po64.as_vec3();
        let u = crate::numeric::UNIT_ROUNDOFF as f64;
        let u64 = f64::EPSILON / 2.0;
        let terms = n_inv * p.as_dvec3().length() + Vec3::from(inv.translation).as_dvec3().length();
        let e_map = (po64 - po.as_dvec3()).length() + 2.0 * u * po.as_dvec3().length() + 8.0 * u64 * terms;
        let e_obj = self.shape.spawn_error(po, hit)? as f64;
        let kappa = n_inv * n_fwd;
        crate::shape::bound_f32(n_fwd * (e_obj + e_map) * (1.0 + 8.0 * kappa * u))
    }

    fn shading_normal(&self, hit: &Hit) -> Vec3 {
        let mut local = *hit;
        local.normal = self.transform.normal_to_object(hit.normal);
        self.transform.normal(self.shape.shading_normal(&local))
    }

    fn primitive_count(&self) -> u32 {
        self.shape.primitive_count()
    }
}
