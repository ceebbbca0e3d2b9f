//! [`check_watertight`]: no ray aimed at a shared edge or a vertex of a closed mesh
//! may slip through it.

use super::closed::{Aim, ClosedMesh};
use super::mesh_reference::MeshReference;
use super::report::{Report, Tally};
use crate::reference::Verdict;
use crate::{Ray, TriangleMesh};
use std::format;
use std::string::String;

/// Checks a closest-hit routine `closest(ray) → Option<t>` for `mesh` (which must be
/// a closed 2-manifold, else `Err`) with `rays_per_group` rays in each of four
/// groups — aimed at shared edges / at vertices, from outside / from inside — drawn
/// from `seed` ([`ClosedMesh::aimed_rays`]).
///
/// Each ray's reference is [`MeshReference::closest`] with the target's star as one
/// patch: a certain hit when the line certainly crosses the star, even though it
/// cannot tell which of the two faces of an edge. Failures by kind:
/// - `"leak"`: a certain crossing reported as no hit, or as a hit beyond it by more
///   than the star's reach (the distance from the target to its farthest star vertex,
///   along the ray): the ray went through the surface. Severity: ∞ for no hit, else
///   the overshoot in units of that reach.
/// - `"early hit"`: a hit before the certain closest crossing by more than that
///   reach (nothing is there). Same severity.
/// - `"false hit"`: a hit where the reference is a certain miss (t interval).
///
/// ```
/// use lancer::procedural::icosphere;
/// use lancer::testkit::check_watertight;
/// use lancer::{Shape, glam::Vec3};
/// let mesh = icosphere(Vec3::new(0.3, -0.2, 0.1), 1.0, 2);
/// let report = check_watertight(&mesh, 200, 1, |ray| mesh.intersect(ray).map(|h| h.t)).unwrap();
/// report.assert_passed(); // lancer's watertight test: no leak
/// assert!(report.scored > 700);
/// ```
pub fn check_watertight<F>(
    mesh: &TriangleMesh,
    rays_per_group: usize,
    seed: u64,
    mut closest: F,
) -> Result<Report, String>
where
    F: FnMut(&Ray) -> Option<f32>,
{
    let closed = ClosedMesh::new(mesh.clone())?;
    let reference = MeshReference::from_mesh(mesh);
    let mut tally = Tally::new("check_watertight");
    for (g, (aim, inside)) in
        [(Aim::Edge, false), (Aim::Edge, true), (Aim::Vertex, false), (Aim::Vertex, true)].into_iter().enumerate()
    {
        for aimed in closed.aimed_rays(aim, inside, rays_per_group, seed.wrapping_mul(8).wrapping_add(g as u64)) {
            let ray = aimed.ray;
            let r = reference.closest(&ray, Some(&aimed.patch));
            let got = closest(&ray);
            let what = || {
                format!(
                    "{} ray at {:?} {}: returned t {got:?}, reference {:?}",
                    if aim == Aim::Edge { "edge" } else { "vertex" },
                    aimed.target,
                    if inside { "from inside" } else { "from outside" },
                    r.reference
                )
            };
            // The star's reach from the target, in units of t.
            let reach = aimed
                .patch
                .faces
                .iter()
                .flat_map(|&f| mesh.triangle(f as usize))
                .map(|v| (v - aimed.target).as_dvec3().length())
                .fold(0.0, f64::max)
                / ray.dir.as_dvec3().length();
            match (r.reference.verdict, got) {
                (Verdict::TooClose, _) => tally.unscored(),
                (Verdict::Miss, None) => tally.pass(),
                (Verdict::Miss, Some(_)) => tally.fail("false hit", f64::INFINITY, Some(ray), what),
                (Verdict::Hit, None) => tally.fail("leak", f64::INFINITY, Some(ray), what),
                (Verdict::Hit, Some(t)) => {
                    let off = t as f64 - r.reference.t;
                    if off > reach {
                        tally.fail("leak", off / reach, Some(ray), what)
                    } else if -off > reach {
                        tally.fail("early hit", -off / reach, Some(ray), what)
                    } else {
                        tally.pass()
                    }
                }
            }
        }
    }
    Ok(tally.finish())
}
