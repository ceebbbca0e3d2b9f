//! The cone about the y axis, apex at the origin.

use super::axial::{Axial, axial_shape};
use crate::Ray;
use glam::Vec3;

/// The cone x² + z² = (y·tan α)² with its apex at the object's origin and its
/// axis along y, for y_min ≤ y ≤ y_max: both nappes when the range spans 0
/// (infinite by default), one nappe for a range on one side, with flat caps at
/// finite ends if `caps` (a cap of zero radius, at the apex, is never hit).
///
/// - Primitive ids: 0 the side; with caps, 1 the cap at y_min and 2 at y_max.
/// - Implicit function: F(p) = s²·(x² + z² − tan²α·y²), s a power of two near
///   1/size; negative inside the cone, normals outward (∓y on the caps). At the
///   apex the gradient vanishes: a hit there gets the normal −dir.
/// - Surface parameters: u = φ/2π, φ = atan2(z, x); on the side
///   v = (y − y_min)/(y_max − y_min) for a finite range, else v = y; on a cap
///   v = ρ/ρ_cap.
/// - Error bound: the axial quadrics' (`src/shape/axial.rs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    tan_half_angle: f32,
    y_min: f32,
    y_max: f32,
    kernel: Axial,
}

impl Cone {
    /// The cone of half-angle `degrees` (0 < α < 90) over [y_min, y_max].
    ///
    /// ```
    /// use lancer::{Cone, Ray, Shape, glam::Vec3};
    /// // Apex at the origin, opening up to radius 1 at y = 1, capped.
    /// let cone = Cone::new(45.0, 0.0, 1.0, true).unwrap();
    /// let hit = cone.intersect(&Ray::new(Vec3::new(2.0, 0.5, 0.0), -Vec3::X)).unwrap();
    /// assert!((hit.t - 1.5).abs() < 1e-6);
    /// let n = std::f32::consts::FRAC_1_SQRT_2;
    /// assert!((hit.normal - Vec3::new(n, -n, 0.0)).length() < 1e-6);
    /// ```
    pub fn new(degrees: f32, y_min: f32, y_max: f32, caps: bool) -> Option<Cone> {
        if !(degrees > 0.0 && degrees < 90.0) {
            return None;
        }
        let k = crate::float::tan_f64((degrees as f64).to_radians());
        Cone::with_slope(k as f32, y_min, y_max, caps)
    }

    /// The cone with tan α = `slope` (radius per unit of height).
    pub fn with_slope(slope: f32, y_min: f32, y_max: f32, caps: bool) -> Option<Cone> {
        if !(slope.is_finite() && slope > 0.0) {
            return None;
        }
        let k = slope as f64;
        let ends = (y_min as f64).abs().max((y_max as f64).abs());
        let size = if ends.is_finite() { ends * k.max(1.0) } else { 1.0 };
        let kernel = Axial::new(k * k, 0.0, 0.0, y_min as f64, y_max as f64, caps, size.max(f64::MIN_POSITIVE))?;
        Some(Cone { tan_half_angle: slope, y_min, y_max, kernel })
    }

    /// tan α.
    pub fn slope(&self) -> f32 {
        self.tan_half_angle
    }

    /// The y range.
    pub fn y_range(&self) -> (f32, f32) {
        (self.y_min, self.y_max)
    }

    /// The quick conservative reject (for finite ranges).
    pub fn may_hit(&self, ray: &Ray) -> bool {
        self.kernel.may_hit(ray)
    }

    /// The analytic side normal at a point of the side (off the apex):
    /// (cos φ, −tan α·sign y, sin φ)/√(1 + tan²α).
    pub fn analytic_normal(&self, p: Vec3) -> Vec3 {
        let phi = crate::float::atan2(p.z, p.x);
        let k = self.tan_half_angle;
        let inv = 1.0 / crate::float::sqrt(1.0 + k * k);
        Vec3::new(crate::float::cos(phi) * inv, -k.copysign(p.y) * inv, crate::float::sin(phi) * inv)
    }
}

axial_shape!(Cone);
