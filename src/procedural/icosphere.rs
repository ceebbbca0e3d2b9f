//! The icosphere: a regular icosahedron whose faces are split into four, again and
//! again, with every new vertex pushed out onto the sphere.

use crate::TriangleMesh;
use crate::float::sqrt_f64;
use alloc::collections::BTreeMap;
use alloc::vec::Vec;
use glam::{DVec3, Vec3};

/// The largest subdivision level [`icosphere`] accepts: 20·4¹² ≈ 3.4·10⁸ triangles,
/// far past any test's needs but still within `u32` ids.
pub const ICOSPHERE_MAX_SUBDIVISIONS: u32 = 12;

/// A closed, indexed triangle mesh approximating the sphere of `radius` around
/// `center`: the icosahedron, each triangle split `subdivisions` times into four.
///
/// - 10·4ˢ + 2 vertices and 20·4ˢ triangles for s = `subdivisions`; every vertex is
///   stored once and shared by all the triangles around it (5 or 6), every edge by
///   exactly two triangles, which traverse it in opposite directions. So the mesh is
///   closed and consistently oriented: a ray that enters it must cross a triangle,
///   which is what the watertight intersection test guarantees to find.
/// - Winding is counter-clockwise seen from outside: the right-hand normal
///   (v1−v0)×(v2−v0) of every triangle points outward.
/// - Vertex normals are attached: the unit radial direction of each vertex (the
///   exact sphere normal there), so [`Shape::shading_normal`](crate::Shape::shading_normal) gives
///   smooth shading.
/// - Vertices are computed in f64 (unit directions, then `center + radius·dir`) and
///   rounded once to f32, so each lies within ½ ulp per coordinate of the sphere.
///
/// # Panics
///
/// If `center` or `radius` is not finite, `radius ≤ 0`, or `subdivisions` exceeds
/// [`ICOSPHERE_MAX_SUBDIVISIONS`].
///
/// ```
/// use lancer::procedural::icosphere;
/// use lancer::{Ray, Shape, glam::Vec3};
/// let ball = icosphere(Vec3::new(0.0, 0.0, -5.0), 2.0, 2);
/// assert_eq!(ball.triangle_count(), 320);
/// assert_eq!(ball.positions().len(), 162);
/// // Every vertex is on the sphere, to f32 rounding.
/// assert!(ball.positions().iter().all(|p| ((*p - Vec3::new(0.0, 0.0, -5.0)).length() - 2.0).abs() < 1e-6));
/// // From level 1 on, the poles (0, 0, ±1) are vertices: a ray down the z axis
/// // meets the near pole at t = 3, with an outward normal.
/// let hit = ball.intersect(&Ray::new(Vec3::ZERO, -Vec3::Z)).unwrap();
/// assert!((hit.t - 3.0).abs() < 1e-5);
/// assert!(hit.normal.z > 0.9);
/// // Off the axis the flat faces lie inside the sphere: the hit is a little beyond.
/// let hit = ball.intersect(&Ray::new(Vec3::ZERO, Vec3::new(0.1, 0.2, -1.0))).unwrap();
/// let p = Vec3::new(0.1, 0.2, -1.0) * hit.t;
/// assert!((p - Vec3::new(0.0, 0.0, -5.0)).length() < 2.0);
/// ```
pub fn icosphere(center: Vec3, radius: f32, subdivisions: u32) -> TriangleMesh {
    assert!(center.is_finite() && radius.is_finite() && radius > 0.0, "icosphere: bad center or radius");
    assert!(
        subdivisions <= ICOSPHERE_MAX_SUBDIVISIONS,
        "icosphere: more than {ICOSPHERE_MAX_SUBDIVISIONS} subdivisions"
    );

    // The icosahedron: the cyclic permutations of (0, ±1, ±φ).
    let phi = (1.0 + sqrt_f64(5.0)) / 2.0;
    let mut dirs: Vec<DVec3> = [
        (-1.0, phi, 0.0),
        (1.0, phi, 0.0),
        (-1.0, -phi, 0.0),
        (1.0, -phi, 0.0),
        (0.0, -1.0, phi),
        (0.0, 1.0, phi),
        (0.0, -1.0, -phi),
        (0.0, 1.0, -phi),
        (phi, 0.0, -1.0),
        (phi, 0.0, 1.0),
        (-phi, 0.0, -1.0),
        (-phi, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
    .collect();
    // Counter-clockwise seen from outside.
    let mut tris: Vec<[u32; 3]> = alloc::vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];

    for _ in 0..subdivisions {
        // One midpoint per edge, shared by the edge's two triangles.
        let mut midpoints: BTreeMap<(u32, u32), u32> = BTreeMap::new();
        let mut midpoint = |a: u32, b: u32, dirs: &mut Vec<DVec3>| -> u32 {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                dirs.push((dirs[a as usize] + dirs[b as usize]).normalize());
                (dirs.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(tris.len() * 4);
        for &[a, b, c] in &tris {
            let ab = midpoint(a, b, &mut dirs);
            let bc = midpoint(b, c, &mut dirs);
            let ca = midpoint(c, a, &mut dirs);
            // Same orientation as the parent.
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }

    let (c, r) = (center.as_dvec3(), radius as f64);
    let positions = dirs.iter().map(|&d| (c + d * r).as_vec3()).collect();
    let normals = dirs.iter().map(|d| d.as_vec3()).collect();
    TriangleMesh::new(positions, tris)
        .and_then(|m| m.with_normals(normals))
        .expect("icosphere: finite vertices and in-range indices by construction")
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::collections::BTreeSet;

    /// Closed and consistently oriented: every directed edge appears exactly once
    /// and its reverse exactly once.
    fn assert_closed_oriented(m: &TriangleMesh) {
        let mut directed = BTreeSet::new();
        for &[a, b, c] in m.indices() {
            for e in [(a, b), (b, c), (c, a)] {
                assert!(directed.insert(e), "directed edge {e:?} used twice");
            }
        }
        for &(a, b) in &directed {
            assert!(directed.contains(&(b, a)), "edge ({a}, {b}) has no twin: the mesh has a hole");
        }
        // Euler: V − E + F = 2 for a sphere.
        let (v, e, f) = (m.positions().len() as i64, directed.len() as i64 / 2, m.triangle_count() as i64);
        assert_eq!(v - e + f, 2);
    }

    #[test]
    fn counts_closure_winding_and_radius() {
        let center = Vec3::new(3.0, -1.0, 0.5);
        for s in 0..=4 {
            let m = icosphere(center, 2.5, s);
            assert_eq!(m.triangle_count(), 20 << (2 * s));
            assert_eq!(m.positions().len(), 10 * (1 << (2 * s)) + 2);
            assert_closed_oriented(&m);
            for i in 0..m.triangle_count() {
                let [a, b, c] = m.triangle(i);
                let n = (b - a).cross(c - a);
                assert!(n.dot((a + b + c) / 3.0 - center) > 0.0, "triangle {i} of level {s} faces inward");
            }
            for p in m.positions() {
                // Rounded once from f64: within ½ ulp of 4 per coordinate, i.e. far
                // below 4u·r in distance.
                assert!(((*p - center).length() - 2.5).abs() <= 4.0 * f32::EPSILON * 4.0);
            }
            let normals = m.normals().unwrap();
            for (p, n) in m.positions().iter().zip(normals) {
                assert!((n.length() - 1.0).abs() < 1e-6);
                assert!((*p - center).normalize().dot(*n) > 1.0 - 1e-6);
            }
        }
    }

    #[test]
    #[should_panic(expected = "bad center or radius")]
    fn refuses_zero_radius() {
        icosphere(Vec3::ZERO, 0.0, 1);
    }
}
