//! Triangle properties against an f64 reference computed from the same f32 inputs.
//!
//! Notation: u = 2⁻²⁴; L = the longest edge; A = the area; θ = the angle between
//! the ray and the triangle's normal; M = max ‖vᵢ − o‖, the size of the
//! ray-relative coordinates the watertight test works in.
//!
//! Error scale S = u·(M·L²/(A·cosθ) + M). Why: the shear forms each vertex's 2D
//! offset from the ray as a[kx] − s_x·a[kz], a difference of terms of size M, so
//! the offset carries ≈ u·M absolute error; an edge function multiplies offsets
//! (size ≤ L once the ray passes through the triangle), so it is off by ≈ u·M·L;
//! dividing by det = 2A·cosθ·(‖d‖/|d_kz|) ≥ 2A·cosθ gives barycentrics off by
//! ≈ u·M·L/(A·cosθ), i.e. points off by that times L. The +M term is the rounding
//! of t itself at distance M. For an origin at the triangle's own scale (M ≈ L,
//! cosθ ≈ 1, A ≈ L²/2) S is a few u·L: scale-relative. Measured maxima over 10⁶
//! rays (see `measure_large`; origins 0.1·L to 10⁴·L away, cosθ ≥ 0.05, A/L² down
//! to 0.003): ‖o + t·d − x‖ 1.01 S (p99 0.25), ‖p(u, v) − x‖ 0.60 S (p99 0.12),
//! (|Δu| + |Δv|)·L 1.17 S (p99 0.45), with x the f64 hit point; the tolerance is
//! 2 S. (A first generator, with random vertices, gave 1.17, 0.55, 1.10.)
//!
//! `cargo test --release --test triangle -- --ignored --nocapture` prints the
//! measurement over 10⁶ rays.

use core::f64::consts::TAU;
use glam::{DQuat, DVec3, Vec3};
use lancer::{Ray, Shape, Triangle, TriangleMesh};
use proptest::prelude::*;

/// f32 unit roundoff.
const U: f64 = 1.0 / (1u64 << 24) as f64;

/// Tolerance in units of S (module doc): measured max 1.17 (barycentrics).
const K: f64 = 2.0;

/// u + v ≤ 1 + 4u: with e₀, e₁, e₂ ≥ 0, u + v = (e₁ + e₂)/(e₀ + e₁ + e₂) up to the two
/// roundings of det, one of 1/det and one of each product: (1 + u)⁴ ≈ 1 + 4u.
/// (Measured max of u + v − 1: 0.375u.)
const SUM_TOL: f64 = 4.0 * U;

/// ‖n‖ = 1 within 4u (a normalisation: squared length, sqrt, reciprocal, product).
const NORMAL_LEN_TOL: f64 = 4.0 * U;

/// The normal's direction: the f32 edges carry u·L each, the cross product's
/// roundings u·L²; divided by ‖cross‖ = 2A that is ≈ 3u·L²/(2A). Measured max
/// 2.0u·L²/(2A); tolerance 4u·L²/(2A).
const NORMAL_DIR_TOL: f64 = 4.0;

// ---------------------------------------------------------------------------
// Set-up

/// Parameters of one scene: a triangle (0,0), (1,0), (a, b) in a local frame,
/// scaled by 10^l_exp, rotated and moved 10^c_exp·L away from the world origin; a
/// target with barycentrics (b1, b2); an origin at 10^dist_exp·L from the target,
/// at angle θ (cosθ in [0.05, 1]) to the normal, on the front or back side; the
/// direction scaled by 10^lambda_exp.
#[derive(Clone, Copy, Debug)]
struct Params {
    l_exp: f64,
    a: f64,
    b_exp: f64,
    axis: DVec3,
    angle: f64,
    c_dir: DVec3,
    c_exp: f64,
    b1: f64,
    b2: f64,
    cos: f64,
    psi: f64,
    back: bool,
    dist_exp: f64,
    lambda_exp: f64,
}

#[derive(Debug)]
struct Case {
    tri: Triangle,
    ray: Ray,
    v: [DVec3; 3],
    o: DVec3,
    d: DVec3,
    /// f64 reference: t, u, v.
    t: f64,
    u: f64,
    w: f64,
    l: f64,
    area: f64,
    /// S, the error scale.
    s: f64,
}

impl Case {
    fn new(p: &Params) -> Case {
        let l = 10f64.powf(p.l_exp);
        let rot = DQuat::from_axis_angle(p.axis, p.angle);
        let c = p.c_dir * l * 10f64.powf(p.c_exp);
        let local = [DVec3::ZERO, DVec3::X, DVec3::new(p.a, 10f64.powf(p.b_exp), 0.0)];
        let vs = local.map(|q| (c + rot * q * l).as_vec3());
        let tri = Triangle::new(vs[0], vs[1], vs[2]);
        let v = vs.map(|q| q.as_dvec3());
        let n = (v[1] - v[0]).cross(v[2] - v[0]);
        let nh = n.normalize();
        let (mut b1, mut b2) = (p.b1, p.b2);
        if b1 + b2 > 1.0 {
            (b1, b2) = (1.0 - b1, 1.0 - b2);
        }
        let target = v[0] * (1.0 - b1 - b2) + v[1] * b1 + v[2] * b2;
        let (ta, tb) = nh.any_orthonormal_pair();
        let sin = (1.0 - p.cos * p.cos).sqrt();
        let side = if p.back { -1.0 } else { 1.0 };
        let w = nh * (p.cos * side) + (ta * p.psi.cos() + tb * p.psi.sin()) * sin;
        let lmax = (v[1] - v[0]).length().max((v[2] - v[1]).length()).max((v[0] - v[2]).length());
        let o = (target + w * lmax * 10f64.powf(p.dist_exp)).as_vec3();
        let d = ((target - o.as_dvec3()) * 10f64.powf(p.lambda_exp)).as_vec3();
        Case::from_f32(tri, Ray::new(o, d))
    }

    /// The references for any triangle and ray (the triangle must have area).
    fn from_f32(tri: Triangle, ray: Ray) -> Case {
        let v = tri.v.map(|q| q.as_dvec3());
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let (e1, e2) = (v[1] - v[0], v[2] - v[0]);
        // Möller–Trumbore in f64: ~1e-16 relative, negligible against u.
        let pv = d.cross(e2);
        let det = e1.dot(pv);
        let sv = o - v[0];
        let qv = sv.cross(e1);
        let (u, w, t) = (sv.dot(pv) / det, d.dot(qv) / det, e2.dot(qv) / det);
        let n = e1.cross(e2);
        let area = n.length() / 2.0;
        let cos = n.normalize().dot(d.normalize()).abs();
        let l = e1.length().max(e2.length()).max((v[2] - v[1]).length());
        let m = v.iter().map(|q| (*q - o).length()).fold(0.0, f64::max);
        let s = U * (m * l * l / (area * cos) + m);
        Case { tri, ray, v, o, d, t, u, w, l, area, s }
    }

    /// The smallest reference barycentric (negative: outside).
    fn depth(&self) -> f64 {
        self.u.min(self.w).min(1.0 - self.u - self.w)
    }

    fn point(&self, t: f32) -> DVec3 {
        self.o + self.d * t as f64
    }

    fn bary_point(&self, u: f32, v: f32) -> DVec3 {
        let (u, v) = (u as f64, v as f64);
        self.v[0] * (1.0 - u - v) + self.v[1] * u + self.v[2] * v
    }
}

fn unit() -> impl Strategy<Value = DVec3> {
    (-1.0f64..1.0, 0.0..TAU).prop_map(|(z, phi)| {
        let s = (1.0 - z * z).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    })
}

prop_compose! {
    fn params()(
        l_exp in -3.0f64..3.0, a in -0.5f64..1.5, b_exp in -2.5f64..0.0, axis in unit(), angle in 0.0..TAU,
        c_dir in unit(), c_exp in -1.0f64..3.0, b1 in 0.0f64..1.0, b2 in 0.0f64..1.0,
        cos in 0.05f64..1.0, psi in 0.0..TAU, back in any::<bool>(), dist_exp in -1.0f64..4.0,
        lambda_exp in -2.0f64..2.0,
    ) -> Params {
        Params { l_exp, a, b_exp, axis, angle, c_dir, c_exp, b1, b2, cos, psi, back, dist_exp, lambda_exp }
    }
}

prop_compose! {
    /// [`params`] over sizes 10⁻¹⁴..10¹² and direction lengths 10⁻²⁰..10²⁵.
    fn wide_params()(p in params(), l_exp in -14.0f64..12.0, lambda_exp in -20.0f64..25.0) -> Params {
        Params { l_exp, lambda_exp, ..p }
    }
}

/// SplitMix64, for the measurement loop.
struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next_f64()
    }
    fn unit(&mut self) -> DVec3 {
        let (z, phi) = (self.range(-1.0, 1.0), self.range(0.0, TAU));
        let s = (1.0 - z * z).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    }
    fn params(&mut self) -> Params {
        Params {
            l_exp: self.range(-3.0, 3.0),
            a: self.range(-0.5, 1.5),
            b_exp: self.range(-2.5, 0.0),
            axis: self.unit(),
            angle: self.range(0.0, TAU),
            c_dir: self.unit(),
            c_exp: self.range(-1.0, 3.0),
            b1: self.next_f64(),
            b2: self.next_f64(),
            cos: self.range(0.05, 1.0),
            psi: self.range(0.0, TAU),
            back: self.next_f64() < 0.5,
            dist_exp: self.range(-1.0, 4.0),
            lambda_exp: self.range(-2.0, 2.0),
        }
    }
}

// ---------------------------------------------------------------------------
// Hits against the f64 reference

/// Every check on one case; `Err` names the first failure.
fn check(case: &Case) -> Result<(), TestCaseError> {
    let hit = case.tri.intersect(&case.ray);
    prop_assert_eq!(hit.is_some(), case.tri.occluded(&case.ray));
    let margin = K * case.s / case.l;
    let Some(h) = hit else {
        // A target deeper inside than the barycentric error must be hit.
        prop_assert!(case.depth() <= margin, "false miss, depth {:e} > {margin:e}: {case:?}", case.depth());
        return Ok(());
    };
    prop_assert!(case.depth() >= -margin, "false hit, depth {:e} < -{margin:e}: {case:?}", case.depth());
    // Barycentrics: non-negative, w = 1 − u − v ≥ −4u.
    prop_assert!(h.u >= 0.0 && h.v >= 0.0, "negative barycentric {} {}", h.u, h.v);
    let sum = h.u as f64 + h.v as f64;
    prop_assert!(sum <= 1.0 + SUM_TOL, "u + v = 1 + {:.2}u", (sum - 1.0) / U);
    // Against the reference.
    let x = case.point(0.0) + case.d * case.t;
    let tol = K * case.s;
    let p_ray = case.point(h.t);
    let p_bary = case.bary_point(h.u, h.v);
    prop_assert!((p_ray - x).length() <= tol, "t = {} vs {}: {:e} > {tol:e}", h.t, case.t, (p_ray - x).length());
    prop_assert!((p_bary - x).length() <= tol, "p(u, v) off by {:e} > {tol:e}", (p_bary - x).length());
    prop_assert!((p_bary - p_ray).length() <= tol, "p(u, v) vs o + t·d: {:e} > {tol:e}", (p_bary - p_ray).length());
    let dbary = (h.u as f64 - case.u).abs() + (h.v as f64 - case.w).abs();
    prop_assert!(dbary <= margin, "barycentrics ({}, {}) vs ({}, {})", h.u, h.v, case.u, case.w);
    // The winding's normal, whichever side the ray comes from.
    let n = h.normal.as_dvec3();
    let n_ref = (case.v[1] - case.v[0]).cross(case.v[2] - case.v[0]).normalize();
    prop_assert!((n.length() - 1.0).abs() <= NORMAL_LEN_TOL, "|n| = {}", n.length());
    let dir_tol = NORMAL_DIR_TOL * U * case.l * case.l / (2.0 * case.area);
    prop_assert!((n - n_ref).length() <= dir_tol, "normal {n} vs {n_ref}");
    Ok(())
}

/// [`t_min_just_below_the_hit_keeps_it`]'s check for one case and step count.
fn t_min_below_keeps(case: &Case, k: u32) -> Result<(), TestCaseError> {
    let from_zero = Ray::with_interval(case.ray.origin, case.ray.dir, 0.0, f32::INFINITY);
    let Some(h0) = case.tri.intersect(&from_zero) else { return Ok(()) };
    if !(h0.t.is_normal() && h0.t > 0.0) || h0.t.to_bits() <= k {
        return Ok(());
    }
    let t_min = f32::from_bits(h0.t.to_bits() - k);
    let ray = Ray::with_interval(case.ray.origin, case.ray.dir, t_min, f32::INFINITY);
    let hit = case.tri.intersect(&ray);
    prop_assert_eq!(hit.is_some(), case.tri.occluded(&ray));
    if case.t > t_min as f64 * (1.0 + 1e-9) {
        prop_assert!(hit.is_some_and(|h| h.t == h0.t), "t_min {t_min}, {k} steps below t {}: {hit:?}, {case:?}", h0.t);
    }
    Ok(())
}

/// The review's cases for the early refusal below t_min (each failed on 929c91b):
/// products eᵢ·zᵢ that underflow to 0, and a depth sum that overflows to −∞.
#[test]
fn the_refusal_below_t_min_survives_underflow_and_overflow() {
    let hit = |v: [[f32; 3]; 3], dir: [f32; 3], t_min: f32| {
        let tri = Triangle::new(v[0].into(), v[1].into(), v[2].into());
        tri.intersect(&Ray::with_interval(Vec3::ZERO, dir.into(), t_min, f32::INFINITY)).map(|h| h.t)
    };
    for (z, dir, t_min) in [(1e-14, [0.0, 0.0, 1e6], 1e-21), (1e-22, [0.0, 0.0, 1.0], 1e-23)] {
        let v = [[-1e-14, -1e-14, z], [1e-14, -1e-14, z], [0.0, 1e-14, z]];
        let t0 = hit(v, dir, 0.0).expect("hit from t_min = 0");
        assert!(t0 > t_min, "t {t0} vs t_min {t_min}");
        assert_eq!(hit(v, dir, t_min), Some(t0), "z = {z}");
    }
    let s = 3.162_277_6e12;
    let v = [[-s, -s, 1.8e13], [0.0, s, -1.75e13], [s, -s, 1.8e13]];
    let t0 = hit(v, [0.0, 0.0, 1.0], 0.0).expect("hit from t_min = 0");
    assert!((t0 / 2.5e11 - 1.0).abs() < 1e-5, "t {t0}");
    assert_eq!(hit(v, [0.0, 0.0, 1.0], 1.0), Some(t0));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn hits_agree_with_the_f64_reference(p in params()) {
        check(&Case::new(&p))?;
    }

    /// The same target seen from the other side: both faces hit, with the same
    /// (winding) normal, not flipped towards the ray.
    #[test]
    fn both_faces_hit(mut p in params()) {
        p.back = false;
        let front = Case::new(&p);
        p.back = true;
        let back = Case::new(&p);
        check(&front)?;
        check(&back)?;
        let (hf, hb) = (front.tri.intersect(&front.ray), back.tri.intersect(&back.ray));
        if front.depth() > K * front.s / front.l && back.depth() > K * back.s / back.l {
            prop_assert!(hf.is_some() && hb.is_some());
            prop_assert_eq!(hf.unwrap().normal, hb.unwrap().normal);
            // From opposite sides of the plane.
            let n = hf.unwrap().normal.as_dvec3();
            prop_assert!(front.d.dot(n) * back.d.dot(n) < 0.0);
        }
    }

    /// A positive t_min changes the answer only by the range check: the hit with
    /// t_min = 0 at t₀ is kept, at the very same t, for any t_min below t₀, unless
    /// the exact t (f64 reference) is itself at most t_min. Aimed at the test's
    /// refusal of triangles whose plane lies below t_min, decided from the f32
    /// watertight t and a bound of its rounding before the f64 t is formed: here,
    /// k f32 steps below t₀, that estimate often falls below t_min, and a bound
    /// too small (or none) refuses hits (it did, with the bound left out).
    #[test]
    fn t_min_just_below_the_hit_keeps_it(p in params(), k in 1u32..16) {
        t_min_below_keeps(&Case::new(&p), k)?;
    }

    /// The same over sizes 10⁻¹⁴..10¹² and direction lengths 10⁻²⁰..10²⁵, where
    /// products underflow and overflow f32 (the first bound took both at face
    /// value: found in review, failing at once with these ranges).
    #[test]
    fn t_min_just_below_the_hit_keeps_it_at_extreme_scales(p in wide_params(), k in 1u32..16) {
        t_min_below_keeps(&Case::new(&p), k)?;
    }

    /// Targets exactly on an edge (one barycentric 0 in f64, then rounded): the
    /// bounds hold at the boundary, where u + v reaches 1.
    #[test]
    fn edge_targets_keep_the_barycentric_bounds(mut p in params(), edge in 0..3usize, s in 0.0f64..1.0) {
        (p.b1, p.b2) = match edge {
            0 => (s, 0.0),
            1 => (0.0, s),
            _ => (s, 1.0 - s),
        };
        let case = Case::new(&p);
        check(&case)?;
        if edge == 2
            && let Some(h) = case.tri.intersect(&case.ray)
        {
            let sum = h.u as f64 + h.v as f64;
            prop_assert!((sum - 1.0).abs() <= K * case.s / case.l + SUM_TOL);
        }
    }
}

/// Runs the sampler; prints max / p99 of each error in units of S; returns the
/// maxima (point error of t, of (u, v), barycentric error × L).
fn measure(n: usize) -> [f64; 3] {
    let mut rng = Rng(0x7219);
    let mut errs = [Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new()];
    for _ in 0..n {
        let case = Case::new(&rng.params());
        if let Some(h) = case.tri.intersect(&case.ray) {
            let x = case.point(0.0) + case.d * case.t;
            errs[0].push((case.point(h.t) - x).length() / case.s);
            errs[1].push((case.bary_point(h.u, h.v) - x).length() / case.s);
            errs[2].push(((h.u as f64 - case.u).abs() + (h.v as f64 - case.w).abs()) * case.l / case.s);
            errs[3].push((h.u as f64 + h.v as f64 - 1.0) / U);
            let n_ref = (case.v[1] - case.v[0]).cross(case.v[2] - case.v[0]).normalize();
            errs[4].push((h.normal.as_dvec3() - n_ref).length() / (U * case.l * case.l / (2.0 * case.area)));
        }
    }
    assert!(errs[0].len() > n * 9 / 10, "only {} hits of {n}", errs[0].len());
    let names =
        ["|o + t d - x| / S", "|p(u,v) - x| / S", "(|du| + |dv|) L / S", "(u + v - 1) / u", "|n - n_ref| / (u L^2/2A)"];
    let mut max = [0.0; 3];
    for (i, e) in errs.iter_mut().enumerate() {
        e.sort_by(f64::total_cmp);
        let q = |p: f64| e[((e.len() - 1) as f64 * p) as usize];
        println!(
            "triangle {}: {} hits, max {:.3}, p99 {:.3}, p99.9 {:.3}",
            names[i],
            e.len(),
            q(1.0),
            q(0.99),
            q(0.999)
        );
        if i < 3 {
            max[i] = q(1.0);
        }
    }
    max
}

#[test]
fn measured_errors_are_within_the_tolerance() {
    let max = measure(50_000);
    assert!(max.iter().all(|&m| m <= K), "max errors {max:?} exceed {K} S");
}

#[test]
#[ignore = "large measurement: run in release with --ignored --nocapture"]
fn measure_large() {
    let max = measure(1_000_000);
    assert!(max.iter().all(|&m| m <= K), "max errors {max:?} exceed {K} S");
}

// ---------------------------------------------------------------------------
// Degenerate triangles, and Triangle vs a one-triangle mesh

/// Triangles without area (or nearly): exactly collinear points on an integer
/// grid (products exact, so the points really are collinear in f32), coincident
/// points, and needles 2⁻²⁰·L off a line, at scales 2⁻⁶⁰..2⁶⁰.
fn degenerate() -> impl Strategy<Value = Triangle> {
    let grid = || (-8i32..8, -8i32..8, -8i32..8).prop_map(|(x, y, z)| Vec3::new(x as f32, y as f32, z as f32));
    (grid(), grid(), -4i32..5, -4i32..5, 0..4u8, -60i32..60, unit()).prop_map(|(base, e, a, b, kind, exp, off)| {
        let scale = 2f32.powi(exp);
        let (p, q, r) = match kind {
            0 => (base, base + e * a as f32, base + e * b as f32),
            1 => (base, base, base),
            2 => (base, base + e, base + e),
            _ => (base, base + e * 4.0, base + e * 2.0 + off.as_vec3() * e.length() * 2f32.powi(-20)),
        };
        Triangle::new(p * scale, q * scale, r * scale)
    })
}

/// Rays at a degenerate triangle: aimed at one of its points (or their middle)
/// from random directions and distances, plus a random part.
fn ray_at(tri: Triangle) -> impl Strategy<Value = (Triangle, Ray)> {
    (0..4usize, unit(), -3.0f64..3.0, -2.0f64..2.0).prop_map(move |(k, w, dist_exp, len_exp)| {
        let target = if k < 3 { tri.v[k] } else { (tri.v[0] + tri.v[1] + tri.v[2]) / 3.0 };
        let size = (tri.v[1] - tri.v[0]).length().max((tri.v[2] - tri.v[0]).length()).max(f32::MIN_POSITIVE);
        let o = (target.as_dvec3() + w * size as f64 * 10f64.powf(dist_exp)).as_vec3();
        (tri, Ray::new(o, (target - o) * 10f32.powf(len_exp as f32)))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    /// Degenerate triangles never give NaN: a miss, or a finite t inside the
    /// interval, finite barycentrics in [0, 1] and a unit normal.
    #[test]
    fn degenerate_triangles_never_give_nan((tri, ray) in degenerate().prop_flat_map(ray_at)) {
        if let Some(h) = tri.intersect(&ray) {
            prop_assert!(h.t.is_finite() && ray.contains(h.t), "t = {}", h.t);
            prop_assert!(h.u.is_finite() && h.v.is_finite() && h.u >= 0.0 && h.v >= 0.0, "{h:?}");
            prop_assert!(h.u as f64 + h.v as f64 <= 1.0 + SUM_TOL, "{h:?}");
            prop_assert!((h.normal.length() as f64 - 1.0).abs() <= NORMAL_LEN_TOL, "{h:?}");
        }
        prop_assert_eq!(tri.intersect(&ray).is_some(), tri.occluded(&ray));
    }

    /// A `Triangle` and the one-triangle `TriangleMesh` give identical answers (the
    /// same test on the same numbers), for regular and degenerate triangles alike.
    #[test]
    fn triangle_and_one_triangle_mesh_agree(
        case in prop_oneof![params().prop_map(|p| { let c = Case::new(&p); (c.tri, c.ray) }),
                            degenerate().prop_flat_map(ray_at)],
        t_min in prop_oneof![Just(0.0f32), -10.0f32..10.0],
    ) {
        let (tri, mut ray) = case;
        ray.t_min = t_min;
        let mesh = TriangleMesh::new(tri.v.to_vec(), vec![[0, 1, 2]]).unwrap();
        prop_assert_eq!(tri.intersect(&ray), mesh.intersect(&ray));
        prop_assert_eq!(tri.occluded(&ray), mesh.occluded(&ray));
        prop_assert_eq!(mesh.primitive_count(), 1);
    }
}

#[test]
fn documented_example_and_exact_cases() {
    let tri = Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y);
    let front = tri.intersect(&Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z)).unwrap();
    assert_eq!((front.t, front.u, front.v, front.normal), (1.0, 0.25, 0.25, Vec3::Z));
    let back = tri.intersect(&Ray::new(Vec3::new(0.25, 0.25, -2.0), Vec3::Z)).unwrap();
    assert_eq!((back.t, back.u, back.v, back.normal), (2.0, 0.25, 0.25, Vec3::Z));
    // Vertices and edges are inside (closed triangle).
    for (p, uv) in [(Vec3::X, (1.0, 0.0)), (Vec3::Y, (0.0, 1.0)), (Vec3::new(0.5, 0.0, 0.0), (0.5, 0.0))] {
        let h = tri.intersect(&Ray::new(p + Vec3::Z, -Vec3::Z)).unwrap();
        assert_eq!((h.u, h.v), uv);
    }
    // Just outside the hypotenuse, and parallel to the plane.
    assert!(tri.intersect(&Ray::new(Vec3::new(0.5, 0.5001, 1.0), -Vec3::Z)).is_none());
    assert!(tri.intersect(&Ray::new(Vec3::new(-1.0, 0.25, 0.0), Vec3::X)).is_none());
}

/// Regression: a needle at scale 2⁻²⁸ whose f32 cross product has a subnormal
/// squared length (≈ 1.4·10⁻⁴⁵). Normalising by it gave a "unit" normal of length
/// 0.858; the normal now falls back to f64 for subnormal lengths.
#[test]
fn tiny_needle_has_a_unit_normal() {
    let tri = Triangle::new(
        Vec3::ZERO,
        Vec3::new(0.0, 3.7252903e-9, 1.1175871e-8),
        Vec3::new(-5.601944e-16, 1.8626476e-9, 5.587934e-9),
    );
    let ray = Ray::new(Vec3::new(1.1780402e-8, 0.0, 0.0), Vec3::new(-1.1780402e-8, 0.0, 0.0));
    let hit = tri.intersect(&ray).expect("the ray goes through the vertex at the origin");
    assert_eq!(hit.t, 1.0);
    assert!((hit.normal.length() as f64 - 1.0).abs() <= NORMAL_LEN_TOL, "{hit:?}");
    let mesh = TriangleMesh::new(tri.v.to_vec(), vec![[0, 1, 2]]).unwrap();
    assert_eq!(mesh.intersect(&ray), Some(hit));
}

/// Regression (found in review, 2026-12-24): a direction of 10⁻²⁰ against a
/// triangle whose vertices lie near z = ±10¹⁹. The watertight depths sz·(v − o)_z
/// overflowed f32 to +∞ and −∞, their barycentric average was NaN, and the ray
/// missed, though the same ray with a unit direction hits at t = 10¹⁸ (so here at
/// t = 10³⁸, an f32). The depths are now averaged in f64 when the f32 sum is not
/// finite.
#[test]
fn a_tiny_direction_against_far_vertices_hits_where_the_unit_one_does() {
    let tri = Triangle::new(Vec3::new(0.0, 0.0, -1e19), Vec3::new(1.0, 0.0, 1e19), Vec3::new(0.5, 1.0, 0.0));
    let o = Vec3::new(0.5, 0.3, -1e18);
    let unit = tri.intersect(&Ray::new(o, Vec3::Z)).expect("the unit direction hits");
    let tiny = tri.intersect(&Ray::new(o, Vec3::new(0.0, 0.0, 1e-20))).expect("the tiny direction hits too");
    assert_eq!(tiny.prim, unit.prim);
    let want = unit.t as f64 * 1e20;
    assert!(((tiny.t as f64 - want) / want).abs() < 1e-5, "t {:e}, want {want:e}", tiny.t);
    assert!((tiny.u - unit.u).abs() < 1e-5 && (tiny.v - unit.v).abs() < 1e-5, "{tiny:?} {unit:?}");
}
