//! `ConvexPolygon` and `Polygon` (both fill rules) against an independent f64
//! point-in-polygon reference (winding number by angle sum), on random convex
//! polygons (sorted random angles on an ellipse) and random simple non-convex ones
//! (star-shaped, random radii), placed in random planes of 3D space.
//!
//! The reference works in the polygon's own 2D frame (the exact rotation and
//! translation that placed it), on the f32 vertices as stored, and the exact
//! intersection of the f32 ray with that frame's plane. Points closer to an edge
//! than BAND (see there) are too close to call and skipped.

use core::f64::consts::TAU;
use glam::{DQuat, DVec2, DVec3, Vec3};
use lancer::{ConvexPolygon, FillRule, Polygon, PolygonError, Ray, Shape};
use proptest::prelude::*;
use proptest::test_runner::Config;

/// f32 unit roundoff.
const U: f64 = 1.0 / (1u64 << 24) as f64;

/// Points within BAND·u·(‖T‖ + L + ‖o − P‖)/cosθ of an edge are skipped, where T
/// is the polygon's offset from the world origin, L its size, P the target and θ
/// the ray's angle to the normal. Why: the stored vertices are rounded by up to
/// u·(‖T‖ + L) per coordinate and so lie off the ideal plane by as much, and the
/// kernel's plane goes through vertex 0 with the rounded Newell normal: along the
/// ray that offset becomes u·(‖T‖ + L)/cosθ; the plane-hit division and the
/// normal's tilt add a few u·‖o − P‖/cosθ; the f32 hit point is rounded by u·‖P‖;
/// the 2D test in the dominant projection (which shrinks in-plane distances by up
/// to √3) then decides on those rounded numbers (its products are formed in f64,
/// so it adds next to nothing). Measured (`measure_band_large`, 4·10⁷
/// rays, half aimed within 10^2.5 scales of an edge, 1.7·10⁶ disagreements): the
/// farthest disagreement of any of the three shapes with the reference was 3.37
/// scales from an edge (p99 0.81, p99.99 2.01).
const BAND: f64 = 6.0;

/// Hit points o + t·d within HIT_TOL of the same scale of the reference point on
/// the ideal plane (the terms above but the 2D test's): measured max 5.07 over the
/// same 4·10⁷ rays.
const HIT_TOL: f64 = 8.0;

/// One placed polygon: the 3D vertices and the frame.
#[derive(Debug, Clone)]
struct Placed {
    verts: Vec<Vec3>,
    /// The stored vertices in the local 2D frame (f64).
    local: Vec<DVec2>,
    origin: DVec3,
    ex: DVec3,
    ey: DVec3,
    ez: DVec3,
    size: f64,
}

impl Placed {
    fn new(shape: &[DVec2], l_exp: f64, axis: DVec3, angle: f64, t_dir: DVec3, t_exp: f64) -> Placed {
        let size = 10f64.powf(l_exp);
        let rot = DQuat::from_axis_angle(axis, angle);
        let (ex, ey, ez) = (rot * DVec3::X, rot * DVec3::Y, rot * DVec3::Z);
        let origin = t_dir * size * 10f64.powf(t_exp);
        let verts: Vec<Vec3> = shape.iter().map(|p| (origin + (ex * p.x + ey * p.y) * size).as_vec3()).collect();
        let local = verts.iter().map(|v| to_local(v.as_dvec3(), origin, ex, ey)).collect();
        Placed { verts, local, origin, ex, ey, ez, size }
    }
}

fn to_local(p: DVec3, origin: DVec3, ex: DVec3, ey: DVec3) -> DVec2 {
    DVec2::new((p - origin).dot(ex), (p - origin).dot(ey))
}

/// The reference: the winding number of the polygon around `p`, by the sum of
/// the signed angles subtended by its edges.
fn winding_number(poly: &[DVec2], p: DVec2) -> i32 {
    let n = poly.len();
    let mut sum = 0.0;
    for i in 0..n {
        let (a, b) = (poly[i] - p, poly[(i + 1) % n] - p);
        sum += a.perp_dot(b).atan2(a.dot(b));
    }
    (sum / TAU).round() as i32
}

fn distance_to_boundary(poly: &[DVec2], p: DVec2) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
            (a + (b - a) * t - p).length()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The smallest exterior turning angle (signed, positive = counter-clockwise).
fn min_turn(poly: &[DVec2]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b, c) = (poly[i], poly[(i + 1) % n], poly[(i + 2) % n]);
            (b - a).angle_to(c - b)
        })
        .fold(f64::INFINITY, f64::min)
}

/// A ray at the local point `q` of the plane, from the front or back, at angle
/// θ to the normal; with the exact local 2D point where it meets the frame's plane
/// and the error scale of BAND.
struct Shot {
    ray: Ray,
    local: DVec2,
    t: f64,
    scale: f64,
}

fn shoot(pl: &Placed, q: DVec2, cos: f64, psi: f64, back: bool, dist_exp: f64, lambda_exp: f64) -> Shot {
    let target = pl.origin + (pl.ex * q.x + pl.ey * q.y) * pl.size;
    let sin = (1.0 - cos * cos).sqrt();
    let side = if back { -1.0 } else { 1.0 };
    let w = pl.ez * (cos * side) + (pl.ex * psi.cos() + pl.ey * psi.sin()) * sin;
    let dist = pl.size * 10f64.powf(dist_exp);
    let o = (target + w * dist).as_vec3();
    let d = ((target - o.as_dvec3()) * 10f64.powf(lambda_exp)).as_vec3();
    let (o64, d64) = (o.as_dvec3(), d.as_dvec3());
    let t = (pl.origin - o64).dot(pl.ez) / d64.dot(pl.ez);
    let x = o64 + d64 * t;
    let cos_actual = d64.normalize().dot(pl.ez).abs();
    let scale = U * (pl.origin.length() + pl.size + (x - o64).length()) / cos_actual;
    Shot { ray: Ray::new(o, d), local: to_local(x, pl.origin, pl.ex, pl.ey), t, scale }
}

// ---------------------------------------------------------------------------
// Generators (in the unit frame; the size is applied by `Placed`)

/// n points at sorted, jittered angles on the ellipse of semi-axes (1, e), turned
/// by `phase`: convex for any jitter.
fn ellipse(n: usize, jitter: &[f64], e: f64, phase: f64) -> Vec<DVec2> {
    (0..n)
        .map(|i| {
            let a = (i as f64 + 0.8 * jitter[i]) * TAU / n as f64;
            let p = DVec2::new(a.cos(), e * a.sin());
            DVec2::from_angle(phase).rotate(p)
        })
        .collect()
}

/// n points at sorted, jittered angles (gaps < 1.8·2π/n ≤ 0.9π for n ≥ 4, so the
/// outline is simple) with radii in [0.2, 1].
fn star(n: usize, jitter: &[f64], radii: &[f64]) -> Vec<DVec2> {
    (0..n)
        .map(|i| {
            let a = (i as f64 + 0.8 * jitter[i]) * TAU / n as f64;
            DVec2::from_angle(a) * radii[i]
        })
        .collect()
}

fn unit() -> impl Strategy<Value = DVec3> {
    (-1.0f64..1.0, 0.0..TAU).prop_map(|(z, phi)| {
        let s = (1.0 - z * z).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    })
}

#[derive(Debug, Clone)]
struct Scene {
    placed: Placed,
    /// The shape in the unit frame (exact).
    shape: Vec<DVec2>,
    convex: bool,
    rays: Vec<RaySpec>,
}

/// Where a ray goes: a point of the box [−1.2, 1.2]² of the unit frame, or (half
/// the time) a point of a random edge moved across it by ±10^off_exp error scales,
/// the region where rounding decides.
#[derive(Clone, Copy, Debug)]
struct RaySpec {
    near_edge: bool,
    x: f64,
    y: f64,
    off_exp: f64,
    cos: f64,
    psi: f64,
    back: bool,
    dist_exp: f64,
    lambda_exp: f64,
}

prop_compose! {
    fn ray_spec()(
        near_edge in any::<bool>(), x in -1.2f64..1.2, y in -1.2f64..1.2, off_exp in -1.0f64..2.5,
        cos in 0.1f64..1.0, psi in 0.0..TAU, back in any::<bool>(), dist_exp in -1.0f64..2.0,
        lambda_exp in -1.0f64..1.0,
    ) -> RaySpec {
        RaySpec { near_edge, x, y, off_exp, cos, psi, back, dist_exp, lambda_exp }
    }
}

fn rays() -> impl Strategy<Value = Vec<RaySpec>> {
    proptest::collection::vec(ray_spec(), 40)
}

/// The ray of `spec` at the polygon `pl` whose unit-frame outline is `shape`.
fn shot_of(pl: &Placed, shape: &[DVec2], spec: &RaySpec) -> Shot {
    let q = if spec.near_edge {
        let n = shape.len();
        let i = (((spec.x + 1.2) / 2.4 * n as f64) as usize).min(n - 1);
        let (a, b) = (shape[i], shape[(i + 1) % n]);
        let on = a + (b - a) * ((spec.y + 1.2) / 2.4);
        let across = (b - a).perp().normalize();
        // One error scale of `shoot`, in unit-frame units.
        let scale = U * (pl.origin.length() / pl.size + 1.0 + 10f64.powf(spec.dist_exp)) / spec.cos;
        on + across * 10f64.powf(spec.off_exp) * scale * spec.x.signum()
    } else {
        DVec2::new(spec.x, spec.y)
    };
    shoot(pl, q, spec.cos, spec.psi, spec.back, spec.dist_exp, spec.lambda_exp)
}

fn placement() -> impl Strategy<Value = (f64, DVec3, f64, DVec3, f64)> {
    (-2.0f64..3.0, unit(), 0.0..TAU, unit(), -1.0f64..2.0)
}

fn convex_scene() -> impl Strategy<Value = Scene> {
    (3usize..13)
        .prop_flat_map(|n| {
            (proptest::collection::vec(0.0f64..1.0, n), 0.25f64..1.0, 0.0..TAU, placement(), rays(), any::<bool>())
        })
        .prop_map(|(jitter, e, phase, (l, axis, angle, t_dir, t_exp), rays, reverse)| {
            let mut shape = ellipse(jitter.len(), &jitter, e, phase);
            if reverse {
                shape.reverse();
            }
            Scene { placed: Placed::new(&shape, l, axis, angle, t_dir, t_exp), shape, convex: true, rays }
        })
}

fn star_scene() -> impl Strategy<Value = Scene> {
    (4usize..17)
        .prop_flat_map(|n| {
            (
                proptest::collection::vec(0.0f64..1.0, n),
                proptest::collection::vec(0.2f64..1.0, n),
                placement(),
                rays(),
                any::<bool>(),
            )
        })
        .prop_map(|(jitter, radii, (l, axis, angle, t_dir, t_exp), rays, reverse)| {
            let mut shape = star(jitter.len(), &jitter, &radii);
            if reverse {
                shape.reverse();
            }
            Scene { placed: Placed::new(&shape, l, axis, angle, t_dir, t_exp), shape, convex: false, rays }
        })
}

// ---------------------------------------------------------------------------
// The checks

fn check_scene(scene: &Scene) -> Result<(), TestCaseError> {
    let pl = &scene.placed;
    let even_odd = Polygon::new(&pl.verts).unwrap();
    let non_zero = Polygon::with_rule(&pl.verts, FillRule::NonZero).unwrap();
    let convex = ConvexPolygon::new(&pl.verts);
    if scene.convex {
        prop_assert!(convex.is_ok(), "convex polygon refused: {:?}", convex);
    }
    // The normal follows the winding: +ez for counter-clockwise in the frame.
    let ccw = signed_area(&pl.local) > 0.0;
    let n_expected = if ccw { pl.ez } else { -pl.ez };
    for spec in &scene.rays {
        let shot = shot_of(pl, &scene.shape, spec);
        let p = shot.local;
        let band = BAND * shot.scale;
        if distance_to_boundary(&pl.local, p) < band {
            continue; // too close to call
        }
        let inside = winding_number(&pl.local, p) != 0;
        for (name, hit) in [("even-odd", even_odd.intersect(&shot.ray)), ("non-zero", non_zero.intersect(&shot.ray))] {
            prop_assert_eq!(hit.is_some(), inside, "{} Polygon at {:?} (band {:e}): {:?}", name, p, band, scene);
            if let Some(h) = hit {
                let x = shot.ray.origin.as_dvec3() + shot.ray.dir.as_dvec3() * h.t as f64;
                let x_ref = shot.ray.origin.as_dvec3() + shot.ray.dir.as_dvec3() * shot.t;
                let tol = HIT_TOL * shot.scale;
                prop_assert!(
                    (x - x_ref).length() <= tol,
                    "{} hit point off by {:e} > {tol:e}",
                    name,
                    (x - x_ref).length()
                );
                // Newell's normal of the rounded vertices: moving vertex i by δᵢ
                // changes the vector area N = ½Σ vᵢ × vᵢ₊₁ by ½Σ δᵢ × (vᵢ₊₁ − vᵢ₋₁),
                // at most δ·P (P the perimeter), so it tilts by at most δ·P/A, with
                // δ ≤ u·(‖T‖ + L) the vertices' rounding, plus the final
                // normalisation; for a square 4δ/L, the old bound. (4δ/L, the bound
                // of a round shape, failed on a skinny triangle: 4.8·10⁻⁶ against
                // 4.4·10⁻⁶.)
                let (perimeter, area) = perimeter_and_area(&pl.local);
                let n_tol = U * (pl.origin.length() + pl.size) * perimeter / area + 4.0 * U;
                let n_err = (h.normal.as_dvec3() - n_expected).length();
                prop_assert!(n_err <= n_tol, "normal {} vs {n_expected}: {n_err:e} > {n_tol:e}", h.normal);
            }
        }
        prop_assert_eq!(even_odd.occluded(&shot.ray), inside);
        prop_assert_eq!(non_zero.occluded(&shot.ray), inside);
        if let Ok(c) = &convex {
            let hit = c.intersect(&shot.ray);
            prop_assert_eq!(hit.is_some(), inside, "ConvexPolygon at {:?}: {:?}", p, scene);
            prop_assert_eq!(c.occluded(&shot.ray), inside);
            // Same plane, same projection, same numbers: identical hits.
            prop_assert_eq!(hit, even_odd.intersect(&shot.ray));
        }
    }
    Ok(())
}

fn signed_area(poly: &[DVec2]) -> f64 {
    let n = poly.len();
    (0..n).map(|i| poly[i].perp_dot(poly[(i + 1) % n])).sum::<f64>() / 2.0
}

proptest! {
    #![proptest_config(Config::with_cases(400))]

    #[test]
    fn convex_polygons_agree_with_the_reference(scene in convex_scene()) {
        check_scene(&scene)?;
    }

    #[test]
    fn star_polygons_agree_with_the_reference(scene in star_scene()) {
        check_scene(&scene)?;
        // A clearly reflex vertex: the convex constructor must refuse it.
        if min_turn_signed(&scene.shape) < -0.05 {
            prop_assert_eq!(ConvexPolygon::new(&scene.placed.verts), Err(PolygonError::NotConvex));
        }
    }
}

/// The smallest turning angle taken with the polygon's orientation (so that a
/// convex polygon of either winding has all turns ≥ 0).
fn min_turn_signed(poly: &[DVec2]) -> f64 {
    if signed_area(poly) > 0.0 { min_turn(poly) } else { min_turn(&poly.iter().rev().copied().collect::<Vec<_>>()) }
}

/// Counts of a measurement run.
#[derive(Debug, Default)]
struct Measured {
    rays: u64,
    inside: u64,
    outside: u64,
    skipped: u64,
    disagreements: u64,
    /// Convex scenes accepted by `ConvexPolygon::new`, star scenes with a clearly
    /// reflex vertex refused with `NotConvex`.
    convex_accepted: u64,
    reflex_refused: u64,
    /// Largest ‖o + t·d − x‖ of a hit, in units of the BAND scale (x: the reference
    /// point on the frame's plane).
    hit_point: f64,
    /// Distance from an edge of each disagreement, in units of the BAND scale.
    distances: Vec<f64>,
}

/// Runs `scenes` scenes (alternately convex and star) through all three shapes
/// and records every disagreement with the reference, however close to an edge.
fn measure(scenes: usize) -> Measured {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut m = Measured::default();
    for i in 0..scenes {
        let strategy = if i % 2 == 0 { convex_scene().boxed() } else { star_scene().boxed() };
        let scene = strategy.new_tree(&mut runner).unwrap().current();
        let pl = &scene.placed;
        let convex = ConvexPolygon::new(&pl.verts);
        if scene.convex {
            assert!(convex.is_ok(), "convex polygon refused: {convex:?}, {scene:?}");
            m.convex_accepted += 1;
        } else if min_turn_signed(&scene.shape) < -0.05 {
            assert_eq!(convex, Err(PolygonError::NotConvex), "{scene:?}");
            m.reflex_refused += 1;
        }
        let shapes: Vec<Box<dyn Shape>> = [
            Some(Box::new(Polygon::new(&pl.verts).unwrap()) as Box<dyn Shape>),
            Some(Box::new(Polygon::with_rule(&pl.verts, FillRule::NonZero).unwrap())),
            convex.ok().map(|c| Box::new(c) as Box<dyn Shape>),
        ]
        .into_iter()
        .flatten()
        .collect();
        for spec in &scene.rays {
            let shot = shot_of(pl, &scene.shape, spec);
            let inside = winding_number(&pl.local, shot.local) != 0;
            let distance = distance_to_boundary(&pl.local, shot.local) / shot.scale;
            m.rays += 1;
            if distance < BAND {
                m.skipped += 1;
            } else if inside {
                m.inside += 1;
            } else {
                m.outside += 1;
            }
            for s in &shapes {
                let hit = s.intersect(&shot.ray);
                if let Some(h) = hit {
                    let d = shot.ray.dir.as_dvec3();
                    m.hit_point = m.hit_point.max((d * (h.t as f64 - shot.t)).length() / shot.scale);
                }
                if hit.is_some() != inside {
                    m.disagreements += 1;
                    m.distances.push(distance);
                }
            }
        }
    }
    m.distances.sort_by(f64::total_cmp);
    let q = |p: f64| m.distances.get(((m.distances.len().max(1) - 1) as f64 * p) as usize).copied().unwrap_or(0.0);
    println!(
        "polygon: {} convex accepted, {} reflex refused; {} rays ({} inside, {} outside, {} within the band), \
         hit points off by at most {:.2} scales, {} disagreements with the reference, their distance from an edge (units of u(|T| + L + |o-P|)/cos): p50 {:.2}, p99 {:.2}, p99.99 {:.2}, max {:.2}",
        m.convex_accepted,
        m.reflex_refused,
        m.rays,
        m.inside,
        m.outside,
        m.skipped,
        m.hit_point,
        m.disagreements,
        q(0.5),
        q(0.99),
        q(0.9999),
        q(1.0)
    );
    m
}

fn assert_within_band(m: &Measured) {
    // Not vacuous: rays on both sides, and the band really is where rounding
    // decides (disagreements occur, all of them inside it).
    assert!(m.inside > 0 && m.outside > 0 && m.disagreements > 0, "{m:?}");
    assert!(m.convex_accepted > 0 && m.reflex_refused > m.convex_accepted / 2, "{m:?}");
    let max = m.distances.last().copied().unwrap_or(0.0);
    assert!(max < BAND, "a disagreement {max:.2} scales from an edge, beyond the band {BAND}");
    assert!(m.hit_point <= HIT_TOL, "a hit point {:.2} scales off, beyond {HIT_TOL}", m.hit_point);
}

#[test]
fn disagreements_stay_within_the_band() {
    assert_within_band(&measure(2_000));
}

#[test]
#[ignore = "large measurement (4e7 rays, ~90 s): run in release with --ignored --nocapture"]
fn measure_band_large() {
    assert_within_band(&measure(1_000_000));
}

/// The perimeter and the (unsigned) area of a polygon.
fn perimeter_and_area(v: &[DVec2]) -> (f64, f64) {
    let n = v.len();
    let perimeter = (0..n).map(|i| (v[(i + 1) % n] - v[i]).length()).sum();
    let area = 0.5 * (0..n).map(|i| v[i].perp_dot(v[(i + 1) % n])).sum::<f64>().abs();
    (perimeter, area)
}
