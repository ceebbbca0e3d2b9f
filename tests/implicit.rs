//! The `Implicit` contract (src/shape/implicit.rs) for every implicit shape —
//! ellipsoid, cylinder, cone, paraboloid, hyperboloids of one and two sheets,
//! the general quadric and the torus — as properties over random shapes of
//! size 10⁻³..10⁴ and random points of their surfaces.
//!
//! A case is a shape from its f32 parameters, a point p* of its surface
//! computed in f64 from surface parameters (angles, height), the exact
//! outward normal n* there (f64, parametric: not from any gradient), and the
//! f32 point p = round(p*). Notation: u = 2⁻²⁴; κ the largest rate at which
//! the unit-gradient field turns per unit of length at p* (its Jacobian's
//! Frobenius norm, by central differences of `Implicit::gradient_f64` in f64:
//! 1/(smallest radius of curvature) on the surface, e.g. 1/r for a torus tube,
//! 1/ρ for a cone at distance ρ from its axis).
//!
//! Asserted:
//!
//! - **∇F-normal is unit and equals the analytic normal**: `gradient_normal(p)`
//!   has length 1 within 4u (a normalisation in f32: the squared length's three
//!   products and two sums, the root, the reciprocal and the product, each
//!   u/2 on the length), and both it and the shape's analytic normal at p lie
//!   within `NORMAL_K`·u·(1 + κ·|p|) of n* (so within twice that of each other).
//!   Why: p is within u·|p| of p* (one rounding per coordinate), so every
//!   normal evaluated at p turns by ≤ κ·u·|p| from n*; the f32 gradient's own
//!   rounding is a few ulps of its terms, which are of the size of |p|·|∇F|/L
//!   near the surface: again ≤ a few u·κ·|p| (the torus's ρ − R carries
//!   4u·ρ against a gradient of size r: 4u·ρ/r ≤ 4u·κ·|p|); the analytic
//!   forms take the point's angle and height through atan2/sqrt/cos: a few u.
//!   The general quadric has no analytic normal of its own: its gradient
//!   normal is held to the parametric normal of the ellipsoid whose ten
//!   coefficients it was given.
//! - **`value_error` bounds F's rounding**: at points on and near the surface
//!   (p* moved by up to 10⁻¹ of the size, rounded to f32),
//!   |value(p) − value_f64(p)| ≤ value_error(p)·(1 + 2⁻²⁰). value_f64 evaluates
//!   the same F in f64, its own rounding bounded by the same expression with
//!   u₆₄ = 2⁻²⁹·u: the factor covers it.
//! - **the distance bound holds**: the exact distance of p from the surface
//!   (|F|/|∇F| in f64, to first order) is at most `distance_bound(p)`.

use glam::{DMat3, DVec3, Vec3};
use lancer::{Cone, Cylinder, Ellipsoid, Hyperboloid, Implicit, Paraboloid, Quadric, Sheets, Torus};
use proptest::prelude::*;
use std::f64::consts::{PI, TAU};

const U: f64 = 1.0 / (1u64 << 24) as f64;

/// The normal tolerance, in units of u·(1 + κ·|p|); measured max ratio of the
/// error to this tolerance is printed by `normals_survey` (about 0.2).
const NORMAL_K: f64 = 16.0;

/// One random surface point of one random shape.
struct Case {
    name: &'static str,
    shape: Box<dyn Implicit>,
    /// The shape's own analytic normal at an f32 point (for the general
    /// quadric: None, see the module comment).
    analytic: Option<Box<dyn Fn(Vec3) -> Vec3>>,
    /// p* and n*, exact (f64).
    point: DVec3,
    normal: DVec3,
    size: f64,
}

impl core::fmt::Debug for Case {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} of size {:e} at {:?} (n* {:?})", self.name, self.size, self.point, self.normal)
    }
}

/// The parameters a case is drawn from: kind, size exponent, two shape ratios,
/// two surface parameters in [0, 1), a sign.
type Params = (usize, f64, f64, f64, f64, f64, bool);

fn params() -> impl Strategy<Value = Params> {
    (0usize..8, -3.0f64..4.0, 0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, any::<bool>())
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

fn build((kind, exp, k1, k2, s1, s2, neg): Params) -> Case {
    let size = 10f64.powf(exp);
    let phi = TAU * s1;
    let (c, s) = (phi.cos(), phi.sin());
    let sign = if neg { -1.0 } else { 1.0 };
    // Rounded parameters, then everything exact in f64 from them.
    let r32 = |x: f64| x as f32;
    match kind {
        0 => {
            let axes = Vec3::new(r32(size), r32(size * lerp(0.2, 1.0, k1)), r32(size * lerp(0.2, 1.0, k2)));
            let e = Ellipsoid::new(axes).unwrap();
            let a = axes.as_dvec3();
            let theta = PI * s2;
            let unit = DVec3::new(theta.sin() * c, theta.cos(), theta.sin() * s);
            Case {
                name: "ellipsoid",
                shape: Box::new(e),
                analytic: Some(Box::new(move |p| e.analytic_normal(p))),
                point: unit * a,
                normal: (unit / a).normalize(),
                size,
            }
        }
        1 => {
            let r = r32(size);
            let cyl = Cylinder::new(r, -2.0 * r, 2.0 * r, false).unwrap();
            let rd = r as f64;
            let y = lerp(-2.0, 2.0, s2) * rd;
            Case {
                name: "cylinder",
                shape: Box::new(cyl),
                analytic: Some(Box::new(move |p| cyl.analytic_normal(p))),
                point: DVec3::new(rd * c, y, rd * s),
                normal: DVec3::new(c, 0.0, s),
                size,
            }
        }
        2 => {
            // tan α in [0.2, 5]; a point off the apex by at least 10⁻³ of the size.
            let k = r32(5f64.powf(lerp(-1.0, 1.0, k1))) as f64;
            let h = r32(size);
            let cone = Cone::with_slope(k as f32, -h, h, false).unwrap();
            let y = sign * h as f64 * 10f64.powf(lerp(-3.0, 0.0, s2));
            let rho = k * y.abs();
            Case {
                name: "cone",
                shape: Box::new(cone),
                analytic: Some(Box::new(move |p| cone.analytic_normal(p))),
                point: DVec3::new(rho * c, y, rho * s),
                normal: DVec3::new(c, -k * y.signum(), s).normalize(),
                size,
            }
        }
        3 => {
            // x² + z² = (r²/h)·y; a point at ρ = r·s2 (the vertex included).
            let (r, h) = (r32(size), r32(size * lerp(0.3, 3.0, k1)));
            let bowl = Paraboloid::new(r, h, false).unwrap();
            let (rd, hd) = (r as f64, h as f64);
            let rho = rd * s2;
            let y = hd * rho * rho / (rd * rd);
            Case {
                name: "paraboloid",
                shape: Box::new(bowl),
                analytic: Some(Box::new(move |p| bowl.analytic_normal(p))),
                point: DVec3::new(rho * c, y, rho * s),
                normal: DVec3::new(2.0 * rho * c, -rd * rd / hd, 2.0 * rho * s).normalize(),
                size,
            }
        }
        4 | 5 => {
            let two = kind == 5;
            let (a, cc) = (r32(size), r32(size * lerp(0.3, 3.0, k1)));
            let (ad, cd) = (a as f64, cc as f64);
            let span = 3.0 * cd;
            let hyp =
                Hyperboloid::new(if two { Sheets::Two } else { Sheets::One }, a, cc, -span as f32, span as f32, false)
                    .unwrap();
            // y over the range: one sheet anywhere in it; two sheets at |y| ≥ c.
            let y = if two { sign * cd * lerp(1.0, 3.0, s2) } else { lerp(-3.0, 3.0, s2) * cd };
            let rho = ad * (if two { y * y / (cd * cd) - 1.0 } else { 1.0 + y * y / (cd * cd) }).max(0.0).sqrt();
            // F = ρ² − (a²/c²)y² ∓ a²: ∇F ∝ (x, −(a²/c²)y, z).
            let ratio = ad * ad / (cd * cd);
            Case {
                name: if two { "hyperboloid, two sheets" } else { "hyperboloid, one sheet" },
                shape: Box::new(hyp),
                analytic: Some(Box::new(move |p| hyp.analytic_normal(p))),
                point: DVec3::new(rho * c, y, rho * s),
                normal: DVec3::new(rho * c, -ratio * y, rho * s).normalize(),
                size,
            }
        }
        6 => {
            let big = r32(size);
            let small = r32(size * lerp(0.05, 0.9, k1));
            let torus = Torus::new(big, small).unwrap();
            let (bd, sd) = (big as f64, small as f64);
            let psi = TAU * s2;
            let tube = DVec3::new(psi.cos() * c, psi.sin(), psi.cos() * s);
            Case {
                name: "torus",
                shape: Box::new(torus),
                analytic: Some(Box::new(move |p| torus.analytic_normal(p))),
                point: DVec3::new(bd * c, 0.0, bd * s) + tube * sd,
                normal: tube,
                size,
            }
        }
        _ => {
            // (p − m)ᵀ R diag(1/a²) Rᵀ (p − m) = 1 as ten coefficients, m up to
            // 10 sizes from the origin.
            let axes = DVec3::new(1.0, lerp(0.2, 1.0, k1), lerp(0.2, 1.0, k2)) * size;
            let rot = DMat3::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 7.0 * k2);
            let m = DVec3::new(k1 - 0.5, k2 - 0.5, s1 - 0.5) * 20.0 * size * (sign + 1.0) / 2.0;
            let a = rot * DMat3::from_diagonal(DVec3::ONE / (axes * axes)) * rot.transpose();
            let b = -2.0 * (a * m);
            let coeffs = [
                a.x_axis.x,
                a.y_axis.y,
                a.z_axis.z,
                2.0 * a.y_axis.x,
                2.0 * a.z_axis.x,
                2.0 * a.z_axis.y,
                b.x,
                b.y,
                b.z,
                m.dot(a * m) - 1.0,
            ];
            let q = Quadric::new(coeffs, None).unwrap();
            let theta = PI * s2;
            let unit = DVec3::new(theta.sin() * c, theta.cos(), theta.sin() * s);
            Case {
                name: "quadric (general)",
                shape: Box::new(q),
                analytic: None,
                point: m + rot * (unit * axes),
                normal: (rot * (unit / axes)).normalize(),
                size: size + m.length(),
            }
        }
    }
}

/// κ at p (see the module comment): the Frobenius norm of the Jacobian of
/// ∇F/|∇F|, by central differences of step 10⁻⁶ of the size in f64.
fn kappa(case: &Case) -> f64 {
    let n = |p: DVec3| case.shape.gradient_f64(p).normalize();
    let h = 1e-6 * case.size.min(case.point.length().max(1e-3 * case.size));
    let mut sum = 0.0;
    for e in [DVec3::X, DVec3::Y, DVec3::Z] {
        let col = (n(case.point + e * h) - n(case.point - e * h)) / (2.0 * h);
        sum += col.length_squared();
    }
    sum.sqrt()
}

/// The normal check; returns the worst error as a fraction of the tolerance.
fn check_normals(case: &Case) -> Result<f64, TestCaseError> {
    let p = case.point.as_vec3();
    let tol = NORMAL_K * U * (1.0 + kappa(case) * p.as_dvec3().length());
    let g = case.shape.gradient_normal(p);
    prop_assert!(g.is_some(), "{case:?}: no gradient normal at {p:?}");
    let g = g.unwrap().as_dvec3();
    prop_assert!((g.length() - 1.0).abs() <= 4.0 * U, "{case:?}: |∇F-normal| = {}", g.length());
    let eg = (g - case.normal).length();
    prop_assert!(eg <= tol, "{case:?}: ∇F-normal {g:?} off n* by {eg:e} > {tol:e}");
    let mut worst = eg / tol;
    if let Some(analytic) = &case.analytic {
        let a = analytic(p).as_dvec3();
        let ea = (a - case.normal).length();
        prop_assert!(ea <= tol, "{case:?}: analytic normal {a:?} off n* by {ea:e} > {tol:e}");
        let both = (g - a).length();
        prop_assert!(both <= 2.0 * tol, "{case:?}: ∇F-normal {g:?} vs analytic {a:?}: {both:e}");
        worst = worst.max(ea / tol);
    }
    Ok(worst)
}

/// The value-error and distance-bound checks at p* moved by `offset`
/// (a fraction of the size, along a direction given by two angles).
fn check_value(case: &Case, offset: f64, a: f64, b: f64) -> Result<(), TestCaseError> {
    let z = 2.0 * a - 1.0;
    let w = DVec3::new((1.0 - z * z).sqrt() * (TAU * b).cos(), z, (1.0 - z * z).sqrt() * (TAU * b).sin());
    let p = (case.point + w * offset * case.size).as_vec3();
    let (v, v64, e) = (case.shape.value(p), case.shape.value_f64(p.as_dvec3()), case.shape.value_error(p));
    prop_assert!(v.is_finite() && e.is_finite() && e >= 0.0, "{case:?}: value {v}, error {e} at {p:?}");
    let diff = (v as f64 - v64).abs();
    prop_assert!(
        diff <= e as f64 * (1.0 + 1.0 / (1u64 << 20) as f64),
        "{case:?}: |F̂ − F| = {diff:e} > value_error {e:e} at {p:?} (F̂ = {v:e}, F = {v64:e})"
    );
    // The distance bound against the f64 first-order distance, where F is
    // small enough for first order to hold (within 10⁻³ of the size).
    let g = case.shape.gradient_f64(p.as_dvec3()).length();
    let dist = v64.abs() / g;
    if dist < 1e-3 * case.size {
        let bound = case.shape.distance_bound(p) as f64;
        prop_assert!(dist <= bound, "{case:?}: distance {dist:e} > distance_bound {bound:e} at {p:?}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4_000))]

    #[test]
    fn gradient_normal_is_unit_and_equals_the_analytic_normal(p in params()) {
        let case = build(p);
        check_normals(&case)?;
    }

    #[test]
    fn value_error_bounds_the_rounding_of_f(p in params(), exp in -8.0f64..-1.0, zero in any::<bool>(), a in 0.0f64..1.0, b in 0.0f64..1.0) {
        let case = build(p);
        let offset = if zero { 0.0 } else { 10f64.powf(exp) };
        check_value(&case, offset, a, b)?;
    }
}

/// A deterministic sweep that prints the worst normal error per shape as a
/// fraction of the tolerance (how much room `NORMAL_K` leaves).
#[test]
fn normals_survey() {
    let mut worst: Vec<(&'static str, f64)> = Vec::new();
    let mut state = 0x1234_5678u64;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    for kind in 0..8 {
        let mut w = 0.0f64;
        let mut name = "";
        for _ in 0..2_000 {
            let p = (kind, lerp(-3.0, 4.0, next()), next(), next(), next(), next(), next() < 0.5);
            let case = build(p);
            name = case.name;
            w = w.max(check_normals(&case).unwrap_or_else(|e| panic!("{e}")));
        }
        worst.push((name, w));
    }
    for (name, w) in &worst {
        println!("{name}: worst normal error {w:.3} of the tolerance {NORMAL_K}u(1 + κ|p|)");
    }
}
