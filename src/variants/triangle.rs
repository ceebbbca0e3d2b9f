//! Ray–triangle variants: Möller & Trumbore, "Fast, Minimum Storage Ray/Triangle
//! Intersection" (JGT 1997) in f32 — edges excluded, edges included, and with
//! FMA products — against the kernel's watertight test ([`WatertightRay`], Woop,
//! Benthin & Wald, JCGT 2013).
//!
//! Möller–Trumbore computes each barycentric from the triangle's own edge vectors
//! (u = (s·p)/det with p = d × e₂, s = o − v₀), so the two triangles sharing an
//! edge round that edge's test differently: a ray through the edge can fail both
//! (a *leak*), whatever the edge rule. The watertight test evaluates the shared
//! edge's function from the same sheared coordinates in both triangles (exactly
//! opposite values), so it cannot.
//!
//! The original's fixed `|det| < ε = 10⁻⁶` rejection is left out: det scales with
//! |d|·L², so a fixed ε would reject every triangle below L ≈ 10⁻³ and is no part
//! of the accuracy being compared; here only det = 0 (or non-finite) rejects.

use crate::float::mul_add;
use crate::numeric::difference_of_products;
use crate::{Ray, WatertightRay};
use glam::Vec3;

/// Whether points on an edge (a barycentric exactly 0) count as inside.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EdgeRule {
    /// u > 0, v > 0, u + v < 1.
    Exclusive,
    /// u ≥ 0, v ≥ 0, u + v ≤ 1 (the original paper's).
    Inclusive,
}

/// The triangle variants, weakest first, the kernel's last.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TriangleVariant {
    /// Möller–Trumbore in f32, edges excluded.
    MtExclusive,
    /// Möller–Trumbore in f32, edges included.
    MtInclusive,
    /// Möller–Trumbore, edges included, cross products by Kahan's difference of
    /// products and dot products as FMA chains.
    MtFma,
    /// The kernel's watertight test ([`WatertightRay`]), including its per-ray
    /// set-up.
    Watertight,
}

impl TriangleVariant {
    /// Every variant, the kernel's last.
    pub const ALL: [TriangleVariant; 4] = [
        TriangleVariant::MtExclusive,
        TriangleVariant::MtInclusive,
        TriangleVariant::MtFma,
        TriangleVariant::Watertight,
    ];

    /// A short stable name.
    pub fn name(self) -> &'static str {
        match self {
            TriangleVariant::MtExclusive => "mt-exclusive",
            TriangleVariant::MtInclusive => "mt-inclusive",
            TriangleVariant::MtFma => "mt-fma",
            TriangleVariant::Watertight => "watertight",
        }
    }

    /// The hit `(t, u, v)` in the ray's open interval (barycentrics of v1 and v2),
    /// both faces.
    ///
    /// ```
    /// use lancer::variants::TriangleVariant;
    /// use lancer::{Ray, glam::Vec3};
    /// let ray = Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z);
    /// for v in TriangleVariant::ALL {
    ///     assert_eq!(v.intersect(Vec3::ZERO, Vec3::X, Vec3::Y, &ray), Some((1.0, 0.25, 0.25)), "{}", v.name());
    /// }
    /// ```
    #[inline]
    pub fn intersect(self, v0: Vec3, v1: Vec3, v2: Vec3, ray: &Ray) -> Option<(f32, f32, f32)> {
        match self {
            TriangleVariant::MtExclusive => moller_trumbore(v0, v1, v2, ray, EdgeRule::Exclusive),
            TriangleVariant::MtInclusive => moller_trumbore(v0, v1, v2, ray, EdgeRule::Inclusive),
            TriangleVariant::MtFma => moller_trumbore_fma(v0, v1, v2, ray),
            TriangleVariant::Watertight => WatertightRay::new(ray)?.intersect(v0, v1, v2),
        }
    }
}

#[inline(always)]
fn inside(u: f32, v: f32, rule: EdgeRule) -> bool {
    match rule {
        EdgeRule::Exclusive => u > 0.0 && v > 0.0 && u + v < 1.0,
        EdgeRule::Inclusive => u >= 0.0 && v >= 0.0 && u + v <= 1.0,
    }
}

/// Möller–Trumbore in plain f32.
#[inline]
pub fn moller_trumbore(v0: Vec3, v1: Vec3, v2: Vec3, ray: &Ray, rule: EdgeRule) -> Option<(f32, f32, f32)> {
    if !ray.is_valid() {
        return None;
    }
    let (e1, e2) = (v1 - v0, v2 - v0);
    let p = ray.dir.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv_det = 1.0 / det;
    let s = ray.origin - v0;
    let u = s.dot(p) * inv_det;
    let q = s.cross(e1);
    let v = ray.dir.dot(q) * inv_det;
    if !inside(u, v, rule) {
        return None;
    }
    let t = e2.dot(q) * inv_det;
    ray.contains(t).then_some((t, u, v))
}

/// a × b with each component by Kahan's difference of products (≤ 1.5 ulp each).
#[inline(always)]
fn cross_fma(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(
        difference_of_products(a.y, b.z, a.z, b.y),
        difference_of_products(a.z, b.x, a.x, b.z),
        difference_of_products(a.x, b.y, a.y, b.x),
    )
}

/// a · b as a chain of two FMAs after one product.
#[inline(always)]
fn dot_fma(a: Vec3, b: Vec3) -> f32 {
    mul_add(a.x, b.x, mul_add(a.y, b.y, a.z * b.z))
}

/// Möller–Trumbore with edges included and FMA products: more accurate
/// barycentrics, still not watertight (each triangle rounds its own edges).
#[inline]
pub fn moller_trumbore_fma(v0: Vec3, v1: Vec3, v2: Vec3, ray: &Ray) -> Option<(f32, f32, f32)> {
    if !ray.is_valid() {
        return None;
    }
    let (e1, e2) = (v1 - v0, v2 - v0);
    let p = cross_fma(ray.dir, e2);
    let det = dot_fma(e1, p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv_det = 1.0 / det;
    let s = ray.origin - v0;
    let u = dot_fma(s, p) * inv_det;
    let q = cross_fma(s, e1);
    let v = dot_fma(ray.dir, q) * inv_det;
    if !inside(u, v, EdgeRule::Inclusive) {
        return None;
    }
    let t = dot_fma(e2, q) * inv_det;
    ray.contains(t).then_some((t, u, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edge_rules_differ_exactly_on_the_edge() {
        // Through the midpoint of edge v1–v2 (u = v = 0.5, exact in every form).
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let ray = Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z);
        assert_eq!(moller_trumbore(a, b, c, &ray, EdgeRule::Exclusive), None);
        assert_eq!(moller_trumbore(a, b, c, &ray, EdgeRule::Inclusive), Some((1.0, 0.5, 0.5)));
        assert_eq!(moller_trumbore_fma(a, b, c, &ray), Some((1.0, 0.5, 0.5)));
    }

    #[test]
    fn degenerate_and_invalid_input_misses() {
        let ray = Ray::new(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z);
        for v in TriangleVariant::ALL {
            // Zero area; a ray in the triangle's plane; NaN direction.
            assert_eq!(v.intersect(Vec3::ZERO, Vec3::X, Vec3::X * 2.0, &ray), None, "{}", v.name());
            assert_eq!(v.intersect(Vec3::ZERO, Vec3::X, Vec3::Y, &Ray::new(Vec3::new(-1.0, 0.2, 0.0), Vec3::X)), None);
            assert_eq!(v.intersect(Vec3::ZERO, Vec3::X, Vec3::Y, &Ray { dir: Vec3::NAN, ..ray }), None);
        }
    }
}
