//! Closed meshes and the rays that test their watertightness: rays aimed exactly
//! at shared edges and vertices, each with the [`Patch`] (the star of its target)
//! that lets the reference call a leak certain. Lifted from lancer's own
//! `tests/watertight.rs`.
//!
//! Edge targets are f32 points `lerp(a, b, s)` of a shared edge (within an ulp of
//! it, on either side), half of them within 10⁻⁷..1 of an end; vertex targets are
//! the vertices themselves. Origins lie outside (random directions at 10⁻²..10³
//! mesh radii from the target) or inside (a ball around the centroid); each
//! direction is scaled by a random factor in [0.1, 10] so t varies. A ray is kept
//! only if it crosses every face of the star transversally (|d̂·n| ≥ 0.2, all from
//! the same side), so that the star is a graph over the plane ⟂ d and a line
//! through the target crosses it (near an end vertex, transversality to the edge's
//! two faces alone is not enough: a line can graze the vertex's cone).

use super::Rng;
use super::mesh_reference::Patch;
use crate::{Ray, TriangleMesh};
use glam::{DVec3, Vec3};
use std::collections::HashMap;
use std::string::String;
use std::vec::Vec;

/// |d̂·n| every face of a target's star must reach.
const MIN_SIN: f64 = 0.2;

/// f32 unit roundoff 2⁻²⁴.
const U: f64 = 1.0 / (1u64 << 24) as f64;

/// A closed 2-manifold triangle mesh with its topology.
#[derive(Clone, Debug)]
pub struct ClosedMesh {
    mesh: TriangleMesh,
    edges: Vec<[u32; 2]>,
    fans: Vec<Vec<u32>>,
    normals: Vec<DVec3>,
    center: DVec3,
    radius: f64,
    inner: f64,
}

/// What a ray is aimed at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Aim {
    /// A point of a shared edge.
    Edge,
    /// A vertex.
    Vertex,
}

/// A ray aimed at a target on a closed mesh, with the star of the target.
#[derive(Clone, Debug)]
pub struct AimedRay {
    /// The ray.
    pub ray: Ray,
    /// The target (on the surface, up to its f32 rounding).
    pub target: Vec3,
    /// The faces around the target and their shared edges.
    pub patch: Patch,
    /// Whether the origin was drawn inside the mesh.
    pub from_inside: bool,
}

impl ClosedMesh {
    /// Checks that every edge has exactly two faces (a closed 2-manifold) and that
    /// every face has a non-zero f64 normal.
    pub fn new(mesh: TriangleMesh) -> Result<ClosedMesh, String> {
        let mut edge_faces: HashMap<[u32; 2], Vec<u32>> = HashMap::new();
        let mut fans = std::vec![Vec::new(); mesh.positions().len()];
        let mut normals = Vec::with_capacity(mesh.triangle_count());
        for (i, &[a, b, c]) in mesh.indices().iter().enumerate() {
            for (p, q) in [(a, b), (b, c), (c, a)] {
                edge_faces.entry([p.min(q), p.max(q)]).or_default().push(i as u32);
            }
            for v in [a, b, c] {
                fans[v as usize].push(i as u32);
            }
            let [a, b, c] = mesh.triangle(i).map(|v| v.as_dvec3());
            let n = (b - a)
                .cross(c - a)
                .try_normalize()
                .ok_or_else(|| std::format!("triangle {i} has no area: not a closed mesh's face"))?;
            normals.push(n);
        }
        if mesh.triangle_count() == 0 {
            return Err("no triangles".into());
        }
        if let Some((e, f)) = edge_faces.iter().find(|(_, f)| f.len() != 2) {
            return Err(std::format!("edge {e:?} has {} faces: not a closed 2-manifold", f.len()));
        }
        let mut edges: Vec<[u32; 2]> = edge_faces.into_keys().collect();
        edges.sort_unstable();
        let used: Vec<DVec3> =
            fans.iter().zip(mesh.positions()).filter(|(f, _)| !f.is_empty()).map(|(_, p)| p.as_dvec3()).collect();
        let center = used.iter().copied().sum::<DVec3>() / used.len() as f64;
        let radius = used.iter().map(|p| (*p - center).length()).fold(0.0, f64::max);
        // Distance from the centroid to the nearest face plane: a ball of a fraction
        // of it is inside a star-shaped mesh (and merely another origin otherwise).
        let inner = (0..mesh.triangle_count())
            .map(|i| (center - mesh.triangle(i)[0].as_dvec3()).dot(normals[i]).abs())
            .fold(f64::INFINITY, f64::min);
        Ok(ClosedMesh { mesh, edges, fans, normals, center, radius, inner })
    }

    /// The mesh.
    pub fn mesh(&self) -> &TriangleMesh {
        &self.mesh
    }

    /// The shared edges (vertex pairs, smaller first).
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    /// Centroid of the vertices and the largest distance of a vertex from it.
    pub fn bounding_sphere(&self) -> (DVec3, f64) {
        (self.center, self.radius)
    }

    /// The patch of `faces` (deduplicated): an edge of a face is interior when the
    /// face across it is also in the patch.
    pub fn patch(&self, faces: &[u32]) -> Patch {
        let mut faces: Vec<u32> = faces.to_vec();
        faces.sort_unstable();
        faces.dedup();
        let idx = self.mesh.indices();
        let interior = faces
            .iter()
            .map(|&f| {
                let t = idx[f as usize];
                core::array::from_fn(|k| {
                    let (p, q) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                    faces.iter().any(|&g| {
                        g != f && {
                            let s = idx[g as usize];
                            s.contains(&p) && s.contains(&q)
                        }
                    })
                })
            })
            .collect();
        Patch { faces, interior }
    }

    /// `n` rays aimed at `aim` targets, from outside or inside, reproducible from
    /// `seed`.
    pub fn aimed_rays(&self, aim: Aim, from_inside: bool, n: usize, seed: u64) -> Vec<AimedRay> {
        let mut rng = Rng(seed);
        let mut out = Vec::with_capacity(n);
        let mut attempts = 0usize;
        while out.len() < n && attempts < 200 * n.max(1) {
            attempts += 1;
            let (target, off, star) = match aim {
                Aim::Vertex => {
                    let v = loop {
                        let v = rng.below(self.fans.len());
                        if !self.fans[v].is_empty() {
                            break v;
                        }
                    };
                    (self.mesh.positions()[v], 0.0, self.fans[v].clone())
                }
                Aim::Edge => {
                    let [ia, ib] = self.edges[rng.below(self.edges.len())];
                    let (a, b) = (self.mesh.positions()[ia as usize], self.mesh.positions()[ib as usize]);
                    let s = edge_param(&mut rng);
                    let target = a.lerp(b, s);
                    let exact = a.as_dvec3() + (b.as_dvec3() - a.as_dvec3()) * s as f64;
                    // An edge's target can round onto an end vertex: its star is
                    // the union of both end fans.
                    let mut star = self.fans[ia as usize].clone();
                    star.extend(&self.fans[ib as usize]);
                    (target, (target.as_dvec3() - exact).length(), star)
                }
            };
            if let Some(ray) = self.shoot(target, off, &star, from_inside, &mut rng) {
                out.push(AimedRay { ray, target, patch: self.patch(&star), from_inside });
            }
        }
        out
    }

    /// A random point of a shared edge (as [`ClosedMesh::aimed_rays`] draws them)
    /// with its star, the union of the end vertices' fans.
    pub fn edge_target(&self, rng: &mut Rng) -> Option<(Vec3, Patch)> {
        let [ia, ib] = *self.edges.get(rng.below(self.edges.len()))?;
        let (a, b) = (self.mesh.positions()[ia as usize], self.mesh.positions()[ib as usize]);
        let target = a.lerp(b, edge_param(rng));
        let mut star = self.fans[ia as usize].clone();
        star.extend(&self.fans[ib as usize]);
        Some((target, self.patch(&star)))
    }

    /// Whether the line from `origin` through `target` crosses every face of
    /// `patch` from the same side with |d̂·n| ≥ 0.2, and the origin is far enough
    /// from the target (16u of its distance over that sine) for the crossing to lie
    /// ahead of it.
    pub fn transversal(&self, origin: Vec3, target: Vec3, patch: &Patch) -> bool {
        let v = target.as_dvec3() - origin.as_dvec3();
        let dist = v.length();
        if !(dist > 0.0) || patch.faces.is_empty() {
            return false;
        }
        let off = 4.0 * U * target.as_dvec3().length();
        if !(dist > 2.0 * (off + 4.0 * U * dist) / MIN_SIN) {
            return false;
        }
        let dn = v / dist;
        let s0 = dn.dot(self.normals[patch.faces[0] as usize]).signum();
        patch.faces.iter().all(|&f| s0 * dn.dot(self.normals[f as usize]) >= MIN_SIN)
    }

    /// One transversal ray at `target` (`off`: the target's distance from the exact
    /// surface point), or `None` after a few tries. The line's crossing of the star
    /// lies within R = (off + 4u·|target − o|)/MIN_SIN of the target; the origin is
    /// kept more than 2R away so that the crossing is ahead of it.
    fn shoot(&self, target: Vec3, off: f64, star: &[u32], inside: bool, rng: &mut Rng) -> Option<Ray> {
        let p = target.as_dvec3();
        for _ in 0..16 {
            let o = if inside {
                let v = rng.unit() * rng.f64().cbrt() * 0.5 * self.inner.min(self.radius);
                (self.center + v).as_vec3()
            } else {
                let dist = self.radius * 10f64.powf(rng.range(-2.0, 3.0));
                (p + rng.unit() * dist).as_vec3()
            };
            let dist = (p - o.as_dvec3()).length();
            if !(dist > 2.0 * (off + 4.0 * U * dist) / MIN_SIN) {
                continue;
            }
            let lambda = 10f64.powf(rng.range(-1.0, 1.0)) as f32;
            let d = (target - o) * lambda;
            let dn = d.as_dvec3().normalize();
            let s0 = dn.dot(self.normals[star[0] as usize]).signum();
            if star.iter().all(|&f| s0 * dn.dot(self.normals[f as usize]) >= MIN_SIN) {
                return Some(Ray::new(o, d));
            }
        }
        None
    }
}

/// The edge parameter: uniform half the time, otherwise within 10⁻⁷..1 of an end
/// (near-vertex points, where lerp rounds hardest).
fn edge_param(rng: &mut Rng) -> f32 {
    if rng.f64() < 0.5 {
        rng.f64() as f32
    } else {
        let s = 10f64.powf(rng.range(-7.0, 0.0)) as f32;
        if rng.f64() < 0.5 { s } else { 1.0 - s }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::procedural::icosphere;
    use crate::reference::Verdict;
    use crate::testkit::MeshReference;

    #[test]
    fn an_icosphere_is_closed_and_aimed_rays_are_certain_hits_mostly() {
        let m = ClosedMesh::new(icosphere(Vec3::new(0.3, -0.2, 0.1), 1.0, 1)).unwrap();
        assert_eq!(m.edges().len(), 120);
        let reference = MeshReference::from_mesh(m.mesh());
        for aim in [Aim::Edge, Aim::Vertex] {
            for inside in [false, true] {
                let rays = m.aimed_rays(aim, inside, 200, 7);
                assert_eq!(rays.len(), 200);
                let hits = rays
                    .iter()
                    .filter(|a| reference.closest(&a.ray, Some(&a.patch)).reference.verdict == Verdict::Hit)
                    .count();
                assert!(hits >= 190, "{aim:?} inside {inside}: {hits} certain hits of 200");
            }
        }
        // A soup is refused.
        let open = TriangleMesh::new(std::vec![Vec3::ZERO, Vec3::X, Vec3::Y], std::vec![[0, 1, 2]]).unwrap();
        assert!(ClosedMesh::new(open).is_err());
    }
}
