//! Hyperboloids of revolution about the y axis: one sheet and two sheets.

use super::axial::{Axial, axial_shape};
use crate::Ray;
use glam::Vec3;

/// One sheet or two.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sheets {
    /// (x² + z²)/a² − y²/c² = 1: connected, a waist of radius a at y = 0.
    One,
    /// y²/c² − (x² + z²)/a² = 1: two bowls with vertices at y = ±c.
    Two,
}

/// A hyperboloid of revolution centred at the object's origin, axis y, for
/// y_min ≤ y ≤ y_max (infinite ends allowed), with flat caps at finite ends if
/// `caps`.
///
/// - Primitive ids: 0 the surface; with caps, 1 the cap at y_min and 2 at y_max.
/// - Implicit function: F(p) = s²·(x² + z² − (a²/c²)·y² ∓ a²), minus for one
///   sheet and plus for two, s a power of two near 1/max(a, c): negative on the
///   side of the axis (inside the waist; inside each bowl), normals outward.
/// - Surface parameters: u = φ/2π, φ = atan2(z, x); on the surface
///   v = (y − y_min)/(y_max − y_min) for a finite range, else v = y; on a cap
///   v = ρ/ρ_cap.
/// - Error bound: the axial quadrics' (`src/shape/axial.rs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hyperboloid {
    a: f32,
    c: f32,
    sheets: Sheets,
    kernel: Axial,
}

impl Hyperboloid {
    /// The hyperboloid with radial semi-axis `a` and axial semi-axis `c` (both
    /// positive, finite) over [y_min, y_max]; `None` also when the range is
    /// empty or holds no surface (for two sheets, a range inside the gap
    /// −c < y < c).
    ///
    /// ```
    /// use lancer::{Hyperboloid, Ray, Shape, Sheets, glam::Vec3};
    /// let tower = Hyperboloid::new(Sheets::One, 1.0, 1.0, -2.0, 2.0, false).unwrap();
    /// let waist = tower.intersect(&Ray::new(Vec3::new(3.0, 0.0, 0.0), -Vec3::X)).unwrap();
    /// assert_eq!(waist.t, 2.0);
    /// let bowls = Hyperboloid::new(Sheets::Two, 1.0, 1.0, -3.0, 3.0, false).unwrap();
    /// let vertex = bowls.intersect(&Ray::new(Vec3::ZERO, Vec3::Y)).unwrap();
    /// assert_eq!((vertex.t, vertex.normal), (1.0, -Vec3::Y));
    /// ```
    pub fn new(sheets: Sheets, a: f32, c: f32, y_min: f32, y_max: f32, caps: bool) -> Option<Hyperboloid> {
        if !(a.is_finite() && a > 0.0 && c.is_finite() && c > 0.0) {
            return None;
        }
        let (a64, c64) = (a as f64, c as f64);
        let alpha = (a64 / c64) * (a64 / c64);
        let gamma = match sheets {
            Sheets::One => a64 * a64,
            Sheets::Two => -a64 * a64,
        };
        let kernel = Axial::new(alpha, 0.0, gamma, y_min as f64, y_max as f64, caps, a64.max(c64))?;
        Some(Hyperboloid { a, c, sheets, kernel })
    }

    /// One sheet or two.
    pub fn sheets(&self) -> Sheets {
        self.sheets
    }

    /// The semi-axes (a, c).
    pub fn semi_axes(&self) -> (f32, f32) {
        (self.a, self.c)
    }

    /// The quick conservative reject (for finite ranges).
    pub fn may_hit(&self, ray: &Ray) -> bool {
        self.kernel.may_hit(ray)
    }

    /// The analytic normal at a point of the surface, n ∝ (ρ cos φ, −(a²/c²)·y,
    /// ρ sin φ), from the surface's chart that is well conditioned there (f64):
    /// the height chart ρ = a·√(±1 + y²/c²) with φ the point's angle, except
    /// near a two-sheet vertex (ρ < a), where √(y²/c² − 1) cancels (a point
    /// 10⁻⁴ of c above the vertex gave a normal 2.5× the tolerance off): there
    /// the radius chart y = ±c·√(1 + ρ²/a²) with the point's own (x, z).
    pub fn analytic_normal(&self, p: Vec3) -> Vec3 {
        use crate::float::sqrt_f64;
        let (a, c) = (self.a as f64, self.c as f64);
        let q = p.as_dvec3();
        let k2 = (a / c) * (a / c);
        let rho_p = sqrt_f64(q.x * q.x + q.z * q.z);
        let n = if self.sheets == Sheets::Two && rho_p < a {
            let y = c * sqrt_f64(1.0 + (rho_p / a) * (rho_p / a));
            glam::DVec3::new(q.x, -k2 * y.copysign(q.y), q.z)
        } else {
            // cos φ, sin φ of the point's angle (φ = 0 on the axis).
            let (cos, sin) = if rho_p > 0.0 { (q.x / rho_p, q.z / rho_p) } else { (1.0, 0.0) };
            let one = if self.sheets == Sheets::One { 1.0 } else { -1.0 };
            let rho = a * sqrt_f64((one + (q.y / c) * (q.y / c)).max(0.0));
            glam::DVec3::new(rho * cos, -k2 * q.y, rho * sin)
        };
        n.try_normalize().map_or(Vec3::Y, |n| n.as_vec3())
    }
}

axial_shape!(Hyperboloid);
