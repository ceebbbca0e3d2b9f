//! proptest strategies for ray-tracing inputs: what lancer's own property tests
//! draw from, for anyone's kernel. Scales are log-uniform (every decade as likely:
//! rounding trouble lives at the extremes, not in the middle of a uniform range).
//!
//! ```
//! use lancer::testkit::strategies::{any_triangle, ray_at};
//! use proptest::prelude::*;
//! use proptest::test_runner::TestRunner;
//! let mut runner = TestRunner::default();
//! runner
//!     .run(&(any_triangle(), ray_at(1.0)), |(tri, ray)| {
//!         // The kernel never returns a non-finite hit, whatever the triangle.
//!         let hit = lancer::WatertightRay::new(&ray).and_then(|w| w.intersect(tri[0], tri[1], tri[2]));
//!         prop_assert!(hit.is_none_or(|(t, u, v)| t.is_finite() && u.is_finite() && v.is_finite()));
//!         Ok(())
//!     })
//!     .unwrap();
//! ```

use crate::accel::ShapeList;
use crate::procedural::icosphere;
use crate::scene::Geometry;
use crate::{Disk, Plane, Ray, Sphere, Transform, Triangle, TriangleMesh};
use glam::{DVec3, Vec3};
use proptest::prelude::*;
use std::vec::Vec;

/// Log-uniform f32 in [lo, hi] (0 < lo ≤ hi).
pub fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f32> + Clone {
    (lo.ln()..=hi.ln()).prop_map(|e| e.exp() as f32)
}

/// A uniform unit vector (f64, rounded to f32).
pub fn unit_vector() -> impl Strategy<Value = Vec3> + Clone {
    (-1.0f64..=1.0, 0.0f64..core::f64::consts::TAU).prop_map(|(z, phi)| unit(z, phi).as_vec3())
}

fn unit(z: f64, phi: f64) -> DVec3 {
    let s = (1.0 - z * z).max(0.0).sqrt();
    DVec3::new(s * phi.cos(), s * phi.sin(), z)
}

/// A unit direction uniform in the cone of half-angle `half_angle_deg` about
/// `axis` (uniform in solid angle).
pub fn direction_in_cone(axis: Vec3, half_angle_deg: f64) -> impl Strategy<Value = Vec3> + Clone {
    let a = axis.as_dvec3().normalize_or(DVec3::Z);
    let cos_max = half_angle_deg.to_radians().cos();
    (cos_max..=1.0, 0.0f64..core::f64::consts::TAU).prop_map(move |(z, phi)| {
        let (t, b) = a.any_orthonormal_pair();
        let s = (1.0 - z * z).max(0.0).sqrt();
        (t * (s * phi.cos()) + b * (s * phi.sin()) + a * z).as_vec3()
    })
}

/// A point in the cube [-h, h]³.
pub fn point_in_cube(h: f32) -> impl Strategy<Value = Vec3> + Clone {
    let c = -h..=h;
    (c.clone(), c.clone(), c).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// A ray from the shell at 1.5..4·`scale` around the origin (a third from inside
/// the cube of half-size `scale`) towards a point of that cube, its direction
/// scaled log-uniformly by 10⁻²..10², t ∈ (0, ∞).
pub fn ray_at(scale: f32) -> impl Strategy<Value = Ray> + Clone {
    (unit_vector(), 1.5f32..4.0, point_in_cube(1.0), point_in_cube(0.9), 0..3u8, log_uniform(1e-2, 1e2)).prop_map(
        move |(dir, dist, target, inner, k, len)| {
            let o = if k == 0 { inner } else { dir * dist } * scale;
            let d = (target * scale - o) * len;
            Ray::new(o, d)
        },
    )
}

/// A ray as [`ray_at`] with a random interval: t_min ∈ {0, 0..1}, t_max ∈ {∞, 0..2}.
pub fn ray_with_interval(scale: f32) -> impl Strategy<Value = Ray> + Clone {
    (ray_at(scale), prop_oneof![Just(0.0f32), 0.0f32..1.0], prop_oneof![Just(f32::INFINITY), 0.0f32..2.0])
        .prop_map(|(r, t_min, t_max)| Ray::with_interval(r.origin, r.dir, t_min, t_max))
}

/// A hostile ray: NaN or infinite components, zero direction, empty or inverted
/// intervals, subnormal directions. A kernel must answer a miss or a finite hit.
pub fn hostile_ray() -> impl Strategy<Value = Ray> + Clone {
    let special = prop_oneof![
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        Just(0.0f32),
        Just(-0.0f32),
        Just(f32::MIN_POSITIVE / 4.0),
        Just(f32::MAX),
        -1.0f32..1.0,
    ];
    proptest::array::uniform8(special).prop_map(|f| Ray {
        origin: Vec3::new(f[0], f[1], f[2]),
        t_min: f[3],
        dir: Vec3::new(f[4], f[5], f[6]),
        t_max: f[7],
    })
}

/// A general triangle: centre in [-1, 1]³, vertices log-uniformly 10⁻³..1 from it.
pub fn triangle() -> impl Strategy<Value = [Vec3; 3]> + Clone {
    (point_in_cube(1.0), log_uniform(1e-3, 1.0), point_in_cube(1.0), point_in_cube(1.0), point_in_cube(1.0))
        .prop_map(|(c, s, a, b, d)| [c + a * s, c + b * s, c + d * s])
}

/// A sliver: the third vertex a relative 10⁻⁷..10⁻² off the segment of the first two.
pub fn sliver() -> impl Strategy<Value = [Vec3; 3]> + Clone {
    (point_in_cube(1.0), point_in_cube(1.0), 0.0f32..=1.0, unit_vector(), log_uniform(1e-7, 1e-2)).prop_map(
        |(a, b, s, n, off)| {
            let c = a.lerp(b, s) + n * off * (b - a).length();
            [a, b, c]
        },
    )
}

/// A degenerate triangle: a point, two equal vertices, collinear vertices, or a
/// non-finite vertex. Every kernel must miss it (or report a finite hit of its
/// zero-area closure), never NaN.
pub fn degenerate_triangle() -> impl Strategy<Value = [Vec3; 3]> + Clone {
    (point_in_cube(1.0), point_in_cube(1.0), 0.0f32..=1.0, 0..5u8).prop_map(|(a, b, s, k)| match k {
        0 => [a, a, a],
        1 => [a, a, b],
        2 => [a, b, a.lerp(b, s)],
        3 => [a, b, Vec3::new(f32::NAN, 0.0, 0.0)],
        _ => [a, Vec3::splat(f32::INFINITY), b],
    })
}

/// Any triangle: general (60%), sliver (25%) or degenerate (15%).
pub fn any_triangle() -> impl Strategy<Value = [Vec3; 3]> + Clone {
    prop_oneof![12 => triangle(), 5 => sliver(), 3 => degenerate_triangle()]
}

/// A ray aimed at a random point of `tri` (barycentrics uniform, 10% of them on an
/// edge exactly in f32), from 10⁻²..10³ triangle sizes away.
pub fn ray_at_triangle(tri: [Vec3; 3]) -> impl Strategy<Value = Ray> + Clone {
    (0.0f32..=1.0, 0.0f32..=1.0, unit_vector(), log_uniform(1e-2, 1e3), 0..10u8).prop_map(
        move |(a, b, dir, dist, k)| {
            let (u, v) = if a + b > 1.0 { (1.0 - a, 1.0 - b) } else { (a, b) };
            let (u, v) = if k == 0 { (u, 0.0) } else { (u, v) };
            let target = tri[0] * (1.0 - u - v) + tri[1] * u + tri[2] * v;
            let size = (tri[1] - tri[0]).length().max((tri[2] - tri[0]).length()).max(1e-30);
            let o = target + dir * dist * size;
            Ray::new(o, target - o)
        },
    )
}

/// A closed mesh: an icosphere (0..3 subdivisions) with its vertices moved radially
/// by up to ±30% (still closed, star-shaped about its centre, no longer convex),
/// radius log-uniform 10⁻²..10², centre up to 10⁵ from the origin.
pub fn closed_mesh() -> impl Strategy<Value = TriangleMesh> + Clone {
    (0..=3u32, log_uniform(1e-2, 1e2), unit_vector(), log_uniform(1e-3, 1e5), any::<u64>()).prop_map(
        |(sub, r, dir, dist, seed)| {
            let c = dir * dist;
            let base = icosphere(Vec3::ZERO, r, sub);
            let mut rng = super::Rng(seed);
            let positions = base.positions().iter().map(|&p| c + p * (0.7 + 0.6 * rng.f64()) as f32).collect();
            TriangleMesh::new(positions, base.indices().to_vec()).expect("finite")
        },
    )
}

/// The kinds of triangle soup [`soup`] draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoupKind {
    /// Independent triangles of log-uniform size.
    Random,
    /// Four tight clusters.
    Clustered,
    /// All in one plane, overlapping.
    Coplanar,
    /// One triangle many times.
    Identical,
    /// Slivers.
    Slivers,
    /// Long thin near-parallel needles (the worst case for boxes).
    Needles,
}

/// A soup of 1..`max_n` triangles of one [`SoupKind`] in [-1, 1]³.
pub fn soup(max_n: usize) -> impl Strategy<Value = TriangleMesh> + Clone {
    let kinds = [
        SoupKind::Random,
        SoupKind::Clustered,
        SoupKind::Coplanar,
        SoupKind::Identical,
        SoupKind::Slivers,
        SoupKind::Needles,
    ];
    (0..kinds.len(), 1..max_n.max(2), any::<u64>()).prop_map(move |(k, n, seed)| soup_of(kinds[k], n, seed))
}

/// The soup of `kind` with `n` triangles from `seed` (as `tests/accel_differential.rs` draws them).
pub fn soup_of(kind: SoupKind, n: usize, seed: u64) -> TriangleMesh {
    let mut rng = super::Rng(seed);
    let mut tris: Vec<[Vec3; 3]> = Vec::with_capacity(n);
    let centers: Vec<Vec3> = (0..4).map(|_| rng.in_cube(0.9)).collect();
    let same = [rng.in_cube(1.0), rng.in_cube(1.0), rng.in_cube(1.0)];
    for i in 0..n {
        tris.push(match kind {
            SoupKind::Random => {
                let c = rng.in_cube(1.0);
                let s = rng.log_uniform(1e-3, 0.5) as f32;
                [c + rng.in_cube(s), c + rng.in_cube(s), c + rng.in_cube(s)]
            }
            SoupKind::Clustered => {
                let c = centers[i % 4] + rng.in_cube(0.05);
                [c + rng.in_cube(0.01), c + rng.in_cube(0.01), c + rng.in_cube(0.01)]
            }
            SoupKind::Coplanar => {
                let mut p = || rng.in_cube(1.0) * Vec3::new(1.0, 1.0, 0.0) + Vec3::new(0.0, 0.0, 0.25);
                [p(), p(), p()]
            }
            SoupKind::Identical => same,
            SoupKind::Slivers => {
                let (a, b) = (rng.in_cube(1.0), rng.in_cube(1.0));
                let c = a.lerp(b, rng.f64() as f32) + rng.unit().as_vec3() * 1e-4;
                [a, b, c]
            }
            SoupKind::Needles => {
                let a = rng.in_cube(1.0);
                let d = Vec3::new(1.5, 0.1, 0.0) + rng.in_cube(0.05);
                [a, a + d, a + d + rng.unit().as_vec3() * 1e-3]
            }
        });
    }
    let positions: Vec<Vec3> = tris.iter().flatten().copied().collect();
    let indices = (0..tris.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    TriangleMesh::new(positions, indices).expect("finite soup")
}

/// A scene of 1..`max_n` analytic shapes in [-1, 1]³: spheres (radii 10⁻³..0.3),
/// disks, triangles and, rarely, an unbounded plane.
pub fn analytic_scene(max_n: usize) -> impl Strategy<Value = ShapeList<Geometry>> + Clone {
    (1..max_n.max(2), any::<u64>()).prop_map(|(n, seed)| {
        let mut rng = super::Rng(seed);
        let shapes = (0..n)
            .map(|k| {
                let c = rng.in_cube(1.0);
                match k % 5 {
                    0 | 1 => Geometry::Sphere(Sphere::new(c, rng.log_uniform(1e-3, 0.3) as f32).expect("valid")),
                    2 => {
                        Geometry::Disk(Disk::new(c, rng.unit().as_vec3(), rng.range(0.01, 0.3) as f32).expect("valid"))
                    }
                    3 => Geometry::Triangle(Triangle::new(c, c + rng.in_cube(0.2), c + rng.in_cube(0.2))),
                    _ if k % 40 == 4 => Geometry::Plane(Plane::new(c * 2.0, rng.unit().as_vec3()).expect("valid")),
                    _ => Geometry::Sphere(Sphere::new(c, 0.05).expect("valid")),
                }
            })
            .collect();
        ShapeList::new(shapes)
    })
}

/// An invertible affine transform: non-uniform scale (each axis log-uniform
/// 0.1..10), a rotation about a random axis, a translation in [-`reach`, `reach`]³.
pub fn transform(reach: f32) -> impl Strategy<Value = Transform> + Clone {
    (
        log_uniform(0.1, 10.0),
        log_uniform(0.1, 10.0),
        log_uniform(0.1, 10.0),
        unit_vector(),
        0.0f64..360.0,
        point_in_cube(reach),
    )
        .prop_map(|(sx, sy, sz, axis, deg, t)| {
            Transform::scale(Vec3::new(sx, sy, sz))
                .and_then(|s| s.then(&Transform::rotate(axis, deg)?))
                .and_then(|m| m.then(&Transform::translate(t)?))
                .expect("scale, rotation and translation are invertible")
        })
}

/// A refraction query: incident direction uniform over the hemisphere facing the
/// normal's either side, indices 1..2.5 (including equal ones).
pub fn refraction_case() -> impl Strategy<Value = super::RefractionCase> + Clone {
    (unit_vector(), unit_vector(), 1.0f32..2.5, prop_oneof![1.0f32..2.5, Just(1.0f32)])
        .prop_map(|(incident, normal, n1, n2)| super::RefractionCase { incident, normal, n1, n2 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::test_runner::TestRunner;

    #[test]
    fn strategies_draw_what_they_promise() {
        let mut runner = TestRunner::deterministic();
        runner
            .run(&(direction_in_cone(Vec3::new(1.0, 2.0, 3.0), 10.0), log_uniform(1e-3, 1e3)), |(d, s)| {
                let axis = Vec3::new(1.0, 2.0, 3.0).normalize();
                prop_assert!((d.length() - 1.0).abs() < 1e-6);
                prop_assert!(d.dot(axis) >= 10f32.to_radians().cos() - 1e-6);
                prop_assert!((1e-3..=1e3).contains(&s));
                Ok(())
            })
            .unwrap();
        runner
            .run(&closed_mesh(), |m| {
                prop_assert!(super::super::ClosedMesh::new(m).is_ok());
                Ok(())
            })
            .unwrap();
        runner
            .run(&transform(10.0), |t| {
                let p = Vec3::new(0.3, -0.7, 2.0);
                prop_assert!((t.inverse().point(t.point(p)) - p).length() < 1e-3);
                Ok(())
            })
            .unwrap();
    }
}
