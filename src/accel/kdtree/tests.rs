//! Unit tests of the k-d tree that need its insides: the sweep against an O(N²)
//! reference builder, split clipping against f64 clipping, the caps, and rays on,
//! in and along splitting planes. (Agreement with brute force on random scenes is
//! `tests/accel_differential.rs`'s, for every accelerator.)

use super::build::{Sah, build_audited, find_split, split_probabilities};
use super::traverse::widen;
use super::*;
use crate::accel::test_rng::Rng;
use crate::accel::{BruteForce, ShapeList};
use crate::procedural::icosphere;
use crate::{Sphere, TriangleMesh};
use alloc::vec;
use alloc::vec::Vec;
use glam::{DVec3, Vec3};

/// A coordinate on the grid of eighths in [-1, 1]: shared by many primitives, so
/// planar events, ties and planes through edges are the rule.
fn grid(rng: &mut Rng) -> f32 {
    (rng.below(17) as f32 - 8.0) / 8.0
}

fn mesh(tris: &[[Vec3; 3]]) -> TriangleMesh {
    let positions = tris.iter().flatten().copied().collect();
    let indices = (0..tris.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    TriangleMesh::new(positions, indices).unwrap()
}

/// The 12 triangles of the box [a, b], consistently wound: a closed mesh whose faces
/// lie in axis planes (where a k-d tree splits) and whose edges are shared.
fn cube(a: Vec3, b: Vec3) -> Vec<[Vec3; 3]> {
    let c = |i: u32| {
        Vec3::new(
            if i & 1 == 0 { a.x } else { b.x },
            if i & 2 == 0 { a.y } else { b.y },
            if i & 4 == 0 { a.z } else { b.z },
        )
    };
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let mut out = Vec::new();
    for q in quads {
        out.push([c(q[0]), c(q[1]), c(q[2])]);
        out.push([c(q[0]), c(q[2]), c(q[3])]);
    }
    out
}

/// Test scenes: random, clustered, grid-aligned flat triangles (planar events),
/// axis-aligned cubes (faces in split planes, shared edges), identical triangles,
/// needles, an icosphere.
fn scenes(seed: u64, n: usize) -> Vec<(&'static str, TriangleMesh)> {
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    let random: Vec<_> = (0..n)
        .map(|_| {
            let c = rng.in_cube(1.0);
            let s = rng.f32(0.01, 0.4);
            [c + rng.in_cube(s), c + rng.in_cube(s), c + rng.in_cube(s)]
        })
        .collect();
    out.push(("random", mesh(&random)));
    let flat: Vec<_> = (0..n)
        .map(|_| {
            let k = rng.below(3);
            let h = grid(&mut rng);
            let mut p = || {
                let mut v = Vec3::new(grid(&mut rng), grid(&mut rng), grid(&mut rng)) * 0.5 + rng.in_cube(0.2);
                v[k] = h;
                v
            };
            [p(), p(), p()]
        })
        .collect();
    out.push(("flat", mesh(&flat)));
    let mut cubes = Vec::new();
    for _ in 0..n.div_ceil(12) {
        let a = Vec3::new(grid(&mut rng), grid(&mut rng), grid(&mut rng));
        let e = Vec3::new(rng.below(4) as f32 + 1.0, rng.below(4) as f32 + 1.0, rng.below(4) as f32 + 1.0) / 8.0;
        cubes.extend(cube(a, a + e));
    }
    out.push(("cubes", mesh(&cubes)));
    let t = [rng.in_cube(1.0), rng.in_cube(1.0), rng.in_cube(1.0)];
    out.push(("identical", mesh(&vec![t; n.min(64)])));
    let needles: Vec<_> = (0..n)
        .map(|_| {
            let a = rng.in_cube(1.0);
            let d = Vec3::new(1.5, 0.1, 0.0) + rng.in_cube(0.05);
            [a, a + d, a + d + rng.in_cube(1e-3)]
        })
        .collect();
    out.push(("needles", mesh(&needles)));
    out.push(("icosphere", icosphere(Vec3::new(0.1, -0.2, 0.05), 0.9, 2)));
    out
}

/// Brute force's answer and the tree's agree: the same t (bit for bit) and
/// primitive, or an equally good tie: a genuine hit of another primitive at most 8
/// ulps later (the contract of `tests/accel_differential.rs`); `occluded` agrees.
fn agree<P: Primitives>(prims: &P, tree: &KdTree, ray: &Ray) -> Result<(), alloc::string::String> {
    let brute = BruteForce::build(prims, &());
    let want = brute.intersect(prims, ray);
    let got = tree.intersect(prims, ray);
    let ok = match (want, got) {
        (None, None) => true,
        (Some(w), Some(g)) => {
            (w.t.to_bits() == g.t.to_bits() && w.prim == g.prim)
                || (g.t >= w.t
                    && g.t.to_bits() - w.t.to_bits() <= 8
                    && prims
                        .prepare(ray)
                        .and_then(|r| prims.prim_intersect(g.prim as usize, &r, f32::INFINITY))
                        .is_some())
        }
        _ => false,
    };
    if !ok {
        return Err(alloc::format!("{ray:?}: kdtree {got:?} vs brute {want:?}"));
    }
    if tree.occluded(prims, ray) != want.is_some() {
        return Err(alloc::format!("{ray:?}: occluded disagrees with {want:?}"));
    }
    Ok(())
}

/// `x` moved by `n` floats up (n > 0) or down.
fn ulp_step(mut x: f32, n: i32) -> f32 {
    for _ in 0..n.unsigned_abs() {
        x = if n > 0 { x.next_up() } else { x.next_down() };
    }
    x
}

/// Every interior node with its voxel, depth first.
fn planes(tree: &KdTree) -> Vec<(usize, f32, Aabb)> {
    let mut out = Vec::new();
    let mut stack = vec![(0usize, tree.bounds)];
    while let Some((i, v)) = stack.pop() {
        if tree.nodes.is_empty() {
            break;
        }
        let n = tree.nodes[i];
        if n.is_leaf() {
            continue;
        }
        let (k, p) = (n.axis(), n.split());
        out.push((k, p, v));
        let (mut vl, mut vr) = (v, v);
        vl.max[k] = p;
        vr.min[k] = p;
        stack.push((i + 1, vl));
        stack.push((n.above(), vr));
    }
    out
}

#[test]
fn node_is_eight_bytes() {
    assert_eq!(core::mem::size_of::<Node>(), 8);
    let n = Node::interior(2, -0.375, 12345);
    assert!(!n.is_leaf() && n.axis() == 2 && n.split() == -0.375 && n.above() == 12345);
    let l = Node::leaf(77, MAX_INDEX);
    assert!(l.is_leaf() && l.count() == MAX_INDEX);
}

#[test]
fn depth_cap_is_pbrts_rule() {
    let c = KdTreeConfig::default();
    // round(8 + 1.3·⌊log₂ N⌋)
    assert_eq!(c.depth_cap(1), 8);
    assert_eq!(c.depth_cap(2), 9);
    assert_eq!(c.depth_cap(69_451), 29); // the bunny: ⌊log₂⌋ = 16
    assert_eq!(c.depth_cap(1 << 20), 34);
    assert_eq!(c.depth_cap(usize::MAX), MAX_DEPTH);
    assert_eq!(KdTreeConfig { max_depth: Some(1000), ..c }.depth_cap(5), MAX_DEPTH);
}

#[test]
fn split_probabilities_are_area_ratios() {
    let v = Aabb::new(Vec3::new(-1.0, 0.0, 2.0), Vec3::new(3.0, 0.5, 2.25));
    for k in 0..3 {
        let p = v.min[k] + 0.3 * (v.max[k] - v.min[k]);
        let (pl, pr) = split_probabilities(&v, k, p, 2.0 / v.surface_area());
        let (mut vl, mut vr) = (v, v);
        vl.max[k] = p;
        vr.min[k] = p;
        assert!((pl - vl.surface_area() / v.surface_area()).abs() < 1e-6);
        assert!((pr - vr.surface_area() / v.surface_area()).abs() < 1e-6);
    }
}

/// The O(N²) reference: the same rules as the sweep (W&H §4.1–4.2), but every
/// candidate plane counted by scanning every box.
fn naive_split(sah: &Sah, v: &Aabb, boxes: &[(u32, Aabb)], budget: usize) -> Option<build::Split> {
    let half_area = v.surface_area() * 0.5;
    if !(half_area > 0.0 && half_area.is_finite()) {
        return None;
    }
    let mut best: Option<build::Split> = None;
    for k in 0..3 {
        let mut cands: Vec<f32> = boxes.iter().flat_map(|(_, b)| [b.min[k] + 0.0, b.max[k] + 0.0]).collect();
        cands.sort_by(f32::total_cmp);
        cands.dedup();
        for p in cands {
            if !(v.min[k] < p && p < v.max[k]) {
                continue;
            }
            let nl = boxes.iter().filter(|(_, b)| b.min[k] < p).count();
            let nr = boxes.iter().filter(|(_, b)| b.max[k] > p).count();
            let np = boxes.iter().filter(|(_, b)| b.min[k] == p && b.max[k] == p).count();
            if nl + np + nr > budget {
                continue;
            }
            let (pl, pr) = split_probabilities(v, k, p, 1.0 / half_area);
            let (cost, planar_left) = sah.planar(pl, pr, nl, nr, np);
            if best.is_none_or(|b| cost < b.cost) {
                best = Some(build::Split { axis: k, pos: p, planar_left, cost });
            }
        }
    }
    best
}

/// A whole tree by the O(N²) search, with the same classification, clipping,
/// budget and termination rules; leaves as sorted primitive sets.
struct NaiveTree<'a, P> {
    prims: &'a P,
    sah: Sah,
    cfg: KdTreeConfig,
    max_depth: usize,
    nodes: Vec<(Node, Vec<u32>)>,
}

impl<P: Primitives> NaiveTree<'_, P> {
    fn node(&mut self, v: Aabb, boxes: Vec<(u32, Aabb)>, budget: usize, depth: usize) {
        let idx = self.nodes.len();
        self.nodes.push((Node::leaf(0, 0), Vec::new()));
        let n = boxes.len();
        let split = if n <= self.cfg.leaf_size || depth >= self.max_depth {
            None
        } else {
            naive_split(&self.sah, &v, &boxes, budget)
        };
        let Some(s) = split.filter(|s| s.cost < self.sah.leaf(n)) else {
            let mut ids: Vec<u32> = boxes.iter().map(|b| b.0).collect();
            ids.sort();
            self.nodes[idx] = (Node::leaf(0, n), ids);
            return;
        };
        let (k, p) = (s.axis, s.pos);
        let (mut vl, mut vr) = (v, v);
        vl.max[k] = p;
        vr.min[k] = p;
        let (mut left, mut right) = (Vec::new(), Vec::new());
        for (i, b) in boxes {
            if b.min[k] == p && b.max[k] == p {
                if s.planar_left { left.push((i, b)) } else { right.push((i, b)) }
            } else if b.max[k] <= p {
                left.push((i, b));
            } else if b.min[k] >= p {
                right.push((i, b));
            } else {
                let mut bl = self.prims.clipped_bounds(i as usize, &vl);
                let mut br = self.prims.clipped_bounds(i as usize, &vr);
                if bl.is_empty() && br.is_empty() {
                    let full = self.prims.prim_bounds(i as usize);
                    (bl, br) = (full.intersection(vl), full.intersection(vr));
                }
                if !bl.is_empty() {
                    left.push((i, bl));
                }
                if !br.is_empty() {
                    right.push((i, br));
                }
            }
        }
        let (nl, nr) = (left.len(), right.len());
        let share = |c: usize| (budget as u128 * c as u128 / (nl + nr) as u128) as usize;
        let (bl, br) = (share(nl), share(nr));
        self.node(vl, left, bl, depth + 1);
        let above = self.nodes.len();
        self.node(vr, right, br, depth + 1);
        self.nodes[idx].0 = Node::interior(k, p, above);
    }
}

fn naive_tree<P: Primitives>(prims: &P, cfg: &KdTreeConfig) -> Vec<(Node, Vec<u32>)> {
    let boxes: Vec<(u32, Aabb)> = (0..prims.len())
        .map(|i| (i as u32, prims.prim_bounds(i)))
        .filter(|(_, b)| !b.is_empty() && b.is_finite())
        .collect();
    let n = boxes.len();
    let mut t = NaiveTree { prims, sah: Sah::new(cfg), cfg: *cfg, max_depth: cfg.depth_cap(n), nodes: Vec::new() };
    if n > 0 {
        let scene = boxes.iter().fold(Aabb::EMPTY, |a, b| a.union(b.1));
        let budget = ((cfg.max_refs_per_prim as f64 * n as f64) as usize).max(n);
        t.node(scene, boxes, budget, 0);
    }
    t.nodes
}

#[test]
fn sweep_finds_the_naive_minimum_at_every_node() {
    for seed in 0..6 {
        for (name, m) in scenes(seed, 90) {
            for cfg in [
                KdTreeConfig::default(),
                KdTreeConfig { traversal_cost: 15.0, intersection_cost: 20.0, ..Default::default() },
                KdTreeConfig { max_refs_per_prim: 1.3, empty_bonus: 0.5, ..Default::default() },
            ] {
                let (_, audit) = build_audited(&m, &cfg);
                let sah = Sah::new(&cfg);
                for a in audit.iter().filter(|a| a.searched) {
                    let fast = find_split(&sah, &a.voxel, &events_of(&a.boxes), a.boxes.len(), a.budget);
                    assert_eq!(fast, a.best, "{name}: the audit records the sweep");
                    assert_eq!(
                        a.split,
                        a.best.is_some_and(|b| b.cost < sah.leaf(a.boxes.len())),
                        "{name}: SAH termination"
                    );
                    let naive = naive_split(&sah, &a.voxel, &a.boxes, a.budget);
                    assert_eq!(
                        fast.map(|s| s.cost.to_bits()),
                        naive.map(|s| s.cost.to_bits()),
                        "{name} seed {seed}: node at depth {} with {} prims: sweep {fast:?} vs naive {naive:?}",
                        a.depth,
                        a.boxes.len()
                    );
                    assert_eq!(fast, naive, "{name}: same plane, same planar side on ties");
                }
            }
        }
    }
}

/// The events of a list of boxes, sorted (to re-run the sweep on an audited node).
fn events_of(boxes: &[(u32, Aabb)]) -> build::Events {
    build::events_of_boxes(boxes)
}

#[test]
fn fast_build_equals_the_naive_builder() {
    for seed in 10..16 {
        for (name, m) in scenes(seed, 70) {
            let cfg = KdTreeConfig::default();
            let (tree, _) = build_audited(&m, &cfg);
            let naive = naive_tree(&m, &cfg);
            assert_eq!(tree.nodes.len(), naive.len(), "{name} seed {seed}: node count");
            for (i, (n, (nn, leaf))) in tree.nodes.iter().zip(&naive).enumerate() {
                if n.is_leaf() {
                    let mut got = tree.leaf_refs(n).to_vec();
                    got.sort();
                    assert!(nn.is_leaf() && &got == leaf, "{name} seed {seed}: leaf {i}: {got:?} vs {leaf:?}");
                } else {
                    assert_eq!(n, nn, "{name} seed {seed}: node {i}");
                }
            }
        }
    }
}

/// Sutherland–Hodgman in f64 from the f32 vertices: the reference clipped box
/// (relative error ~1e-16, far below an f32 ulp).
fn clip_f64(tri: [Vec3; 3], b: &Aabb) -> Option<(DVec3, DVec3)> {
    let mut poly: Vec<DVec3> = tri.iter().map(|p| p.as_dvec3()).collect();
    for axis in 0..3 {
        for (bound, below) in [(b.min[axis] as f64, false), (b.max[axis] as f64, true)] {
            let inside = |p: DVec3| if below { p[axis] <= bound } else { p[axis] >= bound };
            let mut next = Vec::new();
            for k in 0..poly.len() {
                let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
                if inside(p) {
                    next.push(p);
                }
                if inside(p) != inside(q) {
                    let mut x = p + (q - p) * ((bound - p[axis]) / (q[axis] - p[axis]));
                    x[axis] = bound;
                    next.push(x);
                }
            }
            poly = next;
            if poly.is_empty() {
                return None;
            }
        }
    }
    let lo = poly.iter().fold(DVec3::INFINITY, |a, &p| a.min(p));
    let hi = poly.iter().fold(DVec3::NEG_INFINITY, |a, &p| a.max(p));
    Some((lo, hi))
}

/// How far (in units of u·scale, scale = the largest |coordinate| of the voxel and
/// triangle) the f32 box of `tri` in voxel `v` lies outside the exact part
/// (`Err`: it misses some of it).
fn clip_excess(tri: [Vec3; 3], b: &Aabb, v: &Aabb) -> Result<f64, alloc::string::String> {
    let Some((lo, hi)) = clip_f64(tri, v) else { return Ok(0.0) };
    let scale = tri.iter().fold(v.max_abs(), |s, p| s.max(p.abs().max_element())) as f64;
    let u = f32::EPSILON as f64 / 2.0;
    // The f64 reference itself may stray by ~1e-15 relative.
    let slack = 1e-13 * scale;
    if b.is_empty() || (0..3).any(|k| (b.min[k] as f64) > lo[k] + slack || (b.max[k] as f64) < hi[k] - slack) {
        return Err(alloc::format!("{tri:?} in {v:?}: box {b:?} misses the exact part {lo:?}..{hi:?}"));
    }
    let out = (0..3).map(|k| (lo[k] - b.min[k] as f64).max(b.max[k] as f64 - hi[k])).fold(0.0, f64::max);
    Ok(out / (u * scale))
}

/// The tightness of split clipping: the f64 vertices of T ∩ B are rounded outwards
/// to f32 after a pad far below an f32 ulp, so the box exceeds the exact part by
/// at most one or two f32 ulps of its coordinates, ≤ 4u·scale (measured 3.7: two
/// ulps on a sliver two ulps wide; typically ≤ 2).
const CLIP_ULPS: f64 = 4.0;

#[test]
fn split_clipping_matches_f64_clipping() {
    let mut rng = Rng(99);
    let mut worst = 0.0f64;
    for _ in 0..20_000 {
        let s = 10f32.powf(rng.f32(-3.0, 3.0));
        let off = rng.in_cube(1.0) * 10f32.powf(rng.f32(-2.0, 4.0));
        let tri = [rng.in_cube(s) + off, rng.in_cube(s) + off, rng.in_cube(s) + off];
        let v = Aabb::new(rng.in_cube(s) + off, rng.in_cube(s) + off);
        let b = crate::accel::clip::clip_triangle(tri, &v);
        let e = clip_excess(tri, &b, &v).unwrap();
        worst = worst.max(e);
    }
    std::println!("split clipping: worst excess {worst:.2} u·scale");
    assert!(worst <= CLIP_ULPS, "{worst}");
}

#[test]
fn every_node_holds_its_triangles_and_straddlers_are_clipped_exactly() {
    // In the built tree: each primitive's box in a node contains the exact part of
    // its triangle inside the node's voxel (conservative: else a ray could cross the
    // triangle in a cell that does not list it); and each straddler of a split gets,
    // in both children, the box of exactly its part there (tight: perfect splits).
    let mut worst = 0.0f64;
    let mut straddlers = 0;
    for seed in 20..24 {
        for (name, m) in scenes(seed, 150) {
            let (_, audit) = build_audited(&m, &KdTreeConfig::default());
            for a in &audit {
                for &(i, b) in &a.boxes {
                    let tri = m.triangle(i as usize);
                    assert!(
                        b.min.cmpge(a.voxel.min).all() && b.max.cmple(a.voxel.max).all(),
                        "{name}: box outside voxel"
                    );
                    clip_excess(tri, &b, &a.voxel).unwrap_or_else(|e| panic!("{name} seed {seed}: {e}"));
                }
                let Some(s) = a.best.filter(|_| a.split) else { continue };
                let (mut vl, mut vr) = (a.voxel, a.voxel);
                vl.max[s.axis] = s.pos;
                vr.min[s.axis] = s.pos;
                for &(i, bl, br) in &a.clipped {
                    straddlers += 1;
                    let tri = m.triangle(i as usize);
                    for (b, v) in [(bl, vl), (br, vr)] {
                        let e = clip_excess(tri, &b, &v).unwrap_or_else(|e| panic!("{name} seed {seed}: {e}"));
                        if e > worst {
                            std::println!("{name}: {e}: {tri:?} in {v:?}: {b:?} vs {:?}", clip_f64(tri, &v));
                        }
                        worst = worst.max(e);
                    }
                }
            }
        }
    }
    std::println!("tree: {straddlers} straddlers clipped, worst excess {worst:.2} u·scale");
    assert!(straddlers > 100, "the scenes must exercise split clipping");
    assert!(worst <= CLIP_ULPS, "{worst}");
}

#[test]
fn depth_and_duplication_caps_hold() {
    let mut rng = Rng(5);
    let needles: Vec<_> = (0..3000)
        .map(|_| {
            let a = rng.in_cube(1.0);
            let d = Vec3::new(1.5, 0.1, 0.0) + rng.in_cube(0.05);
            [a, a + d, a + d + rng.in_cube(1e-3)]
        })
        .collect();
    let m = mesh(&needles);
    let n = m.triangle_count();
    for cfg in [
        KdTreeConfig::default(),
        KdTreeConfig { max_refs_per_prim: 1.0, ..Default::default() },
        KdTreeConfig { max_refs_per_prim: 1.5, ..Default::default() },
        KdTreeConfig { max_refs_per_prim: 3.0, traversal_cost: 0.01, ..Default::default() },
        KdTreeConfig { max_depth: Some(3), ..Default::default() },
        KdTreeConfig { max_depth: Some(0), ..Default::default() },
        // An empty bonus above 1 makes every empty cut "free": only the caps stop it.
        KdTreeConfig { empty_bonus: 2.0, traversal_cost: 0.0, ..Default::default() },
    ] {
        let tree = KdTree::build(&m, &cfg);
        let s = <KdTree as Accel<TriangleMesh>>::stats(&tree);
        std::println!("{cfg:?}: depth {}, {:.2} refs/prim, {} nodes", s.depth, s.refs_per_prim(), s.nodes);
        assert!(s.depth <= cfg.depth_cap(n), "{cfg:?}: depth {}", s.depth);
        assert!(
            s.references as f64 <= (cfg.max_refs_per_prim as f64).max(1.0) * n as f64,
            "{cfg:?}: {} refs",
            s.references
        );
        assert!(s.references >= n);
        let pts = m.positions();
        for k in 0..200 {
            let o = rng.in_cube(2.0);
            let ray = Ray::new(o, pts[rng.below(pts.len())] - o);
            agree(&m, &tree, &ray).unwrap_or_else(|e| panic!("{cfg:?} ray {k}: {e}"));
        }
    }
    // Uncapped, the needles split far more: the cap is what bounds them.
    let loose = KdTree::build(&m, &KdTreeConfig { max_refs_per_prim: f32::INFINITY, ..Default::default() });
    let tight = KdTree::build(&m, &KdTreeConfig { max_refs_per_prim: 1.5, ..Default::default() });
    let (l, t) = (<KdTree as Accel<TriangleMesh>>::stats(&loose), <KdTree as Accel<TriangleMesh>>::stats(&tight));
    assert!(l.references > t.references, "{} vs {}", l.references, t.references);
}

#[test]
fn nonsense_configs_build_correct_trees() {
    let m = icosphere(Vec3::ZERO, 1.0, 2);
    let mut rng = Rng(8);
    for cfg in [
        KdTreeConfig { traversal_cost: f32::NAN, ..Default::default() },
        KdTreeConfig { intersection_cost: -1.0, ..Default::default() },
        KdTreeConfig { empty_bonus: f32::NAN, ..Default::default() },
        KdTreeConfig { max_refs_per_prim: f32::NAN, ..Default::default() },
        KdTreeConfig { max_refs_per_prim: -3.0, ..Default::default() },
        KdTreeConfig { leaf_size: usize::MAX, ..Default::default() },
        KdTreeConfig { leaf_size: 0, ..Default::default() },
    ] {
        let tree = KdTree::build(&m, &cfg);
        let s = <KdTree as Accel<TriangleMesh>>::stats(&tree);
        assert!(s.depth <= cfg.depth_cap(m.triangle_count()) && s.references >= m.triangle_count());
        for _ in 0..100 {
            let o = rng.in_cube(3.0);
            agree(&m, &tree, &Ray::new(o, rng.in_cube(1.0) - o)).unwrap();
        }
    }
}

#[test]
fn rays_on_in_and_along_splitting_planes() {
    // For every splitting plane of every test scene: rays lying in the plane
    // (d = 0 on its axis, origin on it), rays parallel to it just off it, rays
    // from an origin exactly on it, and rays crossing it exactly at vertices, at
    // points of it inside the voxel, and along axis directions.
    let mut rng = Rng(31);
    let mut planar_hits = 0;
    let mut checked = 0;
    for (name, m) in scenes(3, 120) {
        let tree = KdTree::build(&m, &KdTreeConfig::default());
        let pts = m.positions();
        let all = planes(&tree);
        if all.is_empty() {
            assert_eq!(name, "identical", "only identical triangles cannot be split");
            continue;
        }
        for &(k, p, v) in all.iter().take(60) {
            let in_voxel = |rng: &mut Rng| {
                let mut q = Vec3::new(rng.f32(v.min.x, v.max.x), rng.f32(v.min.y, v.max.y), rng.f32(v.min.z, v.max.z));
                q[k] = p;
                q
            };
            for _ in 0..6 {
                let on = in_voxel(&mut rng);
                // In the plane.
                let mut d = rng.in_cube(1.0);
                d[k] = if rng.below(2) == 0 { 0.0 } else { -0.0 };
                let mut rays = vec![Ray::new(on - d * 3.0, d)];
                // Parallel, a few ulps off the plane on either side.
                for ulps in [-2i32, -1, 1, 2] {
                    let mut o = on - d * 3.0;
                    o[k] = ulp_step(p, ulps);
                    rays.push(Ray::new(o, d));
                }
                // Origin on the plane, any direction; both senses along the axis.
                rays.push(Ray::new(on, rng.in_cube(1.0)));
                let mut axis_dir = Vec3::ZERO;
                axis_dir[k] = 1.0;
                rays.push(Ray::new(on, axis_dir));
                rays.push(Ray::new(on, -axis_dir));
                // Crossing the plane at a point of it, from both sides, and along the
                // axis through it at a vertex lying in it.
                let o = rng.in_cube(2.0);
                rays.push(Ray::new(o, on - o));
                let mut far = on;
                far[k] = p + (p - o[k]);
                rays.push(Ray::new(far, on - far));
                if let Some(&q) = pts.iter().filter(|q| q[k] == p).nth(rng.below(4)) {
                    let mut o = q;
                    o[k] -= 1.0;
                    rays.push(Ray::new(o, axis_dir));
                    rays.push(Ray::new(q + axis_dir, -axis_dir));
                    let o = rng.in_cube(2.0);
                    rays.push(Ray::new(o, q - o));
                }
                // A planar triangle in this very plane, hit at its centroid.
                if let Some(i) = (0..m.triangle_count()).find(|&i| m.triangle(i).iter().all(|q| q[k] == p)) {
                    let c = m.triangle(i).iter().copied().sum::<Vec3>() / 3.0;
                    let mut o = c;
                    o[k] -= 0.5;
                    let r = Ray::new(o, c - o + rng.in_cube(0.01));
                    if BruteForce::build(&m, &()).intersect(&m, &r).is_some() {
                        planar_hits += 1;
                    }
                    rays.push(r);
                }
                for r in &rays {
                    checked += 1;
                    agree(&m, &tree, r).unwrap_or_else(|e| panic!("{name}, plane {k} = {p}: {e}"));
                }
            }
        }
    }
    std::println!("{checked} rays, {planar_hits} hits on triangles lying in a splitting plane");
    assert!(planar_hits > 20, "the scenes must put triangles into splitting planes");
}

#[test]
fn awkward_rays() {
    let mut rng = Rng(77);
    for (name, m) in scenes(4, 100) {
        let tree = KdTree::build(&m, &KdTreeConfig::default());
        let pts = m.positions();
        for _ in 0..100 {
            let q = pts[rng.below(pts.len())];
            let o = rng.in_cube(3.0);
            for d in [
                // Subnormal and tiny components: reciprocals overflow.
                Vec3::new(1e-40, (q - o).y, (q - o).z),
                Vec3::new((q - o).x, -1e-45, (q - o).z),
                Vec3::new(1e-39, 1e-39, (q - o).z),
                (q - o) * 1e-30,
                (q - o) * 1e30,
            ] {
                for (t_min, t_max) in [(0.0, f32::INFINITY), (f32::NEG_INFINITY, f32::INFINITY), (0.3, 0.9)] {
                    let r = Ray::with_interval(o, d, t_min, t_max);
                    agree(&m, &tree, &r).unwrap_or_else(|e| panic!("{name}: {e}"));
                }
            }
        }
        // Origins inside and huge-offset origins.
        for _ in 0..100 {
            let o = rng.in_cube(1e6);
            let q = pts[rng.below(pts.len())];
            agree(&m, &tree, &Ray::new(o, q - o)).unwrap();
            let o = rng.in_cube(0.5);
            agree(&m, &tree, &Ray::with_interval(o, rng.in_cube(1.0), f32::NEG_INFINITY, f32::INFINITY)).unwrap();
        }
    }
}

#[test]
fn widening_covers_the_exact_plane_distance() {
    // |t_s − t̂_s| ≤ γ(3)|t_s| plus underflow: check t̂_s (f64) against widen(t_s).
    let mut rng = Rng(12);
    for _ in 0..100_000 {
        let split = rng.f32(-1.0, 1.0) * 10f32.powf(rng.f32(-30.0, 30.0));
        let o = rng.f32(-1.0, 1.0) * 10f32.powf(rng.f32(-30.0, 30.0));
        let d = rng.f32(-1.0, 1.0) * 10f32.powf(rng.f32(-37.0, 37.0));
        let ts = (split - o) * (1.0 / d);
        let exact = (split as f64 - o as f64) / d as f64;
        let (lo, hi) = widen(ts);
        if ts.is_finite() && exact.abs() < f32::MAX as f64 {
            assert!(lo as f64 <= exact && exact <= hi as f64, "{split} {o} {d}: {ts} vs {exact}");
        }
    }
    assert_eq!(widen(f32::INFINITY), (f32::INFINITY, f32::INFINITY));
    assert_eq!(widen(f32::NEG_INFINITY), (f32::NEG_INFINITY, f32::NEG_INFINITY));
    let (lo, hi) = widen(0.0);
    assert!(lo < 0.0 && hi > 0.0);
}

#[test]
fn shape_lists_with_unbounded_primitives() {
    use crate::Plane;
    use crate::scene::Geometry;
    let mut rng = Rng(2);
    let mut shapes: Vec<Geometry> =
        (0..60).map(|_| Geometry::Sphere(Sphere::new(rng.in_cube(1.0), 0.1).unwrap())).collect();
    shapes.push(Geometry::Plane(Plane::new(Vec3::new(0.0, -0.5, 0.0), Vec3::Y).unwrap()));
    let list = ShapeList::new(shapes);
    let tree = KdTree::build(&list, &KdTreeConfig::default());
    let s = <KdTree as Accel<ShapeList<Geometry>>>::stats(&tree);
    assert_eq!(tree.unbounded, vec![60]);
    assert!(s.references >= 61 && s.primitives == 61);
    for _ in 0..300 {
        let o = rng.in_cube(2.0);
        agree(&list, &tree, &Ray::new(o, rng.in_cube(1.0))).unwrap();
    }
    // Only unbounded, and nothing at all.
    let only = ShapeList::new(vec![Geometry::Plane(Plane::new(Vec3::ZERO, Vec3::Z).unwrap())]);
    let t = KdTree::build(&only, &KdTreeConfig::default());
    assert!(t.nodes.is_empty());
    agree(&only, &t, &Ray::new(Vec3::Z, -Vec3::Z)).unwrap();
    let none = ShapeList::<Geometry>::new(vec![]);
    let t = KdTree::build(&none, &KdTreeConfig::default());
    assert_eq!(<KdTree as Accel<ShapeList<Geometry>>>::stats(&t).nodes, 0);
    assert!(t.intersect(&none, &Ray::new(Vec3::ZERO, Vec3::X)).is_none());
}

#[test]
fn stats_are_honest() {
    let m = icosphere(Vec3::ZERO, 1.0, 3);
    let tree = KdTree::build(&m, &KdTreeConfig::default());
    let s = <KdTree as Accel<TriangleMesh>>::stats(&tree);
    assert_eq!(s.name, "kdtree");
    assert_eq!(s.nodes, tree.nodes.len());
    let leaves: Vec<&Node> = tree.nodes.iter().filter(|n| n.is_leaf()).collect();
    assert_eq!(s.leaves, leaves.len());
    assert_eq!(s.nodes, 2 * s.leaves - 1, "a binary tree");
    assert_eq!(s.references, leaves.iter().map(|n| n.count()).sum::<usize>());
    assert_eq!(s.max_leaf, leaves.iter().map(|n| n.count()).max().unwrap());
    assert_eq!(s.primitives, m.triangle_count());
    assert_eq!(s.bytes, 8 * tree.nodes.capacity() + 4 * (tree.refs.capacity() + tree.unbounded.capacity()));
    assert!(s.depth > 0 && s.depth <= KdTreeConfig::default().depth_cap(m.triangle_count()));
    // Every triangle is referenced somewhere.
    let mut seen = vec![false; m.triangle_count()];
    for n in &leaves {
        for &r in tree.leaf_refs(n) {
            seen[r as usize] = true;
        }
    }
    assert!(seen.iter().all(|&s| s));
    #[cfg(feature = "std")]
    assert!(s.build_seconds > 0.0);
}

#[cfg(feature = "counters")]
#[test]
fn counters_count_visits_and_tests() {
    use crate::accel::counters;
    let m = icosphere(Vec3::ZERO, 1.0, 4);
    let tree = KdTree::build(&m, &KdTreeConfig::default());
    let s = <KdTree as Accel<TriangleMesh>>::stats(&tree);
    let mut rng = Rng(3);
    let (mut visits, mut tests) = (0u64, 0u64);
    let rays = 500;
    for _ in 0..rays {
        let o = rng.in_cube(1.0).normalize() * 3.0;
        counters::reset();
        let hit = tree.intersect(&m, &Ray::new(o, rng.in_cube(0.5) - o));
        let c = counters::get();
        assert!(c.node_visits >= 1 && c.node_visits as usize <= s.nodes, "{c:?}");
        assert!(c.prim_tests as usize <= s.references, "{c:?}");
        assert!(hit.is_none() || c.prim_tests > 0);
        visits += c.node_visits;
        tests += c.prim_tests;
    }
    let (v, t) = (visits as f64 / rays as f64, tests as f64 / rays as f64);
    std::println!("icosphere 4: {v:.1} node visits, {t:.1} prim tests per ray ({} triangles)", m.triangle_count());
    assert!(t < m.triangle_count() as f64 / 50.0, "the tree must cull: {t} tests per ray");
    // A ray that misses the root box visits nothing and tests nothing.
    counters::reset();
    assert!(tree.intersect(&m, &Ray::new(Vec3::splat(5.0), Vec3::X)).is_none());
    assert_eq!(counters::get(), counters::Counts::default());
    counters::reset();
    assert!(!tree.occluded(&m, &Ray::new(Vec3::splat(5.0), Vec3::X)));
    assert_eq!(counters::get(), counters::Counts::default());
}

/// The lecture's traversal over the same tree, exact intervals, no widening: the
/// near child first, and the first leaf with a hit ends the search, wherever along
/// the ray that hit lies. Kept here only to show that the scene below exercises the
/// case the real traversal must get right.
fn lecture_traversal(tree: &KdTree, m: &TriangleMesh, ray: &Ray) -> Option<Hit> {
    fn visit(
        tree: &KdTree,
        m: &TriangleMesh,
        r: &crate::shape::WatertightRay,
        ray: &Ray,
        node: usize,
        ta: f32,
        tb: f32,
    ) -> Option<Hit> {
        let n = tree.nodes[node];
        if n.is_leaf() {
            let mut best: Option<Hit> = None;
            for &i in tree.leaf_refs(&n) {
                if let Some(h) = m.prim_intersect(i as usize, r, best.map_or(ray.t_max, |b| b.t)) {
                    best = Some(h);
                }
            }
            return best;
        }
        let k = n.axis();
        let (below, above) = (node + 1, n.above());
        let (near, far) = if ray.origin[k] < n.split() || (ray.origin[k] == n.split() && ray.dir[k] <= 0.0) {
            (below, above)
        } else {
            (above, below)
        };
        let ts = (n.split() - ray.origin[k]) / ray.dir[k];
        if !(ts > 0.0) || ts > tb {
            visit(tree, m, r, ray, near, ta, tb)
        } else if ts < ta {
            visit(tree, m, r, ray, far, ta, tb)
        } else {
            visit(tree, m, r, ray, near, ta, ts).or_else(|| visit(tree, m, r, ray, far, ts, tb))
        }
    }
    let r = m.prepare(ray)?;
    let (ta, tb) = crate::SlabRay::new(ray).intersect(&tree.bounds, ray.t_min, ray.t_max)?;
    visit(tree, m, &r, ray, 0, ta, tb)
}

#[test]
fn a_hit_beyond_the_plane_does_not_end_the_search() {
    // A: a long slanted triangle from x = −1 to x = 1, crossed by rays along +x at
    // y ≈ 0, z ≈ 0 only at x ≈ 0.6. B: a small upright triangle at x = 0.3 in front
    // of that crossing. Clutter filling x < −0.3 (away from the rays) makes the SAH
    // cut in x between the clutter and B, so A (clipped into both children) is
    // tested first, in the near child, and its hit lies beyond the plane: stopping
    // there misses B. With the depth capped at 1 the near leaf is the whole near
    // half, so the lecture's traversal surely stops too early; the default tree
    // (which clips A away from the rays' cells) is checked as well.
    let a = [Vec3::new(-1.0, -1.0, 1.0), Vec3::new(-1.0, 1.0, 1.0), Vec3::new(1.0, 0.0, -0.25)];
    let b = [Vec3::new(0.29, -0.1, -0.1), Vec3::new(0.31, 0.1, -0.1), Vec3::new(0.3, 0.0, 0.1)];
    let mut tris = vec![a, b];
    let mut rng = Rng(5);
    while tris.len() < 42 {
        let c = Vec3::new(rng.f32(-1.0, -0.35), rng.f32(-1.0, 1.0), rng.f32(-0.25, 1.0));
        if c.y.abs() < 0.15 && c.z.abs() < 0.15 {
            continue; // off the rays
        }
        tris.push([c, c + Vec3::new(0.05, 0.0, 0.0), c + Vec3::new(0.0, 0.05, 0.02)]);
    }
    let m = mesh(&tris);
    let brute = BruteForce::build(&m, &());
    for (cfg, naive_must_fail) in
        [(KdTreeConfig { max_depth: Some(1), ..Default::default() }, true), (KdTreeConfig::default(), false)]
    {
        let tree = KdTree::build(&m, &cfg);
        if naive_must_fail {
            let root = tree.nodes[0];
            assert!(!root.is_leaf() && root.axis() == 0 && root.split() > -0.35 && root.split() <= 0.29, "{root:?}");
        }
        let (mut naive_wrong, mut checked) = (0, 0);
        for _ in 0..400 {
            let y = rng.f32(-0.03, 0.03);
            let z = rng.f32(-0.03, 0.03);
            // From outside the root box, from inside it, and with intervals that
            // start or end inside cells (t in units of the direction: x = x_0 + t).
            for (x0, t_min, t_max) in [
                (-2.0, 0.0, f32::INFINITY),
                (-0.5, 0.0, f32::INFINITY),
                (0.1, 0.0, f32::INFINITY),
                (-2.0, 1.9, f32::INFINITY),
                (-2.0, 0.0, 2.35),
                (-0.5, 0.75, 0.85),
            ] {
                let r = Ray::with_interval(Vec3::new(x0, y, z), Vec3::X, t_min, t_max);
                let want = brute.intersect(&m, &r);
                agree(&m, &tree, &r).unwrap();
                checked += 1;
                if lecture_traversal(&tree, &m, &r).map(|h| h.prim) != want.map(|h| h.prim) {
                    naive_wrong += 1;
                }
            }
        }
        std::println!("max_depth {:?}: {checked} rays; the lecture's traversal got {naive_wrong} wrong", cfg.max_depth);
        if naive_must_fail {
            assert!(naive_wrong > 100, "the scene must put A's hit beyond a plane B lies before ({naive_wrong})");
        }
    }
}
