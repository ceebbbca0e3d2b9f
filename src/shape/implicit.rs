//! Implicit surfaces F(p) = 0: the value, the gradient, and the normal from the
//! gradient (the lecture's: for F(x, y, z) = 0 the normal is ∇F, normalised).
//!
//! Every implicit shape of the kernel (the quadrics, the torus) implements
//! [`Implicit`] and reports, as its hit normal, [`normal_from_gradient`] of its
//! gradient at the hit point. Conventions:
//!
//! - F < 0 inside a closed shape (and on the side of its axis for the open
//!   quadrics), so ∇F, and the normal, point **outward**: toward increasing F.
//! - Each shape's F is the textbook equation multiplied by a positive constant
//!   (a power of two that keeps the f32 arithmetic in range at any scale, stated
//!   by each shape): the zero set, the sign and the direction of ∇F are the
//!   textbook's.
//! - The f64 forms evaluate the same F from the same (f32) parameters in f64:
//!   references for tests, and for the error bounds of secondary-ray origins.

use glam::{DVec3, Vec3};

/// A surface given as the zero set of F, with its gradient.
pub trait Implicit {
    /// F(p), evaluated in f32.
    fn value(&self, p: Vec3) -> f32;

    /// ∇F(p), evaluated in f32.
    fn gradient(&self, p: Vec3) -> Vec3;

    /// F(p) in f64, from the shape's f32 parameters: a reference.
    fn value_f64(&self, p: DVec3) -> f64;

    /// ∇F(p) in f64: a reference.
    fn gradient_f64(&self, p: DVec3) -> DVec3;

    /// A bound on the rounding error of [`Implicit::value`] at `p`:
    /// |value(p) − F(p)| ≤ value_error(p), F computed exactly from the f32
    /// parameters and the f32 point.
    fn value_error(&self, p: Vec3) -> f32;

    /// The unit normal from the gradient at `p`, outward (toward increasing F);
    /// `None` where the gradient vanishes or is not finite (a cone's apex).
    #[inline]
    fn gradient_normal(&self, p: Vec3) -> Option<Vec3> {
        normal_from_gradient(self.gradient(p))
    }

    /// A bound on the distance from `p` to the surface, to first order:
    /// 2·(|F̂(p)| + value_error(p)) / |∇F̂(p)|. The factor 2 covers the rounding
    /// of ∇F̂ and the curvature of F over that distance (a relative change of the
    /// gradient below ½ across it). +∞ where the gradient vanishes.
    #[inline]
    fn distance_bound(&self, p: Vec3) -> f32 {
        let g = self.gradient(p).as_dvec3().length();
        let f = self.value(p).abs() as f64 + self.value_error(p) as f64;
        let d = 2.0 * f / g;
        if d.is_finite() { d as f32 } else { f32::INFINITY }
    }
}

/// An f64 gradient normalised in f64 (scaled by a power of two first, so that
/// no square under- or overflows) and rounded to f32: unit within about u;
/// `None` for a zero or non-finite gradient.
#[inline]
pub(crate) fn normal_from_gradient_f64(g: glam::DVec3) -> Option<Vec3> {
    let m = g.abs().max_element();
    if !(m > 0.0 && m.is_finite()) {
        return None;
    }
    let g = g * crate::numeric::Real::pow2_recip(m);
    Some((g / crate::float::sqrt_f64(g.length_squared())).as_vec3())
}

/// ∇F normalised: the unit normal of an implicit surface. Normalised in f64 when
/// the f32 squared length would be subnormal or overflow (gradients of tiny or
/// huge shapes), so the result is unit within a few ulps for every finite,
/// non-zero gradient; `None` for a zero or non-finite one.
///
/// ```
/// use lancer::normal_from_gradient;
/// use lancer::glam::Vec3;
/// assert_eq!(normal_from_gradient(Vec3::new(0.0, 3.0, 4.0)), Some(Vec3::new(0.0, 0.6, 0.8)));
/// assert!((normal_from_gradient(Vec3::splat(1e-30)).unwrap().length() - 1.0).abs() < 1e-6);
/// assert_eq!(normal_from_gradient(Vec3::ZERO), None);
/// ```
#[inline]
pub fn normal_from_gradient(g: Vec3) -> Option<Vec3> {
    let l2 = g.length_squared();
    if l2 >= f32::MIN_POSITIVE && l2.is_finite() {
        return Some(g * (1.0 / crate::float::sqrt(l2)));
    }
    if !g.is_finite() {
        return None;
    }
    g.as_dvec3().try_normalize().map(|n| n.as_vec3())
}
