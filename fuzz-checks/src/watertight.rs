//! Target `watertight`: closed meshes with arbitrary vertex positions, rays aimed
//! at shared edges and at vertices.
//!
//! The oracle is an f64 test on a *patch* (the two triangles of an edge, or the
//! fan of a vertex): when the line certainly crosses the patch — beyond an f32
//! rounding band of every boundary edge, with the patch's boundary winding
//! around it, whatever happens on the shared edges ([`certainly_crosses`]) — a
//! kernel that reports no triangle of the mesh has leaked. Rays span the whole line (t in (−∞, ∞)), so no interval
//! end can excuse a miss. Checked for the single-triangle test and for the whole
//! mesh through every accelerator.
//!
//! Coordinates stay within ±10¹⁸ of each other: beyond that the sheared edge
//! functions (products of two coordinate differences, ×8 for the shear) can
//! overflow f32, and the kernel then answers a miss by design (README policy).

use crate::input::{magnitude, moderate, moderate_vec3};
use arbitrary::{Result, Unstructured};
use lancer::accel::{Accel, AccelKind, AnyAccel};
use lancer::glam::{DVec2, DVec3, Vec3};
use lancer::procedural::icosphere;
use lancer::reference::triangle_patch;
use lancer::{Ray, Shape, Triangle, TriangleMesh};
use std::collections::HashMap;

/// The largest coordinate magnitude: 10¹⁸ keeps every edge function below
/// 8·(2·10¹⁸)² ≈ 3·10³⁷ < f32::MAX.
pub const MAX_COORD: f32 = 1e18;

/// Panics if a ray that certainly crosses a patch of a closed mesh hits none of it.
pub fn check(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(mesh) = closed_mesh(&mut u) else { return };
    let edges = shared_edges(&mesh);
    let accels: Vec<(AccelKind, AnyAccel)> = AccelKind::ALL.iter().map(|&k| (k, AnyAccel::build(&mesh, &k))).collect();
    let size = mesh.bounds().extent().max_element().max(f32::MIN_POSITIVE);
    for _ in 0..8 {
        let Ok(Some((ray, patch))) = aimed_ray(&mut u, &mesh, &edges, size) else { return };
        let tris: Vec<[Vec3; 3]> = patch.iter().map(|&(t, _)| mesh.triangle(t)).collect();
        let interior: Vec<[bool; 3]> = patch.iter().map(|&(_, inner)| inner).collect();
        if !certainly_crosses(&tris, &interior, &ray) {
            continue;
        }
        let reference = triangle_patch(&tris, &interior, &ray);
        // The line crosses the closed surface, so some triangle must report it:
        // not necessarily one of the patch, since f32 rounding moves the patch's
        // boundary edges by a few ulps and a neighbour across one may take it.
        let single = (0..mesh.triangle_count()).any(|i| {
            let t = mesh.triangle(i);
            Triangle::new(t[0], t[1], t[2]).intersect(&ray).is_some()
        });
        assert!(
            single,
            "leak: no triangle is hit by {ray:?}, which certainly crosses the patch {patch:?} {tris:?} (reference {reference:?})"
        );
        assert!(mesh.intersect(&ray).is_some(), "leak through the mesh's own query: {ray:?}");
        for (kind, accel) in &accels {
            assert!(accel.intersect(&mesh, &ray).is_some(), "leak through {}: {ray:?} patch {tris:?}", kind.name());
            assert!(accel.occluded(&mesh, &ray), "occlusion leak through {}: {ray:?} patch {tris:?}", kind.name());
        }
        if u.is_empty() {
            return;
        }
    }
}

/// Whether the line certainly crosses the patch, allowing for f32 rounding: the
/// kernel sees the vertices as o + fl(v − o), sheared and rounded again, so an
/// edge function w = d·((vᵢ − o) × (vⱼ − o)) is only trusted beyond the band
/// 64u·‖d‖·‖vᵢ − o‖·‖vⱼ − o‖ (a mesh whose features are smaller than that is a
/// different, possibly collapsed, mesh in f32).
///
/// Either the line is beyond the band inside all three edges of one triangle, or
/// it is beyond the band of every *boundary* edge of the patch and the patch's
/// boundary loop winds around it (winding number ≠ 0 in the projection along d):
/// the patch is a disc, so by degree its projection then covers the line's point.
///
/// (The first version asked only that some triangle be certainly inside its
/// boundary edges, which is `reference::triangle_patch`'s rule. That claims a
/// crossing for a line *grazing* a silhouette: through the apex of a fan seen
/// from the side, or along a folded edge, the projected triangles fold over one
/// another, the winding number is 0, and a line moved by an ulp misses the
/// surface altogether. 13 of the first runs' findings were such tangent lines;
/// none was a leak.)
fn certainly_crosses(tris: &[[Vec3; 3]], interior: &[[bool; 3]], ray: &Ray) -> bool {
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let d_len = d.length();
    let (e1, e2) = (d / d_len).any_orthonormal_pair();
    let band = |a: DVec3, b: DVec3| 64.0 * crate::contract::U * d_len * a.length() * b.length();
    let mut angle = 0.0;
    for (t, inner) in tris.iter().zip(interior) {
        let a = t.map(|v| v.as_dvec3() - o);
        let w: [f64; 3] = [0, 1, 2].map(|k| d.dot(a[(k + 1) % 3].cross(a[(k + 2) % 3])));
        let certain: [i8; 3] = [0, 1, 2].map(|k| {
            let b = band(a[(k + 1) % 3], a[(k + 2) % 3]);
            if w[k] > b {
                1
            } else if w[k] < -b {
                -1
            } else {
                0
            }
        });
        if certain.iter().all(|&s| s == 1) || certain.iter().all(|&s| s == -1) {
            return true;
        }
        for k in (0..3).filter(|&k| !inner[k]) {
            if certain[k] == 0 {
                return false;
            }
            // The signed angle the boundary edge vᵢ → vⱼ subtends at the line:
            // its sine's sign is w's (e1 × e2 = d/‖d‖).
            let (p, q) = (a[(k + 1) % 3], a[(k + 2) % 3]);
            let (pp, qq) = (DVec2::new(p.dot(e1), p.dot(e2)), DVec2::new(q.dot(e1), q.dot(e2)));
            angle += (w[k] / d_len).atan2(pp.dot(qq));
        }
    }
    (angle / core::f64::consts::TAU).round() != 0.0
}

/// A closed (genus-0, every edge shared by two triangles) mesh: an icosphere of
/// level 0 or 1, or a bipyramid over an n-gon, each vertex then moved by an
/// arbitrary amount (the mesh may fold and self-intersect: still closed), the
/// whole scaled and offset by arbitrary powers of ten.
pub fn closed_mesh(u: &mut Unstructured) -> Result<TriangleMesh> {
    let base = match u.int_in_range(0u8..=2)? {
        0 => icosphere(Vec3::ZERO, 1.0, 0),
        1 => icosphere(Vec3::ZERO, 1.0, 1),
        _ => bipyramid(u.int_in_range(3usize..=12)?),
    };
    let scale = magnitude(u, 16)?;
    let offset = moderate_vec3(u)? * scale * magnitude(u, 4)?;
    let jitter = if u.arbitrary()? { 0.0 } else { magnitude(u, 6)? };
    let mut positions = Vec::with_capacity(base.positions().len());
    for &p in base.positions() {
        let moved = if u.ratio(1u8, 16u8)? {
            // Snap onto another vertex's position (a pinched surface) or an axis plane.
            let other = base.positions()[u.choose_index(base.positions().len())?];
            if u.arbitrary()? { other } else { Vec3::new(p.x, p.y, 0.0) }
        } else {
            p + moderate_vec3(u)? * jitter
        };
        let q = (moved * scale + offset).clamp(Vec3::splat(-MAX_COORD), Vec3::splat(MAX_COORD));
        positions.push(q);
    }
    let indices = (0..base.triangle_count()).map(|i| base.indices()[i]).collect();
    Ok(TriangleMesh::new(positions, indices).expect("finite positions, the base mesh's indices"))
}

/// The bipyramid over a regular n-gon: 2n triangles, closed.
fn bipyramid(n: usize) -> TriangleMesh {
    let mut positions: Vec<Vec3> = (0..n)
        .map(|i| {
            let a = i as f32 * core::f32::consts::TAU / n as f32;
            Vec3::new(a.cos(), a.sin(), 0.0)
        })
        .collect();
    positions.push(Vec3::Z);
    positions.push(-Vec3::Z);
    let (top, bottom) = (n as u32, n as u32 + 1);
    let mut indices = Vec::with_capacity(2 * n);
    for i in 0..n as u32 {
        let j = (i + 1) % n as u32;
        indices.push([i, j, top]);
        indices.push([j, i, bottom]);
    }
    TriangleMesh::new(positions, indices).expect("a valid bipyramid")
}

/// Edge (lower vertex, higher vertex) → the triangles using it, each with the
/// number of its vertex opposite the edge.
type Edges = Vec<((u32, u32), Vec<(usize, usize)>)>;

fn shared_edges(mesh: &TriangleMesh) -> Edges {
    let mut map: HashMap<(u32, u32), Vec<(usize, usize)>> = HashMap::new();
    for (t, tri) in mesh.indices().iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
            map.entry((a.min(b), a.max(b))).or_default().push((t, k));
        }
    }
    let mut edges: Edges = map.into_iter().collect();
    edges.sort();
    for (e, users) in &edges {
        assert_eq!(users.len(), 2, "the base mesh is not closed at edge {e:?}");
    }
    edges
}

/// A patch: triangles with, per vertex k, whether the edge opposite k is shared
/// within the patch.
type Patch = Vec<(usize, [bool; 3])>;

/// A ray through a point of a shared edge (its f32 lerp) or through a vertex, and
/// the patch around that point.
fn aimed_ray(u: &mut Unstructured, mesh: &TriangleMesh, edges: &Edges, size: f32) -> Result<Option<(Ray, Patch)>> {
    let p = mesh.positions();
    let (target, patch) = if u.arbitrary()? {
        let ((a, b), users) = &edges[u.choose_index(edges.len())?];
        let s = if u.arbitrary()? { moderate(u)?.abs() / 8.0 } else { 10f32.powi(-u.int_in_range(1..=8)?) };
        let s = if u.arbitrary()? { s } else { 1.0 - s };
        let (pa, pb) = (p[*a as usize], p[*b as usize]);
        let target = pa + (pb - pa) * s;
        let patch = users
            .iter()
            .map(|&(t, k)| {
                let mut inner = [false; 3];
                inner[k] = true;
                (t, inner)
            })
            .collect();
        (target, patch)
    } else {
        let v = u.choose_index(p.len())? as u32;
        let patch: Patch = mesh
            .indices()
            .iter()
            .enumerate()
            .filter_map(|(t, tri)| {
                let j = tri.iter().position(|&x| x == v)?;
                let mut inner = [true; 3];
                inner[j] = false; // the edge opposite v is the fan's boundary
                Some((t, inner))
            })
            .collect();
        if patch.len() < 3 || mesh.indices().iter().any(|tri| tri.iter().filter(|&&x| x == v).count() > 1) {
            return Ok(None);
        }
        (p[v as usize], patch)
    };
    let from = match u.int_in_range(0u8..=2)? {
        0 => target + moderate_vec3(u)? * size * magnitude(u, 6)?,
        1 => target + moderate_vec3(u)? * size,
        _ => moderate_vec3(u)? * size * magnitude(u, 3)? + mesh.bounds().center(),
    }
    .clamp(Vec3::splat(-MAX_COORD), Vec3::splat(MAX_COORD));
    let dir = (target - from) * magnitude(u, 10)?;
    Ok(Some((Ray::with_interval(from, dir, f32::NEG_INFINITY, f32::INFINITY), patch)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fan of a square pyramid's apex (0, 0, 1) over the rim ±x, ±y.
    fn fan() -> (Vec<[Vec3; 3]>, Vec<[bool; 3]>) {
        let apex = Vec3::Z;
        let rim = [Vec3::X, Vec3::Y, -Vec3::X, -Vec3::Y];
        let tris = (0..4).map(|i| [apex, rim[i], rim[(i + 1) % 4]]).collect();
        (tris, vec![[false, true, true]; 4])
    }

    #[test]
    fn a_line_through_the_apex_from_above_crosses() {
        let (tris, inner) = fan();
        let down = Ray::with_interval(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z, f32::NEG_INFINITY, f32::INFINITY);
        assert!(certainly_crosses(&tris, &inner, &down));
        // Tilted, still inside the cone of directions that see the apex from above.
        let tilted = Ray::with_interval(Vec3::new(1.0, 0.5, 5.0), Vec3::new(-1.0, -0.5, -4.0), -1e30, 1e30);
        assert!(certainly_crosses(&tris, &inner, &tilted));
        // Inside one face: crosses without the winding argument.
        let face = Ray::with_interval(Vec3::new(0.3, 0.3, 5.0), -Vec3::Z, f32::NEG_INFINITY, f32::INFINITY);
        assert!(certainly_crosses(&tris, &inner, &face));
    }

    #[test]
    fn a_line_grazing_the_apex_from_the_side_does_not() {
        // Horizontal through the apex: it touches the pyramid at one point, and
        // moved by an ulp downward (or upward) it misses (or crosses) the fan.
        // Each triangle is "inside its rim edge", which `reference::triangle_patch`
        // takes for a certain hit; the winding number is 0.
        let (tris, inner) = fan();
        let side = Ray::with_interval(Vec3::new(-5.0, 0.0, 1.0), Vec3::new(1.0, 0.0, 0.0), f32::NEG_INFINITY, 1e30);
        assert_eq!(triangle_patch(&tris, &inner, &side).verdict, lancer::reference::Verdict::Hit);
        assert!(!certainly_crosses(&tris, &inner, &side));
    }

    #[test]
    fn a_folded_edge_seen_edge_on_does_not_cross() {
        // Two triangles sharing the edge (0,0,0)–(0,1,0), folded into a roof
        // (both go down toward −z): a line along x at the ridge grazes it.
        let (a, b) = (Vec3::ZERO, Vec3::Y);
        let tris = vec![[a, b, Vec3::new(1.0, 0.5, -1.0)], [b, a, Vec3::new(-1.0, 0.5, -1.0)]];
        let inner = vec![[false, false, true], [false, false, true]];
        let ridge = Ray::with_interval(Vec3::new(-5.0, 0.5, 0.0), Vec3::X, f32::NEG_INFINITY, f32::INFINITY);
        assert!(!certainly_crosses(&tris, &inner, &ridge));
        // Seen from above, the shared edge is crossed.
        let above = Ray::with_interval(Vec3::new(0.0, 0.5, 3.0), -Vec3::Z, f32::NEG_INFINITY, f32::INFINITY);
        assert!(certainly_crosses(&tris, &inner, &above));
    }
}
