//! Sphere properties, measured against f64 references computed from the same f32
//! inputs (so only the kernel's rounding is measured, not the rounding of the test's
//! set-up).
//!
//! Notation: u = 2⁻²⁴ (f32 unit roundoff), f = o − c, l = the exact perpendicular
//! distance of the centre from the ray's line. The bounds checked here are the ones
//! stated in the doc comment of `src/shape/sphere.rs`.
//!
//! `cargo test --release --test sphere -- --ignored --nocapture` runs the large
//! measurement (10⁶ rays per family) and prints max / p99 / p99.9 errors.

use core::f64::consts::TAU;
use glam::{DVec3, Vec3};
use lancer::{Ray, Shape, Sphere};
use proptest::prelude::*;

/// f32 unit roundoff.
const U: f64 = 1.0 / (1u64 << 24) as f64;

/// Documented hit-point bound: |‖o + t·d − c‖ − r| ≤ HIT_BOUND·u·(‖o − c‖ + r), for
/// the exact point from the kernel's f32 t. Measured max 0.99 since the kernel
/// solves in f64 and rounds t once (5.5 with its former f32 forms; see the
/// report test).
const HIT_BOUND: f64 = 8.0;

/// Documented no-false-miss margin: the kernel hits whenever l < r − MISS_MARGIN·u·‖o − c‖.
/// The perpendicular offset l is formed in f64 from the exact f = o − c and
/// d·(f·d / d·d), so its error is ≲ 6u₆₄‖f‖ = 6·2⁻²⁹·u‖f‖; the margin 2⁻²⁰·u‖f‖
/// leaves a factor ~80 (in f32 the same forms needed 2u‖f‖: measured deficit
/// of a miss up to 1.14 u‖f‖).
const MISS_MARGIN: f64 = 1.0 / (1u64 << 20) as f64;

/// ‖n‖ = 1 within 4u: try_normalize is a squared length (γ(3), i.e. 1.5u in the
/// length), a square root, a reciprocal and a multiply, ≈ 3u; measured 2.9u.
const NORMAL_LEN_TOL: f64 = 4.0 * U;

/// The normal's direction vs the exact direction of the reported point: it is
/// normalised from rel = (o − c) + d·t in f32, whose three roundings are ≲ u‖f‖ +
/// u‖d·t‖ + u·r ≲ 2u(‖f‖ + r) absolute, i.e. 2u(‖f‖ + r)/r in direction, plus the
/// normalisation. Tolerance 4u(‖f‖ + r)/r; measured max 2.7.
const NORMAL_DIR_TOL: f64 = 4.0;

// ---------------------------------------------------------------------------
// Set-up shared by the sampler and the property tests.

/// One scene: sphere, ray, and f64 reference quantities from the f32 values.
#[derive(Debug)]
struct Case {
    sphere: Sphere,
    ray: Ray,
    c: DVec3,
    r: f64,
    o: DVec3,
    d: DVec3,
    /// ‖o − c‖.
    f_len: f64,
    /// Exact perpendicular distance of the centre from the ray line.
    l: f64,
}

impl Case {
    /// The sphere of radius 10^r_exp about a centre at 10^c_exp·r from the world
    /// origin (direction `c_dir`); the ray origin at ρ·r from the centre in
    /// direction `w`; the ray aimed at c + k·r·e with e ⊥ w (angle ψ about w), so
    /// that k < 1 hits when ρ > 1; direction length 10^len_exp. `aim = None` means
    /// "use this direction" (for origins inside).
    #[allow(clippy::too_many_arguments)]
    fn new(
        r_exp: f64,
        c_dir: DVec3,
        c_exp: f64,
        rho: f64,
        w: DVec3,
        psi: f64,
        k: f64,
        len_exp: f64,
        dir: Option<DVec3>,
    ) -> Case {
        let r = 10f64.powf(r_exp) as f32;
        let c = (c_dir * r as f64 * 10f64.powf(c_exp)).as_vec3();
        let sphere = Sphere::new(c, r).unwrap();
        let (c64, r64) = (c.as_dvec3(), r as f64);
        let o = (c64 + w * rho * r64).as_vec3();
        let (a, b) = w.any_orthonormal_pair();
        let e = a * psi.cos() + b * psi.sin();
        let aim = dir.unwrap_or_else(|| (c64 + e * k * r64 - o.as_dvec3()).normalize());
        let d = (aim * 10f64.powf(len_exp)).as_vec3();
        let ray = Ray::new(o, d);
        let (o64, d64) = (o.as_dvec3(), d.as_dvec3());
        let f = o64 - c64;
        let l = (f - d64 * (f.dot(d64) / d64.length_squared())).length();
        Case { sphere, ray, c: c64, r: r64, o: o64, d: d64, f_len: f.length(), l }
    }

    /// Both roots of ‖o + t·d − c‖ = r in f64 (stable q-form), if the line meets the
    /// sphere.
    fn roots(&self) -> Option<(f64, f64)> {
        let f = self.o - self.c;
        let a = self.d.length_squared();
        let h = f.dot(self.d);
        let disc = a * (self.r * self.r - self.l * self.l);
        if disc < 0.0 {
            return None;
        }
        let q = -(h + disc.sqrt().copysign(h));
        let (t0, t1) = ((f.length_squared() - self.r * self.r) / q, q / a);
        Some((t0.min(t1), t0.max(t1)))
    }

    /// The exact point o + t·d for the kernel's t, and its radial error in units of
    /// u(‖o − c‖ + r).
    fn radial_error(&self, t: f32) -> (DVec3, f64) {
        let p = self.o + self.d * t as f64;
        (p, ((p - self.c).length() - self.r).abs() / (U * (self.f_len + self.r)))
    }

    /// The f64 reference clearly hits: the line passes MISS_MARGIN·u‖f‖ inside the
    /// rim, and the far root lies ahead of the origin by more than that margin
    /// measured radially (along-ray distance × sinα). The second condition skips
    /// origins within rounding of the surface on the way out, and f32 origins of an
    /// "inside" family that rounded to just outside, with the sphere behind.
    fn clearly_hits(&self) -> bool {
        let margin = MISS_MARGIN * U * self.f_len;
        self.l < self.r - margin && self.roots().is_some_and(|(_, t1)| t1 * self.d.length() * self.sin_alpha() > margin)
    }

    /// sin of the angle between the ray and the tangent plane at the hit:
    /// √(1 − (l/r)²). An error δs along the ray moves the point by δs·sinα radially,
    /// so a radial bound B gives B / sinα along the ray.
    fn sin_alpha(&self) -> f64 {
        (1.0 - (self.l / self.r).powi(2)).max(0.0).sqrt()
    }
}

/// SplitMix64: a deterministic stream for the measurement loop.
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
        unit_from(self.range(-1.0, 1.0), self.range(0.0, TAU))
    }
}

fn unit_from(z: f64, phi: f64) -> DVec3 {
    let s = (1.0 - z * z).max(0.0).sqrt();
    DVec3::new(s * phi.cos(), s * phi.sin(), z)
}

fn unit() -> impl Strategy<Value = DVec3> {
    (-1.0f64..1.0, 0.0..TAU).prop_map(|(z, phi)| unit_from(z, phi))
}

/// The ray families of the measurement.
const FAMILIES: [&str; 5] = [
    "outside, rho 1..1e5, any aim",
    "outside, rho 1..1e5, grazing (k -> 1)",
    "outside, just above the surface (rho - 1 in 1e-7..1), grazing",
    "inside, rho 0..1",
    "inside, just below the surface (1 - rho in 1e-7..1)",
];

fn sample(family: usize, rng: &mut Rng) -> Case {
    let r_exp = rng.range(-4.0, 4.0);
    let c_dir = rng.unit();
    let c_exp = rng.range(-2.0, 5.0);
    let rho = match family {
        0 | 1 => 10f64.powf(rng.range(0.0, 5.0)),
        2 => 1.0 + 10f64.powf(rng.range(-7.0, 0.0)),
        3 => rng.range(0.0, 1.0),
        _ => 1.0 - 10f64.powf(rng.range(-7.0, 0.0)),
    };
    let k = match family {
        1 | 2 => 1.0 - 10f64.powf(rng.range(-9.0, 0.0)),
        _ => rng.range(0.0, 1.0),
    };
    let (w, psi, len_exp) = (rng.unit(), rng.range(0.0, TAU), rng.range(-3.0, 3.0));
    let dir = (family >= 3).then(|| rng.unit());
    Case::new(r_exp, c_dir, c_exp, rho, w, psi, k, len_exp, dir)
}

/// Runs `n` rays of each family; returns the max radial error over all (in units
/// of u(‖o − c‖ + r)) after printing per-family max / p99 / p99.9. Also asserts
/// that no ray the f64 reference clearly hits (l < r − MISS_MARGIN·u‖f‖) is missed:
/// the inside families are the no-false-miss check for origins inside.
fn measure_hit_error(n: usize) -> f64 {
    let mut overall: f64 = 0.0;
    for (family, name) in FAMILIES.iter().enumerate() {
        let mut rng = Rng(0x5EED + family as u64);
        let mut errs = Vec::with_capacity(n);
        let mut false_misses = 0;
        for _ in 0..n {
            let case = sample(family, &mut rng);
            if let Some(hit) = case.sphere.intersect(&case.ray) {
                errs.push(case.radial_error(hit.t).1);
            } else if case.clearly_hits() {
                false_misses += 1;
                println!("false miss: {case:?}");
            }
        }
        // Outside families 0, 2 and the inside ones hit almost always; the grazing
        // family about 90% of the time. A kernel that missed everything must fail.
        assert!(errs.len() > n * 8 / 10, "{name}: only {} hits of {n}", errs.len());
        errs.sort_by(f64::total_cmp);
        let q = |p: f64| errs[((errs.len() - 1) as f64 * p) as usize];
        println!(
            "sphere hit-point error, {name}: {} hits, max {:.2}, p99 {:.2}, p99.9 {:.2} (u·(|o-c|+r))",
            errs.len(),
            q(1.0),
            q(0.99),
            q(0.999)
        );
        assert_eq!(false_misses, 0, "{name}: {false_misses} false misses");
        overall = overall.max(q(1.0));
    }
    overall
}

// ---------------------------------------------------------------------------
// (a) The hit lies on the sphere within the documented bound.

#[test]
fn hit_points_lie_within_the_documented_bound() {
    let max = measure_hit_error(40_000);
    assert!(max <= HIT_BOUND, "max radial error {max:.2} u(|o-c|+r) exceeds the documented {HIT_BOUND}");
}

#[test]
#[ignore = "large measurement: run in release with --ignored --nocapture"]
fn measure_hit_error_large() {
    let max = measure_hit_error(1_000_000);
    assert!(max <= HIT_BOUND, "max radial error {max:.2} u(|o-c|+r) exceeds the documented {HIT_BOUND}");
}

// ---------------------------------------------------------------------------
// (b) No false misses (and no false hits) outside the margin, for ‖o − c‖/r up to 1e5.

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    /// Rays from outside aimed at l ≈ r·(1 − δ) with |δ| a few times u·ρ either side
    /// of the tangent: the ones whose exact l is below r − 2u‖f‖ must hit, the ones
    /// above r + 2u‖f‖ must miss; the band in between is too close to call.
    #[test]
    fn no_false_misses_near_grazing(
        r_exp in -4.0f64..4.0, c_dir in unit(), c_exp in -2.0f64..5.0,
        rho_exp in 0.001f64..5.0, w in unit(), psi in 0.0f64..TAU,
        delta_exp in -1.0f64..4.0, outside in any::<bool>(), len_exp in -3.0f64..3.0,
    ) {
        let rho = 10f64.powf(rho_exp);
        let delta = (U * rho * 10f64.powf(delta_exp)).min(0.5);
        let k = if outside { 1.0 + delta } else { 1.0 - delta };
        let case = Case::new(r_exp, c_dir, c_exp, rho, w, psi, k, len_exp, None);
        let margin = MISS_MARGIN * U * case.f_len;
        let hit = case.sphere.intersect(&case.ray);
        if case.clearly_hits() {
            prop_assert!(hit.is_some(), "false miss: l = r - {:.3} u|f|, {case:?}", (case.r - case.l) / (U * case.f_len));
        } else if case.l > case.r + margin {
            prop_assert!(hit.is_none(), "false hit: l = r + {:.3} u|f|, {case:?}", (case.l - case.r) / (U * case.f_len));
        }
        prop_assert_eq!(hit.is_some(), case.sphere.occluded(&case.ray));
    }
}

// ---------------------------------------------------------------------------
// (c) The right root; unit, outward normals.

/// Checks the hit against the f64 root `t_ref`: along the ray the radial bound
/// becomes HIT_BOUND·u(‖f‖ + r)/sinα (see `Case::sin_alpha`), and the normal.
fn check_hit(case: &Case, t_ref: f64) -> Result<(), TestCaseError> {
    let hit = case.sphere.intersect(&case.ray);
    prop_assert!(hit.is_some(), "miss, expected t = {t_ref}: {case:?}");
    let hit = hit.unwrap();
    let along = (hit.t as f64 - t_ref).abs() * case.d.length();
    let tol = HIT_BOUND * U * (case.f_len + case.r) / case.sin_alpha();
    prop_assert!(along <= tol, "t = {} vs root {t_ref}: off by {along:e} > {tol:e}, {case:?}", hit.t);
    let (p, _) = case.radial_error(hit.t);
    let n = hit.normal.as_dvec3();
    let n_exact = (p - case.c).normalize();
    prop_assert!((n.length() - 1.0).abs() <= NORMAL_LEN_TOL, "|n| = {}", n.length());
    let dir_tol = NORMAL_DIR_TOL * U * (case.f_len + case.r) / case.r;
    prop_assert!((n - n_exact).length() <= dir_tol, "normal {n} vs {n_exact}, tol {dir_tol:e}");
    prop_assert!(n.dot(p - case.c) > 0.0, "normal points inward");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(5_000))]

    /// Origin outside, line well inside (l ≤ 0.9r, so the roots are ≥ 0.87r/‖d‖
    /// apart, far more than the tolerance): the near root; with t_min between the
    /// roots, the far root; with t_max before the near root, nothing.
    #[test]
    fn outside_origin_gets_the_near_root(
        r_exp in -4.0f64..4.0, c_dir in unit(), c_exp in -2.0f64..5.0,
        rho_exp in 0.01f64..5.0, w in unit(), psi in 0.0f64..TAU, k in 0.0f64..0.9, len_exp in -3.0f64..3.0,
    ) {
        let mut case = Case::new(r_exp, c_dir, c_exp, 10f64.powf(rho_exp), w, psi, k, len_exp, None);
        let (t0, t1) = case.roots().expect("the line meets the sphere");
        prop_assert!(t0 > 0.0);
        check_hit(&case, t0)?;

        case.ray.t_min = ((t0 + t1) / 2.0) as f32;
        check_hit(&case, t1)?;

        case.ray.t_min = 0.0;
        case.ray.t_max = (t0 / 2.0) as f32;
        prop_assert!(case.sphere.intersect(&case.ray).is_none());
        prop_assert!(!case.sphere.occluded(&case.ray));
    }

    /// Origin inside (ρ < 0.99), any direction: the far root (the near one is
    /// behind the origin).
    #[test]
    fn inside_origin_gets_the_far_root(
        r_exp in -4.0f64..4.0, c_dir in unit(), c_exp in -2.0f64..5.0,
        rho in 0.0f64..0.99, w in unit(), dir in unit(), len_exp in -3.0f64..3.0,
    ) {
        let case = Case::new(r_exp, c_dir, c_exp, rho, w, 0.0, 0.0, len_exp, Some(dir));
        // The f32 origin moves by up to u·‖c‖: keep it clearly inside.
        prop_assume!(case.f_len < 0.99 * case.r);
        let (t0, t1) = case.roots().expect("a line through an inside point meets the sphere");
        prop_assert!(t0 < 0.0 && t1 > 0.0);
        check_hit(&case, t1)?;
        prop_assert!(case.sphere.occluded(&case.ray));
    }
}

#[test]
fn documented_examples_of_the_roots() {
    // Exact cases: the axis through a unit sphere at z = −5.
    let s = Sphere::new(Vec3::new(0.0, 0.0, -5.0), 1.0).unwrap();
    let from_outside = s.intersect(&Ray::new(Vec3::ZERO, -Vec3::Z)).unwrap();
    assert_eq!((from_outside.t, from_outside.normal), (4.0, Vec3::Z));
    let from_centre = s.intersect(&Ray::new(Vec3::new(0.0, 0.0, -5.0), -Vec3::Z * 0.5)).unwrap();
    assert_eq!((from_centre.t, from_centre.normal), (2.0, -Vec3::Z));
    // Behind the origin: nothing.
    assert!(s.intersect(&Ray::new(Vec3::ZERO, Vec3::Z)).is_none());
    // The roots in order.
    assert_eq!(s.roots(&Ray::new(Vec3::ZERO, -Vec3::Z)), Some((4.0, 6.0)));
    assert_eq!(s.roots(&Ray::new(Vec3::ZERO, Vec3::Z)), Some((-6.0, -4.0)));
}
