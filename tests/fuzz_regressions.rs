//! Regressions from the fuzz targets (`fuzz/`, `fuzz-checks/`): each case is the
//! minimised finding, stated as the contract it broke. The raw inputs are also in
//! `fuzz/corpus/<target>/`, replayed by `fuzz-checks/tests/replay.rs`.

use lancer::accel::{Accel, AccelKind, AnyAccel, BruteForce};
use lancer::glam::Vec3;
use lancer::numeric::{polynomial_roots, polynomial_roots_in};
use lancer::optics::{fresnel_dielectric, fresnel_schlick, refract, total_internal_reflection};
use lancer::{
    Aabb, ConvexPolygon, Cylinder, Disk, FillRule, Hit, Hyperboloid, Paraboloid, Plane, Polygon, Quadric, Ray, Shape,
    Sheets, Triangle, TriangleMesh,
};

/// `shapes`: a needle cylinder (radius 2.5·10⁻¹⁰, height 19) and a ray passing
/// 5.7·10⁻⁵ from its axis, 9 units from its middle: the origin used to be moved
/// to the ray's point nearest the box centre, ~10 q-units along the ray, and the
/// quadratic formed there reported a side hit 7.5·10⁻⁵ from the axis.
#[test]
fn needle_cylinder_far_from_its_middle() {
    let c = Cylinder::new(2.5e-10, -8.557714, 10.677445, true).unwrap();
    let ray =
        Ray::new(Vec3::new(6.6611325e-28, 1.1869205e-22, 5.7177735e-5), Vec3::new(-1771.3445, 1804.343, -2.5288086));
    assert!(c.intersect(&ray).is_none(), "{:?}", c.intersect(&ray));
    assert!(!c.occluded(&ray));
    // Still hit when aimed at the axis there.
    let hit = c.intersect(&Ray::new(Vec3::new(1e-6, 9.0, 0.0), Vec3::new(-1.0, 0.0, 0.0))).expect("head-on");
    assert!((hit.t - 1e-6).abs() < 1e-9, "{hit:?}");
}

/// `shapes`: a plane whose unit normal has a component that rounds to exactly
/// −1 (the others ~2·10⁻⁴ and 10⁻³⁵) got a flat box x ∈ [0, 0], though it is
/// tilted; its hits (here at x ≈ −7.6·10³⁴) lay outside its bounds, which an
/// accelerator would have culled.
#[test]
fn nearly_axis_aligned_plane_is_unbounded() {
    let p = Plane::new(Vec3::ZERO, Vec3::new(-1.0, 1.5823075e-35, -0.00022527279)).unwrap();
    assert_eq!(p.normal().x, -1.0);
    let b = p.bounds();
    assert!(b.min.x == f32::NEG_INFINITY && b.max.x == f32::INFINITY, "{b:?}");
    // An exactly aligned one keeps its flat box.
    let q = Plane::new(Vec3::new(2.0, 0.0, 0.0), -Vec3::X).unwrap();
    assert_eq!((q.bounds().min.x, q.bounds().max.x), (2.0, 2.0));
}

/// `shapes`: a nonzero-rule polygon of size 10⁻¹⁹ (normal (0.17, 0.02, −0.985))
/// hit along d = (0, 0, −10⁻⁴⁵), the smallest subnormal, from 8.8·10⁻¹⁶ above
/// it: n·d, formed in f32, was subnormal and rounded to 1.4·10⁻⁴⁵ (1.5% off), so
/// t = 6.2·10²⁹ put the hit point 10⁻¹⁷ off the plane, 10⁵ box tolerances
/// outside `bounds()` (and the disk, which projects that point into its plane,
/// 20 radii from its centre, missed). The ray–plane t all planar shapes share is now formed in
/// f64; each of them is held to it here.
#[test]
fn planar_hits_along_a_subnormal_direction() {
    let n = Vec3::new(0.17115708, 0.020657321, -0.9850272).normalize();
    let (a, b) = n.any_orthonormal_pair();
    let (size, center) = (1e-19f32, Vec3::new(-3.2441409e-22, 7.025635e-22, 4.0000004e-22));
    let pentagon: Vec<Vec3> = (0..5)
        .map(|i| {
            let angle = i as f32 * core::f32::consts::TAU / 5.0;
            center + (a * angle.cos() + b * angle.sin()) * size
        })
        .collect();
    let shapes: [(&str, Box<dyn Shape>); 5] = [
        ("polygon (nonzero)", Box::new(Polygon::with_rule(&pentagon, FillRule::NonZero).unwrap())),
        ("polygon (even-odd)", Box::new(Polygon::new(&pentagon).unwrap())),
        ("convex polygon", Box::new(ConvexPolygon::new(&pentagon).unwrap())),
        ("disk", Box::new(Disk::new(center, n, size).unwrap())),
        ("plane", Box::new(Plane::new(center, n).unwrap())),
    ];
    let (n64, c64) = (n.as_dvec3(), center.as_dvec3());
    for dz in [-1e-45f32, -3e-45, -1e-40, -1e-30] {
        let ray = Ray::new(Vec3::new(center.x, center.y, 8.827272e-16), Vec3::new(0.0, 0.0, dz));
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let want = n64.dot(c64 - o) / n64.dot(d);
        for (name, shape) in &shapes {
            let hit = shape.intersect(&ray).unwrap_or_else(|| panic!("{name}: no hit for d_z = {dz:e}"));
            // t rounded once from an f64 quotient of well-conditioned dot products
            // (the offset is along the normal's large component): within 2u = ε, and
            // the plane through the rounded vertices is within u·|centre| of this one.
            assert!(rel(hit.t, want) <= f32::EPSILON as f64, "{name}, d_z = {dz:e}: t = {:e}, want {want:e}", hit.t);
            // So the hit point is inside the box up to the ray's rounding
            // (4u·(|o| + |t·d|), the shape contract's tolerance).
            let p = o + d * hit.t as f64;
            let (lo, hi) = (shape.bounds().min.as_dvec3(), shape.bounds().max.as_dvec3());
            let tol = 2.0 * f32::EPSILON as f64 * (o.abs().max_element() + (d * hit.t as f64).abs().max_element());
            assert!(p.cmpge(lo - tol).all() && p.cmple(hi + tol).all(), "{name}, d_z = {dz:e}: {p} outside {lo}..{hi}");
        }
    }
}

/// `shapes`: a disk whose stored unit normal has a component that rounds to
/// exactly 1 (n = (0, 2.4·10⁻⁴, 1)) got the half extent r·√(1 − n_z²) = 0 along
/// z, a flat box, though it is tilted: hit points 12 box tolerances outside it.
#[test]
fn nearly_axis_aligned_disk_has_a_thick_box() {
    let d = Disk::new(Vec3::new(2.5543965e-9, 0.0, 0.0006670791), Vec3::new(0.0, 0.00024414063, 1.0), 0.013).unwrap();
    let b = d.bounds();
    // The rim reaches r·|n_y| = 3.2·10⁻⁶ above and below the centre along z.
    let reach = 0.013 * 0.00024414063f64;
    assert!((b.max.z - b.min.z) as f64 >= 2.0 * reach * (1.0 - 1e-6), "{b:?}");
    // A ray hitting near the rim (3.1·10⁻⁶ below the centre): its hit point is
    // inside the box up to the contract's 4u·(|o| + |t·d|) ≈ 4.8·10⁻⁷.
    let ray = Ray::new(Vec3::new(0.0, -0.0129, 1.0), Vec3::new(0.0, 0.0, -1.0));
    let hit = d.intersect(&ray).expect("hits near the rim");
    let (p, tol) = (ray.at(hit.t), 4.0 * 2.0 * f32::EPSILON / 2.0);
    assert!(p.cmpge(b.min - tol).all() && p.cmple(b.max + tol).all(), "{p:?} outside {b:?}");
}

/// `optics`: with negative indices (n₁ = −7.28 < n₂ = −2.47) the TIR predicate
/// held and refract gave no ray, but Schlick's form (which tests TIR only for
/// n₁ > n₂) returned 0.24. Invalid indices now reflect everything in both forms.
#[test]
fn fresnel_of_invalid_indices_is_one() {
    let (cos, n1, n2) = (0.81649655, -7.2785645, -2.4660645);
    assert!(total_internal_reflection(cos, n1, n2));
    assert!(refract(Vec3::new(0.0, -cos, (1.0 - cos * cos).sqrt()), Vec3::Y, n1, n2).is_none());
    for (n1, n2) in [(n1, n2), (-2.2262364e-37, -1.917669e-37), (0.0, 1.5), (1.0, f32::NAN), (f32::INFINITY, 1.0)] {
        assert_eq!(fresnel_dielectric(cos, n1, n2), 1.0, "{n1} {n2}");
        assert_eq!(fresnel_schlick(cos, n1, n2), 1.0, "{n1} {n2}");
    }
    assert!((fresnel_schlick(1.0, 1.0, 1.5) - 0.04).abs() < 1e-6);
}

/// `roots`: −1.7·10⁻⁴x + 3.4·10³⁸x³ has roots 0, ±7.15·10⁻²²; the derivative's
/// 3·c₃ overflowed f32, so no critical points were found and only 0 was returned.
#[test]
fn derivative_overflow_keeps_the_roots() {
    let c = [0.0f32, -0.00017387695, 0.0, 3.4028235e38, 0.0];
    let r = polynomial_roots(&c);
    let want = (0.00017387695f64 / 3.4028235e38f64).sqrt();
    assert_eq!(r.len(), 3, "{r:?}");
    assert!((r.as_slice()[0] as f64 + want).abs() <= 1e-6 * want, "{r:?}");
    assert_eq!(r.as_slice()[1], 0.0);
    assert!((r.as_slice()[2] as f64 - want).abs() <= 1e-6 * want, "{r:?}");
}

/// Brute force and every accelerator on `mesh` for `ray`: the same answer, a hit.
fn every_accel_hits(mesh: &TriangleMesh, ray: &Ray) -> Hit {
    let want = BruteForce::build(mesh, &()).intersect(mesh, ray).expect("brute force hits");
    for kind in AccelKind::ALL {
        let accel = AnyAccel::build(mesh, &kind);
        let got = accel.intersect(mesh, ray);
        assert_eq!(got.map(|h| h.t), Some(want.t), "{}: {ray:?}", kind.name());
        assert!(accel.occluded(mesh, ray), "{}: occluded {ray:?}", kind.name());
    }
    want
}

/// A wall of 32 triangles in the plane x = `x`, spanning y, z in [−1, 3].
fn wall(x: f32) -> TriangleMesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            let (y, z) = (-1.0 + i as f32, -1.0 + j as f32);
            let k = positions.len() as u32;
            positions.extend([Vec3::new(x, y, z), Vec3::new(x, y + 1.0, z), Vec3::new(x, y, z + 1.0)]);
            positions.push(Vec3::new(x, y + 1.0, z + 1.0));
            indices.push([k, k + 1, k + 2]);
            indices.push([k + 1, k + 3, k + 2]);
        }
    }
    TriangleMesh::new(positions, indices).unwrap()
}

/// `accel`: direction components below 10⁻³⁰ got the slab reciprocal ±10³⁰,
/// smaller than the true one, so the slab seemed to end far too early: a ray of
/// direction (−10⁻³⁰, −10⁻³², 0) from (2, 0.5, 0.3) leaves y ∈ [0, 1] at
/// t = 5·10³¹, but the clamped test said 5·10²⁹, and every box (hence the hit at
/// t = 1.5·10³⁰) was culled.
#[test]
fn tiny_direction_components_keep_their_slabs() {
    let ray = Ray::new(Vec3::new(2.0, 0.5, 0.3), Vec3::new(-1e-30, -1e-32, 0.0));
    let (enter, exit) = Aabb::new(Vec3::ZERO, Vec3::ONE).intersect(&ray).expect("the unit box");
    assert!(enter <= 1e30 && exit >= 2e30, "{enter} {exit}");
    let hit = every_accel_hits(&wall(0.5), &ray);
    assert!((hit.t - 1.5e30).abs() <= 1e24, "{hit:?}");
}

/// `accel`: Ize's far padding 1 + 2γ(3) moves a *negative* far distance away
/// from +∞: a ray along −x from x = −8.6·10¹³ (t_min = −∞), whose distances to
/// both faces of a unit-sized box round to one value, had far < near and missed
/// the box of a hit at t ≈ −6.3·10⁻¹⁰.
#[test]
fn negative_far_distances_are_padded_outward() {
    let ray = Ray::with_interval(
        Vec3::new(-8.645019e13, 0.5, 0.3),
        Vec3::new(-1.3675447e23, 0.0, 0.0),
        f32::NEG_INFINITY,
        f32::INFINITY,
    );
    assert!(Aabb::new(Vec3::splat(-1.0), Vec3::ONE).intersect(&ray).is_some());
    let hit = every_accel_hits(&wall(0.0), &ray);
    assert!(hit.t < 0.0 && (hit.t as f64 + 8.645019e13 / 1.3675447e23).abs() <= 1e-15, "{hit:?}");
}

/// Relative distance.
fn rel(x: f32, want: f64) -> f64 {
    if want == 0.0 { (x as f64).abs() } else { ((x as f64 - want) / want).abs() }
}

/// `roots`: the closed-form quadratic of the degree ≤ 4 solver ran in f32 after
/// scaling the coefficients by a power of two, and h² (or a·c) underflowed when
/// the coefficients lay ~10³⁰ apart: 7.1x + 1.2·10³⁰x² came out with half its
/// non-zero root, 6.9·10³⁴ − 1.7·10⁻²⁸x² with the double root 0 instead of
/// ±6.4·10³⁰. It now runs in f64.
#[test]
fn quadratics_with_coefficients_far_apart() {
    let r = polynomial_roots(&[0.0f32, 7.1054688, 1.1955685e30]);
    let want = -7.1054688f64 / 1.1955685e30f32 as f64;
    assert_eq!(r.len(), 2, "{r:?}");
    assert!(rel(r.as_slice()[0], want) <= 1e-6 && r.as_slice()[1] == 0.0, "{r:?} vs {want:e}");
    let r = polynomial_roots(&[6.892334e34f32, 0.0, -1.6926082e-28]);
    let want = (6.892334e34f32 as f64 / 1.6926082e-28f32 as f64).sqrt();
    assert_eq!(r.len(), 2, "{r:?}");
    assert!(rel(r.as_slice()[0], -want) <= 1e-6 && rel(r.as_slice()[1], want) <= 1e-6, "{r:?} vs ±{want:e}");
    // Through the interval form (c₃ = 0 lowers the degree): roots 0 and 4.3·10⁻³⁸, not 2.1·10⁻³⁸.
    let r = polynomial_roots_in(&[0.0f32, -0.03173828, 7.411377e35, 0.0], 0.0, 1e-4);
    let want = 0.03173828f32 as f64 / 7.411377e35f32 as f64;
    assert!(r.len() == 2 && r.as_slice()[0] == 0.0 && rel(r.as_slice()[1], want) <= 1e-6, "{r:?} vs {want:e}");
}

/// `roots`: Fujiwara's bound took |c₀/c₃|^{1/3} of a ratio that underflowed f32
/// (−4·10⁻²⁶ + 8·10²⁴x³: 5·10⁻⁵¹), so the search interval collapsed to ±10⁻³⁸
/// and the root 1.7·10⁻¹⁷ was missed.
#[test]
fn root_bound_of_tiny_ratios() {
    for (c0, c3) in [(-3.9631346e-26f32, 7.96875e24f32), (-3.9631346e-26, 7.96875e31), (-7.2456054e-26, -3.980713e26)] {
        let r = polynomial_roots(&[c0, 0.0, 0.0, c3]);
        let want = (-(c0 as f64) / c3 as f64).cbrt();
        assert!(r.len() == 1 && rel(r.as_slice()[0], want) <= 1e-6, "{c0} + {c3}x³: {r:?} vs {want:e}");
    }
    // x⁴ − 10⁻⁴⁵: |c₀|/2 is 0 in f32, its fourth root is not.
    let r = polynomial_roots(&[-1e-45f32, 0.0, 0.0, 0.0, 1.0]);
    assert_eq!(r.len(), 2, "{r:?}");
}

/// `roots`: 10⁻⁴⁵x³ + 9.1·10⁻¹⁴x² − 359x (roots −6.5·10³¹, 0, 3.96·10¹⁵) gave
/// [−4.3·10³¹ twice, 3.96·10¹⁵]: at the critical point −4.3·10³¹ Horner
/// overflowed f32 and the reversed form xⁿ·r(1/x) underflowed (its value is
/// ~10⁻⁴⁵), so p was computed as exactly 0 there — a "touching double root" —
/// and the piece holding 0 was skipped. Values are now computed in f64, where
/// neither can happen for f32 coefficients.
#[test]
fn evaluation_neither_overflows_nor_underflows() {
    let c = [0.0f32, -359.0816, 9.0782125e-14, 1e-45];
    let want = polynomial_roots(&c.map(|x| x as f64));
    assert_eq!(want.len(), 3, "{want:?}");
    for r in [polynomial_roots(&c), polynomial_roots_in(&c, f32::MIN, f32::MAX)] {
        assert_eq!(r.len(), 3, "{r:?} vs {want:?}");
        for (&x, &w) in r.as_slice().iter().zip(want.as_slice()) {
            // Simple, well-separated roots: κ ≈ 1, so 2u + γ(6)·κ ≈ 1.2·10⁻⁷ (f32's u).
            assert!(rel(x, w) <= 2.5e-7, "{r:?} vs {want:?}");
        }
        assert_eq!(r.as_slice()[1], 0.0);
    }
}

/// `roots`: −2.9·10³⁸ − 1.1·10²⁸x − 7.9·10¹⁶x² + 1.5·10⁶x³ (one real root,
/// 1.25·10¹¹) gave a double root at the critical point −3.6·10¹⁰ too, where
/// p = −5.2·10³⁷: Horner's bound Σ|cᵢ||x|ⁱ = 8.7·10³⁸ overflowed f32 there, and
/// |p̂| ≤ ∞ read as touching zero. The bound is now summed in f64.
#[test]
fn error_bound_overflow_is_no_double_root() {
    let c = [-2.9240262e38f32, -1.1454564e28, -7.879497e16, 1505888.6];
    let want = polynomial_roots(&c.map(|x| x as f64));
    assert_eq!(want.len(), 1, "{want:?}");
    let r = polynomial_roots(&c);
    assert!(r.len() == 1 && rel(r.as_slice()[0], want.as_slice()[0]) <= 2.5e-7, "{r:?} vs {want:?}");
}

/// `watertight`: with the conservative slab test a line whose only moving axes
/// have directions below 10⁻³⁰ (and t_min = −∞) enters the grid's box at
/// t = −∞; the grid then took its start cell from the point at −∞ (NaN) and
/// leaked. Here the line lies inside the box between two walls.
#[test]
fn grid_walk_from_an_infinite_entry() {
    let (a, b) = (wall(0.0), wall(1.0));
    let n = a.positions().len() as u32;
    let positions = [a.positions(), b.positions()].concat();
    let indices = a.indices().iter().copied().chain(b.indices().iter().map(|t| t.map(|i| i + n))).collect();
    let mesh = TriangleMesh::new(positions, indices).unwrap();
    let ray =
        Ray::with_interval(Vec3::new(0.5, 0.5, 0.25), Vec3::new(-1e-32, 0.0, 1e-33), f32::NEG_INFINITY, f32::INFINITY);
    let hit = every_accel_hits(&mesh, &ray);
    // The first crossing on the whole line: the wall x = 1, at t = −5·10³¹.
    assert!((hit.t as f64 + 5e31).abs() <= 1e26, "{hit:?}");
}

/// `torus` fuzz target: an instance whose matrix mixes entries of 10³⁸ and
/// 10⁻⁴² brought a unit normal back 21u short of unit length (the inverse
/// transpose's product and its length were formed in f32). Normals are now
/// transformed and renormalised in f64: unit within 2u for any finite matrix.
#[test]
fn normals_stay_unit_under_extreme_matrices() {
    let rows = [
        0.0,
        -3.4028234663852886e38,
        0.0,
        -2.4410619248538313e-42,
        -154956061474816.0,
        -3.1184083582047606e-7,
        6.295897794000671e-38,
        0.0,
        8.532715127281235e19,
        1.3833007656005591e-11,
        -5.206349556614146e25,
        610644558610432.0,
    ];
    let t = lancer::Transform::from_rows(rows).expect("invertible");
    for n in [Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(0.6, 0.0, -0.8), Vec3::new(0.0, 1.0, -1.8e-6).normalize()] {
        for m in [t.normal(n), t.normal_to_object(n)] {
            let len = m.as_dvec3().length();
            assert!((len - 1.0).abs() <= 2.0 * f64::from(f32::EPSILON), "|{m}| = {len} for {n}");
        }
    }
}

/// How far `ray`'s hit point (o + t·d in f64) lies outside `shape.bounds()`, in
/// units of u·(|o| + |t·d| + the box's magnitude): the `shapes` target's measure
/// (it fails above 4).
fn box_excess(shape: &dyn Shape, ray: &Ray, t: f32) -> f64 {
    let b = shape.bounds();
    let (o, td) = (ray.origin.as_dvec3(), ray.dir.as_dvec3() * t as f64);
    let p = o + td;
    let mag = o.abs().max_element() + td.abs().max_element() + b.max_abs() as f64;
    let out = (b.min.as_dvec3() - p).max(p - b.max.as_dvec3()).max_element().max(0.0);
    out / (mag * f32::EPSILON as f64 / 2.0)
}

/// `shapes`: the axial kernel (hyperboloids, paraboloid, cone, cylinder) rounded
/// its parameters in the scaled frame to f32, and a needle shape's (a/c)² and
/// γ·s² underflowed to 0: the two-sheet hyperboloid a = 3.5·10⁻³⁰, c = 3.5·10¹²
/// (its range inside the gap between the sheets: no surface at all) became a
/// zero-radius cylinder, and the one-sheet ring of waist 1.2·10⁻³⁸, c = 0.69 got
/// zero-radius bounds and reported a hit inside its waist. The parameters are
/// now f64 (and the kernel's arithmetic): the empty one is refused, the ring
/// keeps its radius, misses the fuzz ray and is hit where it is.
#[test]
fn needle_hyperboloids_keep_their_parameters() {
    assert!(
        Hyperboloid::new(Sheets::Two, 3.520966e-30, 3451172000000.0, -3.0891978e-30, 6.5957225e-30, true).is_none()
    );
    let a = 1.1754944e-38f32;
    let ring = Hyperboloid::new(Sheets::One, a, 0.69285095, -0.0, a, false).unwrap();
    let b = ring.bounds();
    assert!(b.max.x >= a && b.min.z <= -a, "{b:?}");
    let ray = Ray::with_interval(
        Vec3::new(0.0, 6.504542e-39, 6.2707e-40),
        Vec3::splat(-6.706823e-22),
        f32::NEG_INFINITY,
        f32::INFINITY,
    );
    assert!(ring.intersect(&ray).is_none(), "{:?}", ring.intersect(&ray));
    assert!(!ring.occluded(&ray));
    let ray = Ray::new(Vec3::new(8.0 * a, 0.5 * a, 0.0), -Vec3::X);
    let hit = ring.intersect(&ray).expect("the ring from outside");
    assert!(rel(hit.t, 7.0 * a as f64) <= 1e-6, "{hit:?}");
}

/// `shapes`: a paraboloid of rim radius 4.5·10⁻²⁶ and depth 1.2·10⁻³⁸ (y extent
/// 10⁻¹³ of its radius) accepted side hits whose y was within 2u of the shifted
/// origin's |y| (≈ 10⁻³ in the scaled frame, the whole range 4.5·10⁻¹³): for
/// rays passing above the rim it reported the unclipped bowl's crossing, 100
/// radii away (ρ² = β·y magnifies a y error by β/2ρ ≈ 10¹²). In f64 the band is
/// 8u₆₄, and hit points must also lie in the bounds.
#[test]
fn flat_paraboloid_rejects_hits_above_its_rim() {
    let bowl = Paraboloid::new(4.454834e-26, 1.1754944e-38, false).unwrap();
    for ray in [
        Ray::new(Vec3::new(5.0389922e-24, 5.877472e-39, 0.0), Vec3::new(-7.310725e-26, 4.138464e-29, 4.5268592e-29)),
        Ray::new(Vec3::new(0.0, 2.5135765e-29, 6.4347557e-27), Vec3::new(-4.053896e-28, -2.5135766e-32, -6.434756e-30)),
    ] {
        assert!(bowl.intersect(&ray).is_none(), "{:?}", bowl.intersect(&ray));
        assert!(!bowl.occluded(&ray));
    }
    // Straight down at half the rim radius: the bowl at y = h/4.
    let (r, h) = (4.454834e-26f32, 1.1754944e-38f32);
    let ray = Ray::new(Vec3::new(0.5 * r, h, 0.0), -Vec3::Y);
    let hit = bowl.intersect(&ray).expect("inside the rim");
    assert!(rel(hit.t, 0.75 * h as f64) <= 1e-6, "{hit:?}");
}

/// `shapes`: a two-sheet hyperboloid whose range ends exactly at the upper
/// vertex (a = c = y_max = 39.27521): the f32-rounded γ made ρ²(y_max) < 0, so
/// the bounds left out the upper sheet's one point, and a ray down the axis
/// (direction 6·10⁻²⁷, t ≈ 10³⁰) was reported there, 78 units outside them. In
/// f64 ρ²(y_max) = 0 exactly; and where the rounding does put an end just off
/// the surface (a ≠ c: (a/c)²·c² − a² = −4·10⁻¹⁶), the side's rim band would
/// still accept the vertex, so hit points must also lie in the bounds.
#[test]
fn two_sheet_vertex_at_the_end_of_the_range() {
    let c = 39.27521f32;
    let h = Hyperboloid::new(Sheets::Two, c, c, -39.29847, c, false).unwrap();
    let ray = Ray::new(Vec3::new(0.0, 5742.721, 0.0), Vec3::new(-1.489991e-39, -5.782008e-27, 0.0));
    if let Some(hit) = h.intersect(&ray) {
        assert!(box_excess(&h, &ray, hit.t) <= 4.0, "{hit:?} outside {:?}", h.bounds());
    }
    let (a, c) = (1.4773895f32, 1.6830851f32);
    let h = Hyperboloid::new(Sheets::Two, a, c, -1.5 * c, c, false).unwrap();
    let ray = Ray::new(Vec3::new(0.0, 3.0 * c, 0.0), -Vec3::Y);
    let hit = h.intersect(&ray).expect("the lower sheet");
    assert!(box_excess(&h, &ray, hit.t) <= 4.0, "{hit:?} outside {:?}", h.bounds());
    assert!(rel(hit.t, 4.0 * c as f64) <= 1e-6, "{hit:?}");
}

/// `shapes`: a general quadric (an ellipsoid of size ~1 and 10⁻⁸ along z)
/// clipped to a box 3·10²⁵ long: the scale followed the box, and in f32 its
/// coefficients b/s and k spanned more than f32's range (b underflowed to a
/// subnormal, k to 0), so its bounds reached z = 2·10²¹ and a ray along the
/// clip segment from the quadric's one point on it (the origin, F = C·z² there)
/// was reported hit at t = 4.7·10³⁰. The coefficients are now f64.
#[test]
fn quadric_clipped_to_a_huge_box() {
    let k = [
        3.056640625,
        3.068359375,
        1.0288085633440154e17,
        0.0,
        4.23291015625,
        -1.396728515625,
        -3.667724609375,
        0.030517578125,
        0.0,
        0.0,
    ];
    let clip = Aabb::new(Vec3::ZERO, Vec3::new(0.0, 0.0, 3.2599792e25));
    let q = Quadric::new(k, Some(clip)).unwrap();
    let ray = Ray::new(Vec3::ZERO, Vec3::new(-0.0, 0.0, 1.1529215e-9));
    assert!(q.intersect(&ray).is_none(), "{:?}", q.intersect(&ray));
    assert!(!q.occluded(&ray));
    // The ellipsoid's z half-extent is ~10⁻⁸: so are the bounds.
    assert!(q.bounds().max.z < 1e-6, "{:?}", q.bounds());
}

/// `shapes` (found after the f64 kernel): a general quadric whose centre
/// −½A⁻¹b lies far outside its clip box (y = −10¹⁶ for a box in y ∈ [0, 1.3·10⁴];
/// 10³⁴ for one at 10¹⁹, A nearly singular) was expanded about that centre, and
/// the origin shift toward it moved along the ray by as much: σ ≈ −τ_c
/// cancelled, and hits were reported 28 and 1.8·10⁵ tolerances outside the
/// bounds. The centre is now clamped into the clip box.
#[test]
fn quadric_centre_outside_its_clip_box() {
    let cases = [
        (
            [
                -5.55078125,
                5.0927734375,
                7.829345703125,
                0.0,
                0.0,
                0.0,
                3.068359375,
                1.0148925257075917e17,
                0.0,
                4.23291015625,
            ],
            Aabb::new(Vec3::new(-2410.5586, 0.0, -6329.9814), Vec3::new(13512.359, 13414.184, 13512.359)),
            Ray::new(Vec3::new(0.0, 120801.29, 104644.38), Vec3::new(0.0, -1.2235669e-20, -1.0837128e-20)),
        ),
        (
            [
                0.0,
                0.0,
                -3.081298978832777e-24,
                -6.199951171875,
                -6.902099609375,
                3.943115234375,
                2.0498046875,
                -6.13720703125,
                -6.114990515056029e34,
                -6.880859375,
            ],
            Aabb::new(Vec3::new(-6.9021e18, -2.2966678e-28, -80089470000000.0), Vec3::ZERO),
            Ray::new(
                Vec3::new(-4.416634e19, 2.9295392e19, -4.7492785e19),
                Vec3::new(7584291500000.0, -5457036000000.0, 8846771000000.0),
            ),
        ),
    ];
    for (k, clip, ray) in cases {
        let q = Quadric::new(k, Some(clip)).unwrap();
        if let Some(hit) = q.intersect(&ray) {
            assert!(box_excess(&q, &ray, hit.t) <= 4.0, "{hit:?} outside {:?}", q.bounds());
        }
    }
}

/// `shapes` fuzz target: a mesh at scale 10⁻²⁹ with per-vertex normals of that
/// size gave a shading normal of length 1 − 1.7·10⁻⁴ (interpolated and
/// normalised in f32, where their squares underflow). Now in f64: unit within 2u.
#[test]
fn tiny_vertex_normals_interpolate_to_unit_shading_normals() {
    let s = 3e-21f32; // squares ~10⁻⁴¹: subnormal in f32, a few bits left
    // A unit triangle (the normals' magnitude is what matters).
    let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
    let mesh = TriangleMesh::new(positions, vec![[0, 1, 2]]).unwrap();
    let mesh = mesh.with_normals(vec![Vec3::new(0.0, -s, -s), Vec3::new(-1e-3 * s, -s, -s), Vec3::Z * s]).unwrap();
    let ray = Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z);
    let hit = mesh.intersect(&ray).expect("the triangle");
    let n = mesh.shading_normal(&hit);
    assert!((n.as_dvec3().length() - 1.0).abs() <= 2.0 * f64::from(f32::EPSILON), "{n}");
}

/// `shapes`: long thin triangles seen from far away or along a huge direction.
/// The watertight test's t, the barycentric average of the vertices' depths after
/// the f32 translation to the ray origin, carried that translation's error times
/// the depth slope across the needle: hit points 20, 34 and 2770 tolerances outside
/// the bounds (the worst a needle 7.7·10⁶ long and ~50 wide seen from 7·10⁷ away,
/// its t 10⁵ units off the triangle). Hit/miss was right. t now comes from the
/// triangle's plane in f64: on the plane to f32 rounding, inside the box, in every
/// accelerator.
#[test]
fn needle_triangles_seen_from_far_get_their_plane_t() {
    let cases = [
        (
            [
                Vec3::new(0.0, 6.60791e-5, 31345214.0),
                Vec3::new(1.1754944e-38, 31376.953, 1.387207e-26),
                Vec3::new(0.93177474, -1.7403572, -1.1832453),
            ],
            Ray::new(
                Vec3::new(1966729.1, -1935735.8, 19521884.0),
                Vec3::new(-1.9821538e-23, 1.9667285e-23, -3.879468e-23),
            ),
        ),
        (
            [
                Vec3::new(-0.0025975509, -0.0026460278, -0.012387542),
                Vec3::new(5.9021284e-5, -0.00864833, 0.0085827),
                Vec3::new(1.0399434e-8, 9.540315e-11, 288.62305),
            ],
            Ray::with_interval(
                Vec3::new(-398.49185, -398.49493, -254.18915),
                Vec3::new(4.6726544e22, 4.6726544e22, 4.6726544e22),
                f32::NEG_INFINITY,
                f32::INFINITY,
            ),
        ),
        (
            [
                Vec3::new(-129.1249, -129.1249, -129.1249),
                Vec3::new(0.0, 0.0, -7655029.5),
                Vec3::new(-129.1249, -94.33468, -94.19878),
            ],
            Ray::with_interval(
                Vec3::new(-38848490.0, -35882576.0, -45322320.0),
                Vec3::new(6.5010175e16, 6.0046924e16, 6.9438635e16),
                1.7769072e-15,
                4.4548338e27,
            ),
        ),
    ];
    for (v, ray) in cases {
        needle_hit_has_its_plane_t(v, ray);
    }
}

/// `shapes` (found after the plane t): a needle 8·10⁵ long and 10⁻² wide whose
/// first vertex is its tip. The plane's normal was formed there, from the two long
/// edges, where its f64 error bound 2⁻⁵²/sin(angle) failed the accuracy test, and
/// the watertight t stayed, 939 tolerances off. The normal is now formed at the
/// vertex of the largest angle.
#[test]
fn needle_seen_from_its_tip_gets_its_plane_t() {
    let v = [
        Vec3::new(-7.7977355e-36, 809570.3, -0.0005141602),
        Vec3::splat(-0.0012091775),
        Vec3::new(0.0073726624, -0.006897846, 0.004233505),
    ];
    let ray =
        Ray::new(Vec3::new(-4231.712, 1.0000001, -5804.7314), Vec3::new(4.823829e-21, 1.0586965e-20, 6.6169465e-21));
    needle_hit_has_its_plane_t(v, ray);
}

/// Every accelerator hits the one-triangle mesh `v` inside its box, at the f64
/// plane t from the f32 data to within f32 rounding.
fn needle_hit_has_its_plane_t(v: [Vec3; 3], ray: Ray) {
    let mesh = TriangleMesh::new(v.to_vec(), vec![[0, 1, 2]]).unwrap();
    let hit = every_accel_hits(&mesh, &ray);
    let excess = box_excess(&mesh, &ray, hit.t);
    assert!(excess <= 4.0, "{excess:.1} tolerances outside {:?}: {hit:?}", mesh.bounds());
    // The plane t in f64 from the f32 data: within f32's rounding of it.
    let [a, b, c] = v.map(|x| x.as_dvec3());
    let n = (b - a).cross(c - a);
    let want = n.dot(a - ray.origin.as_dvec3()) / n.dot(ray.dir.as_dvec3());
    assert!(rel(hit.t, want) <= f32::EPSILON as f64, "t {} vs the plane's {want}", hit.t);
}

/// `shapes` (found after the plane t): a sliver 10⁻²⁸ wide beside a vertex at 7.
/// Its f64 normal, formed at that far vertex from two edges 7 long that f64
/// rounds to parallel, was noise, and the plane t put the hit 1.5·10⁷ tolerances
/// outside the bounds. The normal is now formed at the vertex of the largest
/// angle (here between the 10⁻²⁸ edge and a long one), where f64 resolves it.
#[test]
fn sliver_gets_its_normal_at_its_largest_angle() {
    let v = [Vec3::new(6.081131e-13, 2.697998, 7.010498), Vec3::ZERO, Vec3::splat(1.0940764e-28)];
    let mesh = TriangleMesh::new(v.to_vec(), vec![[0, 1, 2]]).unwrap();
    let ray = Ray::with_interval(
        Vec3::new(1.04e-43, 0.5, 2.7299803e-31),
        Vec3::new(306200.06, 8.5498416e17, 3.5299598e18),
        f32::NEG_INFINITY,
        f32::INFINITY,
    );
    let hit = every_accel_hits(&mesh, &ray);
    let excess = box_excess(&mesh, &ray, hit.t);
    assert!(excess <= 4.0, "{excess:.1} tolerances outside {:?}: {hit:?}", mesh.bounds());
}

/// `shapes` (found after the plane t): a cap sliver, a needle 3.9·10⁷ long whose
/// third vertex lies 1.9 off the segment between the other two, seen from
/// 2.6·10⁸ away. At its largest angle (near 180°, sin ≈ 3·10⁻⁷) the f64 normal is
/// still good to 10⁻⁹; a first accuracy test (2⁻³⁰ over sin·cos) refused it and
/// kept the f32 t, 16 051 tolerances off.
#[test]
fn cap_sliver_seen_from_far_gets_its_plane_t() {
    let v = [
        Vec3::new(0.0, 0.0, -7655029.5),
        Vec3::new(0.0, 6.60791e-5, 31345214.0),
        Vec3::new(0.93730354, -1.7600176, -1.1783854),
    ];
    let ray = Ray::with_interval(
        Vec3::new(117029300.0, 106707944.0, -209930720.0),
        Vec3::new(-0.019391907, -0.017681645, 0.03674854),
        f32::NEG_INFINITY,
        f32::INFINITY,
    );
    let mesh = TriangleMesh::new(v.to_vec(), vec![[0, 1, 2]]).unwrap();
    let hit = every_accel_hits(&mesh, &ray);
    let excess = box_excess(&mesh, &ray, hit.t);
    assert!(excess <= 4.0, "{excess:.1} tolerances outside {:?}: {hit:?}", mesh.bounds());
}

/// A hit's point lies in the shape's box (the contract's 4u tolerance), checked
/// with `occluded` agreeing.
fn hit_in_box(shape: &dyn Shape, ray: &Ray) -> Option<Hit> {
    let hit = shape.intersect(ray);
    assert_eq!(shape.occluded(ray), hit.is_some(), "{ray:?}");
    if let Some(h) = hit {
        let excess = box_excess(shape, ray, h.t);
        assert!(excess <= 4.0, "{excess:.1} tolerances outside {:?}: {ray:?} {h:?}", shape.bounds());
    }
    hit
}

/// `shapes` fuzz target, 10-minute run on 30f09a1 (`crash-a9bf656a…`,
/// `crash-94429ab8…`, `crash-b5e067f6…`, `crash-2fb5424a…`): triangles seen from
/// 10³..10⁵ of their size away or at grazing angles, whose f32 edge test accepts
/// rays that pass beside them within its rounding, and slivers whose plane f64
/// does not determine (their watertight t 50% off). The plane t put the point on
/// the plane up to 26 601 tolerances beside the triangle's box; t is now clamped to
/// the ray's slab interval with that box (`shape/box_clamp.rs`).
#[test]
fn triangle_hits_are_clamped_into_their_box() {
    let far = Triangle::new(
        Vec3::new(-1.6048762, -1.6038432, -1.6038432),
        Vec3::new(-8.712344, -1.7029436, -2.0978029),
        Vec3::new(-1.7039765, -1.7029436, -1.7029436),
    );
    let ray =
        Ray::new(Vec3::new(-31424.318, -31046.371, -31046.568), Vec3::new(0.0003146806, 0.00031093034, 0.00031093034));
    assert!(hit_in_box(&far, &ray).is_some(), "the edge test accepts it");
    let sliver = Triangle::new(Vec3::new(0.0, 0.0, 1.0000001), Vec3::ZERO, Vec3::new(0.0, 6.0811507e-13, 2.697998));
    let ray = Ray::with_interval(
        Vec3::new(0.011676933, 0.01239654, 1.3618666),
        Vec3::new(-1.671254e23, -1.7742473e23, -1.8416633e23),
        f32::NEG_INFINITY,
        f32::INFINITY,
    );
    assert!(hit_in_box(&sliver, &ray).is_some(), "the edge test accepts it");
    let meshes = [
        (
            vec![
                Vec3::new(-0.0012425181, -0.0012425181, -0.0012425181),
                Vec3::new(-0.0012425181, 6.767032e-5, 0.0),
                Vec3::new(-2.8432908e-7, -0.0014551962, -0.0012425181),
                Vec3::new(-0.0021572048, 0.006186432, -0.005325199),
            ],
            [2, 3, 0],
            Ray::with_interval(
                Vec3::new(459.51874, 986.51086, -597.9715),
                Vec3::new(-7.671939e26, -1.6470308e27, 9.9834126e26),
                f32::NEG_INFINITY,
                f32::INFINITY,
            ),
        ),
        (
            vec![
                Vec3::new(-3.7077756e-5, -0.0014889209, 0.0012089008),
                Vec3::new(-21450.195, -2.3383788e-37, 7.5439454e-13),
                Vec3::new(0.0014999888, -0.0068422295, -0.004203898),
            ],
            [0, 1, 2],
            Ray::with_interval(
                Vec3::new(-10712.376, 12.665151, 12.666665),
                Vec3::new(-1.3811767e-29, -1.3757277e-29, -1.3757277e-29),
                f32::NEG_INFINITY,
                f32::INFINITY,
            ),
        ),
    ];
    for (positions, tri, ray) in meshes {
        let mesh = TriangleMesh::new(positions, vec![tri]).unwrap();
        let hit = every_accel_hits(&mesh, &ray);
        let excess = box_excess(&mesh, &ray, hit.t);
        assert!(excess <= 4.0, "{excess:.1} tolerances outside {:?}: {hit:?}", mesh.bounds());
    }
}

/// `shapes` fuzz target (`crash-e7108072…`): a sliver 3.6·10⁻⁴³ high, the ray
/// grazing its plane 2·10⁻³ beside it. Its sheared edge functions are products of
/// 10⁻³ and 10⁻⁴³, which underflowed f32 to 0 or to the least subnormal with
/// either sign, and the edge test accepted the ray; below 2⁻¹⁰⁰ they are now
/// formed in f64 (exact), and it misses.
#[test]
fn subnormal_edge_functions_are_formed_in_f64() {
    let sliver =
        Triangle::new(Vec3::new(0.0, 0.0, 4.352845e-39), Vec3::new(0.0, 3.57e-43, 0.0), Vec3::new(1.0000001, 0.0, 0.0));
    let ray = Ray::new(Vec3::new(0.0, 1.8e-43, 2.2510989), Vec3::new(-1.9540786e-33, 0.0, -2.251099e-30));
    assert_eq!(hit_in_box(&sliver, &ray), None);
    // The same sliver hit: a ray through its middle along −z.
    let ray = Ray::new(Vec3::new(0.25, 1.0e-43, 1.0), Vec3::new(0.0, 0.0, -1.0));
    let hit = hit_in_box(&sliver, &ray).expect("through the middle");
    // y = 1.0·10⁻⁴³ is 71 least subnormals, the sliver's height 255 of them.
    assert!((hit.v as f64 - 0.25).abs() < 1e-6 && (hit.u as f64 - 71.0 / 255.0).abs() < 1e-6, "{hit:?}");
}

/// `shapes` fuzz target (`crash-36d15196…`, `crash-7dca7372…`): polygons not
/// planar to f32, 4·10⁵ and 3·10⁴ long, whose Newell plane leaves their vertices'
/// box where a ray meets it (6.4 and 57.9 tolerances beside it). The inside test
/// still sees the plane point; the reported t is clamped into the box.
#[test]
fn polygon_hits_are_clamped_into_their_box() {
    let cases = [
        (
            vec![
                Vec3::new(-1.1754944e-38, -425024.4, 6.081176e-13),
                Vec3::new(0.003057808, 0.003057808, 0.003057808),
                Vec3::new(1.1898086e-5, 0.0, 0.0),
                Vec3::new(1.0000001, -2.441e-42, -2.4414062e-15),
                Vec3::new(-2.7669967e-7, -0.006532326, 0.0039675967),
                Vec3::new(-0.0050492156, -0.0050492156, -0.0050492156),
                Vec3::new(-0.0050492156, -0.0050492156, -0.0050492156),
            ],
            Ray::new(Vec3::new(0.0, -212512.2, -0.0005408095), Vec3::new(-1.5672805e-24, 0.0, 0.0)),
        ),
        (
            vec![
                Vec3::new(1.0, 0.0, 32833.0),
                Vec3::new(-2.4442803e-5, -1.7276103e-5, -0.00072675146),
                Vec3::new(-0.6314402, -0.107002966, -0.10739505),
                Vec3::new(0.075441726, -0.10668558, -0.10739505),
                Vec3::new(0.507828, 0.2570951, -0.6609276),
            ],
            Ray::new(Vec3::ZERO, Vec3::new(1.2266394, -1.8688661, 16.417774)),
        ),
    ];
    for (vertices, ray) in cases {
        let polygon = Polygon::with_rule(&vertices, FillRule::NonZero).unwrap();
        assert!(hit_in_box(&polygon, &ray).is_some(), "its inside test accepts it");
    }
}

/// `shapes` fuzz target (`crash-23ce6340…`): a general quadric clipped to the
/// single point 0, 15 units from its centre, and a ray along −y from 7.3·10⁻⁹
/// above it. t = tc + σ, about the ray's point nearest the centre, cancelled to
/// 0 (the hit point the origin); it is now clamped to the ray's slab interval
/// with the bounds, which pins it to the point.
#[test]
fn quadric_clipped_to_a_point_gets_its_t() {
    let k = [0.002197265625, 0.0, 0.0, 0.0, 3717.7734375, 1.265625, -1.5241699801873754e-27, 0.030517578125, 0.0, 0.0];
    let q = Quadric::new(k, Some(Aabb::new(Vec3::ZERO, Vec3::ZERO))).unwrap();
    let ray = Ray::with_interval(
        Vec3::new(0.0, 7.3183593e-9, 0.0),
        Vec3::new(0.0, -1.1274579e19, 0.0),
        -0.055415038,
        1.636612e37,
    );
    assert!(hit_in_box(&q, &ray).is_some(), "the point is on the quadric");
}

/// `shapes` fuzz target, 10-minute run on ca18646 (`crash-ca607eaf…` and five
/// more polygons, `crash-e5b79425…` a convex polygon, `crash-70bf1487…` a mesh):
/// rays from 10¹⁴..10³⁶ away that the f32 inside or edge test accepts beside the
/// shape's box. Where the ray's slab intervals with the box are disjoint, the
/// clamp took the t nearest the box between the last slab entered and the first
/// left, ignoring the third axis: 1.7·10⁷ tolerances beside the box in it. The
/// max-norm nearest t now weighs all three axes (`box_clamp::nearest_beside`).
#[test]
fn hits_beside_the_box_get_the_nearest_point_of_all_three_axes() {
    let polygon = Polygon::with_rule(
        &[
            Vec3::new(0.015372191, -0.0041211545, -0.011251035),
            Vec3::new(0.008667281, -0.015891999, 0.007224718),
            Vec3::new(-0.015881272, 0.0088214725, 0.007059801),
            Vec3::new(-0.0039402572, 0.01532276, -0.0113825025),
            Vec3::new(0.01344606, 0.00064851006, -0.01409457),
        ],
        FillRule::EvenOdd,
    )
    .unwrap();
    let ray = Ray::new(
        Vec3::new(0.0, -699609400000000.0, -4.3247073e28),
        Vec3::new(-3.032715e-10, 6.9960935e-16, 0.043247074),
    );
    hit_in_box(&polygon, &ray);
    let positions = vec![
        Vec3::new(-6.9360435e-29, -5.3605335e-29, 2.3824595e-29),
        Vec3::new(-1.1746194e-28, 4.254066e-29, 4.272691e-29),
        Vec3::new(1.6344249e-31, 0.0, 0.0),
        Vec3::new(2.9765106e29, 0.0, 0.0),
        Vec3::new(0.0, 1.0000001, -8.808137e-5),
    ];
    let mesh = TriangleMesh::new(positions, vec![[3, 2, 4], [2, 3, 1], [0, 3, 4], [2, 1, 0], [0, 4, 2]]).unwrap();
    let ray = Ray::new(Vec3::new(-4.7060546e-30, -0.0, -2.441e-42), Vec3::new(2.65e-43, -3.97949e-40, -6.3010257e28));
    hit_in_box(&mesh, &ray);
}

/// `shapes` fuzz target, the same run (`crash-53a667cd…` and five more): a
/// triangle with a vertex at −f32::MAX, its sheared determinant 2.9·10³⁸, whose
/// reciprocal 3.5·10⁻³⁹ is subnormal and keeps 17 bits: u = 1 + 2⁻²², v = 4·10⁻⁹.
/// Beyond 2¹²⁶ the ratios are now formed in f64.
#[test]
fn barycentrics_of_a_determinant_beyond_2_126_stay_in_range() {
    let tri = Triangle::new(Vec3::new(0.0, 0.0, -f32::MAX), Vec3::ZERO, Vec3::new(0.42004722, 0.42004722, 0.42004722));
    let ray = Ray::new(
        Vec3::new(-0.041288193, 0.041383855, -0.00046469766),
        Vec3::new(0.04122949, -0.041325014, 0.00046403692),
    );
    let hit = tri.intersect(&ray).expect("through the vertex at the origin");
    let (u, v) = (hit.u as f64, hit.v as f64);
    assert!(u >= 0.0 && v >= 0.0 && u + v <= 1.0 + 4.0 / (1u64 << 24) as f64, "{hit:?}");
}

/// `accel` fuzz target, the same run (`crash-5b61dfcd…` and six more): rays
/// 2·10⁻⁴² beside a vertex, which brute force reported as hits and the
/// accelerators, pruning by boxes, did not. The edge functions below 2⁻¹⁰⁰ are
/// formed in f64 (exact signs) and scaled to put the largest in [1, 2); two of
/// ±9·10⁻³⁵ beside one of 3·10¹⁵ rounded to 0 there, and the sign test read a
/// hit on the vertex. The signs now decide in f64, before the scaling.
#[test]
fn edge_functions_far_below_the_largest_keep_their_signs() {
    let tri = Triangle::new(
        Vec3::new(-206408130.0, -174447490.0, -209760750.0),
        Vec3::new(-127739980.0, -95779336.0, -131092600.0),
        Vec3::new(117458810000000.0, -2.441e-42, -2.441e-42),
    );
    let ray = Ray::new(Vec3::ZERO, Vec3::new(1.1745881e-16, -0.0, -0.0));
    assert_eq!(tri.intersect(&ray), None);
    assert!(!tri.occluded(&ray));
    // Aimed at the vertex itself, it is hit.
    let ray = Ray::new(Vec3::new(0.0, -2.441e-42, -2.441e-42), Vec3::new(1.0, 0.0, 0.0));
    assert!(tri.intersect(&ray).is_some());
}

/// `optics` fuzz target, the same run (`crash-cc749d87…`): η = 4.9·10⁸ at
/// normal incidence. η·i + (η·cos θ₁ − cos θ₂)·n cancelled two terms of 4.9·10⁸ to
/// the zero vector; η·(i + cos θ₁·n) − cos θ₂·n forms the tangential part first.
#[test]
fn refraction_with_a_huge_index_ratio_goes_straight_through() {
    let t = refract(Vec3::new(-0.0, 0.0, 1.0), Vec3::new(-0.0, -0.0, -1.0), 909805.75, 0.0018486329).unwrap();
    assert_eq!(t, Vec3::new(0.0, 0.0, 1.0));
}

/// `shapes` fuzz target, 300 s on 83854ba (`crash-50a6b64b…`): a disk of
/// radius 10⁻⁴⁵ (the least subnormal) around 0 in the plane x = 0, and a ray
/// from (−10⁻⁴⁵, −10⁻⁴⁵, 0) that meets the plane at t = 2·10⁻⁴³. The f32 plane
/// point rounded onto the rim (its coordinates are multiples of 1.4·10⁻⁴⁵), so
/// the radius test accepted a point that lies 2.1·10⁻⁴⁵ from the centre:
/// 2.3·10⁶ box tolerances outside the disk's box (the ray passes beside it).
/// The disk now clamps its t into its box as the polygons do (`t_in_box`).
#[test]
fn disk_hits_are_clamped_into_their_box() {
    let tiny = f32::from_bits(1);
    let disk = Disk::new(Vec3::ZERO, Vec3::new(-1.0, 1.3685682e-16, -1.7546429e-15), tiny).unwrap();
    let ray = Ray::with_interval(
        Vec3::new(-tiny, -tiny, 0.0),
        Vec3::new(0.007124756, -0.003011963, -0.003011963),
        -0.0,
        1.671875e-6,
    );
    assert_eq!(hit_in_box(&disk, &ray), None);
    // A ray through the centre still hits.
    let through = Ray::new(Vec3::new(-1.0, 0.0, 0.0), Vec3::X);
    assert!(hit_in_box(&disk, &through).is_some());
    // Found by the same target on the first form of that clamp
    // (`crash-d41d4280…`): a ray nearly parallel to a disk's plane meets it at
    // t = 3·10³⁵, its f32 plane point infinite and the projected radius NaN. The
    // test read NaN as inside (`>` instead of `!(≤)`) and the clamp made it a hit.
    let disk =
        Disk::new(Vec3::new(1.8790962e-9, 0.0, 0.000667079), Vec3::new(0.0, 0.00024414063, 1.0), 0.0125).unwrap();
    let ray =
        Ray::new(Vec3::new(-0.010342455, -0.0070964103, 0.00062808435), Vec3::new(-1.2551271e25, 5.5639647e-37, 0.0));
    assert_eq!(hit_in_box(&disk, &ray), None);
}
