//! The quadrics (ellipsoid, cylinder, cone, paraboloid, hyperboloids, the general
//! quadric) against f64 references computed from the same f32 inputs.
//!
//! The reference for every shape is generic: its implicit function in f64
//! (`Implicit::value_f64`, the kernel's own parameters) restricted to the exact
//! line o + t·d is a quadratic a·σ² + 2h·σ + c, read off from three evaluations
//! around the point of the line closest to the shape's centre (exact enough in
//! f64: the quadratic's coefficients carry ~1e-16 relative error), then the y
//! range and the caps are applied exactly as the shape documents them.
//!
//! Notation: u = 2⁻²⁴, L the shape's size, c its centre, E = u·(|o − c| + L) the
//! scale of the kernel's rounding (the origin shift rounds o − c, the
//! coefficients carry terms of size L). Asserted:
//!
//! - (a) every hit's exact point o + t·d (f64, from the f32 t) lies within
//!   `HIT_BOUND`·E of the surface, measured as |F|/|∇F| (its first-order
//!   distance); a cap hit, within `HIT_BOUND`·E of its plane;
//! - (b) no false misses: a ray whose exact line dips deeper than `MISS_MARGIN`·E
//!   inside the surface (−min F/|∇F| along the line) at a root inside the ray's
//!   interval and farther than 1e-4·L from a rim is hit; and no false hits: a
//!   ray whose line stays `MISS_MARGIN`·E outside is not;
//! - (c) normals: unit within 4u; the gradient normal of the hit equals the
//!   shape's analytic normal at the hit point within `NORMAL_TOL` (see there);
//! - (d) an `Instance` of the unit sphere under a non-uniform scale equals the
//!   `Ellipsoid` of those semi-axes (t within the bound, same normals), and the
//!   general `Quadric` of a specialised shape's coefficients equals it;
//! - (e) the quick reject (`may_hit`) never rejects a ray the reference hits,
//!   and does reject lines that miss the bounding sphere by 1e-5 of its radius.
//!
//! (a)–(c) run over a fixed sweep (`hits_lie_on_the_surface_and_agree_with_the_reference`)
//! and as a proptest (`every_ray_meets_the_bounds`: shape, size, family and
//! seed shrink); (d)'s ellipsoid equivalence is a proptest too
//! (`scaled_sphere_instance_equals_the_ellipsoid`: t, point and normal).
//!
//! `cargo test --release --test quadrics -- --ignored --nocapture` runs the
//! large measurement and prints max / p99 per shape.

mod common;

use common::Rng;
use glam::{DVec3, Vec3};
use lancer::{
    Cone, Cylinder, Ellipsoid, Hyperboloid, Implicit, Instance, Paraboloid, Quadric, Ray, Shape, Sheets, Sphere,
    Transform,
};
use proptest::prelude::*;

const U: f64 = 1.0 / (1u64 << 24) as f64;

/// Documented hit-point bound, in units of E = u·(|o − c| + L), for every
/// quadric (their docs); measured max 3.8 (`measure_large` prints it).
const HIT_BOUND: f64 = 8.0;

/// The depth (in E) beyond which the kernel must agree with the reference.
const MISS_MARGIN: f64 = 4.0;

// ---------------------------------------------------------------------------
// Subjects

trait Subject: Shape + Implicit {
    fn analytic(&self, p: Vec3) -> Vec3;
    fn quick_reject_passes(&self, ray: &Ray) -> bool;
}

macro_rules! subject {
    ($($t:ty),*) => {$(
        impl Subject for $t {
            fn analytic(&self, p: Vec3) -> Vec3 { self.analytic_normal(p) }
            fn quick_reject_passes(&self, ray: &Ray) -> bool { self.may_hit(ray) }
        }
    )*};
}
subject!(Ellipsoid, Cylinder, Cone, Paraboloid, Hyperboloid);

impl Subject for Quadric {
    /// The general quadric has no other normal than its gradient: the f64 one.
    fn analytic(&self, p: Vec3) -> Vec3 {
        self.gradient_f64(p.as_dvec3()).normalize().as_vec3()
    }
    fn quick_reject_passes(&self, ray: &Ray) -> bool {
        self.may_hit(ray)
    }
}

struct Case {
    name: &'static str,
    shape: Box<dyn Subject>,
    /// The y range and whether capped (axial shapes), for the reference.
    range: Option<(f64, f64, bool)>,
    /// Centre and size.
    center: DVec3,
    size: f64,
}

fn make(kind: usize, size: f64) -> Case {
    let s = size as f32;
    let k =
        |name, shape: Box<dyn Subject>, range, center: DVec3| Case { name, shape, range, center: center * size, size };
    match kind {
        0 => k("ellipsoid", Box::new(Ellipsoid::new(Vec3::new(2.0, 1.0, 0.5) * s).unwrap()), None, DVec3::ZERO),
        1 => k(
            "cylinder (capped)",
            Box::new(Cylinder::new(s, -s, 2.0 * s, true).unwrap()),
            Some((-1.0, 2.0, true)),
            DVec3::new(0.0, 0.5, 0.0),
        ),
        2 => k(
            "cylinder (infinite)",
            Box::new(Cylinder::infinite(s).unwrap()),
            Some((f64::NEG_INFINITY, f64::INFINITY, false)),
            DVec3::ZERO,
        ),
        3 => k(
            "cone (capped, one nappe)",
            Box::new(Cone::new(30.0, 0.0, 2.0 * s, true).unwrap()),
            Some((0.0, 2.0, true)),
            DVec3::new(0.0, 1.0, 0.0),
        ),
        4 => k(
            "cone (double, open)",
            Box::new(Cone::new(40.0, -s, s, false).unwrap()),
            Some((-1.0, 1.0, false)),
            DVec3::ZERO,
        ),
        5 => k(
            "paraboloid (capped)",
            Box::new(Paraboloid::new(s, 2.0 * s, true).unwrap()),
            Some((0.0, 2.0, true)),
            DVec3::new(0.0, 1.0, 0.0),
        ),
        6 => k(
            "hyperboloid, one sheet",
            Box::new(Hyperboloid::new(Sheets::One, s, 1.5 * s, -s, s, false).unwrap()),
            Some((-1.0, 1.0, false)),
            DVec3::ZERO,
        ),
        7 => k(
            "hyperboloid, two sheets (capped)",
            Box::new(Hyperboloid::new(Sheets::Two, s, 0.5 * s, -2.0 * s, 2.0 * s, true).unwrap()),
            Some((-2.0, 2.0, true)),
            DVec3::ZERO,
        ),
        _ => {
            // A general quadric: a rotated, shifted ellipsoid-like one,
            // (p − m)ᵀ R diag(1, 1/4, 4) Rᵀ (p − m) = size², clipped to nothing.
            let r = glam::DMat3::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
            let a = r * glam::DMat3::from_diagonal(DVec3::new(1.0, 0.25, 4.0)) * r.transpose();
            let m = DVec3::new(0.3, -0.2, 0.1) * size;
            let b = -2.0 * (a * m);
            let c = m.dot(a * m) - size * size;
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
                c,
            ];
            Case {
                name: "quadric (general, definite)",
                shape: Box::new(Quadric::new(coeffs, None).unwrap()),
                range: None,
                center: m,
                size: 2.0 * size,
            }
        }
    }
}

const KINDS: usize = 9;

// ---------------------------------------------------------------------------
// The f64 reference

/// What the exact line does: the first root in the interval and how clearly.
#[derive(Debug)]
struct Reference {
    /// The first hit in (t_min, t_max) and whether it is clear (far from rims,
    /// not near tangency by the margin), or None.
    first: Option<(f64, bool)>,
    /// The line stays this far outside (in units of E) where it could hit: the
    /// reference is a clear miss when this exceeds the margin.
    clear_miss: bool,
}

/// Side roots of F along the line, in t, with the depth −F_min/|∇F| at the
/// line's closest approach (positive: the line dips inside).
fn side_roots(case: &Case, o: DVec3, d: DVec3) -> (Vec<f64>, f64) {
    let f = &case.shape;
    // Shift to the point of the line closest to the centre.
    let tc = -(o - case.center).dot(d) / d.length_squared();
    let p0 = o + d * tc;
    // Samples one size away along the line (σ = ±s): with σ = ±1 a short
    // direction (|d| ≪ L) leaves a = (f₊ + f₋)/2 − f₀ to cancellation.
    let s = case.size / d.length();
    let (fm, f0, fp) = (f.value_f64(p0 - d * s), f.value_f64(p0), f.value_f64(p0 + d * s));
    let a = (0.5 * (fp + fm) - f0) / (s * s);
    let h = 0.25 * (fp - fm) / s;
    let c = f0;
    if a == 0.0 {
        if h == 0.0 {
            return (vec![], f64::NEG_INFINITY);
        }
        let s = -c / (2.0 * h);
        return (vec![tc + s], f64::INFINITY);
    }
    let disc = h * h - a * c;
    let smin = -h / a;
    let pmin = p0 + d * smin;
    let fmin = c - h * h / a;
    let depth = -fmin * a.signum() / f.gradient_f64(pmin).length().max(1e-300);
    if disc < 0.0 {
        return (vec![], depth);
    }
    let q = -(h + disc.sqrt().copysign(h));
    let (r0, r1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    let mut v = vec![tc + r0.min(r1), tc + r0.max(r1)];
    v.sort_by(f64::total_cmp);
    (v, depth)
}

fn reference(case: &Case, ray: &Ray) -> Reference {
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let e = U * ((o - case.center).length() + case.size);
    let margin = MISS_MARGIN * e;
    let rim = 1e-4 * case.size;
    let (roots, depth) = side_roots(case, o, d);
    let (t_min, t_max) = (ray.t_min as f64, ray.t_max as f64);
    let dl = d.length();
    let mut hits: Vec<(f64, bool)> = Vec::new();
    let mut near_miss = depth > -margin; // the side could be grazed
    for &t in &roots {
        let p = o + d * t;
        let in_t = t > t_min && t < t_max;
        let t_clear = (t - t_min) * dl > margin && (t_max - t) * dl > margin;
        let (in_range, range_clear) = match case.range {
            Some((y0, y1, _)) => {
                let (y0, y1) = (y0 * case.size, y1 * case.size);
                (p.y >= y0 && p.y <= y1, p.y > y0 + rim && p.y < y1 - rim)
            }
            None => (true, true),
        };
        if in_t && in_range {
            hits.push((t, depth > margin && t_clear && range_clear));
        }
        if in_range && !range_clear || in_t != t_clear {
            near_miss = true;
        }
    }
    if let Some((y0, y1, true)) = case.range {
        for y in [y0 * case.size, y1 * case.size] {
            if !y.is_finite() || d.y == 0.0 {
                continue;
            }
            let t = (y - o.y) / d.y;
            let mut p = o + d * t;
            p.y = y;
            // Inside the cap: F ≤ 0 on its plane; clear if the point is inside by
            // more than the rim distance (F / |∇F| as a distance to the rim).
            let fv = case.shape.value_f64(p);
            let dist = -fv / case.shape.gradient_f64(p).length().max(1e-300);
            let in_t = t > t_min && t < t_max;
            let t_clear = (t - t_min) * dl > margin && (t_max - t) * dl > margin;
            let sin = (d.y.abs() / dl).max(1e-300);
            if in_t && dist >= 0.0 {
                hits.push((t, dist > rim && t_clear && (margin / sin) < rim));
            }
            if dist.abs() <= rim || in_t != t_clear {
                near_miss = true;
            }
        }
    }
    hits.sort_by(|a, b| a.0.total_cmp(&b.0));
    // A clear first hit needs every earlier candidate to be clear too.
    let first = hits.first().map(|&(t, clear)| (t, clear));
    Reference { first, clear_miss: hits.is_empty() && !near_miss }
}

// ---------------------------------------------------------------------------
// Sampling

/// A ray toward the shape: origin at ρ·L from the centre (ρ log-uniform in
/// [1, 1e5], or inside), aimed at a point of the shape's box region, direction
/// length 10^[−3, 3].
fn sample_ray(case: &Case, rng: &mut Rng, family: usize) -> Ray {
    let l = case.size;
    let c = case.center;
    let len = 10f64.powf(rng.range(-3.0, 3.0));
    let target = c + rng.unit().as_dvec3() * l * rng.range(0.0, 1.2);
    let (o, dir) = match family {
        // Far and near origins, aimed at the region of the shape.
        0 => {
            let rho = 10f64.powf(rng.range(0.0, 5.0));
            let o = c + rng.unit().as_dvec3() * l * (1.0 + rho);
            (o, target - o)
        }
        // Just above the region (ρ − 1 in 1e-6..1): grazing-prone.
        1 => {
            let o = c + rng.unit().as_dvec3() * l * (1.5 + 10f64.powf(rng.range(-6.0, 0.0)));
            (o, target - o)
        }
        // From inside the region, any direction.
        _ => (c + rng.unit().as_dvec3() * l * rng.range(0.0, 0.8), rng.unit().as_dvec3()),
    };
    let o32 = o.as_vec3();
    Ray::new(o32, (dir.normalize() * len).as_vec3())
}

const FAMILIES: [&str; 3] = ["far (rho 1..1e5)", "near (grazing-prone)", "inside the region"];

#[derive(Default)]
struct Stats {
    hits: usize,
    errs: Vec<f64>,
    normal_errs: Vec<f64>,
    false_misses: usize,
    false_hits: usize,
    first_failure: Option<String>,
}

/// The tolerance between the gradient normal at the hit point and the analytic
/// normal there: both are evaluated at the same f32 point p, which lies within
/// δ = HIT_BOUND·E + u·|p| of the surface; the analytic forms use the point's
/// angle and height only (they place it on the surface), the gradient its
/// actual position, so they differ by up to about δ over the local radius of
/// the surface ρ (the distance to the axis; the smallest semi-axis for the
/// ellipsoid), plus their own few roundings (atan2, cos, sin, sqrt: 8u).
fn normal_tol(case: &Case, p: DVec3, e: f64) -> f64 {
    let delta = HIT_BOUND * e + U * p.length();
    let rho = match case.name {
        n if n.starts_with("ellipsoid") => 0.5 * case.size,
        n if n.starts_with("quadric") => case.size * 0.25,
        _ => (p.x * p.x + p.z * p.z).sqrt().max(1e-300),
    };
    8.0 * U + delta / rho
}

fn run(case: &Case, rng: &mut Rng, n: usize, family: usize, st: &mut Stats) {
    for _ in 0..n {
        let ray = sample_ray(case, rng, family);
        let r = reference(case, &ray);
        let hit = case.shape.intersect(&ray);
        assert_eq!(hit.is_some(), case.shape.occluded(&ray), "{}: occluded disagrees for {ray:?}", case.name);
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let e = U * ((o - case.center).length() + case.size);
        match (hit, &r.first) {
            (None, Some((t, true))) => {
                st.false_misses += 1;
                st.first_failure.get_or_insert(format!("{}: false miss, ref t = {t}: {ray:?} {r:?}", case.name));
            }
            (Some(h), _) if r.clear_miss => {
                st.false_hits += 1;
                st.first_failure.get_or_insert(format!("{}: false hit {h:?}: {ray:?} {r:?}", case.name));
            }
            _ => {}
        }
        let Some(h) = hit else { continue };
        st.hits += 1;
        let p = o + d * h.t as f64;
        let err = if h.prim == 0 {
            let f = &case.shape;
            f.value_f64(p).abs() / f.gradient_f64(p).length().max(1e-300)
        } else {
            let (y0, y1, _) = case.range.unwrap();
            let y = if h.prim == 1 { y0 } else { y1 } * case.size;
            (p.y - y).abs()
        };
        st.errs.push(err / e);
        let len = h.normal.as_dvec3().length();
        assert!((len - 1.0).abs() <= 4.0 * U, "{}: |n| = {len}", case.name);
        if h.prim == 0 {
            let p32 = ray.at(h.t);
            let a = case.shape.analytic(p32).as_dvec3();
            let diff = (h.normal.as_dvec3() - a).length();
            let tol = normal_tol(case, p32.as_dvec3(), e);
            st.normal_errs.push(diff / tol);
        }
    }
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q) as usize]
}

/// Runs `n` rays per family and shape at sizes 1e-3..1e4; prints and asserts.
fn measure(n: usize) {
    let mut rng = Rng(0x00AD_B1C5);
    let mut worst = 0.0f64;
    for kind in 0..KINDS {
        for (family, fname) in FAMILIES.iter().enumerate() {
            let mut st = Stats::default();
            let mut name = "";
            for _ in 0..n / 100 {
                let size = rng.log_uniform(1e-3, 1e4);
                let case = make(kind, size);
                name = case.name;
                run(&case, &mut rng, 100, family, &mut st);
            }
            let (mx, p99) = (quantile(&mut st.errs, 1.0), quantile(&mut st.errs, 0.99));
            let nmax = quantile(&mut st.normal_errs, 1.0);
            println!(
                "{name}, {fname}: {} rays, {} hits; hit-point distance max {mx:.2} p99 {p99:.2} (u(|o-c|+L)); \
                 normal diff max {nmax:.3} of tolerance; false misses {}, false hits {}",
                n, st.hits, st.false_misses, st.false_hits
            );
            assert!(st.first_failure.is_none(), "{}", st.first_failure.unwrap());
            assert!(mx <= HIT_BOUND, "{name}: hit-point distance {mx:.2} > {HIT_BOUND}");
            assert!(nmax <= 1.0, "{name}: normals differ by {nmax} of the tolerance");
            worst = worst.max(mx);
        }
    }
    println!("worst hit-point distance over all quadrics: {worst:.2} u(|o-c|+L)");
}

#[test]
fn hits_lie_on_the_surface_and_agree_with_the_reference() {
    measure(3_000);
}

#[test]
#[ignore = "large measurement: run in release with --ignored --nocapture"]
fn measure_large() {
    measure(300_000);
}

// ---------------------------------------------------------------------------
// (d) Equivalences

/// The distance of `p` from the surface of `s` to first order, |F|/|∇F| (f64).
fn surface_distance(s: &dyn Implicit, p: DVec3) -> f64 {
    s.value_f64(p).abs() / s.gradient_f64(p).length().max(1e-300)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1_500))]

    /// (a)–(c) ray by ray: hit points within `HIT_BOUND`·E of the surface, no
    /// false miss beyond `MISS_MARGIN`·E of tangency (nor false hit), unit
    /// gradient normals equal to the analytic ones within `normal_tol`.
    #[test]
    fn every_ray_meets_the_bounds(kind in 0..KINDS, exp in -3.0f64..4.0, family in 0..3usize, seed in any::<u64>()) {
        let case = make(kind, 10f64.powf(exp));
        let mut st = Stats::default();
        run(&case, &mut Rng(seed), 4, family, &mut st);
        prop_assert!(st.first_failure.is_none(), "{}", st.first_failure.unwrap());
        for &e in &st.errs {
            prop_assert!(e <= HIT_BOUND, "{}: hit point {e:.2} E from the surface", case.name);
        }
        for &n in &st.normal_errs {
            prop_assert!(n <= 1.0, "{}: normals differ by {n:.2} of the tolerance", case.name);
        }
    }

    /// (d) An `Instance` of the unit sphere under the non-uniform scale `axes`
    /// is the `Ellipsoid` of semi-axes `axes`: same hit or miss away from
    /// tangency, and, for the hits, the same t, point and normal within the
    /// tolerances that the two routines' own bounds give:
    ///
    /// - each exact point o + t·d lies within its routine's bound of the
    ///   surface: the ellipsoid's δ_e = 8u·(|o| + L); the instance's is the
    ///   sphere's 8u·(|o′| + 1) in the unit frame plus the map's rounding of
    ///   o′ = o ⊘ axes (≤ 2u·|o′|), |o′| ≤ |o|/ℓ (ℓ the smallest semi-axis),
    ///   brought back by at most L: δ_i = 10u·(|o|/ℓ + 1)·L (both asserted);
    /// - the ray crosses the surface at the angle α (sin α = |n·d̂|): two points
    ///   of the ray within δ_e, δ_i of the surface near the same crossing are
    ///   within (δ_e + δ_i)/sin α of each other, to first order — asserted for
    ///   sin α ≥ 10⁻², where the second-order term (δ/sin α)²·κ_c is below
    ///   10⁻² of it for these δ; t alike, divided by |d|, plus one f32 ulp of t
    ///   for each t's rounding;
    /// - normals: the ellipsoid's largest curvature is κ_c = L/ℓ²; each normal
    ///   is a gradient at its own point, so they differ by κ_c·(|p_e − p_i| +
    ///   δ_e + δ_i), plus the instance's normal map (inverse transpose: a unit
    ///   frame normal 4u off, turned by up to κ_A = L/ℓ) and the roundings of
    ///   the normalisations: 16u·(1 + κ_A).
    #[test]
    fn scaled_sphere_instance_equals_the_ellipsoid(
        k in proptest::array::uniform3(0.2f32..5.0),
        exp in -3.0f32..3.0,
        family in 0..3usize,
        seed in any::<u64>(),
    ) {
        let axes = Vec3::from(k) * 10f32.powf(exp);
        let e = Ellipsoid::new(axes).unwrap();
        let inst = Instance::new(Sphere::new(Vec3::ZERO, 1.0).unwrap(), Transform::scale(axes).unwrap());
        let (l, ell) = (axes.max_element() as f64, axes.min_element() as f64);
        let case = Case { name: "ellipsoid", shape: Box::new(e), range: None, center: DVec3::ZERO, size: l };
        let ray = sample_ray(&case, &mut Rng(seed), family);
        let r = reference(&case, &ray);
        let clear_hit = r.first.is_some_and(|f| f.1);
        match (e.intersect(&ray), inst.intersect(&ray)) {
            (Some(a), Some(b)) => {
                let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
                let de = HIT_BOUND * U * (o.length() + l);
                let di = (HIT_BOUND + 2.0) * U * (o.length() / ell + 1.0) * l;
                let (pa, pb) = (o + d * a.t as f64, o + d * b.t as f64);
                prop_assert!(surface_distance(&e, pa) <= de, "ellipsoid point off by {:e} > {de:e}", surface_distance(&e, pa));
                prop_assert!(surface_distance(&e, pb) <= di, "instance point off by {:e} > {di:e}", surface_distance(&e, pb));
                let n = e.gradient_f64(pa).normalize();
                let sin = n.dot(d.normalize()).abs();
                if clear_hit && sin >= 1e-2 {
                    let ulp = |t: f32| (t.abs().next_up() - t.abs()) as f64;
                    let tol_p = (de + di) / sin;
                    let tol_t = tol_p / d.length() + ulp(a.t) + ulp(b.t);
                    prop_assert!((a.t as f64 - b.t as f64).abs() <= tol_t, "t {} vs {}: {tol_t:e}", a.t, b.t);
                    // And each against the reference root, within its own bound.
                    let t_ref = r.first.unwrap().0;
                    for (t, dt) in [(a.t, de), (b.t, di)] {
                        let tol = dt / sin / d.length() + ulp(t);
                        prop_assert!((t as f64 - t_ref).abs() <= tol, "t {t} vs reference {t_ref}: > {tol:e}");
                    }
                    prop_assert!((pa - pb).length() <= tol_p + U * (pa.length() + pb.length()), "points {pa} vs {pb}");
                    let kc = l / (ell * ell);
                    let tol_n = kc * ((pa - pb).length() + de + di) + 16.0 * U * (1.0 + l / ell);
                    let dn = (a.normal - b.normal).as_dvec3().length();
                    prop_assert!(dn <= tol_n, "normals {} vs {}: {dn:e} > {tol_n:e}", a.normal, b.normal);
                }
            }
            (None, None) => {}
            (a, b) => prop_assert!(
                !(clear_hit || r.clear_miss),
                "ellipsoid {a:?} vs instance {b:?} on a clear case: {ray:?} axes {axes}, {r:?}"
            ),
        }
    }
}

#[test]
fn general_quadric_equals_the_specialised_forms() {
    let mut rng = Rng(99);
    for kind in [0usize, 1, 3, 5, 6, 7] {
        for _ in 0..2_000 {
            let size = rng.log_uniform(1e-2, 1e3);
            let case = make(kind, size);
            let s = size;
            // The same surface as a general quadric, clipped to the y range.
            let (coeffs, clip_y): ([f64; 10], Option<(f64, f64)>) = match kind {
                0 => ([1.0 / (4.0 * s * s), 1.0 / (s * s), 4.0 / (s * s), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0], None),
                1 => ([1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -s * s], Some((-s, 2.0 * s))),
                3 => {
                    let k2 = (30f64.to_radians().tan() as f32 as f64).powi(2);
                    ([1.0, -k2, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], Some((0.0, 2.0 * s)))
                }
                5 => ([1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -s / 2.0, 0.0, 0.0], Some((0.0, 2.0 * s))),
                6 => ([1.0, -1.0 / 2.25, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -s * s], Some((-s, s))),
                _ => ([1.0, -4.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, s * s], Some((-2.0 * s, 2.0 * s))),
            };
            let clip = clip_y.map(|(y0, y1)| {
                let big = 1e3 * s;
                lancer::Aabb::new(DVec3::new(-big, y0, -big).as_vec3(), DVec3::new(big, y1, big).as_vec3())
            });
            let q = Quadric::new(coeffs, clip).unwrap();
            let family = rng.below(3);
            let ray = sample_ray(&case, &mut rng, family);
            // Compare side hits only: the quadric has no caps.
            let a = case.shape.intersect(&ray).filter(|h| h.prim == 0);
            let b = q.intersect(&ray);
            let r = reference(&case, &ray);
            let clear = r.first.is_some_and(|f| f.1);
            if let (Some(a), Some(b)) = (a, b) {
                let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
                let e = U * ((o - case.center).length() + case.size);
                let n = case.shape.gradient_f64(o + d * a.t as f64).normalize();
                let sin = n.dot(d.normalize()).abs();
                if clear && sin > 1e-3 {
                    let along = (a.t as f64 - b.t as f64).abs() * d.length();
                    assert!(along <= 2.0 * HIT_BOUND * e / sin, "{}: t {} vs quadric {}: {ray:?}", case.name, a.t, b.t);
                    // Both normals are gradients at points within HIT_BOUND·E of
                    // the surface and of each other's along-ray distance: they
                    // differ by that over the smallest curvature radius (≥ L/8
                    // for these shapes), plus rounding.
                    let tol = 1e-5 + 8.0 * 2.0 * HIT_BOUND * e / sin / case.size;
                    let diff = (a.normal - b.normal).length() as f64;
                    assert!(diff < tol, "{}: {a:?} vs {b:?}: {diff:e} > {tol:e}", case.name);
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------
// (e) The quick reject

#[test]
fn quick_reject_never_rejects_a_hit_and_does_reject() {
    let mut rng = Rng(5);
    let mut rejected = 0;
    for kind in 0..KINDS {
        for _ in 0..5_000 {
            let size = rng.log_uniform(1e-3, 1e4);
            let case = make(kind, size);
            let family = rng.below(3);
            let mut ray = sample_ray(&case, &mut rng, family);
            if rng.below(2) == 0 {
                // Aimed anywhere within 5 sizes: many miss the bounding sphere.
                let target = case.center + rng.unit().as_dvec3() * case.size * rng.range(0.0, 5.0);
                ray.dir = ((target - ray.origin.as_dvec3()).normalize() * rng.log_uniform(1e-3, 1e3)).as_vec3();
            }
            let hit = case.shape.intersect(&ray).is_some();
            let r = reference(&case, &ray);
            let may = case.shape.quick_reject_passes(&ray);
            assert!(may || (!hit && r.first.is_none()), "{}: rejected a hit: {ray:?}", case.name);
            rejected += !may as usize;
        }
    }
    assert!(rejected > 1000, "the reject never fired ({rejected})");
    // Lines just outside the bounding sphere of a unit ellipsoid (radius 2):
    // distance 2·(1 + 1e-5) from the centre are rejected.
    let e = Ellipsoid::new(Vec3::new(2.0, 1.0, 0.5)).unwrap();
    for i in 0..100 {
        let a = i as f32 * 0.0628;
        let side = Vec3::new(a.cos(), a.sin(), 0.0);
        let o = side * 2.0 * (1.0 + 1e-5) + Vec3::new(0.0, 0.0, 10.0);
        assert!(!e.may_hit(&Ray::new(o, -Vec3::Z)), "{o}");
        let o = side * 2.0 * (1.0 - 1e-6) + Vec3::new(0.0, 0.0, 10.0);
        assert!(e.may_hit(&Ray::new(o, -Vec3::Z)), "{o}");
    }
}
