//! The (p, q) torus knot as a closed tube: a classic benchmark mesh (long, thin,
//! curving triangles with a lot of empty space inside the bounding box).

use crate::TriangleMesh;
use crate::float::{cos, sin};
use alloc::vec::Vec;
use glam::Vec3;

/// A closed tube of radius `tube` around the (p, q) torus knot on a torus of major
/// radius `radius` (minor radius `radius/2`, axis +y), with `segments` rings along
/// the knot and `sides` vertices per ring: 2·segments·sides triangles, outward
/// winding. `p` and `q` should be coprime (else the curve retraces itself).
///
/// # Panics
///
/// If `segments < 3`, `sides < 3`, or the radii are not positive and finite.
///
/// ```
/// use lancer::procedural::torus_knot;
/// let knot = torus_knot(2, 3, 1.0, 0.15, 128, 12);
/// assert_eq!(knot.triangle_count(), 2 * 128 * 12);
/// ```
pub fn torus_knot(p: u32, q: u32, radius: f32, tube: f32, segments: u32, sides: u32) -> TriangleMesh {
    assert!(segments >= 3 && sides >= 3, "torus_knot: too few segments or sides");
    assert!(radius.is_finite() && radius > 0.0 && tube.is_finite() && tube > 0.0, "torus_knot: bad radii");
    let curve = |s: f32| {
        let (phi, theta) = (p as f32 * s, q as f32 * s);
        let r = radius * (1.0 + 0.5 * cos(theta));
        Vec3::new(r * cos(phi), radius * 0.5 * sin(theta), r * sin(phi))
    };
    let tau = core::f32::consts::TAU;
    let mut positions = Vec::with_capacity((segments * sides) as usize);
    for i in 0..segments {
        let s = tau * i as f32 / segments as f32;
        let c = curve(s);
        // A frame from the tangent (finite difference) and the direction to the axis.
        let tangent = (curve(s + 1e-3) - curve(s - 1e-3)).normalize();
        let n = tangent.cross(Vec3::Y).cross(tangent).try_normalize().unwrap_or(Vec3::X);
        let b = tangent.cross(n);
        for j in 0..sides {
            let a = tau * j as f32 / sides as f32;
            positions.push(c + (n * cos(a) + b * sin(a)) * tube);
        }
    }
    let id = |i: u32, j: u32| (i % segments) * sides + (j % sides);
    let mut indices = Vec::with_capacity((2 * segments * sides) as usize);
    for i in 0..segments {
        for j in 0..sides {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            indices.push([a, d, c]);
            indices.push([a, c, b]);
        }
    }
    TriangleMesh::new(positions, indices).expect("finite knot")
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::collections::BTreeMap;

    #[test]
    fn the_tube_is_closed_and_consistently_wound() {
        let m = torus_knot(2, 3, 1.0, 0.1, 64, 8);
        // Every directed edge appears once and its reverse once.
        let mut edges: BTreeMap<(u32, u32), u32> = BTreeMap::new();
        for t in m.indices() {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
            }
        }
        for (&(a, b), &n) in &edges {
            assert_eq!(n, 1, "edge {a}-{b} used {n} times in one direction");
            assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}-{b} has no twin");
        }
        // Outward: each face normal points away from the knot curve at its ring.
        let centroid_ring = |i: usize| {
            let ring = &m.positions()[i * 8..i * 8 + 8];
            ring.iter().copied().sum::<Vec3>() / 8.0
        };
        for (k, t) in m.indices().iter().enumerate() {
            let [a, b, c] = m.triangle(k);
            let ring = (t[0] / 8) as usize;
            assert!((b - a).cross(c - a).dot(a - centroid_ring(ring)) > 0.0, "face {k} inward");
        }
    }
}
