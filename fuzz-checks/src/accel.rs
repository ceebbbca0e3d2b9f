//! Target `accel`: every accelerator of `AccelKind::ALL`, built on an arbitrary
//! triangle soup, answers as brute force.
//!
//! Soups: vertices from a small pool (so triangles share vertices, repeat, and
//! degenerate), optionally flattened onto one plane (coplanar), optionally with
//! NaN/±∞ vertices. A mesh refuses non-finite vertices at build time
//! (`MeshError::NonFiniteVertex`), which is checked; the same triangles as a
//! `ShapeList<Triangle>`, which has no such check, must still build and agree
//! with brute force (never-hit triangles, NaN boxes). The comparison is the one of
//! `tests/accel_differential.rs`: hit/miss exactly, t bit for bit with the same
//! primitive, or a *tie* (another primitive, genuinely hit at that t, beyond
//! brute force's t by at most the triangle test's error bound), and `occluded`
//! equal to brute force's hit/miss.

use crate::input::{magnitude, moderate, moderate_vec3, ray_at, wild_f32, wild_vec3};
use arbitrary::{Result, Unstructured};
use lancer::accel::{Accel, AccelKind, AnyAccel, BruteForce, Primitives, ShapeList};
use lancer::glam::Vec3;
use lancer::{Hit, MeshError, Ray, Triangle, TriangleMesh};

/// At most this many triangles: enough for several tree levels at the default
/// leaf size of 4. Each input builds all eight structures: about 7.5·10⁶
/// instructions for one corpus input, the BSP's and the k-d tree's builds the
/// largest parts (callgrind, 2026-12-25), so `cargo fuzz run -O accel` (with
/// ASan) does about 40 executions per second.
pub const MAX_TRIANGLES: usize = 96;

/// Panics if an accelerator disagrees with brute force on a soup from `data`.
pub fn check(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok((tris, scale)) = soup(&mut u) else { return };
    let Ok(rays) = rays(&mut u, &tris, scale) else { return };
    let finite = tris.iter().flatten().all(|p| p.is_finite());
    let positions: Vec<Vec3> = tris.iter().flatten().copied().collect();
    let indices = (0..tris.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    match TriangleMesh::new(positions, indices) {
        Ok(mesh) => {
            assert!(finite, "a mesh with non-finite vertices was accepted");
            compare_all(&mesh, &rays);
        }
        Err(e) => assert!(!finite && matches!(e, MeshError::NonFiniteVertex { .. }), "mesh refused: {e}"),
    }
    let list = ShapeList::new(tris.iter().map(|t| Triangle::new(t[0], t[1], t[2])).collect::<Vec<_>>());
    compare_all(&list, &rays);
}

/// A soup and its scale.
fn soup(u: &mut Unstructured) -> Result<(Vec<[Vec3; 3]>, f32)> {
    let wide = u.ratio(1u8, 4u8)?;
    let scale = magnitude(u, if wide { 18 } else { 3 })?;
    let offset = moderate_vec3(u)? * scale * magnitude(u, 4)?;
    let pool_len = u.int_in_range(1usize..=24)?;
    let plane_z = if u.ratio(1u8, 4u8)? { Some(moderate(u)? * scale) } else { None };
    let mut pool = Vec::with_capacity(pool_len);
    for _ in 0..pool_len {
        let mut p = if u.ratio(1u8, 24u8)? { wild_vec3(u)? } else { offset + moderate_vec3(u)? * scale };
        if let Some(z) = plane_z {
            p.z = offset.z + z;
        }
        if u.ratio(1u8, 32u8)? {
            p.x = wild_f32(u)?;
        }
        pool.push(p);
    }
    let n = u.int_in_range(1usize..=MAX_TRIANGLES)?;
    let mut tris = Vec::with_capacity(n);
    for _ in 0..n {
        let t = [pool[u.choose_index(pool_len)?], pool[u.choose_index(pool_len)?], pool[u.choose_index(pool_len)?]];
        // Sometimes many copies of the same triangle.
        let copies = if u.ratio(1u8, 16u8)? { u.int_in_range(2usize..=16)? } else { 1 };
        for _ in 0..copies {
            if tris.len() < MAX_TRIANGLES {
                tris.push(t);
            }
        }
        if u.is_empty() {
            break;
        }
    }
    Ok((tris, scale))
}

/// Rays aimed at vertices, at edge points, at random points, or wild.
fn rays(u: &mut Unstructured, tris: &[[Vec3; 3]], scale: f32) -> Result<Vec<Ray>> {
    let n = u.int_in_range(1usize..=24)?;
    let mut out = Vec::with_capacity(n + 2);
    for _ in 0..n {
        let t = tris[u.choose_index(tris.len())?];
        let target = match u.int_in_range(0u8..=3)? {
            0 => t[u.choose_index(3)?],
            1 => t[0] + (t[1] - t[0]) * (moderate(u)?.abs() / 8.0),
            2 => (t[0] + t[1] + t[2]) / 3.0,
            _ => t[0] + moderate_vec3(u)? * scale,
        };
        out.push(ray_at(u, target, scale)?);
    }
    out.push(Ray::new(Vec3::splat(f32::NAN), Vec3::X));
    out.push(Ray::new(Vec3::ZERO, Vec3::ZERO));
    Ok(out)
}

/// Builds every accelerator over `prims` and compares each with brute force.
pub fn compare_all<P: Primitives>(prims: &P, rays: &[Ray]) {
    let brute = BruteForce::build(prims, &());
    let live = (0..prims.len()).filter(|&i| !prims.prim_bounds(i).is_empty()).count();
    for kind in AccelKind::ALL {
        let accel = AnyAccel::build(prims, &kind);
        let stats = Accel::<P>::stats(&accel);
        assert!(stats.references >= live, "{}: {} references for {live} live primitives", stats.name, stats.references);
        for (k, ray) in rays.iter().enumerate() {
            let want = brute.intersect(prims, ray);
            let got = accel.intersect(prims, ray);
            let name = kind.name();
            match (want, got) {
                (None, None) => {}
                // Brute force's hit is certainly false: the exact ray misses the
                // triangle's box. The f32 edge test, from an origin R away, accepts
                // rays up to ~u·R²/L beside an edge of length L (kept: refusing
                // them opens gaps between triangles), while the accelerators prune
                // by boxes. A miss, or a genuine farther hit, is then the better
                // answer (and `occluded` may give either).
                (Some(w), g) if misses_box_for_certain(&prims.prim_bounds(w.prim as usize), ray) => {
                    assert!(
                        g.is_none_or(|g| g.t >= w.t && is_hit_at(prims, ray, g)),
                        "{name}: ray {k} {ray:?}: {g:?} vs brute {w:?} (beside its box)"
                    );
                    continue;
                }
                (Some(w), Some(g)) => {
                    let same = w.t.to_bits() == g.t.to_bits() && w.prim == g.prim;
                    let tie = g.t >= w.t && g.t - w.t <= tie_tolerance(prims, ray, &w, &g) && is_hit_at(prims, ray, g);
                    assert!(same || tie, "{name}: ray {k} {ray:?}: {g:?} vs brute {w:?}");
                }
                (w, g) => panic!("{name}: ray {k} {ray:?}: {g:?} vs brute {w:?}"),
            }
            assert_eq!(accel.occluded(prims, ray), want.is_some(), "{name}: ray {k} {ray:?}: occluded vs {want:?}");
        }
    }
}

/// Whether the exact ray (its f32 origin and direction, in f64) misses `b` by more
/// than f64 rounding: its slab intervals are disjoint by more than 2⁻⁵⁰ of their
/// ends (each end carries three roundings, 3·2⁻⁵³ relative), or it is parallel
/// to an axis outside the box's slab there.
fn misses_box_for_certain(b: &lancer::Aabb, ray: &Ray) -> bool {
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let (lo, hi) = (b.min.as_dvec3() - o, b.max.as_dvec3() - o);
    if !(lo.is_finite() && hi.is_finite()) {
        return false;
    }
    let (mut enter, mut leave) = (f64::from(ray.t_min), f64::from(ray.t_max));
    for k in 0..3 {
        if d[k] == 0.0 {
            if lo[k] > 0.0 || hi[k] < 0.0 {
                return true;
            }
            continue;
        }
        let inv = 1.0 / d[k];
        let (t0, t1) = if inv > 0.0 { (lo[k] * inv, hi[k] * inv) } else { (hi[k] * inv, lo[k] * inv) };
        enter = enter.max(t0);
        leave = leave.min(t1);
    }
    enter - leave > (enter.abs() + leave.abs()) * (1.0 / (1u64 << 50) as f64)
}

/// How far an accelerator's t may lie beyond brute force's when it reports another
/// primitive: 16× the watertight test's error on t, u·R/(‖d‖·cos θ) with R the
/// distance from the origin to the farther triangle's farthest vertex
/// (`tests/accel_differential.rs`, `tie_tolerance`).
fn tie_tolerance<P: Primitives>(prims: &P, ray: &Ray, a: &Hit, b: &Hit) -> f32 {
    let reach = |h: &Hit| -> f64 {
        let corners: Vec<Vec3> = match prims.polygon(h.prim as usize) {
            Some(v) => v.to_vec(),
            None => {
                let bb = prims.prim_bounds(h.prim as usize);
                vec![bb.min, bb.max]
            }
        };
        let r = corners.iter().map(|c| (c.as_dvec3() - ray.origin.as_dvec3()).length()).fold(0.0, f64::max);
        let n = h.normal.as_dvec3();
        let cos = if n == lancer::glam::DVec3::ZERO { 1.0 } else { n.dot(ray.dir.as_dvec3().normalize()).abs() };
        r / cos.max(1e-3)
    };
    (16.0 * f32::EPSILON as f64 * 0.5 * reach(a).max(reach(b)) / ray.dir.as_dvec3().length()) as f32
}

/// Whether `hit` is a genuine hit of its primitive at exactly that t.
fn is_hit_at<P: Primitives>(prims: &P, ray: &Ray, hit: Hit) -> bool {
    let Some(prep) = prims.prepare(ray) else { return false };
    (0..prims.len()).any(|i| {
        prims
            .prim_intersect(i, &prep, f32::INFINITY)
            .is_some_and(|h| h.prim == hit.prim && h.t.to_bits() == hit.t.to_bits())
    })
}
