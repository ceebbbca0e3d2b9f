//! One generator per suite: geometry, rays, and the reference for each ray.

use super::offset::{SpawnOffset, barycentric_point_error};
use super::{Expected, Suite};
use crate::procedural::icosphere;
use crate::reference::Verdict;
use crate::testkit::Rng;
use crate::testkit::closed::{Aim, ClosedMesh};
use crate::testkit::mesh_reference::{MeshReference, Patch};
use crate::{Ray, TriangleMesh};
use glam::{DVec3, Vec3};
use std::vec::Vec;

/// f32 unit roundoff 2⁻²⁴.
const U: f64 = 1.0 / (1u64 << 24) as f64;

/// Generates suite `name` with about `n` rays from `seed` (`None` for an unknown
/// name). `offset` is how the self-hit suite moves its origins off the surface
/// ([`SpawnOffset::Conservative`] unless a weakened form is being demonstrated).
pub fn generate(name: &str, n: usize, seed: u64, offset: SpawnOffset) -> Option<Suite> {
    let n = n.max(8);
    let near = (Vec3::new(0.3, -0.2, 0.1), 1.0);
    let far = (Vec3::new(150_000.0, -149_000.0, 151_000.0), 2.0);
    Some(match name {
        "edges" => aimed(
            "edges",
            "rays exactly at shared edges of a closed mesh near the origin",
            near,
            1.0,
            Aim::Edge,
            n,
            seed,
        ),
        "vertices" => aimed(
            "vertices",
            "rays exactly at vertices of a closed mesh near the origin",
            near,
            1.0,
            Aim::Vertex,
            n,
            seed,
        ),
        "far-edges" => {
            aimed("far-edges", "rays exactly at shared edges of a closed mesh at 1.5e5", far, 1.0, Aim::Edge, n, seed)
        }
        "far-vertices" => {
            aimed("far-vertices", "rays exactly at vertices of a closed mesh at 1.5e5", far, 1.0, Aim::Vertex, n, seed)
        }
        "huge" => aimed(
            "huge",
            "rays at shared edges and vertices of a closed mesh of radius 1e15",
            (Vec3::new(3.0, -2.0, 1.0), 1.0),
            1e15,
            Aim::Edge,
            n,
            seed,
        ),
        "tiny" => aimed(
            "tiny",
            "rays at shared edges and vertices of a closed mesh of radius 1e-15",
            (Vec3::new(3.0, -2.0, 1.0), 1.0),
            1e-15,
            Aim::Edge,
            n,
            seed,
        ),
        "silhouettes" => silhouettes(n, seed),
        "tiny-far" => tiny_far(n, seed),
        "thin" => thin(n, seed),
        "coplanar" => coplanar(n, seed),
        "self-hit" => self_hit(n, seed, offset),
        _ => return None,
    })
}

impl Suite {
    /// A suite of the given rays on `mesh`, each with its reference (open geometry:
    /// no aimed patches, no known origin triangles), each ray given with its
    /// number in the file it comes from: what `lancer compare` scores engines on
    /// where their answers to a ray file differ. Each reference is a pass over
    /// every triangle, so this is meant for a subset of a ray file.
    ///
    /// ```
    /// use lancer::reference::Verdict;
    /// use lancer::testkit::suite::Suite;
    /// use lancer::{Ray, TriangleMesh, glam::Vec3};
    /// let mesh = TriangleMesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]]).unwrap();
    /// let rays = [(7, Ray::new(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z)), (9, Ray::new(Vec3::new(2.0, 2.0, 1.0), -Vec3::Z))];
    /// let suite = Suite::from_rays("mine", "two rays", mesh, &rays);
    /// assert_eq!(suite.numbers, [7, 9]);
    /// assert_eq!(suite.expected[0].reference.reference.verdict, Verdict::Hit);
    /// assert_eq!(suite.expected[1].reference.reference.verdict, Verdict::Miss);
    /// ```
    pub fn from_rays(
        name: &'static str,
        description: &'static str,
        mesh: TriangleMesh,
        rays: &[(usize, Ray)],
    ) -> Suite {
        let cases = rays.iter().map(|&(_, ray)| Case { ray, patch: None, origin_prim: None }).collect();
        Suite { numbers: rays.iter().map(|&(i, _)| i).collect(), ..finish(name, description, mesh, cases, false) }
    }
}

/// One ray with what its reference needs.
struct Case {
    ray: Ray,
    patch: Option<Patch>,
    origin_prim: Option<u32>,
}

/// The reference for every case.
fn finish(name: &'static str, description: &'static str, mesh: TriangleMesh, cases: Vec<Case>, closed: bool) -> Suite {
    let reference = MeshReference::from_mesh(&mesh);
    // The largest triangle extent: the reach of a tie's (unnamed) triangle.
    let longest = (0..mesh.triangle_count())
        .map(|i| {
            let [a, b, c] = mesh.triangle(i).map(Vec3::as_dvec3);
            (a - b).length().max((b - c).length()).max((c - a).length())
        })
        .fold(0.0, f64::max);
    let mut rays = Vec::with_capacity(cases.len());
    let mut expected = Vec::with_capacity(cases.len());
    for c in cases {
        let r = reference.closest(&c.ray, c.patch.as_ref());
        let (o, d) = (c.ray.origin.as_dvec3(), c.ray.dir.as_dvec3());
        let d_len = d.length();
        let allowance = if r.reference.verdict == Verdict::Hit {
            let p = o + d * r.reference.t;
            // The farthest vertex of the surface hit, from p.
            let faces: Vec<usize> = match (&c.patch, r.prim) {
                (_, Some(i)) => std::vec![i as usize],
                (Some(patch), None) => patch.faces.iter().map(|&f| f as usize).collect(),
                (None, None) => Vec::new(),
            };
            let reach = if faces.is_empty() {
                longest
            } else {
                faces.iter().flat_map(|&f| mesh.triangle(f)).map(|v| (v.as_dvec3() - p).length()).fold(0.0, f64::max)
            };
            ALLOWANCE_ULPS * U * ((p - o).length() + reach) / (d_len * r.cos.max(1e-3))
        } else {
            0.0
        };
        let conditioning = r.prim.map_or(1.0, |i| {
            let [a, b, c] = mesh.triangle(i as usize).map(Vec3::as_dvec3);
            let longest = (a - b).length().max((b - c).length()).max((c - a).length());
            let area2 = (b - a).cross(c - a).length();
            if area2 > 0.0 { (longest * longest / area2).max(1.0) } else { f64::INFINITY }
        });
        rays.push(c.ray);
        expected.push(Expected { reference: r, allowance, conditioning, origin_prim: c.origin_prim });
    }
    let numbers = (0..rays.len()).collect();
    Suite { name, description, mesh, rays, numbers, expected, closed }
}

/// The f32 allowance in t, in u of the distance from the origin to the hit
/// surface's vertices, over |d|·cos θ: an f32 engine works on vᵢ − o (rounded by
/// u|vᵢ − o|), and its t is the barycentric or plane depth of those, a few
/// roundings more, divided by the incidence. 64 leaves room for any sound f32
/// method on well-shaped triangles (lancer's own t errors are ≤ 14 ulps on the
/// closed-mesh suites); a sliver's t is worse conditioned (∝ its length over its
/// width, [`Expected::conditioning`]).
const ALLOWANCE_ULPS: f64 = 64.0;

/// Rays at edges (`Aim::Edge`: half at edges, and for `huge`/`tiny` a quarter of
/// each kind at vertices too) of an icosphere (1280 triangles) scaled by `scale`,
/// half from outside, half from inside.
fn aimed(
    name: &'static str,
    description: &'static str,
    (center, radius): (Vec3, f32),
    scale: f32,
    aim: Aim,
    n: usize,
    seed: u64,
) -> Suite {
    let mesh = icosphere(center * scale, radius * scale, 3);
    let closed = ClosedMesh::new(mesh.clone()).expect("an icosphere is closed");
    let both = scale != 1.0;
    let mut cases = Vec::with_capacity(n);
    for (k, inside) in [false, true].into_iter().enumerate() {
        let groups: &[Aim] = if both { &[Aim::Edge, Aim::Vertex] } else { core::slice::from_ref(&aim) };
        for (g, &a) in groups.iter().enumerate() {
            let count = n / (2 * groups.len());
            // Twice as many drawn: the huge suite keeps the rays within range.
            let drawn = closed.aimed_rays(a, inside, 2 * count, seed.wrapping_mul(31).wrapping_add((4 * k + g) as u64));
            for r in drawn.into_iter().filter(|r| in_range(&r.ray)).take(count) {
                cases.push(Case { ray: r.ray, patch: Some(r.patch), origin_prim: None });
            }
        }
    }
    finish(name, description, mesh, cases, true)
}

/// Whether every component of the ray's origin and direction is below 10¹⁸ in
/// magnitude: engines may bound them (Embree 3 asserts |org|, |dir| ≤ 1.844·10¹⁸,
/// `FLT_LARGE`, in `RayK::valid`), and the huge suite measures precision at 10¹⁵,
/// not that range (its farthest origins, 10³ radii out with directions scaled ×10,
/// would pass it).
fn in_range(ray: &Ray) -> bool {
    ray.origin.abs().max_element() < 1e18 && ray.dir.abs().max_element() < 1e18
}

/// Rays grazing the silhouette of a closed icosphere (for the ray's direction):
/// aimed 10⁻⁷..10⁻² radii off a silhouette edge, outward or inward.
fn silhouettes(n: usize, seed: u64) -> Suite {
    let (center, r) = (Vec3::new(0.3, -0.2, 0.1), 1.0f32);
    let mesh = icosphere(center, r, 3);
    let closed = ClosedMesh::new(mesh.clone()).expect("closed");
    let normals: Vec<DVec3> = (0..mesh.triangle_count())
        .map(|i| {
            let [a, b, c] = mesh.triangle(i).map(Vec3::as_dvec3);
            (b - a).cross(c - a).normalize()
        })
        .collect();
    // The two faces of every edge.
    let mut faces_of = std::collections::HashMap::<[u32; 2], Vec<usize>>::new();
    for (i, t) in mesh.indices().iter().enumerate() {
        for (p, q) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            faces_of.entry([p.min(q), p.max(q)]).or_default().push(i);
        }
    }
    let mut rng = Rng(seed ^ 0x5111);
    let mut cases = Vec::with_capacity(n);
    while cases.len() < n {
        let d = rng.unit();
        let sil: Vec<[u32; 2]> = closed
            .edges()
            .iter()
            .copied()
            .filter(|e| {
                let f = &faces_of[e];
                d.dot(normals[f[0]]).signum() != d.dot(normals[f[1]]).signum()
            })
            .collect();
        if sil.is_empty() {
            continue;
        }
        let [ia, ib] = sil[rng.below(sil.len())];
        let (a, b) = (mesh.positions()[ia as usize].as_dvec3(), mesh.positions()[ib as usize].as_dvec3());
        let on = a.lerp(b, rng.f64());
        // Off the edge in the plane ⟂ d, outward or inward.
        let mut w = d.cross(b - a).normalize();
        if w.dot(on - center.as_dvec3()) < 0.0 {
            w = -w;
        }
        let side = if rng.f64() < 0.5 { 1.0 } else { -1.0 };
        let target = on + w * side * rng.log_uniform(1e-7, 1e-2) * r as f64;
        let origin = target - d * rng.log_uniform(1.0, 1e3) * r as f64;
        let (o, t) = (origin.as_vec3(), target.as_vec3());
        cases.push(Case {
            ray: Ray::new(o, (t - o) * rng.log_uniform(0.1, 10.0) as f32),
            patch: None,
            origin_prim: None,
        });
    }
    finish("silhouettes", "rays grazing silhouette edges of a closed mesh", mesh, cases, false)
}

/// Concatenates meshes (primitive ids in order).
fn concat(meshes: &[TriangleMesh]) -> TriangleMesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for m in meshes {
        let base = positions.len() as u32;
        positions.extend_from_slice(m.positions());
        indices.extend(m.indices().iter().map(|t| t.map(|i| i + base)));
    }
    TriangleMesh::new(positions, indices).expect("finite")
}

/// Sixteen tiny closed icospheres (radius 10⁻⁵..10⁻⁴ of their distance) 10²..10⁴ away; rays from near the origin at points of
/// their faces (70%) and at their shared edges (30%, with the edge's star).
fn tiny_far(n: usize, seed: u64) -> Suite {
    let mut rng = Rng(seed ^ 0x71F4);
    let parts: Vec<TriangleMesh> = (0..16)
        .map(|_| {
            // Radius 10⁻⁵..10⁻⁴ of the distance: ≥ 100 f32 steps of the coordinates,
            // so the faces keep their shape.
            let dist = rng.log_uniform(1e2, 1e4);
            let c = (rng.unit() * dist).as_vec3();
            icosphere(c, (dist * rng.log_uniform(1e-5, 1e-4)) as f32, 1)
        })
        .collect();
    let mesh = concat(&parts);
    let closed = ClosedMesh::new(mesh.clone()).expect("closed");
    let mut cases = Vec::with_capacity(n);
    while cases.len() < n {
        let o = rng.in_cube(1.0);
        if rng.f64() < 0.3 {
            if let Some((target, patch)) = closed.edge_target(&mut rng)
                && closed.transversal(o, target, &patch)
            {
                let d = (target - o) * rng.log_uniform(0.1, 10.0) as f32;
                cases.push(Case { ray: Ray::new(o, d), patch: Some(patch), origin_prim: None });
            }
            continue;
        }
        let i = rng.below(mesh.triangle_count());
        let target = point_in(mesh.triangle(i), &mut rng);
        cases.push(Case {
            ray: Ray::new(o, (target - o) * rng.log_uniform(0.1, 10.0) as f32),
            patch: None,
            origin_prim: None,
        });
    }
    finish("tiny-far", "tiny closed objects 1e2..1e4 away, at their faces and edges", mesh, cases, true)
}

/// A uniform point of a triangle (f32).
fn point_in(t: [Vec3; 3], rng: &mut Rng) -> Vec3 {
    let (mut a, mut b) = (rng.f64(), rng.f64());
    if a + b > 1.0 {
        (a, b) = (1.0 - a, 1.0 - b);
    }
    let [p, q, r] = t.map(Vec3::as_dvec3);
    (p + (q - p) * a + (r - p) * b).as_vec3()
}

/// Long thin triangles (needles and slivers), rays at points inside them.
fn thin(n: usize, seed: u64) -> Suite {
    let mut rng = Rng(seed ^ 0x7415);
    let mut tris = Vec::with_capacity(300);
    for _ in 0..300 {
        let a = rng.in_cube(5.0);
        let len = rng.log_uniform(1.0, 10.0);
        let dir = rng.unit();
        let b = a.as_dvec3() + dir * len;
        let side = dir.any_orthonormal_vector();
        let c = a.as_dvec3().lerp(b, rng.f64()) + side * len * rng.log_uniform(1e-6, 1e-3);
        tris.push([a, b.as_vec3(), c.as_vec3()]);
    }
    let mesh = soup(&tris);
    let mut cases = Vec::with_capacity(n);
    for _ in 0..n {
        let i = rng.below(tris.len());
        let target = point_in(tris[i], &mut rng);
        let o = target + (rng.unit() * rng.log_uniform(1.0, 20.0)).as_vec3();
        cases.push(Case {
            ray: Ray::new(o, (target - o) * rng.log_uniform(0.1, 10.0) as f32),
            patch: None,
            origin_prim: None,
        });
    }
    finish("thin", "long thin triangles (width 1e-6..1e-3 of the length), rays inside them", mesh, cases, false)
}

/// A triangle soup mesh.
fn soup(tris: &[[Vec3; 3]]) -> TriangleMesh {
    let positions: Vec<Vec3> = tris.iter().flatten().copied().collect();
    let indices = (0..tris.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    TriangleMesh::new(positions, indices).expect("finite")
}

/// Overlapping triangles in one plane (a quarter of them repeated exactly), rays
/// from both sides.
fn coplanar(n: usize, seed: u64) -> Suite {
    let mut rng = Rng(seed ^ 0xC0B1);
    // The plane z = 0.25 tilted by a rotation, so that it is not axis-aligned.
    let (u, v) = (Vec3::new(0.8, 0.0, 0.6), Vec3::new(-0.36, 0.8, 0.48));
    let origin = Vec3::new(0.1, 0.2, 0.25);
    let mut tris: Vec<[Vec3; 3]> = Vec::with_capacity(400);
    for _ in 0..300 {
        let mut p = || origin + u * rng.range(-1.0, 1.0) as f32 + v * rng.range(-1.0, 1.0) as f32;
        tris.push([p(), p(), p()]);
    }
    for k in 0..100 {
        tris.push(tris[k * 3]);
    }
    let mesh = soup(&tris);
    let normal = u.cross(v);
    let mut cases = Vec::with_capacity(n);
    for _ in 0..n {
        let target = origin + u * rng.range(-0.9, 0.9) as f32 + v * rng.range(-0.9, 0.9) as f32;
        let side = if rng.f64() < 0.5 { 1.0 } else { -1.0 };
        let o = target + (normal * side * rng.range(0.1, 3.0) as f32) + (rng.unit() * 0.5).as_vec3();
        cases.push(Case {
            ray: Ray::new(o, (target - o) * rng.log_uniform(0.1, 10.0) as f32),
            patch: None,
            origin_prim: None,
        });
    }
    finish("coplanar", "overlapping coplanar triangles, some identical", mesh, cases, false)
}

/// Rays starting on faces of closed icospheres (near the origin and at 1.5·10⁵),
/// the origin moved off by `offset`, leaving outward (no further hit on a convex
/// mesh) or inward (the far side).
fn self_hit(n: usize, seed: u64, offset: SpawnOffset) -> Suite {
    let mesh = concat(&[
        icosphere(Vec3::new(0.3, -0.2, 0.1), 1.0, 3),
        icosphere(Vec3::new(150_000.0, -149_000.0, 151_000.0), 2.0, 3),
    ]);
    let mut rng = Rng(seed ^ 0x5E1F);
    let mut cases = Vec::with_capacity(n);
    for _ in 0..n {
        let i = rng.below(mesh.triangle_count());
        let v = mesh.triangle(i);
        let (mut a, mut b) = (rng.f64() as f32, rng.f64() as f32);
        if a + b > 1.0 {
            (a, b) = (1.0 - a, 1.0 - b);
        }
        let bary = [1.0 - a - b, a, b];
        let p = v[0] * bary[0] + v[1] * bary[1] + v[2] * bary[2];
        let err = barycentric_point_error(v, bary);
        let [p0, p1, p2] = v.map(Vec3::as_dvec3);
        let n_out = (p1 - p0).cross(p2 - p0).normalize();
        let side = if rng.f64() < 0.5 { 1.0 } else { -1.0 };
        // A direction in the hemisphere of side·n, at least 3° off the surface.
        let dir = loop {
            let d = rng.unit();
            let c = d.dot(n_out) * side;
            if c > 0.05 {
                break d;
            }
            if c < -0.05 {
                break -d;
            }
        };
        let o = offset.origin(p, err, n_out.as_vec3(), dir.as_vec3());
        let d = (dir * rng.log_uniform(0.1, 10.0)).as_vec3();
        cases.push(Case { ray: Ray::new(o, d), patch: None, origin_prim: Some(i as u32) });
    }
    finish(
        "self-hit",
        "rays starting on faces of closed meshes (conservative origin offset), outward and inward",
        mesh,
        cases,
        true,
    )
}
