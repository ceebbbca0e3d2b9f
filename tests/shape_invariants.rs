//! The `Shape` contract (src/shape/mod.rs), checked the same way for every shape:
//! Sphere, Plane, Disk, Triangle, ConvexPolygon, Polygon (both fill rules),
//! TriangleMesh (an icosphere and a soup with degenerate triangles), the
//! quadrics (Ellipsoid, Cylinder capped and infinite, Cone, Paraboloid,
//! Hyperboloid of one and two sheets, the general Quadric), the Torus, and an `Instance` of
//! each under a random transform.
//!
//! For random rays — aimed at the shape, or with NaN, ±∞, zero or subnormal
//! components, empty or inverted intervals, huge and tiny magnitudes — the answer
//! is a miss or a hit with a finite t strictly inside (t_min, t_max), a unit normal
//! and prim < primitive_count(); invalid rays miss; `occluded` agrees with
//! `intersect`; nothing panics; and the hit point lies in `bounds()` up to BOX_TOL.

use core::f64::consts::TAU;
use glam::{DVec3, Vec3};
use lancer::procedural::icosphere;
use lancer::{
    Cone, ConvexPolygon, Cylinder, Disk, Ellipsoid, FillRule, Hyperboloid, Instance, Paraboloid, Plane, Polygon,
    Quadric, Ray, Shape, Sheets, Sphere, Torus, Transform, Triangle, TriangleMesh,
};
use proptest::prelude::*;

/// f32 unit roundoff.
const U: f64 = 1.0 / (1u64 << 24) as f64;

/// ‖n‖ = 1 within 4u: every normal is the last result of one normalisation (≈ 3u:
/// squared length, sqrt, reciprocal, product; an instance renormalises after the
/// inverse transpose). Measured max 2.64u over 3.1·10⁵ hits (`contract_survey_large`).
const NORMAL_TOL: f64 = 4.0 * U;

/// The hit point o + t·d (exact, from the f32 t) lies in `bounds()` grown by
/// BOX_TOL·u·κ·(‖o‖ + ‖t·d‖ + the box's magnitude), κ = the transform's condition
/// number (1 without one). Why: t carries a few u of relative error in every
/// shape (the sphere 8u·(‖o − c‖ + r), the triangle a convex combination of its
/// vertices' depths up to a few roundings, the planar shapes one plane division),
/// i.e. a few u·‖t·d‖ along the ray plus a few u·‖o‖ from forming o − p; an
/// instance adds the rounding of the inverse transform, ≈ u·κ·(‖o‖ + ‖t·d‖); the
/// boxes themselves are padded by a few u. Measured: the farthest of 3.1·10⁵ hit
/// points lay 1.25 of these units outside its box (`contract_survey_large`).
const BOX_TOL: f64 = 4.0;

/// The smallest positive f32, 2⁻¹⁴⁹: no t is reported closer to the true one than
/// half of it.
const T_RESOLUTION: f64 = 1.401298464324817e-45;

// ---------------------------------------------------------------------------
// Shapes

/// A shape under test, with where to aim at it.
struct Subject {
    name: String,
    shape: Box<dyn Shape>,
    /// A point on or in the shape and its size, for aimed rays.
    center: DVec3,
    size: f64,
    /// Condition number of the instance transform (1 for none).
    kappa: f64,
    /// How it was made, for failure reports.
    params: String,
}

impl core::fmt::Debug for Subject {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} (center {}, size {:e}) from {}", self.name, self.center, self.size, self.params)
    }
}

/// Parameters for the shapes: a kind, a log scale (mostly moderate, sometimes
/// 10⁻²⁰..10²⁰), a position, an orientation, and shape-specific numbers.
#[derive(Clone, Debug)]
struct ShapeParams {
    kind: u8,
    scale_exp: f64,
    offset: DVec3,
    offset_exp: f64,
    normal: DVec3,
    normal_len_exp: f64,
    points: Vec<DVec3>,
    n: usize,
    jitter: Vec<f64>,
}

fn unit() -> impl Strategy<Value = DVec3> {
    (-1.0f64..1.0, 0.0..TAU).prop_map(|(z, phi)| {
        let s = (1.0 - z * z).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    })
}

fn shape_params() -> impl Strategy<Value = ShapeParams> {
    (
        0u8..KINDS,
        prop_oneof![4 => -3.0f64..3.0, 1 => -20.0f64..20.0],
        unit(),
        -1.0f64..3.0,
        unit(),
        prop_oneof![3 => Just(0.0f64), 1 => -30.0f64..30.0],
        proptest::collection::vec(unit(), 12),
        3usize..10,
        proptest::collection::vec(0.0f64..1.0, 10),
    )
        .prop_map(|(kind, scale_exp, offset, offset_exp, normal, normal_len_exp, points, n, jitter)| ShapeParams {
            kind,
            scale_exp,
            offset,
            offset_exp,
            normal,
            normal_len_exp,
            points,
            n,
            jitter,
        })
}

/// How many kinds `build` makes.
const KINDS: u8 = 19;

fn build(p: &ShapeParams) -> Subject {
    let size = 10f64.powf(p.scale_exp);
    let center = p.offset * size * 10f64.powf(p.offset_exp);
    let c = center.as_vec3();
    let size32 = size as f32;
    // An unnormalised normal of length 10^normal_len_exp: the constructors normalise.
    let normal = (p.normal * 10f64.powf(p.normal_len_exp)).as_vec3();
    let (ta, tb) = p.normal.any_orthonormal_pair();
    let in_plane = |x: f64, y: f64| (center + (ta * x + tb * y) * size).as_vec3();
    // A convex outline: sorted jittered angles on a circle; a star: radii vary.
    let outline = |star: bool| -> Vec<Vec3> {
        (0..p.n.max(4))
            .map(|i| {
                let a = (i as f64 + 0.8 * p.jitter[i]) * TAU / p.n.max(4) as f64;
                let r = if star { 0.3 + 0.7 * p.jitter[(i + 3) % 10] } else { 1.0 };
                in_plane(r * a.cos(), r * a.sin())
            })
            .collect()
    };
    let pts: Vec<Vec3> = p.points.iter().map(|q| (center + *q * size).as_vec3()).collect();
    let (name, shape): (&str, Box<dyn Shape>) = match p.kind {
        0 => ("Sphere", Box::new(Sphere::new(c, size32).unwrap_or(Sphere { center: c, radius: 1.0 }))),
        1 => ("Plane", Box::new(Plane::new(c, normal).unwrap_or_else(|| Plane::new(c, Vec3::Z).unwrap()))),
        2 => ("Disk", Box::new(Disk::new(c, normal, size32).unwrap_or_else(|| Disk::new(c, Vec3::Z, 1.0).unwrap()))),
        3 => ("Triangle", Box::new(Triangle::new(pts[0], pts[1], pts[2]))),
        4 => match ConvexPolygon::new(&outline(false)) {
            Ok(poly) => ("ConvexPolygon", Box::new(poly)),
            Err(_) => ("Triangle (polygon refused)", Box::new(Triangle::new(pts[0], pts[1], pts[2]))),
        },
        5 | 6 => {
            let rule = if p.kind == 5 { FillRule::EvenOdd } else { FillRule::NonZero };
            match Polygon::with_rule(&outline(true), rule) {
                Ok(poly) => ("Polygon", Box::new(poly)),
                Err(_) => ("Triangle (polygon refused)", Box::new(Triangle::new(pts[0], pts[1], pts[2]))),
            }
        }
        7 => ("TriangleMesh (icosphere)", Box::new(icosphere(c, size32.max(f32::MIN_POSITIVE), 1))),
        // The quadrics sit at their object origin (the instanced subjects move
        // them); the general quadric carries the offset in its coefficients.
        9..KINDS => {
            let s = size32.max(f32::MIN_POSITIVE);
            let j = |i: usize| 0.5 + p.jitter[i] as f32; // shape ratios in [0.5, 1.5)
            let quadric = || {
                let (cc, r) = (center, size);
                let coeffs =
                    [1.0, 1.0, 1.0, 0.0, 0.0, 0.0, -2.0 * cc.x, -2.0 * cc.y, -2.0 * cc.z, cc.length_squared() - r * r];
                Quadric::new(coeffs, None)
            };
            let (name, shape): (&str, Option<Box<dyn Shape>>) = match p.kind {
                9 => ("Ellipsoid", Ellipsoid::new(Vec3::new(j(0), j(1), j(2)) * s).map(|x| Box::new(x) as _)),
                10 => ("Cylinder (capped)", Cylinder::new(s, -s * j(0), s * j(1), true).map(|x| Box::new(x) as _)),
                11 => ("Cylinder (infinite)", Cylinder::infinite(s).map(|x| Box::new(x) as _)),
                12 => (
                    "Cone (capped)",
                    Cone::new(10.0 + 60.0 * p.jitter[0] as f32, 0.0, s, true).map(|x| Box::new(x) as _),
                ),
                13 => (
                    "Cone (double, infinite)",
                    Cone::with_slope(j(0), f32::NEG_INFINITY, f32::INFINITY, false).map(|x| Box::new(x) as _),
                ),
                14 => ("Paraboloid", Paraboloid::new(s * j(0), s * j(1), p.jitter[2] < 0.5).map(|x| Box::new(x) as _)),
                15 => (
                    "Hyperboloid (one sheet)",
                    Hyperboloid::new(Sheets::One, s * j(0), s * j(1), -s, s, true).map(|x| Box::new(x) as _),
                ),
                16 => (
                    "Hyperboloid (two sheets)",
                    Hyperboloid::new(Sheets::Two, s * j(0), s * j(1), -3.0 * s, 3.0 * s, false)
                        .map(|x| Box::new(x) as _),
                ),
                18 => ("Torus", Torus::new(s, s * (0.05 + 0.9 * p.jitter[0] as f32)).map(|x| Box::new(x) as _)),
                _ => {
                    // Centred at c: the only quadric subject not at the origin.
                    let q = quadric();
                    return Subject {
                        name: if q.is_some() { "Quadric (sphere)" } else { "Sphere (quadric refused)" }.to_string(),
                        shape: q
                            .map(|x| Box::new(x) as Box<dyn Shape>)
                            .unwrap_or_else(|| Box::new(Sphere::new(c, 1.0).unwrap())),
                        center,
                        size,
                        kappa: 1.0,
                        params: format!("{p:?}"),
                    };
                }
            };
            let shape = shape.unwrap_or_else(|| Box::new(Sphere::new(Vec3::ZERO, 1.0).unwrap()));
            return Subject {
                name: name.to_string(),
                shape,
                center: DVec3::ZERO,
                size,
                kappa: 1.0,
                params: format!("{p:?}"),
            };
        }
        _ => {
            // A soup: three random triangles, one collinear (vertex 8 = 0 + 2·(1 − 0)),
            // one with a repeated vertex.
            let mut positions = pts[..8].to_vec();
            positions.push(pts[0] + (pts[1] - pts[0]) * 2.0);
            let indices = vec![[0, 1, 2], [3, 4, 5], [5, 6, 7], [0, 1, 8], [2, 2, 3]];
            ("TriangleMesh (soup)", Box::new(TriangleMesh::new(positions, indices).unwrap()))
        }
    };
    Subject { name: name.to_string(), shape, center, size, kappa: 1.0, params: format!("{p:?}") }
}

/// A random affine map: rotation, non-uniform scale in [0.5, 2], translation of
/// up to 10³ sizes. Its condition number is at most 4.
fn transform() -> impl Strategy<Value = (DVec3, f64, DVec3, DVec3, f64)> {
    (unit(), 0.0f64..360.0, (0.5f64..2.0, 0.5f64..2.0, 0.5f64..2.0), unit(), -1.0f64..3.0)
        .prop_map(|(axis, deg, (x, y, z), t, t_exp)| (axis, deg, DVec3::new(x, y, z), t, t_exp))
}

fn instanced(p: &ShapeParams, (axis, deg, s, t, t_exp): (DVec3, f64, DVec3, DVec3, f64)) -> Subject {
    let inner = build(p);
    let params = format!("{p:?}, transform {:?}", (axis, deg, s, t, t_exp));
    let size = inner.size;
    let xf = Transform::scale(s.as_vec3())
        .unwrap()
        .then(&Transform::rotate(axis.as_vec3(), deg).unwrap())
        .unwrap()
        .then(&Transform::translate((t * size * 10f64.powf(t_exp)).as_vec3()).unwrap())
        .unwrap();
    let center = xf.point(inner.center.as_vec3()).as_dvec3();
    let kappa = s.max_element() / s.min_element();
    Subject {
        name: format!("Instance<{}>", inner.name),
        shape: Box::new(Instance::new(inner.shape, xf)),
        center,
        size: size * s.max_element(),
        kappa,
        params,
    }
}

fn subject() -> impl Strategy<Value = Subject> {
    prop_oneof![
        shape_params().prop_map(|p| build(&p)),
        (shape_params(), transform()).prop_map(|(p, t)| instanced(&p, t)),
    ]
}

// ---------------------------------------------------------------------------
// Rays

/// Ray parameters: aimed at center + size·(1.5·random in the ball) from
/// 10^dist_exp sizes away, direction scaled by 10^len_exp (sometimes 10^±30); then
/// possibly a field replaced by an arbitrary f32 (NaN, ±∞, subnormal, any
/// magnitude), an interval around the target, or everything arbitrary.
#[derive(Clone, Debug)]
struct RayParams {
    target: DVec3,
    w: DVec3,
    dist_exp: f64,
    len_exp: f64,
    mode: u8,
    field: usize,
    wild: [f32; 8],
    interval: (f64, f64),
}

fn ray_params() -> impl Strategy<Value = RayParams> {
    (
        (unit(), 0.0f64..1.5).prop_map(|(v, r)| v * r),
        unit(),
        -1.0f64..4.0,
        prop_oneof![6 => -3.0f64..3.0, 1 => -30.0f64..30.0],
        0u8..6,
        0usize..8,
        proptest::array::uniform8(proptest::num::f32::ANY),
        (-1.0f64..2.0, -3.0f64..1.0),
    )
        .prop_map(|(target, w, dist_exp, len_exp, mode, field, wild, interval)| RayParams {
            target,
            w,
            dist_exp,
            len_exp,
            mode,
            field,
            wild,
            interval,
        })
}

fn make_ray(s: &Subject, p: &RayParams) -> Ray {
    let target = s.center + p.target * s.size;
    let o = (target + p.w * s.size * 10f64.powf(p.dist_exp)).as_vec3();
    let lambda = 10f64.powf(p.len_exp);
    let d = ((target - o.as_dvec3()) * lambda).as_vec3();
    let mut ray = Ray::new(o, d);
    let t_hit = 1.0 / lambda;
    let mut fields = [o.x, o.y, o.z, 0.0, d.x, d.y, d.z, f32::INFINITY];
    match p.mode {
        // Aimed, over (0, ∞).
        0 | 1 => return ray,
        // An interval around the expected hit (may exclude it, may be empty).
        2 => {
            let t_min = t_hit * p.interval.0;
            ray.t_min = t_min as f32;
            ray.t_max = (t_min + t_hit * 10f64.powf(p.interval.1)) as f32;
            if p.field.is_multiple_of(2) {
                (ray.t_min, ray.t_max) = (ray.t_max, ray.t_min);
            }
            return ray;
        }
        // One field arbitrary.
        3 => fields[p.field] = p.wild[p.field],
        // A zero direction component, or all.
        4 => {
            if p.field < 3 {
                fields[4 + p.field] = 0.0;
            } else {
                fields[4..7].copy_from_slice(&[0.0; 3]);
            }
        }
        // Everything arbitrary.
        _ => fields = p.wild,
    }
    Ray::with_interval(
        Vec3::new(fields[0], fields[1], fields[2]),
        Vec3::new(fields[4], fields[5], fields[6]),
        fields[3],
        fields[7],
    )
}

// ---------------------------------------------------------------------------
// The contract

fn check(s: &Subject, ray: &Ray) -> Result<(), TestCaseError> {
    let hit = s.shape.intersect(ray);
    prop_assert_eq!(s.shape.occluded(ray), hit.is_some(), "occluded disagrees: {:?} {:?} {:?}", s, ray, hit);
    let Some(h) = hit else { return Ok(()) };
    prop_assert!(ray.is_valid(), "an invalid ray hit: {:?} {:?} {:?}", s, ray, h);
    prop_assert!(
        h.t.is_finite() && h.t > ray.t_min && h.t < ray.t_max,
        "t outside the interval: {:?} {:?} {:?}",
        s,
        ray,
        h
    );
    let len = h.normal.as_dvec3().length();
    prop_assert!((len - 1.0).abs() <= NORMAL_TOL, "|n| = 1 {:+.2}u: {:?} {:?} {:?}", (len - 1.0) / U, s, ray, h);
    prop_assert!(h.prim < s.shape.primitive_count(), "prim {} of {}: {:?}", h.prim, s.shape.primitive_count(), s);
    prop_assert!(!h.u.is_nan() && !h.v.is_nan(), "NaN surface parameters: {:?} {:?} {:?}", s, ray, h);
    let shading = s.shape.shading_normal(&h);
    prop_assert!((shading.as_dvec3().length() - 1.0).abs() <= NORMAL_TOL, "shading normal {shading}: {:?}", s);
    // The hit point in the box.
    let excess = box_excess(s, ray, &h);
    prop_assert!(
        excess <= BOX_TOL,
        "hit point outside {:?} by {excess:.1} > {BOX_TOL}: {:?} {:?} {:?}",
        s.shape.bounds(),
        s,
        ray,
        h
    );
    Ok(())
}

/// How far the hit point o + t·d lies outside `bounds()`, in units of
/// u·κ·(‖o‖ + ‖t·d‖ + the box's magnitude) (0 inside), after allowing for the
/// resolution of t itself: the smallest subnormal times ‖d‖ (a root below it, with
/// a huge direction, can only be reported as 0).
fn box_excess(s: &Subject, ray: &Ray, h: &lancer::Hit) -> f64 {
    let b = s.shape.bounds();
    let (o, td) = (ray.origin.as_dvec3(), ray.dir.as_dvec3() * h.t as f64);
    let p = o + td;
    let magnitude = o.abs().max_element() + td.abs().max_element() + b.max_abs().min(f32::MAX) as f64;
    let resolution = T_RESOLUTION * ray.dir.abs().max_element() as f64;
    let outside = (b.min.as_dvec3() - p).max(p - b.max.as_dvec3()).max(DVec3::ZERO).max_element();
    (outside - resolution).max(0.0) / (U * s.kappa * magnitude)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4_000))]

    #[test]
    fn every_shape_keeps_the_contract(s in subject(), rays in proptest::collection::vec(ray_params(), 16)) {
        for p in &rays {
            check(&s, &make_ray(&s, p))?;
        }
    }
}

/// The same check on 10⁵ subjects × 16 rays, counting violations per shape kind
/// instead of stopping at the first (a survey: which shapes fail, and how).
#[test]
#[ignore = "1.6e6 rays: run in release with --ignored --nocapture"]
fn contract_survey_large() {
    use proptest::strategy::ValueTree;
    use std::collections::BTreeMap;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut per_shape: BTreeMap<String, (u64, u64, u64)> = BTreeMap::new(); // rays, hits, violations
    let mut first = None;
    let (mut worst_excess, mut worst_normal) = (0.0f64, 0.0f64);
    for _ in 0..100_000 {
        let s = subject().new_tree(&mut runner).unwrap().current();
        let rays = proptest::collection::vec(ray_params(), 16).new_tree(&mut runner).unwrap().current();
        let kind = s.name.clone();
        for p in &rays {
            let ray = make_ray(&s, p);
            let entry = per_shape.entry(kind.clone()).or_default();
            entry.0 += 1;
            let hit = s.shape.intersect(&ray);
            entry.1 += hit.is_some() as u64;
            if let Some(h) = hit {
                worst_excess = worst_excess.max(box_excess(&s, &ray, &h));
                worst_normal = worst_normal.max((h.normal.as_dvec3().length() - 1.0).abs() / U);
            }
            if let Err(e) = check(&s, &ray) {
                entry.2 += 1;
                first.get_or_insert(e);
            }
        }
    }
    let (mut rays, mut hits, mut violations) = (0, 0, 0);
    for (kind, (r, h, v)) in &per_shape {
        println!("contract: {kind}: {r} rays, {h} hits, {v} violations");
        (rays, hits, violations) = (rays + r, hits + h, violations + v);
    }
    println!(
        "contract total: {rays} rays, {hits} hits, {violations} violations; \
         farthest hit point outside its box: {worst_excess:.2} (BOX_TOL units); largest | |n| - 1 |: {worst_normal:.2}u"
    );
    assert!(first.is_none(), "{violations} violations, the first: {}", first.unwrap());
}

// ---------------------------------------------------------------------------
// Regressions: each of these broke the contract before the fix named.

fn assert_close(got: f32, want: f64, rel: f64) {
    assert!(((got as f64 - want) / want).abs() <= rel, "{got} vs {want}");
}

/// Triangle: t was Σ eᵢ·zᵢ / det, and that sum underflows for a small triangle
/// seen along a long direction (here ≈ 10⁻⁵⁰), giving t = 0: a miss over (0, ∞),
/// a hit at the origin over (−1, 1). Now t is the barycentric average of the depths.
#[test]
fn triangle_t_does_not_underflow() {
    let tri = Triangle::new(Vec3::ZERO, Vec3::new(1e-8, 0.0, 0.0), Vec3::new(0.0, 1e-8, 0.0));
    let ray = Ray::new(Vec3::new(2.5e-9, 2.5e-9, 1e-8), Vec3::new(0.0, 0.0, -1e25));
    let hit = tri.intersect(&ray).expect("the ray goes through the triangle");
    assert_close(hit.t, 1e-33, 1e-6);
    let before = Ray::with_interval(ray.origin, ray.dir, -1.0, 1e-34);
    assert!(tri.intersect(&before).is_none(), "the hit at 1e-33 is past t_max = 1e-34");
}

/// Triangle: edge functions of ≈ −1.4·10³⁸ each sum to det = −∞; inv_det = −0 then
/// gave t = 0 (and u = v = 0), a hit at the origin over (−1, 1.6), where the plane
/// is at t = 0.5. Now a miss (det cannot be formed), never a wrong hit.
#[test]
fn triangle_with_overflowing_det_gives_no_wrong_hit() {
    let tri =
        Triangle::new(Vec3::new(-1.2e19, -1.2e19, 0.5), Vec3::new(1.2e19, -1.2e19, 0.5), Vec3::new(0.0, 1.2e19, 0.5));
    let ray = Ray::with_interval(Vec3::ZERO, Vec3::Z, -1.0, 1.6);
    if let Some(hit) = tri.intersect(&ray) {
        assert_close(hit.t, 0.5, 1e-6);
    }
}

/// Sphere: a·(r² − l²) is a product of four lengths; with r = 10⁻¹¹ and ‖d‖ =
/// 10⁻¹³ it underflowed. Now the quadratic is scaled by powers of two first.
#[test]
fn sphere_small_radius_and_short_direction() {
    let s = Sphere::new(Vec3::new(0.0, 0.0, -1e-10), 1e-11).unwrap();
    let hit = s.intersect(&Ray::new(Vec3::ZERO, Vec3::new(0.0, 0.0, -1e-13))).expect("head-on");
    assert_close(hit.t, 900.0, 1e-6);
    assert!((hit.normal - Vec3::Z).length() < 1e-6);
    // And the same scene scaled up by 10²⁵ (products near overflow).
    let s = Sphere::new(Vec3::new(0.0, 0.0, -1e15), 1e14).unwrap();
    let hit = s.intersect(&Ray::new(Vec3::ZERO, Vec3::new(0.0, 0.0, -1e12))).expect("head-on");
    assert_close(hit.t, 900.0, 1e-6);
}

/// Sphere: with r = 10⁻²¹ the squared length of o + t·d − c is subnormal and the
/// f32 normalisation gave a normal that was not unit. Now done in f64 there.
#[test]
fn sphere_tiny_radius_has_a_unit_normal() {
    let s = Sphere::new(Vec3::new(0.0, 0.0, -1e-20), 1e-21).unwrap();
    let hit = s.intersect(&Ray::new(Vec3::ZERO, -Vec3::Z)).expect("head-on");
    assert_close(hit.t, 9e-21, 1e-6);
    assert!((hit.normal.length() as f64 - 1.0).abs() <= NORMAL_TOL, "{hit:?}");
}

/// Plane and Disk normalised their normal in f32: a tiny one (squared length
/// subnormal) came out not unit, a huge one (squared length ∞) was refused.
#[test]
fn plane_and_disk_normalise_any_normal() {
    for n in [Vec3::splat(1e-22), Vec3::new(3e-30, -1e-30, 2e-30), Vec3::new(0.0, 1e30, 1e30)] {
        let plane = Plane::new(Vec3::ZERO, n).expect("a finite non-zero normal");
        assert!((plane.normal().length() as f64 - 1.0).abs() <= NORMAL_TOL, "{n} -> {}", plane.normal());
        let disk = Disk::new(Vec3::ZERO, n, 1.0).expect("a finite non-zero normal");
        let origin = (n.as_dvec3().normalize() * 2.0).as_vec3();
        let hit = disk.intersect(&Ray::new(origin, -n)).expect("head-on");
        assert!((hit.normal.length() as f64 - 1.0).abs() <= NORMAL_TOL, "{n} -> {}", hit.normal);
    }
}

/// Disk: r² overflowed for r > 1.8·10¹⁹, so every plane hit counted.
#[test]
fn huge_disk_has_an_edge() {
    let disk = Disk::new(Vec3::ZERO, Vec3::Z, 1e20).unwrap();
    assert!(disk.intersect(&Ray::new(Vec3::new(5e19, 0.0, 1.0), -Vec3::Z)).is_some());
    assert!(disk.intersect(&Ray::new(Vec3::new(2e20, 0.0, 1.0), -Vec3::Z)).is_none());
}

/// Polygons: the 2D products overflowed for coordinates beyond ~10¹⁹ (false hits
/// far outside, for `Polygon`; false misses for `ConvexPolygon`); and the Newell
/// normal of a polygon smaller than ~10⁻¹⁰ was normalised by a subnormal squared
/// length.
#[test]
fn polygons_at_extreme_scales() {
    for scale in [1e-12f32, 1e-20, 1e22] {
        let offset = Vec3::new(3.0, -2.0, 0.5) * scale;
        let square: Vec<Vec3> = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
            .iter()
            .map(|&(x, y)| offset + Vec3::new(x, y, 0.0) * scale)
            .collect();
        let shapes: [Box<dyn Shape>; 3] = [
            Box::new(ConvexPolygon::new(&square).unwrap()),
            Box::new(Polygon::new(&square).unwrap()),
            Box::new(Polygon::with_rule(&square, FillRule::NonZero).unwrap()),
        ];
        for shape in &shapes {
            let at = |x: f32, y: f32| Ray::new(offset + Vec3::new(x, y, 1.0) * scale, Vec3::new(0.0, 0.0, -scale));
            let hit = shape.intersect(&at(0.5, 0.25)).unwrap_or_else(|| panic!("scale {scale}: a miss inside"));
            assert!((hit.normal.length() as f64 - 1.0).abs() <= NORMAL_TOL, "scale {scale}: {hit:?}");
            assert!(shape.intersect(&at(1.5, 0.5)).is_none(), "scale {scale}: a hit outside");
            assert!(shape.intersect(&at(-0.5, 0.5)).is_none(), "scale {scale}: a hit outside");
        }
    }
}

/// Plane: a ray from near f32::MAX hits an unbounded plane with a finite t at a
/// point beyond the f32 range, which gave NaN surface parameters. Now a miss.
#[test]
fn plane_hit_beyond_the_f32_range_is_a_miss() {
    let plane =
        Plane::new(Vec3::new(-50.42544, -60.938873, 77.01011), Vec3::new(-0.5509189, 0.7349709, 0.39535573)).unwrap();
    let ray = Ray::new(Vec3::new(3.2438867e38, -1039.9048, -685.37006), Vec3::new(20.858284, 13.831288, 11.986529));
    match plane.intersect(&ray) {
        Some(h) => assert!(!h.u.is_nan() && !h.v.is_nan(), "{h:?}"),
        None => assert!(!plane.occluded(&ray)),
    }
}

/// Instance: a subnormal direction (≈ 10⁻⁴² toward a shape of size 10⁻²⁰) kept
/// only a few bits through the inverse transform, so the object-space ray
/// pointed elsewhere (hit points hundreds of tolerance units outside the box,
/// for an ellipsoid). Now an extreme direction is rescaled by a power of two
/// first: the hit equals that of the same ray with a normal direction.
#[test]
fn instance_with_a_subnormal_direction() {
    let xf = Transform::scale(Vec3::new(0.5, 1.8, 1.7))
        .unwrap()
        .then(&Transform::rotate(Vec3::new(-0.5, -0.4, 0.76), 80.0).unwrap())
        .unwrap();
    for shape in [
        Box::new(Instance::new(Sphere::new(Vec3::ZERO, 1e-20).unwrap(), xf)) as Box<dyn Shape>,
        Box::new(Instance::new(Ellipsoid::new(Vec3::new(1.3e-20, 1e-20, 0.7e-20)).unwrap(), xf)),
    ] {
        let origin = Vec3::new(1.6e-19, 6.8e-21, -7.6e-20);
        // Subnormal components (≈ 10⁻⁴², a few bits each); the same direction
        // scaled by 2⁷⁷ (exact) is an ordinary one.
        let dir = Vec3::new(-1.6e-19, -6.8e-21, 7.6e-20) * 2f32.powi(-77);
        assert!(dir.x.abs() < f32::MIN_POSITIVE);
        let tiny = shape.intersect(&Ray::new(origin, dir)).expect("aimed at the centre");
        let normal = shape.intersect(&Ray::new(origin, dir * 2f32.powi(77))).expect("aimed at the centre");
        assert_close(tiny.t * 2f32.powi(-77), normal.t as f64, 1e-6);
        assert!((tiny.normal - normal.normal).length() < 1e-6);
    }
}
