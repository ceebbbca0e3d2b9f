//! Adversarial ray suites with reference answers, for any engine that reads an OBJ
//! mesh and a ray file and writes a hit (or occlusion) file (design.md's formats).
//! `lancer verify` generates them, runs the engine and scores it ([`score_closest`], [`score_occluded`]).
//!
//! | suite | geometry | rays | scores |
//! |---|---|---|---|
//! | `edges`, `far-edges` | closed icosphere (1280 triangles) near the origin / at ≈1.5·10⁵ | exactly at shared edges, from outside and inside | leaks, t |
//! | `vertices`, `far-vertices` | the same | exactly at vertices | leaks, t |
//! | `silhouettes` | closed icosphere | grazing silhouette edges, 10⁻⁷..10⁻² radii off | false hits/misses, t |
//! | `tiny-far` | 16 closed icospheres 10²..10⁴ away, radius 10⁻⁵..10⁻⁴ of that | from near the origin at their faces and edges | leaks, t |
//! | `thin` | 300 needles 1..10 long, 10⁻⁶..10⁻³ of that wide | at points inside them | false hits/misses, t |
//! | `coplanar` | 400 overlapping triangles in one plane (some identical) | from both sides | false hits/misses, t |
//! | `self-hit` | closed icospheres near the origin and at ≈1.5·10⁵ | starting on a face (origin moved off by the conservative bound), leaving outward or inward | self-hits, leaks |
//! | `huge`, `tiny` | closed icospheres of radius 10¹⁵ / 10⁻¹⁵ | at shared edges and vertices (ray components < 10¹⁸) | leaks, t |
//!
//! Every ray's reference comes from [`MeshReference::closest`](crate::testkit::MeshReference::closest) in f64 with error
//! bounds (rays aimed at a shared edge or vertex decide the union of the target's
//! star, which is what makes a leak certain). Rays the reference cannot decide are
//! marked too close to call and not scored; so are rays whose line passes within
//! the f32 blur of an *open* edge — a boundary edge, or a shared edge folded as
//! seen along the ray (a silhouette edge) — where no f32 routine can be held to
//! either answer (the band, 32u·|d|·(|aᵢ| + |aⱼ|)·(|aᵢ⊥| + |aⱼ⊥| + |vᵢ − vⱼ|) of
//! the edge function, bounds the rounding of the watertight and Plücker tests; see
//! `edge_band` in the reference). Unfolded shared edges have no such band: a line
//! near one crosses one of its faces, and watertightness is exactly what is tested.
//!
//! Files ([`Suite::write`]): `NAME.obj`, `NAME.rays` (ray file), `NAME.ref.hits` (the
//! reference as a hit file: t rounded to f32, the triangle when one is certainly the
//! closest, else 0xFFFFFFFE; a miss record for misses and too-close rays),
//! `NAME.ref.occ` (occlusion file), `NAME.unscored` (one byte per ray, 1 = too close
//! to call).

mod generators;
mod offset;
mod score;

pub use generators::generate;
pub use offset::{SpawnOffset, barycentric_point_error};
pub use score::{SuiteScore, score_closest, score_occluded};

use super::mesh_reference::ClosestReference;
use crate::io::{HitRecord, encode_hits, encode_occlusion, encode_rays};
use crate::reference::Verdict;
use crate::{Ray, TriangleMesh};
use std::path::{Path, PathBuf};
use std::string::String;
use std::vec::Vec;

/// The suites, in the order `lancer verify` runs them.
pub const SUITES: [&str; 11] = [
    "edges",
    "vertices",
    "far-edges",
    "far-vertices",
    "silhouettes",
    "tiny-far",
    "thin",
    "coplanar",
    "self-hit",
    "huge",
    "tiny",
];

/// What one ray of a suite should get.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Expected {
    /// The reference closest hit (verdict, t and its bound, the triangle if one).
    pub reference: ClosestReference,
    /// The f32 allowance in t around the reference t: a hit within it is at the
    /// reference surface (64u·(|p − o| + reach)/(|d| cos θ), reach the distance from
    /// the hit point p to the farthest vertex of the surface hit: generous for any
    /// f32 engine, which works on the vertices relative to the origin).
    pub allowance: f64,
    /// The conditioning of the reference triangle's t, its longest edge over its
    /// height on that edge (≈ 1.15 for an equilateral triangle, 10⁶ for a needle
    /// 10⁶ times longer than wide; 1 without a named triangle): a hit on that very
    /// triangle is at the reference surface within `allowance · conditioning`,
    /// since an f32 t interpolated from barycentrics (the watertight test's) or from
    /// a plane through the vertices is only that well determined.
    pub conditioning: f64,
    /// The triangle the ray starts on (the self-hit suite).
    pub origin_prim: Option<u32>,
}

impl Expected {
    /// The reference answer to the occlusion query: occluded if any triangle is
    /// certainly hit in the interval, not if the closest-hit reference is a certain
    /// miss, too close to call otherwise.
    pub fn occluded(&self) -> Verdict {
        if self.reference.any_certain_hit { Verdict::Hit } else { self.reference.reference.verdict }
    }
}

/// A generated suite.
#[derive(Clone, Debug)]
pub struct Suite {
    /// Its name (one of [`SUITES`]).
    pub name: &'static str,
    /// One line saying what it tests.
    pub description: &'static str,
    /// The mesh the engine loads.
    pub mesh: TriangleMesh,
    /// The rays.
    pub rays: Vec<Ray>,
    /// Each ray's number in the ray file it was taken from ([`Suite::from_rays`]);
    /// its index for a generated suite. Defects name rays by it.
    pub numbers: Vec<usize>,
    /// The reference answers, one per ray.
    pub expected: Vec<Expected>,
    /// Whether the mesh is closed (a certain crossing missed is a *leak*).
    pub closed: bool,
}

impl Suite {
    /// How many rays the reference decides.
    pub fn scored(&self) -> usize {
        self.expected.iter().filter(|e| e.reference.reference.verdict != Verdict::TooClose).count()
    }

    /// The mesh as OBJ text (`v` lines with round-trip f32 values, `f` lines in
    /// triangle order: the OBJ numbering gives triangle i = primitive i).
    pub fn obj(&self) -> String {
        use core::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(s, "# lancer verify suite `{}`: {}", self.name, self.description);
        for p in self.mesh.positions() {
            let _ = writeln!(s, "v {:?} {:?} {:?}", p.x, p.y, p.z);
        }
        for t in self.mesh.indices() {
            let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        s
    }

    /// Writes `NAME.obj`, `NAME.rays`, `NAME.ref.hits`, `NAME.ref.occ` and
    /// `NAME.unscored` into `dir`; returns the paths of the mesh and the rays.
    pub fn write(&self, dir: &Path) -> std::io::Result<(PathBuf, PathBuf)> {
        let mesh = dir.join(std::format!("{}.obj", self.name));
        let rays = dir.join(std::format!("{}.rays", self.name));
        std::fs::write(&mesh, self.obj())?;
        std::fs::write(&rays, encode_rays(&self.rays))?;
        let hits: Vec<HitRecord> = self
            .expected
            .iter()
            .map(|e| match e.reference.reference.verdict {
                Verdict::Hit => HitRecord {
                    t: e.reference.reference.t as f32,
                    prim: e.reference.prim.unwrap_or(0xFFFF_FFFE),
                    u: 0.0,
                    v: 0.0,
                },
                _ => HitRecord::MISS,
            })
            .collect();
        std::fs::write(dir.join(std::format!("{}.ref.hits", self.name)), encode_hits(&hits))?;
        let occ: Vec<bool> = self.expected.iter().map(|e| e.occluded() == Verdict::Hit).collect();
        std::fs::write(dir.join(std::format!("{}.ref.occ", self.name)), encode_occlusion(&occ))?;
        let unscored: Vec<bool> =
            self.expected.iter().map(|e| e.reference.reference.verdict == Verdict::TooClose).collect();
        std::fs::write(dir.join(std::format!("{}.unscored", self.name)), encode_occlusion(&unscored))?;
        Ok((mesh, rays))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Shape;

    #[test]
    fn lancer_scores_zero_and_misses_or_far_hits_leak() {
        let suite = generate("edges", 64, 3, SpawnOffset::Conservative).unwrap();
        let lancer: Vec<HitRecord> = suite.rays.iter().map(|r| HitRecord::from(suite.mesh.intersect(r))).collect();
        let s = score_closest(&suite, &lancer, &lancer);
        assert_eq!((s.defects(), s.lancer_disagreements, s.scored), (0, 0, 64), "{s:?}");
        assert!(s.max_ulps.unwrap() < 64.0, "{s:?}");
        let hits = suite.expected.iter().filter(|e| e.reference.reference.verdict == Verdict::Hit).count() as u64;
        let misses = std::vec![HitRecord::MISS; suite.rays.len()];
        let s = score_closest(&suite, &misses, &lancer);
        assert_eq!((s.leaks, s.lancer_disagreements), (Some(hits), hits));
        assert!(s.first_defect.unwrap().starts_with("leak (no hit): ray "));
        // A hit on the far side of the sphere (3 × t) is a leak too.
        let far: Vec<HitRecord> = lancer.iter().map(|h| HitRecord { t: 3.0 * h.t, ..*h }).collect();
        assert_eq!(score_closest(&suite, &far, &lancer).leaks, Some(hits));
        let occluded: Vec<bool> = lancer.iter().map(HitRecord::is_hit).collect();
        assert_eq!(score_occluded(&suite, &occluded, &occluded).defects(), 0);
        assert_eq!(score_occluded(&suite, &std::vec![false; 64], &occluded).leaks, Some(hits));
    }
}
