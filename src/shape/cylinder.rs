//! The cylinder about the y axis: infinite, or clipped to a y range, open or
//! capped.

use super::axial::{Axial, axial_shape};
use crate::Ray;
use glam::Vec3;

/// The cylinder x² + z² = r² about the object's y axis, for y_min ≤ y ≤ y_max
/// (either end may be infinite: the infinite cylinder is `Cylinder::infinite`),
/// with flat caps at finite ends if `caps`.
///
/// - Primitive ids: 0 the side; with caps, 1 the cap at y_min and 2 at y_max
///   (`primitive_count()` is 3 with caps, 1 without).
/// - Implicit function: F(p) = s²·(x² + z² − r²), s the power of two bringing
///   r near 1 (see [`Implicit`](crate::Implicit)); negative inside, normals
///   outward; the caps' normals are −y and +y.
/// - Surface parameters: u = φ/2π, φ = atan2(z, x) in [0, 2π); on the side
///   v = (y − y_min)/(y_max − y_min) for a finite range, else v = y; on a cap
///   v = ρ/r.
/// - Bounds: |x|, |z| ≤ r, y in the range (infinite in y for an infinite range:
///   the accelerators test it with every ray).
/// - Error bound: the axial quadrics' (`src/shape/axial.rs`): the exact point at
///   the returned t is within 8u·(|o − c| + size) of the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    radius: f32,
    y_min: f32,
    y_max: f32,
    kernel: Axial,
}

impl Cylinder {
    /// The cylinder of `radius` over [y_min, y_max]; `None` unless radius > 0,
    /// y_min < y_max (±∞ allowed) and everything is finite or an infinite end.
    ///
    /// ```
    /// use lancer::{Cylinder, Ray, Shape, glam::Vec3};
    /// let can = Cylinder::new(1.0, 0.0, 2.0, true).unwrap();
    /// let side = can.intersect(&Ray::new(Vec3::new(5.0, 1.0, 0.0), -Vec3::X)).unwrap();
    /// assert_eq!((side.t, side.prim, side.normal), (4.0, 0, Vec3::X));
    /// let top = can.intersect(&Ray::new(Vec3::new(0.5, 5.0, 0.0), -Vec3::Y)).unwrap();
    /// assert_eq!((top.t, top.prim, top.normal), (3.0, 2, Vec3::Y));
    /// ```
    pub fn new(radius: f32, y_min: f32, y_max: f32, caps: bool) -> Option<Cylinder> {
        if !(radius.is_finite() && radius > 0.0) {
            return None;
        }
        let r = radius as f64;
        let kernel = Axial::new(0.0, 0.0, r * r, y_min as f64, y_max as f64, caps, r)?;
        Some(Cylinder { radius, y_min, y_max, kernel })
    }

    /// The infinite cylinder of `radius` (no caps).
    pub fn infinite(radius: f32) -> Option<Cylinder> {
        Cylinder::new(radius, f32::NEG_INFINITY, f32::INFINITY, false)
    }

    /// The radius.
    pub fn radius(&self) -> f32 {
        self.radius
    }

    /// The y range.
    pub fn y_range(&self) -> (f32, f32) {
        (self.y_min, self.y_max)
    }

    /// Whether it has caps.
    pub fn has_caps(&self) -> bool {
        self.kernel.has_caps()
    }

    /// The quick conservative reject (a bounding sphere, for finite ranges):
    /// false only if the ray certainly misses.
    pub fn may_hit(&self, ray: &Ray) -> bool {
        self.kernel.may_hit(ray)
    }

    /// The analytic side normal at a point of the side: (cos φ, 0, sin φ).
    pub fn analytic_normal(&self, p: Vec3) -> Vec3 {
        let phi = crate::float::atan2(p.z, p.x);
        Vec3::new(crate::float::cos(phi), 0.0, crate::float::sin(phi))
    }
}

axial_shape!(Cylinder);
