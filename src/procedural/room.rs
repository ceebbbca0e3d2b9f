//! A small, detailed object in a big, plain room: the "teapot in a stadium" case,
//! where uniform subdivision wastes its cells and adaptive structures shine.

use super::icosphere;
use crate::TriangleMesh;
use alloc::vec::Vec;
use glam::Vec3;

/// A box room of half-size `room` (floor at y = 0, each wall split into 2×2 quads,
/// normals inward), open towards +z where cameras look in from (the usual ray
/// sets' camera stands there), holding an icosphere of radius `object` at
/// subdivision `detail`, resting on the floor off-centre (a quarter of the way to a
/// corner).
///
/// ```
/// use lancer::procedural::small_object_in_room;
/// let scene = small_object_in_room(100.0, 1.0, 4);
/// assert_eq!(scene.triangle_count(), 5 * 8 + 20 * 4usize.pow(4));
/// ```
pub fn small_object_in_room(room: f32, object: f32, detail: u32) -> TriangleMesh {
    let ball = icosphere(Vec3::new(room * 0.25, object, room * 0.25), object, detail);
    let mut positions: Vec<Vec3> = Vec::new();
    let mut indices: Vec<[u32; 3]> = Vec::new();
    // Five walls, each 2×2 quads, wound so the normals point into the room.
    let faces: [(Vec3, Vec3, Vec3); 5] = [
        (Vec3::new(0.0, 0.0, 0.0), Vec3::X, Vec3::Z),  // floor, y = 0
        (Vec3::new(0.0, 2.0, 0.0), Vec3::Z, Vec3::X),  // ceiling
        (Vec3::new(-1.0, 1.0, 0.0), Vec3::Z, Vec3::Y), // x = -room
        (Vec3::new(1.0, 1.0, 0.0), Vec3::Y, Vec3::Z),  // x = +room
        (Vec3::new(0.0, 1.0, -1.0), Vec3::Y, Vec3::X), // z = -room
    ];
    for (center, u, v) in faces {
        let base = positions.len() as u32;
        for j in 0..3 {
            for i in 0..3 {
                let p = center + u * (i as f32 - 1.0) + v * (j as f32 - 1.0);
                positions.push(p * room);
            }
        }
        for j in 0..2 {
            for i in 0..2 {
                let a = base + j * 3 + i;
                indices.push([a, a + 3, a + 4]);
                indices.push([a, a + 4, a + 1]);
            }
        }
    }
    let offset = positions.len() as u32;
    positions.extend_from_slice(ball.positions());
    indices.extend(ball.indices().iter().map(|t| t.map(|i| i + offset)));
    TriangleMesh::new(positions, indices).expect("finite room")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walls_face_inward_and_the_ball_outward() {
        let m = small_object_in_room(10.0, 1.0, 1);
        let center = Vec3::new(0.0, 10.0, 0.0);
        for i in 0..40 {
            let [a, b, c] = m.triangle(i);
            let n = (b - a).cross(c - a);
            assert!(n.dot(center - (a + b + c) / 3.0) > 0.0, "wall triangle {i} faces out");
        }
        let ball = Vec3::new(2.5, 1.0, 2.5);
        for i in 40..m.triangle_count() {
            let [a, b, c] = m.triangle(i);
            assert!((b - a).cross(c - a).dot((a + b + c) / 3.0 - ball) > 0.0);
        }
    }
}
