//! The non-finite and degenerate input policy (docs/input-policy.md), one test per
//! row of its table: each input class gets the behaviour the table names —
//! refused with an error, a defined miss, or clamped — from every routine it can
//! reach (every shape, every accelerator, scenes, the optics and the solvers).

use lancer::accel::{Accel, AccelKind, AnyAccel, ShapeList};
use lancer::glam::Vec3;
use lancer::numeric::{polynomial_roots, polynomial_roots_in, solve_quadratic};
use lancer::optics::{fresnel_dielectric, fresnel_schlick, refract};
use lancer::procedural::icosphere;
use lancer::{
    Cone, ConvexPolygon, Cylinder, Disk, Ellipsoid, Hyperboloid, MeshError, Paraboloid, Plane, Polygon, PolygonError,
    Quadric, Ray, Shape, Sheets, Sphere, Transform, Triangle, TriangleMesh,
};

/// One shape of every kind, each placed so that the ray from (0.1, 0.2, 5)
/// along −z hits it.
fn every_shape() -> Vec<(&'static str, Box<dyn Shape>)> {
    let square =
        [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0), Vec3::new(-1.0, 1.0, 0.0)];
    let sphere_quadric = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0];
    let xf = Transform::rotate(Vec3::X, 90.0).unwrap(); // y axis (of the axial shapes) → z
    vec![
        ("sphere", Box::new(Sphere::new(Vec3::ZERO, 1.0).unwrap())),
        ("plane", Box::new(Plane::new(Vec3::ZERO, Vec3::Z).unwrap())),
        ("disk", Box::new(Disk::new(Vec3::ZERO, Vec3::Z, 1.0).unwrap())),
        ("triangle", Box::new(Triangle::new(Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::Y))),
        ("convex polygon", Box::new(ConvexPolygon::new(&square).unwrap())),
        ("polygon", Box::new(Polygon::new(&square).unwrap())),
        ("mesh", Box::new(icosphere(Vec3::ZERO, 1.0, 1))),
        ("ellipsoid", Box::new(Ellipsoid::new(Vec3::new(1.0, 2.0, 1.5)).unwrap())),
        ("cylinder", Box::new(lancer::Instance::new(Cylinder::new(1.0, -1.0, 1.0, true).unwrap(), xf))),
        ("cone", Box::new(lancer::Instance::new(Cone::new(30.0, 0.0, 1.0, true).unwrap(), xf))),
        ("paraboloid", Box::new(lancer::Instance::new(Paraboloid::new(1.0, 1.0, true).unwrap(), xf))),
        (
            "hyperboloid",
            Box::new(lancer::Instance::new(Hyperboloid::new(Sheets::One, 1.0, 1.0, -1.0, 1.0, true).unwrap(), xf)),
        ),
        ("quadric", Box::new(Quadric::new(sphere_quadric, None).unwrap())),
    ]
}

const O: Vec3 = Vec3::new(0.1, 0.2, 5.0);

/// Every shape and every accelerator over a mesh and a shape list answer a miss
/// (and not occluded) for `ray`.
fn misses_everywhere(ray: &Ray) {
    for (name, s) in every_shape() {
        assert!(s.intersect(ray).is_none(), "{name} hit {ray:?}");
        assert!(!s.occluded(ray), "{name} occluded {ray:?}");
    }
    let mesh = icosphere(Vec3::ZERO, 1.0, 2);
    let list = ShapeList::new(every_shape().into_iter().map(|(_, s)| s).collect::<Vec<_>>());
    for kind in AccelKind::ALL {
        let a = AnyAccel::build(&mesh, &kind);
        assert!(a.intersect(&mesh, ray).is_none() && !a.occluded(&mesh, ray), "{} (mesh) hit {ray:?}", kind.name());
        let a = AnyAccel::build(&list, &kind);
        assert!(a.intersect(&list, ray).is_none() && !a.occluded(&list, ray), "{} (list) hit {ray:?}", kind.name());
    }
}

/// The valid version of the rays below hits every shape (so the misses are
/// the policy, not the geometry).
#[test]
fn the_reference_ray_hits_every_shape() {
    for (name, s) in every_shape() {
        assert!(s.intersect(&Ray::new(O, -Vec3::Z)).is_some(), "{name}");
    }
}

#[test]
fn non_finite_rays_miss_everywhere() {
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        for k in 0..3 {
            let mut o = O;
            o[k] = bad;
            misses_everywhere(&Ray::new(o, -Vec3::Z));
            let mut d = -Vec3::Z;
            d[k] = bad;
            misses_everywhere(&Ray::new(O, d));
        }
    }
}

/// Inside the shapes' boxes, where a box test lets the rays below in (a zero
/// direction is inside every slab that holds its origin; a NaN t_min drops out
/// of the entry maximum): they reach the leaves, where the wide BVH forms the
/// watertight ray only now, and must still miss there.
const INSIDE: Vec3 = Vec3::new(0.1, 0.2, 0.3);

#[test]
fn zero_direction_misses_everywhere() {
    for o in [O, INSIDE] {
        misses_everywhere(&Ray::new(o, Vec3::ZERO));
        misses_everywhere(&Ray::new(o, Vec3::new(0.0, -0.0, 0.0)));
    }
}

#[test]
fn empty_inverted_or_nan_intervals_miss_everywhere() {
    for (t_min, t_max) in [(1.0, 1.0), (10.0, 1.0), (f32::NAN, 10.0), (0.0, f32::NAN), (f32::INFINITY, f32::INFINITY)] {
        for o in [O, INSIDE] {
            misses_everywhere(&Ray::with_interval(o, -Vec3::Z, t_min, t_max));
        }
    }
}

/// t_min = −∞, t_max = +∞ is valid: the whole line (the watertightness fuzz
/// target's rays); the hit is then the first crossing, possibly behind.
#[test]
fn infinite_interval_ends_are_the_whole_line() {
    let s = Sphere::new(Vec3::ZERO, 1.0).unwrap();
    let h = s.intersect(&Ray::with_interval(O, Vec3::Z, f32::NEG_INFINITY, f32::INFINITY)).unwrap();
    assert!((h.t + 5.97).abs() < 0.01, "{h:?}"); // behind the origin
}

/// Direction length is free: a tiny or a huge direction hits at the scaled t.
#[test]
fn extreme_direction_lengths_scale_t() {
    for (name, s) in every_shape() {
        let unit = s.intersect(&Ray::new(O, -Vec3::Z)).unwrap().t as f64;
        for scale in [1e-30f32, 1e-20, 1e20, 1e30] {
            let h = s.intersect(&Ray::new(O, -Vec3::Z * scale)).unwrap_or_else(|| panic!("{name} at {scale:e}"));
            let rel = (h.t as f64 * scale as f64 - unit).abs() / unit;
            assert!(rel < 1e-5, "{name}: t·|d| = {} vs {unit} at |d| = {scale:e}", h.t as f64 * scale as f64);
        }
    }
}

/// A hit whose t would overflow f32 (a far plane seen along a subnormal
/// direction) is a miss, not an infinite t.
#[test]
fn a_t_beyond_the_f32_range_is_a_miss() {
    let p = Plane::new(Vec3::new(0.0, 0.0, -1e30), Vec3::Z).unwrap();
    assert!(p.intersect(&Ray::new(Vec3::ZERO, Vec3::new(0.0, 0.0, -1e-40))).is_none());
}

#[test]
fn meshes_refuse_non_finite_vertices_and_bad_indices() {
    let tri = vec![[0, 1, 2]];
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let e = TriangleMesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::new(0.0, bad, 0.0)], tri.clone()).unwrap_err();
        assert_eq!(e, MeshError::NonFiniteVertex { vertex: 2 });
    }
    let e = TriangleMesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 3]]).unwrap_err();
    assert_eq!(e, MeshError::IndexOutOfRange { triangle: 0, index: 3 });
}

/// Zero-area triangles (repeated vertices, collinear, a point) are kept so that
/// ids stay the file's, and are never hit — by the mesh, by every accelerator.
#[test]
fn degenerate_triangles_are_kept_and_never_hit() {
    let p =
        vec![Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];
    let mesh = TriangleMesh::new(p, vec![[0, 1, 2], [0, 0, 3], [1, 1, 1], [0, 1, 3]]).unwrap();
    assert_eq!(mesh.triangle_count(), 4);
    // Through the collinear one's line, and through the repeated vertex.
    for o in [Vec3::new(0.5, 0.0, 3.0), Vec3::new(-1.0, 0.0, 3.0), Vec3::new(1.0, 0.0, 3.0)] {
        let ray = Ray::new(o, -Vec3::Z);
        for kind in AccelKind::ALL {
            let a = AnyAccel::build(&mesh, &kind);
            if let Some(h) = a.intersect(&mesh, &ray) {
                assert_eq!(h.prim, 3, "{}: a degenerate triangle was hit: {h:?}", kind.name());
            }
        }
    }
}

/// A triangle with a NaN vertex (possible outside meshes, which refuse it) is
/// never hit, and accelerators over it still build and answer.
#[test]
fn a_triangle_with_a_nan_vertex_is_never_hit() {
    let nan = Triangle::new(Vec3::new(f32::NAN, 0.0, 0.0), Vec3::X, Vec3::Y);
    let good = Triangle::new(Vec3::new(-1.0, -1.0, -1.0), Vec3::new(1.0, -1.0, -1.0), Vec3::new(0.0, 1.0, -1.0));
    let ray = Ray::new(Vec3::new(0.1, 0.1, 3.0), -Vec3::Z);
    assert!(nan.intersect(&ray).is_none());
    let list = ShapeList::new(vec![nan, good, nan]);
    for kind in AccelKind::ALL {
        let a = AnyAccel::build(&list, &kind);
        assert_eq!(a.intersect(&list, &ray).map(|h| h.prim), Some(1), "{}", kind.name());
    }
}

/// Coordinates so large that the triangle test's edge functions overflow f32
/// (beyond ~10¹⁹): a miss, never a hit at a wrong t.
#[test]
fn overflowing_triangles_miss() {
    let big = 1e20f32;
    let tri = Triangle::new(Vec3::new(-big, -big, 1.0), Vec3::new(big, -big, 1.0), Vec3::new(0.0, big, 1.0));
    match tri.intersect(&Ray::new(Vec3::ZERO, Vec3::Z)) {
        None => {}
        Some(h) => assert!((h.t - 1.0).abs() < 1e-6, "{h:?}"),
    }
}

#[test]
fn constructors_refuse_degenerate_parameters() {
    for r in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        assert!(Sphere::new(Vec3::ZERO, r).is_none(), "sphere radius {r}");
        assert!(Disk::new(Vec3::ZERO, Vec3::Z, r).is_none(), "disk radius {r}");
        assert!(Cylinder::new(r, 0.0, 1.0, true).is_none(), "cylinder radius {r}");
    }
    assert!(Sphere::new(Vec3::splat(f32::NAN), 1.0).is_none());
    assert!(Plane::new(Vec3::ZERO, Vec3::ZERO).is_none());
    assert!(Plane::new(Vec3::ZERO, Vec3::new(f32::NAN, 0.0, 1.0)).is_none());
    assert!(Ellipsoid::new(Vec3::new(1.0, 0.0, 1.0)).is_none());
    assert!(Cylinder::new(1.0, 1.0, 1.0, true).is_none(), "empty y range");
    assert!(Cone::new(90.0, 0.0, 1.0, true).is_none());
    assert!(Quadric::new([0.0; 10], None).is_none());
    assert!(Transform::scale(Vec3::new(1.0, 0.0, 1.0)).is_none(), "singular");
    assert!(Transform::from_rows([f64::NAN; 12]).is_none());
    assert!(Transform::rotate(Vec3::ZERO, 30.0).is_none());
}

#[test]
fn polygons_refuse_degenerate_outlines() {
    let flat = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
    assert!(Polygon::new(&flat).is_err(), "collinear");
    assert!(Polygon::new(&[Vec3::ZERO, Vec3::X]).is_err(), "two vertices");
    let bent = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.0, 1.0, 1.0)];
    assert!(Polygon::new(&bent).is_err(), "non-planar");
    let l = [
        Vec3::ZERO,
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(2.0, 1.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(1.0, 2.0, 0.0),
        Vec3::new(0.0, 2.0, 0.0),
    ];
    assert_eq!(ConvexPolygon::new(&l).unwrap_err(), PolygonError::NotConvex);
    assert!(Polygon::new(&[Vec3::ZERO, Vec3::X, Vec3::new(f32::NAN, 1.0, 0.0)]).is_err(), "NaN vertex");
}

/// Vertex normals that are NaN, zero or cancel: the shading normal falls back
/// to the geometric one (always unit).
#[test]
fn bad_vertex_normals_fall_back_to_the_geometric_normal() {
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
    for normals in [vec![Vec3::NAN; 3], vec![Vec3::ZERO; 3], vec![Vec3::Z, -Vec3::Z, Vec3::ZERO]] {
        let mesh = TriangleMesh::new(p.clone(), vec![[0, 1, 2]]).unwrap().with_normals(normals.clone()).unwrap();
        let h = mesh.intersect(&Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z)).unwrap();
        let n = mesh.shading_normal(&h);
        assert!((n.length() - 1.0).abs() < 1e-6 && n.is_finite(), "{normals:?} -> {n}");
    }
}

/// refract: `None` for non-positive or non-finite indices and non-finite
/// directions; Fresnel: always in [0, 1] (1 for NaN input).
#[test]
fn optics_clamp_or_refuse_non_finite_input() {
    let (i, n) = (Vec3::new(0.6, -0.8, 0.0), Vec3::Y);
    for bad in [0.0, -1.5, f32::NAN, f32::INFINITY] {
        assert!(refract(i, n, bad, 1.5).is_none() && refract(i, n, 1.0, bad).is_none(), "index {bad}");
    }
    assert!(refract(Vec3::splat(f32::NAN), n, 1.0, 1.5).is_none());
    assert!(refract(Vec3::new(f32::INFINITY, -1.0, 0.0), n, 1.0, 1.5).is_none());
    for (c, n1, n2) in [(f32::NAN, 1.0, 1.5), (0.5, f32::NAN, 1.5), (2.0, 1.0, 1.5), (-7.0, 1.5, 1.0), (0.5, 0.0, 0.0)]
    {
        for r in [fresnel_dielectric(c, n1, n2), fresnel_schlick(c, n1, n2)] {
            assert!((0.0..=1.0).contains(&r), "({c}, {n1}, {n2}) -> {r}");
        }
    }
}

/// The solvers: non-finite coefficients or bounds give no roots; a = b = 0 has
/// no isolated root.
#[test]
fn solvers_give_no_roots_for_non_finite_input() {
    assert!(solve_quadratic(f32::NAN, 1.0, 1.0).is_none());
    assert!(solve_quadratic(1.0, f32::INFINITY, 1.0).is_none());
    assert!(solve_quadratic(0.0, 0.0, 1.0).is_none());
    assert!(polynomial_roots(&[1.0f32, f32::NAN, 1.0]).is_empty());
    assert!(polynomial_roots_in(&[-1.0f32, 0.0, 1.0], f32::NEG_INFINITY, 2.0).is_empty());
    assert!(polynomial_roots_in(&[-1.0f32, 0.0, 1.0], 2.0, -2.0).is_empty());
    assert!(polynomial_roots(&[0.0f32; 5]).is_empty());
}
