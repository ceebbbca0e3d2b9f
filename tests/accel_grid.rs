//! The uniform grid's own contract, beyond the shared differential tests:
//! - the resolution follows the Cleary–Wyvill rule and stays under its caps;
//! - the CSR cells list exactly the primitives that overlap them (checked against an
//!   f64 separating-axis triangle/box test, and box overlap for shapes);
//! - the walk visits every cell the ray passes through, front to back;
//! - hits exactly on cell planes, edges and corners are found, for rays crossing,
//!   lying in and starting on them, and a multiply-referenced primitive's far hit
//!   never hides a closer one in a later cell;
//! - traversal counters are sane when compiled in.

mod common;

use common::Rng;
use lancer::accel::{Accel, BruteForce, Grid, GridConfig, Primitives, ShapeList, counters};
use lancer::glam::{DVec3, Vec3};
use lancer::procedural::icosphere;
use lancer::{Aabb, Plane, Ray, Sphere, TriangleMesh};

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

/// Closest hit equal to brute force's (bit for bit, or an exact tie: another
/// triangle on the same plane), and `occluded` consistent.
fn agrees<P: Primitives>(prims: &P, grid: &Grid, ray: &Ray) -> Result<(), String> {
    let want = BruteForce::build(prims, &()).intersect(prims, ray);
    let got = grid.intersect(prims, ray);
    let ok = match (want, got) {
        (None, None) => true,
        (Some(w), Some(g)) => (w.t == g.t && w.prim == g.prim) || (g.t >= w.t && same_plane_tie(prims, ray, g, w)),
        _ => false,
    };
    if !ok {
        return Err(format!("{ray:?}: grid {got:?}, brute {want:?}"));
    }
    if grid.occluded(prims, ray) != want.is_some() {
        return Err(format!("{ray:?}: occluded disagrees with {want:?}"));
    }
    Ok(())
}

/// The grid's hit is genuine and its triangle's exact plane crossing is no farther
/// than brute force's (see `exactly_as_close` in accel_differential.rs).
fn same_plane_tie<P: Primitives>(prims: &P, ray: &Ray, g: lancer::Hit, w: lancer::Hit) -> bool {
    let Some(prep) = prims.prepare(ray) else { return false };
    let genuine = prims.prim_intersect(g.prim as usize, &prep, f32::INFINITY).is_some_and(|h| h.t == g.t);
    let crossing = |id: u32| {
        let [a, b, c] = prims.polygon(id as usize)?.map(Vec3::as_dvec3);
        let n = (b - a).cross(c - a);
        Some(n.dot(a - ray.origin.as_dvec3()) / n.dot(ray.dir.as_dvec3()))
    };
    genuine
        && match (crossing(g.prim), crossing(w.prim)) {
            (Some(tg), Some(tw)) => tg <= tw + tw.abs() * 8.0 * f32::EPSILON as f64,
            _ => false,
        }
}

// ---------------------------------------------------------------- resolution

#[test]
fn resolution_follows_the_cleary_wyvill_rule() {
    // Small triangles filling a 4×2×1 box: the reference budget does not bind, so
    // the grid has ≈ λN cells in proportion to the extents.
    let mut rng = Rng(11);
    let n = 4000;
    let tris: Vec<[Vec3; 3]> = (0..n)
        .map(|_| {
            let c = Vec3::new(rng.f32(0.0, 4.0), rng.f32(0.0, 2.0), rng.f32(0.0, 1.0));
            [c, c + rng.in_cube(0.01), c + rng.in_cube(0.01)]
        })
        .collect();
    let m = mesh(&tris);
    let cfg = GridConfig::default();
    let g = Grid::build(&m, &cfg);
    let r = g.resolution();
    let cells = (r[0] * r[1] * r[2]) as f64;
    let target = cfg.density as f64 * n as f64;
    assert!((cells / target - 1.0).abs() < 0.15, "{r:?}: {cells} cells for λN = {target}");
    // Extents 4:2:1 (the box is a little smaller than the sampled one).
    let ratio = |a: usize, b: usize| r[a] as f64 / r[b] as f64;
    assert!((ratio(0, 1) - 2.0).abs() < 0.2 && (ratio(1, 2) - 2.0).abs() < 0.2, "{r:?}");
    let s = Accel::<TriangleMesh>::stats(&g);
    assert_eq!(s.nodes as f64, cells);
    assert!(s.refs_per_prim() < 1.5, "small triangles: {}", s.refs_per_prim());

    // The density scales the cell count.
    let g2 = Grid::build(&m, &GridConfig { density: 0.5, ..cfg });
    let r2 = g2.resolution();
    let cells2 = (r2[0] * r2[1] * r2[2]) as f64;
    assert!((cells2 / (0.5 * n as f64) - 1.0).abs() < 0.2, "{r2:?}");
}

#[test]
fn resolution_caps_hold() {
    let m = random_soup(3000, 5);
    // Per axis.
    let g = Grid::build(&m, &GridConfig { max_resolution: 6, ..GridConfig::default() });
    assert!(g.resolution().iter().all(|&r| (1..=6).contains(&r)), "{:?}", g.resolution());
    // Total: an absurd density is clamped to max_cells_per_prim·N + 64.
    let cfg = GridConfig { density: 1e9, max_cells_per_prim: 2.0, max_refs_per_prim: 1e6, ..GridConfig::default() };
    let g = Grid::build(&m, &cfg);
    let cells: u64 = g.resolution().iter().map(|&r| r as u64).product();
    assert!(cells <= 2 * 3000 + 64, "{cells}");
    assert!(cells >= 3000, "{cells}: the cap should be nearly reached");
    // References: big triangles over a fine grid are coarsened to the budget.
    let big: Vec<[Vec3; 3]> = (0..500)
        .map(|i| {
            let z = i as f32 / 500.0;
            [Vec3::new(0.0, 0.0, z), Vec3::new(1.0, 0.0, z + 0.5), Vec3::new(0.0, 1.0, z + 0.2)]
        })
        .collect();
    let m = mesh(&big);
    let g = Grid::build(&m, &GridConfig { max_refs_per_prim: 3.0, ..GridConfig::default() });
    let s = Accel::<TriangleMesh>::stats(&g);
    assert!(s.references <= 3 * 500 + 64, "{} refs", s.references);
}

#[test]
fn degenerate_sets() {
    // All identical, one triangle, all coplanar (a zero-extent axis), a point-like
    // triangle, nothing bounded (a plane only), nothing at all.
    let t = [Vec3::new(0.1, 0.2, 0.3), Vec3::new(0.9, 0.1, 0.5), Vec3::new(0.4, 0.8, 0.2)];
    let identical = mesh(&vec![t; 2000]);
    let one = mesh(&[t]);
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
    let point = mesh(&[[Vec3::ONE, Vec3::ONE, Vec3::ONE]]);
    for (name, m) in [("identical", &identical), ("one", &one), ("coplanar", &coplanar), ("point", &point)] {
        let g = Grid::build(m, &GridConfig::default());
        let s = Accel::<TriangleMesh>::stats(&g);
        assert!(s.references >= m.triangle_count() && s.refs_per_prim() <= 8.1, "{name}: {s:?}");
        if name == "coplanar" {
            assert_eq!(g.resolution()[2], 1, "a flat axis gets one cell");
            assert!(g.resolution()[0] > 10 && g.resolution()[1] > 10, "{:?}", g.resolution());
        }
        for ray in boundary_rays(&g, 300, 17) {
            agrees(m, &g, &ray).map_err(|e| format!("{name}: {e}")).unwrap();
        }
    }
    let planes = ShapeList::new(vec![Plane::new(Vec3::ZERO, Vec3::Z).unwrap()]);
    let g = Grid::build(&planes, &GridConfig::default());
    assert_eq!(g.resolution(), [0; 3]);
    assert_eq!(g.unbounded(), &[0]);
    assert!(g.intersect(&planes, &Ray::new(Vec3::Z, -Vec3::Z)).is_some_and(|h| h.t == 1.0));
    let empty = mesh(&[]);
    let g = Grid::build(&empty, &GridConfig::default());
    assert!(g.intersect(&empty, &Ray::new(Vec3::ZERO, Vec3::X)).is_none());
    assert!(g.cells_along(&Ray::new(Vec3::ZERO, Vec3::X)).is_empty());
}

// ---------------------------------------------------------------- CSR

/// Separating-axis triangle/box overlap in f64 (Akenine-Möller 2001), for the box
/// [lo, hi] grown (or shrunk, for `grow` < 0) by `grow` on every side.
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

fn every_cell(g: &Grid) -> impl Iterator<Item = [u32; 3]> {
    let r = g.resolution();
    (0..r[2]).flat_map(move |z| (0..r[1]).flat_map(move |y| (0..r[0]).map(move |x| [x, y, z])))
}

#[test]
fn cells_list_exactly_the_overlapping_triangles() {
    for seed in 0..12u64 {
        let m = random_soup(60 + 20 * seed as usize, seed);
        let g = Grid::build(&m, &GridConfig::default());
        let mut refs = 0;
        for c in every_cell(&g) {
            let cb = g.cell_bounds(c);
            let listed = g.cell(c);
            assert!(listed.windows(2).all(|w| w[0] < w[1]), "cell {c:?}: not ascending/unique");
            refs += listed.len();
            // Padding allowed: 8 ulps of the coordinates (the builder clips against the
            // cell grown by 4).
            let pad = cb.max_abs() as f64 * 8.0 * f32::EPSILON as f64;
            for i in 0..m.triangle_count() {
                let tri = m.triangle(i);
                let is_listed = listed.binary_search(&(i as u32)).is_ok();
                // Must: overlaps robustly (the cell shrunk by the pad). May: overlaps the grown cell.
                if tri_box_overlap(tri, &cb, -pad) {
                    assert!(is_listed, "seed {seed}: triangle {i} overlaps cell {c:?} but is not listed");
                }
                if is_listed {
                    assert!(tri_box_overlap(tri, &cb, pad), "seed {seed}: triangle {i} listed in cell {c:?} it misses");
                }
            }
        }
        assert_eq!(refs, Accel::<TriangleMesh>::stats(&g).references, "seed {seed}");
    }
}

#[test]
fn cells_list_exactly_the_overlapping_shape_boxes() {
    // Shapes have no clipping: a sphere is listed in every cell its box overlaps
    // (closed: touching counts), and no other.
    let mut rng = Rng(9);
    let spheres: Vec<Sphere> = (0..150).map(|_| Sphere::new(rng.in_cube(1.0), rng.f32(0.01, 0.4)).unwrap()).collect();
    let list = ShapeList::new(spheres);
    let g = Grid::build(&list, &GridConfig::default());
    let mut refs = 0;
    for c in every_cell(&g) {
        let cb = g.cell_bounds(c);
        let want: Vec<u32> = (0..list.len())
            .filter(|&i| {
                let b = list.prim_bounds(i);
                b.min.cmple(cb.max).all() && b.max.cmpge(cb.min).all()
            })
            .map(|i| i as u32)
            .collect();
        assert_eq!(g.cell(c), &want[..], "cell {c:?}");
        refs += want.len();
    }
    assert_eq!(refs, Accel::<ShapeList<Sphere>>::stats(&g).references);
    // Outside the grid: nothing.
    assert!(g.cell([u32::MAX, 0, 0]).is_empty());
}

// ---------------------------------------------------------------- the walk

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

/// Rays aimed at cell planes, edges and corners of `g` (from outside, from inside,
/// axis-parallel ones lying in planes), the cases where a DDA goes wrong.
fn boundary_rays(g: &Grid, n: usize, seed: u64) -> Vec<Ray> {
    let mut rng = Rng(seed);
    let b = g.bounds();
    let r = g.resolution();
    let plane = |rng: &mut Rng, a: usize| -> f32 {
        let i = rng.below(r[a] as usize + 1) as u32;
        let mut cell = [0, 0, 0];
        cell[a] = i.min(r[a] - 1);
        let cb = g.cell_bounds(cell);
        if i == r[a] { cb.max[a] } else { cb.min[a] }
    };
    let e = b.extent().max(Vec3::splat(1e-3));
    (0..n)
        .map(|k| {
            // A target on 1, 2 or 3 planes (a face, an edge, a corner).
            let mut target = b.min + e * Vec3::new(rng.f32(0.0, 1.0), rng.f32(0.0, 1.0), rng.f32(0.0, 1.0));
            for a in 0..3 {
                if k % 3 >= a || rng.below(2) == 0 {
                    target[a] = plane(&mut rng, a);
                }
            }
            match k % 5 {
                // Axis-parallel, lying in the target's planes.
                0 => {
                    let a = rng.below(3);
                    let mut d = Vec3::ZERO;
                    d[a] = if rng.below(2) == 0 { 1.0 } else { -1.0 };
                    let o = target - d * e[a] * 2.0;
                    Ray::new(o, d)
                }
                // Starting inside the grid (at the target itself, or short of it).
                1 => {
                    let o = target;
                    Ray::with_interval(o, rng.unit(), 0.0, f32::INFINITY)
                }
                2 => {
                    let o = b.min + e * Vec3::new(rng.f32(0.0, 1.0), rng.f32(0.0, 1.0), rng.f32(0.0, 1.0));
                    Ray::with_interval(o, (target - o) * rng.f32(0.5, 2.0), rng.f32(0.0, 0.3), f32::INFINITY)
                }
                // From outside, through the target.
                _ => {
                    let o = target + rng.unit() * e.max_element() * rng.f32(1.0, 3.0);
                    Ray::new(o, target - o)
                }
            }
        })
        .collect()
}

#[test]
fn the_walk_visits_every_crossed_cell_front_to_back() {
    for seed in 0..6u64 {
        let m = random_soup(300, 100 + seed);
        let g = Grid::build(&m, &GridConfig::default());
        for (k, ray) in boundary_rays(&g, 400, seed).iter().enumerate() {
            let visited = g.cells_along(ray);
            // Every cell the exact ray passes through (positive length) is visited.
            let mut crossed: Vec<([u32; 3], f64)> =
                every_cell(&g).filter_map(|c| exact_interval(ray, &g.cell_bounds(c)).map(|(t0, _)| (c, t0))).collect();
            for (c, _) in &crossed {
                assert!(visited.contains(c), "seed {seed} ray {k} {ray:?}: crossed cell {c:?} not visited");
            }
            // Visited in front-to-back order: the crossed cells appear sorted by entry.
            crossed.sort_by(|a, b| a.1.total_cmp(&b.1));
            let pos: Vec<usize> = crossed.iter().map(|(c, _)| visited.iter().position(|v| v == c).unwrap()).collect();
            for w in crossed.windows(2).zip(pos.windows(2)) {
                let ((a, b), p) = ((w.0[0], w.0[1]), w.1);
                // Equal entries (a corner) may come in either order.
                assert!(
                    p[0] < p[1] || (b.1 - a.1).abs() <= 1e-6 * a.1.abs().max(1e-30),
                    "seed {seed} ray {k}: {a:?} visited after {b:?}"
                );
            }
            // Neighbouring steps: consecutive visits are face, edge or corner neighbours.
            for w in visited.windows(2) {
                let far = (0..3).any(|a| (w[0][a] as i64 - w[1][a] as i64).abs() > 1);
                assert!(!far, "seed {seed} ray {k}: jump {:?} -> {:?}", w[0], w[1]);
            }
            // No cell twice.
            let mut sorted = visited.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), visited.len(), "seed {seed} ray {k}: a cell visited twice");
            agrees(&m, &g, ray).unwrap();
        }
    }
}

/// A 4×4×4 grid over [0, 4]³ (64 small tetra-like triangles at the cell centres pin
/// the box and the resolution): cell planes at the integers.
fn integer_grid(extra: &[[Vec3; 3]]) -> (TriangleMesh, Grid) {
    let mut tris = vec![[Vec3::ZERO, Vec3::new(0.01, 0.0, 0.0), Vec3::new(0.0, 0.01, 0.0)]];
    tris.push([Vec3::splat(4.0), Vec3::new(3.99, 4.0, 4.0), Vec3::new(4.0, 3.99, 4.0)]);
    tris.extend_from_slice(extra);
    let m = mesh(&tris);
    let cfg = GridConfig { density: 64.0 / tris.len() as f32, max_resolution: 4, ..GridConfig::default() };
    let g = Grid::build(&m, &cfg);
    assert_eq!(g.resolution(), [4, 4, 4]);
    for i in 0..=4 {
        let c = [i.min(3), 0, 0];
        let cb = g.cell_bounds(c);
        assert_eq!(if i == 4 { cb.max.x } else { cb.min.x }, i as f32);
    }
    (m, g)
}

#[test]
fn hits_on_cell_boundaries_are_found() {
    // A triangle lying in the plane x = 2 (a cell boundary), one straddling y = 2,
    // one through the corner (1, 1, 1) of eight cells.
    let wall = [Vec3::new(2.0, 0.5, 0.5), Vec3::new(2.0, 1.5, 0.5), Vec3::new(2.0, 0.5, 1.5)];
    let straddle = [Vec3::new(0.5, 1.5, 3.0), Vec3::new(1.5, 2.5, 3.0), Vec3::new(0.5, 2.5, 3.0)];
    // (A lone triangle may miss a ray through its vertex: watertightness is about
    // fans. So the corner lies inside this one, whose centroid it is.)
    let corner = [Vec3::new(1.2, 0.9, 0.9), Vec3::new(0.9, 1.2, 0.9), Vec3::new(0.9, 0.9, 1.2)];
    let (m, g) = integer_grid(&[wall, straddle, corner]);
    assert!(g.cell([1, 0, 0]).contains(&2) && g.cell([2, 0, 0]).contains(&2), "the wall is on both sides");
    for c in every_cell(&g) {
        let touches = (0..3).all(|a| c[a] == 0 || c[a] == 1);
        assert_eq!(g.cell(c).contains(&4), touches && g.cell_bounds(c).min.cmple(Vec3::ONE).all(), "corner in {c:?}");
    }
    let cases = [
        // Through the wall, along +x and −x, hit exactly at the boundary plane.
        (Ray::new(Vec3::new(0.2, 0.7, 1.2), Vec3::X), Some((2, 1.8))),
        (Ray::new(Vec3::new(3.7, 0.7, 1.2), -Vec3::X), Some((2, 1.7))),
        // Starting exactly on the wall's plane, inside the wall: t = 0 is excluded.
        (Ray::new(Vec3::new(2.0, 0.8, 0.8), Vec3::X), None),
        // Parallel to the wall, lying in its plane: the watertight test calls that a miss.
        (Ray::new(Vec3::new(2.0, -1.0, 0.8), Vec3::Y), None),
        // Down −z through the straddler exactly on the plane y = 2.
        (Ray::new(Vec3::new(0.7, 2.0, 4.5), -Vec3::Z), Some((3, 1.5))),
        // Along the cell edge x = 1, y = 2 (in two planes at once).
        (Ray::new(Vec3::new(1.0, 2.0, -1.0), Vec3::Z), Some((3, 4.0))),
        // Through the corner point (1, 1, 1), diagonally: three crossings tie.
        (Ray::new(Vec3::new(2.0, 2.0, 2.0), Vec3::splat(-1.0)), Some((4, 1.0))),
        (Ray::new(Vec3::new(0.0, 2.0, 0.0), Vec3::new(1.0, -1.0, 1.0)), Some((4, 1.0))),
    ];
    for (k, (ray, want)) in cases.iter().enumerate() {
        let got = g.intersect(&m, ray).map(|h| (h.prim, h.t));
        match want {
            None => assert!(got.is_none(), "case {k}: {got:?}"),
            Some((p, t)) => {
                let (gp, gt) = got.unwrap_or_else(|| panic!("case {k}: missed"));
                assert_eq!(gp, *p, "case {k}");
                assert!((gt - t).abs() <= 4.0 * f32::EPSILON * t, "case {k}: t {gt} vs {t}");
            }
        }
        agrees(&m, &g, ray).unwrap();
    }
}

#[test]
fn a_far_hit_of_a_spanning_primitive_does_not_hide_a_closer_one() {
    // Spheres are listed by their boxes. A big sphere's box reaches into cell
    // x = 0 of the ray's row, but the ray along +x at (y, z) = (1.5, 1.3) meets the
    // sphere only at x ≈ 1.3, in cell 1, beyond a small sphere's hit at x = 1.05.
    // The walk meets the big sphere first, in cell 0, with its hit beyond that cell:
    // stopping there (the naive rule) would return it.
    let pin = |c: f32| Sphere::new(Vec3::splat(c), 0.05).unwrap();
    let big = Sphere::new(Vec3::new(2.2, 1.5, 2.5), 1.5).unwrap();
    let small = Sphere::new(Vec3::new(1.15, 1.5, 1.3), 0.1).unwrap();
    let list = ShapeList::new(vec![pin(0.05), pin(3.95), big, small]);
    let cfg = GridConfig { density: 16.0, max_resolution: 4, ..GridConfig::default() };
    let g = Grid::build(&list, &cfg);
    assert_eq!(g.resolution(), [4, 4, 4]);
    assert!(g.cell([0, 1, 1]).contains(&2) && !g.cell([0, 1, 1]).contains(&3));
    let ray = Ray::new(Vec3::new(-0.5, 1.5, 1.3), Vec3::X);
    assert_eq!(g.cells_along(&ray)[0], [0, 1, 1]);
    let h = g.intersect(&list, &ray).unwrap();
    assert_eq!(h.prim, 3, "{h:?}");
    assert!((h.t - 1.55).abs() < 1e-5, "{h:?}");
    agrees(&list, &g, &ray).unwrap();
    // Without the small sphere in the way, the big one is found in cell 1.
    let ray = Ray::new(Vec3::new(-0.5, 1.75, 1.3), Vec3::X);
    assert_eq!(g.intersect(&list, &ray).unwrap().prim, 2);
    // Shadow rays: blocked only when the segment reaches the small sphere.
    let ray = Ray::with_interval(Vec3::new(-0.5, 1.5, 1.3), Vec3::X, 0.0, 1.5);
    assert!(!g.occluded(&list, &ray));
    assert!(g.occluded(&list, &Ray { t_max: 1.6, ..ray }));
}

#[test]
fn rays_starting_inside_and_parallel_to_cell_planes() {
    let m = icosphere(Vec3::new(0.3, -0.2, 0.1), 1.0, 3);
    let g = Grid::build(&m, &GridConfig::default());
    let mut rng = Rng(77);
    for k in 0..3000 {
        // Within 0.3 of the centre, t_min ≤ 0.4: still inside (inradius > 0.95).
        let o = rng.unit() * rng.f32(0.0, 0.3) + Vec3::new(0.3, -0.2, 0.1);
        let dir = match k % 4 {
            0 => [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z][rng.below(6)],
            1 => {
                // In a coordinate plane.
                let mut d = rng.unit();
                d[rng.below(3)] = 0.0;
                d
            }
            _ => rng.unit(),
        };
        let t_min = if k % 3 == 0 { rng.f32(0.0, 0.4) } else { 0.0 };
        let ray = Ray::with_interval(o, dir.normalize(), t_min, f32::INFINITY);
        // From inside a closed sphere every ray hits it.
        assert!(g.intersect(&m, &ray).is_some(), "ray {k} {ray:?} escaped");
        agrees(&m, &g, &ray).unwrap();
    }
}

#[test]
fn counters_are_sane() {
    let m = icosphere(Vec3::ZERO, 1.0, 3);
    let g = Grid::build(&m, &GridConfig::default());
    let s = Accel::<TriangleMesh>::stats(&g);
    let r = g.resolution();
    // A ray missing the grid box: no cell, no test.
    counters::reset();
    assert!(g.intersect(&m, &Ray::new(Vec3::new(5.0, 5.0, 5.0), Vec3::X)).is_none());
    assert_eq!(counters::get(), counters::Counts::default());
    // Through the centre: the cells of the walk, each primitive tested at most once
    // (the mailbox), and at least the one that is hit.
    let ray = Ray::new(Vec3::new(0.01, 0.02, -3.0), Vec3::Z);
    counters::reset();
    let hit = g.intersect(&m, &ray);
    let c = counters::get();
    assert!(hit.is_some());
    let walk = g.cells_along(&ray).len() as u64;
    if counters::ENABLED {
        assert!(c.node_visits >= 1 && c.node_visits <= walk, "{c:?}, walk of {walk}");
        assert!(c.prim_tests >= 1 && c.prim_tests <= s.max_leaf as u64 * c.node_visits, "{c:?}");
        // Closest hit stops at the near side: far fewer cells than the whole column.
        assert!(c.node_visits < r[2] as u64, "{c:?} for {r:?}");
        counters::reset();
        assert!(g.occluded(&m, &ray));
        let o = counters::get();
        assert!(o.node_visits <= c.node_visits && o.prim_tests <= c.prim_tests, "{o:?} vs {c:?}");
    } else {
        assert_eq!(c, counters::Counts::default());
    }
}

#[test]
fn stats_are_honest() {
    let m = random_soup(500, 4);
    let g = Grid::build(&m, &GridConfig::default());
    let s = Accel::<TriangleMesh>::stats(&g);
    let sizes: Vec<usize> = every_cell(&g).map(|c| g.cell(c).len()).collect();
    assert_eq!(s.name, "grid");
    assert_eq!(s.nodes, sizes.len());
    assert_eq!(s.leaves, sizes.iter().filter(|&&n| n > 0).count());
    assert_eq!(s.references, sizes.iter().sum::<usize>());
    assert_eq!(s.max_leaf, *sizes.iter().max().unwrap());
    assert_eq!(s.primitives, 500);
    assert_eq!(s.depth, 0);
    // Offsets (cells + 1) and references, 4 bytes each, at least.
    assert!(s.bytes >= 4 * (sizes.len() + 1 + s.references), "{s:?}");
    assert!(s.bytes <= 8 * (sizes.len() + 1 + s.references), "{s:?}");
    assert!(s.build_seconds > 0.0 && s.build_seconds < 10.0);
}
