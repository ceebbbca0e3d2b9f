//! The ellipsoid: the sphere's stable forms in the frame where it is the unit
//! sphere.

use super::Shape;
use super::bounding_sphere::BoundingSphere;
use super::implicit::{Implicit, normal_from_gradient};
use crate::float::{acos, atan2, sqrt};
use crate::numeric::{Real, gamma};
use crate::{Aabb, Hit, Ray};
use glam::{DVec3, Vec3};

/// The ellipsoid (x/a)² + (y/b)² + (z/c)² = 1 centred at the object's origin,
/// semi-axes (a, b, c) along x, y, z; placed in a scene by a transform.
///
/// - Implicit function: F(p) = |p ⊘ axes|² − 1 (⊘: per-coordinate division by
///   the rounded reciprocals of the axes), negative inside, normals outward.
/// - Surface parameters: those of the unit sphere it maps to, p ⊘ axes:
///   u = φ/2π with φ = atan2(z/c, x/a) in [0, 2π), v = θ/π with θ the angle
///   from +y.
/// - The quick reject: the bounding sphere of radius max(a, b, c).
///
/// # Error bound
///
/// The ray is mapped to the unit sphere's frame (one rounding per coordinate,
/// as if the axes were perturbed by u relative) and solved by the sphere's
/// forms (RT Gems ch. 7: the perpendicular offset for the discriminant, the
/// q-form roots), so the sphere's bound carries over: the exact point o + t·d
/// at the returned t lies within 8u·(|o| + L) of the surface (L the largest
/// semi-axis; distance as |F|/|∇F|), measured in f64 by `tests/quadrics.rs`
/// (max 3.5), and a ray whose line dips 4u·(|o| + L) inside is never missed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipsoid {
    axes: Vec3,
    inv: Vec3,
    reject: BoundingSphere,
}

impl Ellipsoid {
    /// The ellipsoid of semi-axes `axes`; `None` unless all are positive and
    /// finite (and their reciprocals finite).
    ///
    /// ```
    /// use lancer::{Ellipsoid, Ray, Shape, glam::Vec3};
    /// let e = Ellipsoid::new(Vec3::new(2.0, 1.0, 1.0)).unwrap();
    /// let hit = e.intersect(&Ray::new(Vec3::new(-5.0, 0.0, 0.0), Vec3::X)).unwrap();
    /// assert_eq!((hit.t, hit.normal), (3.0, -Vec3::X));
    /// ```
    pub fn new(axes: Vec3) -> Option<Ellipsoid> {
        let inv = Vec3::ONE / axes;
        if !(axes.is_finite() && axes.min_element() > 0.0 && inv.is_finite()) {
            return None;
        }
        let r = axes.max_element();
        let reject = BoundingSphere { center: Vec3::ZERO, radius: r * (1.0 + 4.0 * f32::EPSILON) };
        Some(Ellipsoid { axes, inv, reject })
    }

    /// The semi-axes.
    pub fn semi_axes(&self) -> Vec3 {
        self.axes
    }

    /// The quick conservative reject: false only if the ray certainly misses the
    /// bounding sphere of radius max(a, b, c).
    pub fn may_hit(&self, ray: &Ray) -> bool {
        self.reject.may_hit_ray(ray)
    }

    /// Both roots t0 ≤ t1 of the ray's quadratic, unclipped, and the unit-frame
    /// hit points' basis: `None` for a miss.
    #[inline]
    fn solve(&self, ray: &Ray) -> Option<(f32, f32, Vec3, Vec3, f64)> {
        if !ray.is_valid() || !self.may_hit(ray) {
            return None;
        }
        // The unit frame: f = o ⊘ axes, e = d ⊘ axes, both scaled by powers of
        // two (exact) so that e is near unit length; t = τ·k with k below.
        let sd = ray.dir.abs().max_element().pow2_recip();
        let e = (ray.dir * sd) * self.inv;
        let se = e.abs().max_element().pow2_recip();
        let e = e * se;
        let f = ray.origin * self.inv;
        if !(f.is_finite() && e.is_finite()) {
            return None;
        }
        let k = sd as f64 * se as f64;
        let a = e.length_squared();
        let h = f.dot(e);
        let l = f - e * (h / a);
        let discrim = a * (1.0 - l.length_squared());
        if !(discrim >= 0.0) || !discrim.is_finite() {
            return None;
        }
        let c = f.length_squared() - 1.0;
        let q = -(h + sqrt(discrim).copysign(h));
        let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (c / q, q / a) };
        let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
        Some((t0, t1, f, e, k))
    }

    #[inline]
    fn first(&self, ray: &Ray) -> Option<(f32, Vec3)> {
        let (t0, t1, f, e, k) = self.solve(ray)?;
        for tau in [t0, t1] {
            let t = (tau as f64 * k) as f32;
            if ray.contains(t) {
                return Some((t, f + e * tau));
            }
        }
        None
    }

    /// The analytic normal at a point: the unit-sphere point it maps to,
    /// reprojected (n_u = (p ⊘ axes)/|p ⊘ axes|), divided by the axes again and
    /// normalised — the parametric form (cos φ sin θ / a, cos θ / b, sin φ sin θ / c).
    pub fn analytic_normal(&self, p: Vec3) -> Vec3 {
        let pu = p * self.inv;
        let nu = normal_from_gradient(pu).unwrap_or(Vec3::Y);
        normal_from_gradient(nu * self.inv).unwrap_or(nu)
    }
}

impl Shape for Ellipsoid {
    /// The a posteriori distance of p plus the stated band 8u·(|p| + L).
    fn spawn_error(&self, p: Vec3, _hit: &Hit) -> Option<f32> {
        let band =
            8.0 * crate::numeric::UNIT_ROUNDOFF as f64 * (p.as_dvec3().length() + self.axes.max_element() as f64);
        super::implicit_spawn_error(self, p, band)
    }

    fn bounds(&self) -> Aabb {
        // As the sphere's box: 16u of the size beyond the axes.
        let pad = self.axes * (1.0 + 16.0 * f32::EPSILON);
        Aabb { min: -pad, max: pad }
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let (t, pu) = self.first(ray)?;
        // The gradient path: ∇F = 2·(p ⊘ axes) ⊘ axes, with p ⊘ axes = pu.
        let normal = normal_from_gradient(pu * self.inv).unwrap_or(Vec3::Y);
        let nu = normal_from_gradient(pu).unwrap_or(Vec3::Y);
        let mut phi = atan2(nu.z, nu.x);
        if phi < 0.0 {
            phi += core::f32::consts::TAU;
        }
        let u = (phi / core::f32::consts::TAU).min(1.0 - f32::EPSILON / 2.0);
        let v = acos(nu.y.clamp(-1.0, 1.0)) / core::f32::consts::PI;
        Some(Hit { t, prim: 0, u, v, normal })
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.first(ray).is_some()
    }
}

impl Implicit for Ellipsoid {
    #[inline]
    fn value(&self, p: Vec3) -> f32 {
        (p * self.inv).length_squared() - 1.0
    }

    #[inline]
    fn gradient(&self, p: Vec3) -> Vec3 {
        (p * self.inv) * self.inv * 2.0
    }

    fn value_f64(&self, p: DVec3) -> f64 {
        (p * self.inv.as_dvec3()).length_squared() - 1.0
    }

    fn gradient_f64(&self, p: DVec3) -> DVec3 {
        let i = self.inv.as_dvec3();
        p * i * i * 2.0
    }

    fn value_error(&self, p: Vec3) -> f32 {
        // Three products, three squares, three sums: γ(7) of the sum of squares
        // (the reciprocals' own rounding is part of the shape's definition).
        gamma(7) * ((p * self.inv).length_squared() + 1.0)
    }
}
