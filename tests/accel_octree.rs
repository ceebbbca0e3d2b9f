//! The octree's own contract, beyond the shared differential tests:
//! - subdivision stops at the depth cap and the leaf size, and the references stay
//!   under the duplication caps (per split and in total);
//! - every leaf lists exactly the triangles that overlap it (checked against an f64
//!   separating-axis triangle/box test, and box overlap for shapes);
//! - the traversal enters every leaf the ray passes through, front to back;
//! - a multiply-referenced primitive's hit found in an early leaf, beyond that leaf,
//!   never hides a closer one in a later leaf (the naive "first leaf with a hit"
//!   rule is shown to fail on the scene);
//! - degenerate sets, counters, stats.

mod common;

use common::Rng;
use lancer::accel::{Accel, BruteForce, Octree, OctreeConfig, Primitives, ShapeList, counters};
use lancer::glam::{DVec3, Vec3};
use lancer::procedural::icosphere;
use lancer::scene::Geometry;
use lancer::{Aabb, Plane, Ray, Shape, Sphere, Triangle, TriangleMesh};

fn mesh(tris: &[[Vec3; 3]]) -> TriangleMesh {
    let positions = tris.iter().flatten().copied().collect();
    let indices = (0..tris.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    TriangleMesh::new(positions, indices).unwrap()
}

fn random_soup(n: usize, seed: u64) -> TriangleMesh {
    let mut rng = Rng(seed);
    let tris: Vec<[Vec3; 3]> = (0..n)
        .map(|_| {
            let c = rng.in_cube(1.0);
            let s = rng.log_uniform(1e-3, 0.6) as f32;
            [c + rng.in_cube(s), c + rng.in_cube(s), c + rng.in_cube(s)]
        })
        .collect();
    mesh(&tris)
}

/// Closest hit equal to brute force's (bit for bit, or another triangle hit at the
/// same t: identical or coplanar ones), and `occluded` consistent.
fn agrees<P: Primitives>(prims: &P, tree: &Octree, ray: &Ray) -> Result<(), String> {
    let want = BruteForce::build(prims, &()).intersect(prims, ray);
    let got = tree.intersect(prims, ray);
    let ok = match (want, got) {
        (None, None) => true,
        (Some(w), Some(g)) => {
            (w.t == g.t && w.prim == g.prim)
                || (g.t >= w.t && g.t - w.t <= 4.0 * f32::EPSILON * w.t && genuine(prims, ray, g))
        }
        _ => false,
    };
    if !ok {
        return Err(format!("{ray:?}: octree {got:?}, brute {want:?}"));
    }
    if tree.occluded(prims, ray) != want.is_some() {
        return Err(format!("{ray:?}: occluded disagrees with {want:?}"));
    }
    Ok(())
}

fn genuine<P: Primitives>(prims: &P, ray: &Ray, g: lancer::Hit) -> bool {
    let Some(prep) = prims.prepare(ray) else { return false };
    prims.prim_intersect(g.prim as usize, &prep, f32::INFINITY).is_some_and(|h| h.t == g.t)
}

/// The references the builder may make: `max_refs_per_prim · N + 64`.
fn budget(cfg: &OctreeConfig, n: usize) -> usize {
    (cfg.max_refs_per_prim as f64 * n as f64) as usize + 64
}

// ---------------------------------------------------------------- limits

#[test]
fn subdivision_stops_at_the_depth_cap_and_the_leaf_size() {
    let m = random_soup(800, 5);
    for (max_depth, max_leaf) in [(0, 8), (1, 8), (3, 1), (6, 4), (16, 8), (64, 2)] {
        let cfg = OctreeConfig { max_depth, max_leaf, ..OctreeConfig::default() };
        let t = Octree::build(&m, &cfg);
        let s = Accel::<TriangleMesh>::stats(&t);
        let cap = max_depth.min(lancer::accel::OCTREE_MAX_DEPTH);
        assert!(s.depth <= cap, "{max_depth}/{max_leaf}: {s:?}");
        assert!(s.references <= budget(&cfg, 800), "{max_depth}/{max_leaf}: {s:?}");
        assert!(s.references >= 800, "{s:?}");
        let leaves = t.leaves();
        if max_depth == 0 {
            assert_eq!((s.nodes, leaves.len(), leaves[0].2.len()), (1, 1, 800));
        }
        // A leaf over the size limit is at the depth cap, or splitting it would have
        // passed a duplication cap (its references would more than quadruple, or the
        // budget is nearly spent), or made no progress (a child keeps them all).
        for (b, d, refs) in &leaves {
            if refs.len() > max_leaf && *d < cap {
                let (lo, hi) = (b.min.as_dvec3(), b.max.as_dvec3());
                let mid = (lo + hi) * 0.5;
                let (mut sum, mut most) = (0, 0);
                for k in 0..8 {
                    let pick = |a: usize, l: f64, h: f64| if k & (1 << a) != 0 { (mid[a], h) } else { (l, mid[a]) };
                    let (x, y, z) = (pick(0, lo.x, hi.x), pick(1, lo.y, hi.y), pick(2, lo.z, hi.z));
                    let child = Aabb::new(
                        Vec3::new(x.0 as f32, y.0 as f32, z.0 as f32),
                        Vec3::new(x.1 as f32, y.1 as f32, z.1 as f32),
                    );
                    let inside =
                        refs.iter().filter(|&&r| tri_box_overlap(m.triangle(r as usize), &child, 1e-6)).count();
                    sum += inside;
                    most = most.max(inside);
                }
                assert!(
                    sum as f64 > 3.9 * refs.len() as f64
                        || most == refs.len()
                        || (s.references + sum).saturating_sub(refs.len()) as f64 > 0.99 * budget(&cfg, 800) as f64,
                    "{max_depth}/{max_leaf}: a leaf of {} at depth {d} whose split makes only {sum}",
                    refs.len()
                );
            }
        }
        for ray in boundary_rays(&t, 150, max_depth as u64) {
            agrees(&m, &t, &ray).unwrap();
        }
    }
}

#[test]
fn duplication_caps_bound_the_references() {
    // Identical triangles: a split copies every reference, so the root stays a leaf.
    let t = [Vec3::new(0.1, 0.2, 0.3), Vec3::new(0.9, 0.1, 0.5), Vec3::new(0.4, 0.8, 0.2)];
    let identical = mesh(&vec![t; 3000]);
    let tree = Octree::build(&identical, &OctreeConfig::default());
    let s = Accel::<TriangleMesh>::stats(&tree);
    assert_eq!((s.leaves, s.references), (1, 3000), "{s:?}");
    // Long needles spanning the scene: each straddles many children; the total
    // budget stops the splits (breadth first: the shallow levels get it).
    let mut rng = Rng(3);
    let needles: Vec<[Vec3; 3]> = (0..2000)
        .map(|_| {
            let a = rng.in_cube(1.0) * Vec3::new(0.0, 1.0, 1.0) - Vec3::X;
            let b = a + Vec3::new(2.0, rng.f32(-0.2, 0.2), rng.f32(-0.2, 0.2));
            [a, b, b + rng.unit() * 1e-3]
        })
        .collect();
    let needles = mesh(&needles);
    for per in [1.0, 2.0, 8.0] {
        let cfg = OctreeConfig { max_refs_per_prim: per, ..OctreeConfig::default() };
        let tree = Octree::build(&needles, &cfg);
        let s = Accel::<TriangleMesh>::stats(&tree);
        assert!(s.references <= budget(&cfg, 2000), "{per}: {s:?}");
        let mut rng = Rng(per as u64);
        for _ in 0..100 {
            let o = rng.unit() * 3.0;
            agrees(&needles, &tree, &Ray::new(o, rng.in_cube(1.0) - o)).unwrap();
        }
    }
    // The growth cap: with 1.0 no split may add a reference (only drop slivers).
    let m = random_soup(500, 8);
    let cfg = OctreeConfig { max_split_growth: 1.0, max_leaf: 1, ..OctreeConfig::default() };
    let s = Accel::<TriangleMesh>::stats(&Octree::build(&m, &cfg));
    assert!(s.references <= 500, "{s:?}");
}

#[test]
fn degenerate_sets() {
    // All coplanar (z cannot be halved: the high-z children stay empty), one
    // triangle, a point-like triangle, nothing bounded (a plane only), nothing.
    let mut rng = Rng(3);
    let coplanar = mesh(
        &(0..500)
            .map(|_| {
                let c = rng.in_cube(1.0);
                let mut p = || {
                    let v = c + rng.in_cube(0.05);
                    Vec3::new(v.x, v.y, 0.5)
                };
                [p(), p(), p()]
            })
            .collect::<Vec<_>>(),
    );
    let one = mesh(&[[Vec3::new(0.1, 0.2, 0.3), Vec3::new(0.9, 0.1, 0.5), Vec3::new(0.4, 0.8, 0.2)]]);
    let point = mesh(&[[Vec3::ONE, Vec3::ONE, Vec3::ONE]]);
    let tiny = mesh(&[[Vec3::ZERO, Vec3::new(1e-38, 0.0, 0.0), Vec3::new(0.0, 1e-38, 1e-38)]; 50]);
    for (name, m) in [("coplanar", &coplanar), ("one", &one), ("point", &point), ("tiny", &tiny)] {
        let t = Octree::build(m, &OctreeConfig::default());
        let s = Accel::<TriangleMesh>::stats(&t);
        assert!(s.references >= m.triangle_count() && s.refs_per_prim() <= 8.2, "{name}: {s:?}");
        if name == "coplanar" {
            assert!(s.depth >= 3, "{name}: a flat set still splits in x and y: {s:?}");
            assert!(t.leaves().iter().all(|(b, _, _)| b.min.z == 0.5 && b.max.z == 0.5), "{name}");
        }
        for ray in boundary_rays(&t, 300, 17) {
            agrees(m, &t, &ray).map_err(|e| format!("{name}: {e}")).unwrap();
        }
    }
    let planes = ShapeList::new(vec![Plane::new(Vec3::ZERO, Vec3::Z).unwrap()]);
    let t = Octree::build(&planes, &OctreeConfig::default());
    assert!(t.bounds().is_empty() && t.leaves().is_empty());
    assert_eq!(t.unbounded(), &[0]);
    assert!(t.intersect(&planes, &Ray::new(Vec3::Z, -Vec3::Z)).is_some_and(|h| h.t == 1.0));
    assert!(t.occluded(&planes, &Ray::new(Vec3::Z, -Vec3::Z)));
    let empty = mesh(&[]);
    let t = Octree::build(&empty, &OctreeConfig::default());
    assert!(t.intersect(&empty, &Ray::new(Vec3::ZERO, Vec3::X)).is_none());
    assert!(t.leaves_along(&Ray::new(Vec3::ZERO, Vec3::X)).is_empty());
    // Invalid rays miss.
    let t = Octree::build(&one, &OctreeConfig::default());
    for ray in [Ray::new(Vec3::splat(f32::NAN), Vec3::X), Ray::new(Vec3::ZERO, Vec3::ZERO)] {
        assert!(t.intersect(&one, &ray).is_none() && !t.occluded(&one, &ray));
        assert!(t.leaves_along(&ray).is_empty());
    }
}

// ---------------------------------------------------------------- leaves

/// Separating-axis triangle/box overlap in f64 (Akenine-Möller 2001), for the box
/// grown (or shrunk, for `grow` < 0) by `grow` on every side.
fn tri_box_overlap(tri: [Vec3; 3], b: &Aabb, grow: f64) -> bool {
    let c = (b.min.as_dvec3() + b.max.as_dvec3()) * 0.5;
    let h = (b.max.as_dvec3() - b.min.as_dvec3()) * 0.5 + DVec3::splat(grow);
    if h.min_element() < 0.0 {
        return false;
    }
    let v = tri.map(|p| p.as_dvec3() - c);
    let e = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    let separated = |axis: DVec3| {
        if axis.length_squared() == 0.0 {
            return false;
        }
        let p = v.map(|x| x.dot(axis));
        let r = h.x * axis.x.abs() + h.y * axis.y.abs() + h.z * axis.z.abs();
        p.iter().copied().fold(f64::INFINITY, f64::min) > r || p.iter().copied().fold(f64::NEG_INFINITY, f64::max) < -r
    };
    for a in [DVec3::X, DVec3::Y, DVec3::Z] {
        if separated(a) {
            return false;
        }
        for ei in e {
            if separated(a.cross(ei)) {
                return false;
            }
        }
    }
    !separated(e[0].cross(e[1]))
}

#[test]
fn leaves_list_exactly_the_overlapping_triangles() {
    for seed in 0..10u64 {
        let m = random_soup(100 + 40 * seed as usize, seed);
        let t = Octree::build(&m, &OctreeConfig { max_leaf: 2 + seed as usize % 4, ..OctreeConfig::default() });
        let leaves = t.leaves();
        let mut refs = 0;
        let mut covered = vec![false; m.triangle_count()];
        for (b, _, listed) in &leaves {
            let mut sorted = listed.to_vec();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), listed.len(), "seed {seed}: a triangle twice in one leaf");
            refs += listed.len();
            // The builder clips against children grown by 4 ulps of their coordinates
            // (and the clip pads one more): 8 ulps either way.
            let pad = b.max_abs() as f64 * 8.0 * f32::EPSILON as f64;
            for (i, covered) in covered.iter_mut().enumerate() {
                let tri = m.triangle(i);
                let is_listed = sorted.binary_search(&(i as u32)).is_ok();
                if tri_box_overlap(tri, b, -pad) {
                    assert!(is_listed, "seed {seed}: triangle {i} overlaps leaf {b:?} but is not listed");
                }
                if is_listed {
                    *covered = true;
                    assert!(tri_box_overlap(tri, b, pad), "seed {seed}: triangle {i} listed in leaf {b:?} it misses");
                }
            }
        }
        assert!(covered.iter().all(|&c| c), "seed {seed}: a triangle in no leaf");
        assert_eq!(refs, Accel::<TriangleMesh>::stats(&t).references, "seed {seed}");
        // Leaves are disjoint but for their faces: their volumes add up to at most the root's.
        let vol = |b: &Aabb| b.extent().as_dvec3().element_product();
        let sum: f64 = leaves.iter().map(|(b, _, _)| vol(b)).sum();
        assert!(sum <= vol(&t.bounds()) * (1.0 + 1e-9), "seed {seed}: {sum} > root");
    }
}

#[test]
fn leaves_list_exactly_the_overlapping_shape_boxes() {
    // Shapes have no clipping: a sphere is listed in every leaf its box overlaps.
    let mut rng = Rng(9);
    let spheres: Vec<Sphere> = (0..200).map(|_| Sphere::new(rng.in_cube(1.0), rng.f32(0.01, 0.3)).unwrap()).collect();
    let list = ShapeList::new(spheres);
    let t = Octree::build(&list, &OctreeConfig { max_leaf: 4, ..OctreeConfig::default() });
    let mut refs = 0;
    for (b, _, listed) in t.leaves() {
        let pad = Vec3::splat(b.max_abs() * 8.0 * f32::EPSILON);
        let overlaps = |i: usize, p: Vec3| {
            let s = list.prim_bounds(i);
            s.min.cmple(b.max + p).all() && s.max.cmpge(b.min - p).all()
        };
        for i in 0..list.len() {
            let is_listed = listed.contains(&(i as u32));
            if overlaps(i, -pad) {
                assert!(is_listed, "sphere {i} overlaps {b:?} but is not listed");
            }
            if is_listed {
                assert!(overlaps(i, pad), "sphere {i} listed in {b:?} it misses");
            }
        }
        refs += listed.len();
    }
    assert_eq!(refs, Accel::<ShapeList<Sphere>>::stats(&t).references);
}

// ---------------------------------------------------------------- traversal

/// The exact t-interval (f64) of the ray inside box `b`, if it has positive length.
fn exact_interval(ray: &Ray, b: &Aabb) -> Option<(f64, f64)> {
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let (mut t0, mut t1) = (ray.t_min as f64, ray.t_max as f64);
    for a in 0..3 {
        let (lo, hi) = (b.min[a] as f64, b.max[a] as f64);
        if d[a] == 0.0 {
            if o[a] <= lo || o[a] >= hi {
                return None;
            }
            continue;
        }
        let (ta, tb) = ((lo - o[a]) / d[a], (hi - o[a]) / d[a]);
        t0 = t0.max(ta.min(tb));
        t1 = t1.min(ta.max(tb));
    }
    (t0 < t1).then_some((t0, t1))
}

/// Rays aimed at leaf faces, edges and corners of `t` (from outside, from inside,
/// axis-parallel ones lying in split planes): where a traversal goes wrong.
fn boundary_rays(t: &Octree, n: usize, seed: u64) -> Vec<Ray> {
    let mut rng = Rng(seed);
    let leaves = t.leaves();
    let b = if t.bounds().is_empty() { Aabb::new(Vec3::ZERO, Vec3::ONE) } else { t.bounds() };
    let e = b.extent().max(Vec3::splat(1e-3));
    (0..n)
        .map(|k| {
            // A target on 1, 2 or 3 faces of a leaf (a face, an edge, a corner).
            let mut target = b.min + e * Vec3::new(rng.f32(0.0, 1.0), rng.f32(0.0, 1.0), rng.f32(0.0, 1.0));
            if !leaves.is_empty() {
                let (lb, _, _) = leaves[rng.below(leaves.len())];
                target = lb.min + lb.extent() * Vec3::new(rng.f32(0.0, 1.0), rng.f32(0.0, 1.0), rng.f32(0.0, 1.0));
                for a in 0..3 {
                    if k % 3 >= a || rng.below(2) == 0 {
                        target[a] = if rng.below(2) == 0 { lb.min[a] } else { lb.max[a] };
                    }
                }
            }
            match k % 5 {
                0 => {
                    let a = rng.below(3);
                    let mut d = Vec3::ZERO;
                    d[a] = if rng.below(2) == 0 { 1.0 } else { -1.0 };
                    Ray::new(target - d * e[a] * 2.0, d)
                }
                1 => Ray::with_interval(target, rng.unit(), 0.0, f32::INFINITY),
                2 => {
                    let o = b.min + e * Vec3::new(rng.f32(0.0, 1.0), rng.f32(0.0, 1.0), rng.f32(0.0, 1.0));
                    Ray::with_interval(o, (target - o) * rng.f32(0.5, 2.0), rng.f32(0.0, 0.3), f32::INFINITY)
                }
                _ => {
                    let o = target + rng.unit() * e.max_element() * rng.f32(1.0, 3.0);
                    let t_max = if k % 7 == 0 { rng.f32(0.2, 1.5) } else { f32::INFINITY };
                    Ray::with_interval(o, target - o, 0.0, t_max)
                }
            }
        })
        .collect()
}

#[test]
fn the_traversal_enters_every_crossed_leaf_front_to_back() {
    for seed in 0..6u64 {
        let m = random_soup(400, 200 + seed);
        let t = Octree::build(&m, &OctreeConfig { max_leaf: 4, ..OctreeConfig::default() });
        let leaves = t.leaves();
        assert!(Accel::<TriangleMesh>::stats(&t).depth >= 3);
        for (k, ray) in boundary_rays(&t, 300, seed).iter().enumerate() {
            let visited = t.leaves_along(ray);
            for (b, _, _) in &leaves {
                if let Some((t0, t1)) = exact_interval(ray, b) {
                    let v = visited.iter().find(|v| v.bounds == *b);
                    let v = v.unwrap_or_else(|| panic!("seed {seed} ray {k} {ray:?}: crossed leaf {b:?} not entered"));
                    // The conservative interval contains the exact one.
                    let slack = 1e-5 * t1.abs().max(1e-30);
                    assert!(v.t_enter as f64 <= t0 + slack && v.t_exit as f64 >= t1 - slack, "{v:?} vs {t0}..{t1}");
                }
            }
            // Front to back: the leaves crossed through their inside (disjoint
            // intervals) come in the order of their exact entries. Exceptions only by
            // rounding: equal entries (the ray through an edge or corner), and a leaf
            // grazed over an interval within rounding (its sibling subtree's
            // conservative entry may sort before its own).
            let mut crossed: Vec<(usize, f64, f64)> = leaves
                .iter()
                .filter_map(|(b, _, _)| {
                    let (t0, t1) = exact_interval(ray, b)?;
                    Some((visited.iter().position(|v| v.bounds == *b)?, t0, t1))
                })
                .collect();
            crossed.sort_by(|a, b| a.1.total_cmp(&b.1));
            for w in crossed.windows(2) {
                let tol = 1e-6 * w[0].2.abs().max(1e-30);
                let near = w[1].1 - w[0].1 <= tol || w[0].2 - w[0].1 <= tol;
                assert!(
                    w[0].0 < w[1].0 || near,
                    "seed {seed} ray {k}: {:?} entered before {:?}",
                    visited[w[1].0],
                    visited[w[0].0]
                );
            }
            // No leaf twice.
            for (i, v) in visited.iter().enumerate() {
                assert!(!visited[..i].iter().any(|u| u.bounds == v.bounds), "seed {seed} ray {k}: {v:?} twice");
            }
            agrees(&m, &t, ray).unwrap();
        }
    }
}

#[test]
fn a_far_hit_of_a_multiply_referenced_primitive_does_not_hide_a_closer_one() {
    // Two tiny triangles (exact boxes) pin the root box to [0, 4]³. Spheres are
    // listed by their boxes: the big
    // sphere's box reaches into the leaf [0,1]×[1,2]×[1,2], which the ray along +x at
    // (y, z) = (1.5, 1.3) enters first; the ray meets the big sphere only at
    // x ≈ 1.19 (t ≈ 1.69), beyond that leaf, and the small sphere at x = 1.05
    // (t = 1.55) in the next leaf. The naive rule (return the first leaf's hit)
    // returns the big one.
    let pin = |c: Vec3, s: f32| Geometry::Triangle(Triangle::new(c, c + Vec3::X * s, c + Vec3::Y * s));
    let big = Geometry::Sphere(Sphere::new(Vec3::new(2.2, 1.6, 2.4), 1.5).unwrap());
    let small = Geometry::Sphere(Sphere::new(Vec3::new(1.15, 1.5, 1.3), 0.1).unwrap());
    let list = ShapeList::new(vec![pin(Vec3::ZERO, 0.01), pin(Vec3::splat(4.0), -0.01), big, small]);
    let t = Octree::build(&list, &OctreeConfig { max_leaf: 2, ..OctreeConfig::default() });
    assert_eq!(t.bounds(), Aabb::new(Vec3::ZERO, Vec3::splat(4.0)));
    let ray = Ray::new(Vec3::new(-0.5, 1.5, 1.3), Vec3::X);
    let visited = t.leaves_along(&ray);
    let first = visited[0];
    assert_eq!(first.bounds, Aabb::new(Vec3::new(0.0, 1.0, 1.0), Vec3::new(1.0, 2.0, 2.0)), "{visited:?}");
    assert_eq!(first.count, 1, "only the big sphere: {visited:?}");
    let big_hit = list.shapes()[2].intersect(&ray).unwrap();
    assert!(big_hit.t > first.t_exit, "the big sphere's hit lies beyond the first leaf");
    let h = t.intersect(&list, &ray).unwrap();
    assert_eq!(h.prim, 3, "{h:?}");
    assert!((h.t - 1.55).abs() < 1e-5, "{h:?}");
    agrees(&list, &t, &ray).unwrap();
    // Without the small sphere in the way, the big one is found.
    let ray2 = Ray::new(Vec3::new(-0.5, 1.75, 1.3), Vec3::X);
    assert_eq!(t.intersect(&list, &ray2).unwrap().prim, 2);
    // Shadow rays: blocked only when the segment reaches the small sphere.
    let seg = Ray::with_interval(Vec3::new(-0.5, 1.5, 1.3), Vec3::X, 0.0, 1.5);
    assert!(!t.occluded(&list, &seg));
    assert!(t.occluded(&list, &Ray { t_max: 1.6, ..seg }));
}

#[test]
fn rays_starting_inside_a_closed_mesh_never_escape() {
    let m = icosphere(Vec3::new(0.3, -0.2, 0.1), 1.0, 3);
    let t = Octree::build(&m, &OctreeConfig::default());
    let mut rng = Rng(77);
    for k in 0..2000 {
        let o = rng.unit() * rng.f32(0.0, 0.3) + Vec3::new(0.3, -0.2, 0.1);
        let dir = match k % 4 {
            0 => [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z][rng.below(6)],
            1 => {
                let mut d = rng.unit();
                d[rng.below(3)] = 0.0;
                d
            }
            _ => rng.unit(),
        };
        let ray =
            Ray::with_interval(o, dir.normalize(), if k % 3 == 0 { rng.f32(0.0, 0.4) } else { 0.0 }, f32::INFINITY);
        assert!(t.intersect(&m, &ray).is_some(), "ray {k} {ray:?} escaped");
        agrees(&m, &t, &ray).unwrap();
    }
}

// ---------------------------------------------------------------- counters, stats

#[test]
fn counters_are_sane() {
    let m = icosphere(Vec3::ZERO, 1.0, 4);
    let t = Octree::build(&m, &OctreeConfig::default());
    let s = Accel::<TriangleMesh>::stats(&t);
    counters::reset();
    assert!(t.intersect(&m, &Ray::new(Vec3::new(5.0, 5.0, 5.0), Vec3::X)).is_none());
    assert_eq!(counters::get(), counters::Counts::default(), "a ray missing the root costs nothing");
    let ray = Ray::new(Vec3::new(0.01, 0.02, -3.0), Vec3::Z);
    counters::reset();
    assert!(t.intersect(&m, &ray).is_some());
    let c = counters::get();
    if counters::ENABLED {
        let leaves = t.leaves_along(&ray).len() as u64;
        assert!(c.node_visits >= 1 && c.prim_tests >= 1, "{c:?}");
        // Front to back: the search stops near the first surface, far short of every
        // leaf along the ray (and of every triangle).
        assert!(c.prim_tests < m.triangle_count() as u64 / 20, "{c:?}");
        assert!(c.prim_tests <= s.max_leaf as u64 * leaves, "{c:?}");
        counters::reset();
        assert!(t.occluded(&m, &ray));
        let o = counters::get();
        assert!(o.prim_tests <= c.prim_tests, "{o:?} vs {c:?}");
    } else {
        assert_eq!(c, counters::Counts::default());
    }
}

#[test]
fn stats_are_honest() {
    let m = random_soup(600, 4);
    let t = Octree::build(&m, &OctreeConfig::default());
    let s = Accel::<TriangleMesh>::stats(&t);
    let leaves = t.leaves();
    assert_eq!(s.name, "octree");
    assert_eq!(s.primitives, 600);
    assert_eq!(s.leaves, leaves.len());
    assert_eq!(s.references, leaves.iter().map(|l| l.2.len()).sum::<usize>());
    assert_eq!(s.max_leaf, leaves.iter().map(|l| l.2.len()).max().unwrap());
    assert_eq!(s.depth, leaves.iter().map(|l| l.1).max().unwrap());
    // Interior nodes have 8 children each: nodes = 1 + 8·interior.
    assert_eq!((s.nodes - 1) % 8, 0, "{s:?}");
    assert!(s.nodes > s.leaves, "{s:?}");
    // 8 bytes a node, 4 a reference, at least; not more than twice that.
    let least = 8 * s.nodes + 4 * s.references;
    assert!(s.bytes >= least && s.bytes <= 2 * least, "{s:?}");
    assert!(s.build_seconds > 0.0 && s.build_seconds < 10.0);
}
