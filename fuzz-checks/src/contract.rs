//! The `Shape` contract (lancer's `src/shape/mod.rs`) as one panicking check, shared
//! by the `shapes`, `scene` and `rays` targets.

use lancer::glam::DVec3;
use lancer::{Hit, Ray, Shape};

/// f32 unit roundoff u = 2⁻²⁴.
pub const U: f64 = 1.0 / (1u64 << 24) as f64;

/// ‖n‖ = 1 within 4u: every normal is the last result of one normalisation (≈ 3u:
/// squared length, sqrt, reciprocal, product; an instance renormalises after its
/// inverse transpose). The same bound `tests/shape_invariants.rs` measures (2.64u).
pub const NORMAL_TOL: f64 = 4.0 * U;

/// u, v ≥ 0 and u + v ≤ 1 + 4u for triangles: the watertight test returns
/// u = e₁·(1/det), v = e₂·(1/det) with e₀, e₁, e₂ of one sign and det = e₀ + e₁ + e₂,
/// so each carries two roundings (reciprocal and product) and the sum det one per
/// term: u + v ≤ (1 + u)³·(e₁ + e₂)/(e₀ + e₁ + e₂) < 1 + 4u (the sum taken in f64).
pub const BARYCENTRIC_TOL: f64 = 4.0 * U;

/// The hit point lies in `bounds()` grown by 4u·(‖o‖ + ‖t·d‖ + the box's magnitude):
/// the tolerance `tests/shape_invariants.rs` derives and measures (1.25 units).
pub const BOX_TOL: f64 = 4.0;

/// What a check knows about the shape beyond the trait.
#[derive(Clone, Copy, Debug, Default)]
pub struct Expect {
    /// `u`, `v` are triangle barycentrics.
    pub barycentric: bool,
    /// Check that hit points lie in `bounds()` (false under arbitrary transforms,
    /// whose condition number is unbounded).
    pub in_bounds: bool,
}

/// Checks one query of `shape` with `ray`; panics with `what` and the inputs on a
/// violation. Returns the hit.
pub fn check_query(shape: &dyn Shape, ray: &Ray, expect: Expect, what: &dyn core::fmt::Debug) -> Option<Hit> {
    let hit = shape.intersect(ray);
    let occluded = shape.occluded(ray);
    assert_eq!(occluded, hit.is_some(), "occluded disagrees with intersect: {what:?} {ray:?} {hit:?}");
    let h = hit?;
    assert!(ray.is_valid(), "an invalid ray hit: {what:?} {ray:?} {h:?}");
    assert!(h.t.is_finite() && ray.contains(h.t), "t outside the open interval: {what:?} {ray:?} {h:?}");
    let len = h.normal.as_dvec3().length();
    assert!((len - 1.0).abs() <= NORMAL_TOL, "|n| = 1 {:+.2}u: {what:?} {ray:?} {h:?}", (len - 1.0) / U);
    assert!(h.prim < shape.primitive_count(), "prim {} of {}: {what:?} {ray:?}", h.prim, shape.primitive_count());
    assert!(!h.u.is_nan() && !h.v.is_nan(), "NaN surface parameters: {what:?} {ray:?} {h:?}");
    if expect.barycentric {
        let (u, v) = (h.u as f64, h.v as f64);
        assert!(
            u >= 0.0 && v >= 0.0 && u + v <= 1.0 + BARYCENTRIC_TOL,
            "barycentrics out of range: {what:?} {ray:?} {h:?}"
        );
    }
    let shading = shape.shading_normal(&h);
    let len = shading.as_dvec3().length();
    assert!((len - 1.0).abs() <= NORMAL_TOL, "shading normal {shading}: {what:?} {ray:?} {h:?}");
    if expect.in_bounds {
        let excess = box_excess(shape, ray, &h);
        assert!(
            excess <= BOX_TOL,
            "hit point outside the bounds {:?} by {excess:.2} units: {what:?} {ray:?} {h:?}",
            shape.bounds()
        );
    }
    Some(h)
}

/// How far o + t·d lies outside `bounds()` in units of u·(‖o‖ + ‖t·d‖ + box
/// magnitude), after allowing for the resolution of t (the smallest subnormal
/// times ‖d‖).
pub fn box_excess(shape: &dyn Shape, ray: &Ray, h: &Hit) -> f64 {
    let b = shape.bounds();
    let (o, td) = (ray.origin.as_dvec3(), ray.dir.as_dvec3() * h.t as f64);
    let p = o + td;
    let magnitude = o.abs().max_element() + td.abs().max_element() + b.max_abs().min(f32::MAX) as f64;
    let resolution = 1.401298464324817e-45 * ray.dir.abs().max_element() as f64;
    let outside = (b.min.as_dvec3() - p).max(p - b.max.as_dvec3()).max(DVec3::ZERO).max_element();
    if outside <= resolution {
        return 0.0;
    }
    (outside - resolution) / (U * magnitude)
}
