//! The paraboloid of revolution about the y axis, vertex at the origin.

use super::axial::{Axial, axial_shape};
use crate::Ray;
use glam::Vec3;

/// The bowl x² + z² = (r²/h)·y, vertex at the object's origin, opening toward
/// +y, for 0 ≤ y ≤ h: radius r at its rim y = h, with a flat lid there if `cap`.
///
/// - Primitive ids: 0 the bowl; with the cap, 2 the lid (the ids of the axial
///   quadrics: 1 would be a cap at y_min, which here has zero radius and is
///   never hit; `primitive_count()` is 3 with the cap).
/// - Implicit function: F(p) = s²·(x² + z² − (r²/h)·y), s a power of two near
///   1/max(r, h); negative inside the bowl, normals outward (+y on the lid).
/// - Surface parameters: u = φ/2π, φ = atan2(z, x); on the bowl v = y/h; on
///   the lid v = ρ/r.
/// - Error bound: the axial quadrics' (`src/shape/axial.rs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Paraboloid {
    radius: f32,
    height: f32,
    kernel: Axial,
}

impl Paraboloid {
    /// The bowl of rim `radius` and depth `height` (both positive, finite).
    ///
    /// ```
    /// use lancer::{Paraboloid, Ray, Shape, glam::Vec3};
    /// let bowl = Paraboloid::new(2.0, 4.0, false).unwrap(); // y = x²
    /// let hit = bowl.intersect(&Ray::new(Vec3::new(1.0, 10.0, 0.0), -Vec3::Y)).unwrap();
    /// assert_eq!(hit.t, 9.0);
    /// ```
    pub fn new(radius: f32, height: f32, cap: bool) -> Option<Paraboloid> {
        if !(radius.is_finite() && radius > 0.0 && height.is_finite() && height > 0.0) {
            return None;
        }
        let (r, h) = (radius as f64, height as f64);
        let kernel = Axial::new(0.0, r * r / h, 0.0, 0.0, h, cap, r.max(h))?;
        Some(Paraboloid { radius, height, kernel })
    }

    /// The rim radius.
    pub fn radius(&self) -> f32 {
        self.radius
    }

    /// The depth.
    pub fn height(&self) -> f32 {
        self.height
    }

    /// The quick conservative reject (a bounding sphere).
    pub fn may_hit(&self, ray: &Ray) -> bool {
        self.kernel.may_hit(ray)
    }

    /// The analytic normal at a point of the bowl, from its height and angle
    /// only: ρ = r·√(y/h), n ∝ (2ρ cos φ, −r²/h, 2ρ sin φ).
    pub fn analytic_normal(&self, p: Vec3) -> Vec3 {
        let phi = crate::float::atan2(p.z, p.x);
        let (r, h) = (self.radius, self.height);
        let rho = r * crate::float::sqrt((p.y / h).max(0.0));
        let n = Vec3::new(2.0 * rho * crate::float::cos(phi), -r * (r / h), 2.0 * rho * crate::float::sin(phi));
        super::normal_from_gradient(n).unwrap_or(-Vec3::Y)
    }
}

axial_shape!(Paraboloid);
