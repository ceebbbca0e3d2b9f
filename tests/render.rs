//! The Whitted tracer's contract, on scenes whose answer is known in closed form:
//! refraction through a glass slab, a 45° mirror, the Lambert value of point,
//! spot and directional lights, umbra / full light / penumbra of a disk light behind
//! an edge against the f64 reference of `render::penumbra`, the depth and weight
//! cut-offs in a hall of mirrors, nested dielectrics and total internal reflection,
//! shading normals (mesh vertex normals, a sphere under a non-uniform scale) and the
//! "skip what a scene doesn't need" counters.
//!
//! Tolerances are in units of u = 2⁻²⁴ (f32 unit roundoff) with the reason next to
//! each; every expected value is computed in f64.

use lancer::accel::AccelKind;
use lancer::glam::{DVec3, Vec3};
use lancer::render::penumbra::{DiskOccluder, disk_irradiance};
use lancer::render::{
    AreaSampling, CameraSpec, FresnelMode, Light, Material, Outcome, Pcg32, RayEvent, RayKind, RayObserver, RayStats,
    RenderSettings, Whitted, World,
};
use lancer::scene::Geometry;
use lancer::{Camera, ConvexPolygon, Instance, Plane, Ray, Sphere, SurfacePoint, Transform, TriangleMesh};

const U: f64 = 1.0 / 16_777_216.0;

/// Records every traced ray.
#[derive(Default)]
struct Recorder(Vec<RayEvent>);

impl RayObserver for Recorder {
    fn traced(&mut self, e: &RayEvent) {
        self.0.push(*e);
    }
}

fn camera() -> Camera {
    Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 40.0, 9, 9).unwrap()
}

fn world() -> World {
    World::new(CameraSpec::Lecture(camera()))
}

/// Traces one ray through `world` with `settings`, recording every ray.
fn trace(world: &World, settings: RenderSettings, ray: Ray) -> (Vec3, RayStats, Vec<RayEvent>) {
    let w = Whitted::with_settings(world, settings);
    let mut rng = Pcg32::new(1, 1);
    let mut stats = RayStats::default();
    let mut rec = Recorder::default();
    let c = w.trace_observed(&ray, &mut rng, &mut stats, &mut rec);
    (c, stats, rec.0)
}

/// A closed axis-aligned box of 12 triangles with outward winding.
fn box_mesh(min: Vec3, max: Vec3) -> TriangleMesh {
    let p: Vec<Vec3> = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        })
        .collect();
    let quads = [[0, 2, 6, 4], [1, 5, 7, 3], [0, 4, 5, 1], [2, 3, 7, 6], [0, 1, 3, 2], [4, 6, 7, 5]];
    let centre = (min + max) * 0.5;
    let mut tris = Vec::new();
    for q in quads {
        for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            let [a, b, c] = t.map(|k: u32| p[k as usize]);
            let outward = (b - a).cross(c - a).dot((a + b + c) / 3.0 - centre) > 0.0;
            tris.push(if outward { t } else { [t[0], t[2], t[1]] });
        }
    }
    TriangleMesh::new(p, tris).unwrap()
}

fn angle(a: Vec3, b: Vec3) -> f64 {
    let (a, b) = (a.as_dvec3().normalize(), b.as_dvec3().normalize());
    a.cross(b).length().atan2(a.dot(b))
}

/// A ray through a glass slab leaves parallel to its entry, displaced sideways by
/// the analytic t·sin(θ − θ')/cos θ' (here measured along x: t·tan θ' past the
/// entry point), and inside it obeys Snell's law.
#[test]
fn glass_slab_exits_parallel_to_the_entry() {
    let mut w = world();
    let glass = w.add_material(Material::glass(1.5)).unwrap();
    w.add_object(
        Geometry::mesh(box_mesh(Vec3::new(-50.0, 0.0, -50.0), Vec3::new(50.0, 1.0, 50.0)), AccelKind::Bvh),
        glass,
    );
    w.accelerate(AccelKind::Auto);
    let mut worst = 0.0f64;
    for deg in [0.0f64, 5.0, 20.0, 35.0, 50.0, 65.0, 80.0] {
        let th = deg.to_radians();
        let d = Vec3::new(th.sin() as f32, -th.cos() as f32, 0.0);
        let (_, stats, events) = trace(&w, RenderSettings::default(), Ray::new(Vec3::new(0.0, 3.0, 0.1), d));
        let inside = events.iter().find(|e| e.kind == RayKind::Refraction && e.depth == 1).expect("enters");
        let out = events.iter().find(|e| e.kind == RayKind::Refraction && e.depth == 2).expect("leaves");
        // Snell inside: sin θ' = sin θ / 1.5.
        let sin_in = inside.ray.dir.as_dvec3().normalize().x;
        assert!((sin_in - th.sin() / 1.5).abs() < 8.0 * U, "{deg}°: sin θ' = {sin_in}");
        // Parallel: two refractions, each within a few u of the exact direction
        // (refract's own bound), and the two normals are exactly ±y; measured
        // worst 6.4u over the angles.
        let a = angle(out.ray.dir, d);
        worst = worst.max(a);
        assert!(a < 16.0 * U, "{deg}°: exit direction off by {a} rad");
        // Sideways displacement: entry x = 2 tan θ (from y = 3 to y = 1), exit x
        // = entry + 1·tan θ'. The points carry the hit-point and offset error,
        // relative to the slab's scale (50): 64u·50 ≈ 2e-4 is generous for both.
        let entry_x = 2.0 * th.tan();
        let th2 = (th.sin() / 1.5).asin();
        let expected = entry_x + th2.tan();
        assert!((out.ray.origin.x as f64 - expected).abs() < 1e-4 + 64.0 * U * expected.abs(), "{deg}°");
        // Below the slab by twice the triangle's spawn error: its watertight band
        // γ(16)·(distance to the farthest vertex ≤ the slab's diagonal, 142) ≈ 1.4e-4.
        let below = 2.0 * 17.0 * U * 142.0;
        assert!(out.ray.origin.y < 0.0 && out.ray.origin.y as f64 > -below, "the exit ray starts just below the slab");
        assert_eq!(stats.total_internal_reflection, 0);
    }
    eprintln!("glass slab: worst exit-direction error {:.2} u (rad)", worst / U);
}

/// A camera ray along −z meets a mirror whose normal is (0, 1, 1)/√2: it goes
/// straight up and meets the red ball above at its lowest point; the pixel is the
/// mirror's k times the ball's Lambert value there.
#[test]
fn mirror_at_45_degrees_sends_the_ray_up() {
    let mut w = world();
    let mirror = w.add_material(Material::mirror(Vec3::splat(0.8))).unwrap();
    let red = w.add_material(Material::lambert(Vec3::new(0.9, 0.1, 0.1))).unwrap();
    w.add_object(Geometry::Plane(Plane::new(Vec3::ZERO, Vec3::new(0.0, 1.0, 1.0)).unwrap()), mirror);
    w.add_object(Geometry::Sphere(Sphere::new(Vec3::new(0.0, 5.0, 0.0), 0.5).unwrap()), red);
    w.add_light(Light::point(Vec3::new(0.0, 2.0, 0.0), Vec3::splat(10.0)).unwrap());
    let cam = camera();
    let ray = cam.ray(4, 4);
    assert_eq!(ray.dir.normalize(), -Vec3::Z, "the centre pixel looks straight ahead");
    let (c, stats, events) = trace(&w, RenderSettings::default(), ray);
    let refl = events.iter().find(|e| e.kind == RayKind::Reflection).expect("a reflection ray");
    assert!(angle(refl.ray.dir, Vec3::Y) < 4.0 * U);
    let Outcome::Surface { point, object, .. } = refl.outcome else { panic!("the reflection hits the ball") };
    assert_eq!(object, 1);
    assert!((point - Vec3::new(0.0, 4.5, 0.0)).length() < 1e-5, "{point}");
    // 0.8 · ρ/π · I·cos/r², cos = 1, r = 2.5.
    let expected = DVec3::new(0.9, 0.1, 0.1) * 0.8 / std::f64::consts::PI * 10.0 / 6.25;
    let rel = ((c.as_dvec3() - expected) / expected).abs().max_element();
    eprintln!("45° mirror: pixel {:.1} u from the expected value", rel / U);
    // Measured 0.9u: the reflected direction is exact here, the rest as above.
    assert!(rel < 8.0 * U, "{c} vs {expected}: {} u", rel / U);
    // The mirror has no local term: its shadow ray was skipped and counted.
    assert_eq!((stats.shadow_point, stats.skipped_shadow_no_local), (1, 1));
}

/// The value of an unoccluded point light on a Lambert plane, ρ/π·I·cos θ/r², and
/// of a directional and a spot light, against f64 at the actual hit point.
#[test]
fn unoccluded_lights_give_the_lambert_value() {
    let albedo = Vec3::new(0.5, 0.25, 1.0);
    let lights = [
        Light::point(Vec3::new(1.0, 2.0, 0.5), Vec3::new(10.0, 5.0, 2.0)).unwrap(),
        Light::directional(Vec3::new(-1.0, -3.0, 0.5), Vec3::new(2.0, 1.0, 3.0)).unwrap(),
        Light::spot(Vec3::new(0.5, 3.0, 0.0), Vec3::new(-0.5, -3.0, 0.0), Vec3::splat(7.0), 30.0, 20.0).unwrap(),
    ];
    for (k, light) in lights.into_iter().enumerate() {
        let mut w = world();
        let m = w.add_material(Material::lambert(albedo)).unwrap();
        w.add_object(Geometry::Plane(Plane::new(Vec3::ZERO, Vec3::Y).unwrap()), m);
        w.add_light(light);
        let ray = Ray::new(Vec3::new(0.0, 3.0, 3.0), Vec3::new(0.0, -3.0, -3.0));
        let (c, stats, events) = trace(&w, RenderSettings::default(), ray);
        let Outcome::Surface { point, .. } = events[0].outcome else { panic!("hits the floor") };
        let p = point.as_dvec3();
        let e = match light {
            Light::Point(l) => {
                let v = l.position.as_dvec3() - p;
                l.intensity.as_dvec3() * (v.normalize().y / v.length_squared())
            }
            Light::Directional(l) => l.irradiance.as_dvec3() * (-l.direction.as_dvec3().normalize().y),
            Light::Spot(l) => {
                let v = l.position.as_dvec3() - p;
                // Inside the inner cone: the full intensity.
                assert!((-v.normalize()).dot(l.axis.as_dvec3()) > 20f64.to_radians().cos());
                l.intensity.as_dvec3() * (v.normalize().y / v.length_squared())
            }
            Light::Area(_) => unreachable!(),
        };
        let expected = albedo.as_dvec3() / std::f64::consts::PI * e;
        // A dozen roundings (the direction, its normalisation, the BRDF, the
        // products), measured ≤ 1.6u: 8u leaves room for another libm or FMA.
        let rel = ((c.as_dvec3() - expected) / expected).abs().max_element();
        eprintln!("Lambert value, {}: {:.1} u", ["point", "directional", "spot"][k], rel / U);
        assert!(rel < 8.0 * U, "{light:?}: {c} vs {expected}: {} u", rel / U);
        assert_eq!(stats.shadow_point, 1);
        assert_eq!(stats.shadow_occluded, 0);
    }
}

/// Umbra, full light and penumbra of a disk light (radius 0.5, height 2, facing
/// down, L = 1) behind the straight edge of a big opaque square at height 1, seen
/// by the direct-light estimator on a white Lambert floor: E = π·(returned value).
struct EdgeScene {
    world: World,
    height: f64,
    radius: f64,
}

impl EdgeScene {
    fn new() -> EdgeScene {
        let mut world = world();
        let white = world.add_material(Material::lambert(Vec3::ONE)).unwrap();
        let black = world.add_material(Material::lambert(Vec3::ZERO)).unwrap();
        world.add_object(Geometry::Plane(Plane::new(Vec3::ZERO, Vec3::Y).unwrap()), white);
        // The occluder covers x ≤ 0 at height 1 (z in ±20: infinite for this light).
        let sq = [
            Vec3::new(-20.0, 1.0, -20.0),
            Vec3::new(0.0, 1.0, -20.0),
            Vec3::new(0.0, 1.0, 20.0),
            Vec3::new(-20.0, 1.0, 20.0),
        ];
        world.add_object(Geometry::ConvexPolygon(ConvexPolygon::new(&sq).unwrap()), black);
        world.add_light(Light::disk(Vec3::new(0.0, 2.0, 0.0), -Vec3::Y, 0.5, Vec3::ONE, false).unwrap());
        world.accelerate(AccelKind::Auto);
        EdgeScene { world, height: 2.0, radius: 0.5 }
    }

    /// E at the floor point (x, 0, 0) with `strategy`, stream `seed`.
    fn estimate(&self, x: f32, strategy: AreaSampling, seed: u64) -> (f64, RayStats) {
        let settings = RenderSettings { area: strategy, ..RenderSettings::default() };
        let w = Whitted::with_settings(&self.world, settings);
        let mut rng = Pcg32::new(seed, 7);
        let mut stats = RayStats::default();
        let p = Vec3::new(x, 0.0, 0.0);
        // The floor point is exact; 1e-6 stands for a hit point's error bound.
        let sp = SurfacePoint { p, error: 1e-6, normal: Vec3::Y };
        let white = Material::lambert(Vec3::ONE);
        let f = w.direct(&sp, Vec3::Y, Vec3::Y, Vec3::Y, &white, &mut rng, &mut stats);
        (f.x as f64 * std::f64::consts::PI, stats)
    }

    /// The f64 reference at (x, 0, 0): light centre at (−x, 0) from the receiver,
    /// occluder x ≤ −x.
    fn reference(&self, x: f64) -> f64 {
        let occ = [[-20.0 - x, -20.0], [-x, -20.0], [-x, 20.0], [-20.0 - x, 20.0]];
        DiskOccluder {
            light_height: self.height,
            light_center: [-x, 0.0],
            radius: self.radius,
            occluder_height: 1.0,
            occluder: &occ,
        }
        .irradiance()
    }
}

#[test]
fn umbra_is_dark_and_outside_the_shadow_is_fully_lit() {
    let s = EdgeScene::new();
    for strategy in
        [AreaSampling::Grid { n: 8 }, AreaSampling::Stratified { n: 8 }, AreaSampling::MonteCarlo { samples: 64 }]
    {
        // Umbra: from (−1, 0, 0) the edge hides every light point with x < 1.
        let (e, stats) = s.estimate(-1.0, strategy, 1);
        assert_eq!(e, 0.0, "{strategy:?}");
        assert_eq!(stats.shadow_occluded, stats.shadow_area);
        assert_eq!(stats.shadow_area, strategy.count() as u64);
        // Full light: from (2, 0, 0) nothing hides it (edge shadow starts at x < −2).
        let (e, stats) = s.estimate(2.0, strategy, 1);
        assert_eq!(stats.shadow_occluded, 0, "{strategy:?}");
        let exact = disk_irradiance(2.0, 0.5, 2.0);
        assert!((s.reference(2.0) - exact).abs() < 1e-12 * exact);
        // The unoccluded estimate's error: grid and stratified 8×8 integrate the
        // smooth cos²/r² term to well under 1%; Monte Carlo with 64 samples has a
        // relative standard deviation of ~5% here: 25% is > 4σ.
        let tol = if let AreaSampling::MonteCarlo { .. } = strategy { 0.25 } else { 0.01 };
        assert!((e - exact).abs() < tol * exact, "{strategy:?}: {e} vs {exact}");
    }
}

/// The penumbra: mean and spread of the Monte Carlo and stratified estimates over
/// independent streams converge to the f64 reference; the grid, deterministic,
/// converges as 1/n.
#[test]
fn penumbra_fraction_converges_to_the_analytic_value() {
    let s = EdgeScene::new();
    for x in [-0.35f32, -0.1, 0.0, 0.2, 0.4] {
        let exact = s.reference(x as f64);
        let full = disk_irradiance(2.0, 0.5, x as f64);
        assert!(exact > 0.02 * full && exact < 0.98 * full, "x = {x} is in the penumbra");
        // Monte Carlo: 200 independent 16-sample estimates; the mean lies within 4
        // standard errors of the reference.
        for strategy in [AreaSampling::MonteCarlo { samples: 16 }, AreaSampling::Stratified { n: 4 }] {
            let runs: Vec<f64> = (0..200).map(|k| s.estimate(x, strategy, k).0).collect();
            let mean = runs.iter().sum::<f64>() / runs.len() as f64;
            let var = runs.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (runs.len() - 1) as f64;
            let se = (var / runs.len() as f64).sqrt();
            assert!(
                (mean - exact).abs() < 4.0 * se + 1e-6 * exact,
                "{strategy:?} x = {x}: {mean} vs {exact} (se {se})"
            );
        }
        // Stratified beats plain Monte Carlo at equal count (variance O(N^-1.5) at an
        // edge vs O(N^-1)): compared at 64 samples over 100 streams.
        let rms = |strategy: AreaSampling| {
            let sq: f64 = (0..100).map(|k| (s.estimate(x, strategy, 1000 + k).0 - exact).powi(2)).sum();
            (sq / 100.0).sqrt()
        };
        let (mc, st) = (rms(AreaSampling::MonteCarlo { samples: 64 }), rms(AreaSampling::Stratified { n: 8 }));
        eprintln!("penumbra x = {x}: E = {exact:.6}, RMSE at 64 samples: stratified {st:.2e}, Monte Carlo {mc:.2e}");
        assert!(st < mc, "x = {x}: stratified RMSE {st} vs Monte Carlo {mc}");
        // The grid: error under 2/n of the full irradiance (each of the ~n cells the
        // edge crosses is all-or-nothing, each worth ≲ full/n²·(a constant ≤ 2)).
        for n in [8u32, 32, 64] {
            let (e, _) = s.estimate(x, AreaSampling::Grid { n }, 0);
            assert!((e - exact).abs() < 2.0 * full / n as f64, "grid {n}: x = {x}: {e} vs {exact}");
        }
    }
}

/// Two facing perfect mirrors: recursion stops at the maximum depth, exactly; with
/// k = 1/2 it stops when the weight 2⁻ᵏ falls under 1/512, after 9 reflections.
#[test]
fn hall_of_mirrors_terminates_by_depth_and_by_weight() {
    let build = |k: f32| {
        let mut w = world();
        let m = w.add_material(Material::mirror(Vec3::splat(k))).unwrap();
        w.add_object(Geometry::Plane(Plane::new(Vec3::ZERO, Vec3::Y).unwrap()), m);
        w.add_object(Geometry::Plane(Plane::new(Vec3::Y, -Vec3::Y).unwrap()), m);
        w.add_light(Light::point(Vec3::new(0.0, 0.5, 0.0), Vec3::ONE).unwrap());
        w.accelerate(AccelKind::Auto);
        w
    };
    let ray = Ray::new(Vec3::new(0.0, 0.5, 0.0), Vec3::new(1.0, 0.7, 0.2));
    let perfect = build(1.0);
    for max_depth in [0u32, 1, 5, 17, 64] {
        let settings = RenderSettings { max_depth, ..RenderSettings::default() };
        let (c, stats, events) = trace(&perfect, settings, ray);
        assert_eq!(stats.reflection, max_depth as u64);
        assert_eq!((stats.cut_depth, stats.cut_weight), (1, 0));
        assert!(events.iter().all(|e| e.depth <= max_depth));
        assert_eq!(c, Vec3::ZERO, "mirrors without a local term and a black background");
    }
    let half = build(0.5);
    let settings = RenderSettings { max_depth: 64, min_weight: 1.0 / 512.0, ..RenderSettings::default() };
    let (_, stats, events) = trace(&half, settings, ray);
    assert_eq!(stats.reflection, 9);
    assert_eq!((stats.cut_depth, stats.cut_weight), (0, 1));
    let last = events.iter().filter(|e| e.kind == RayKind::Reflection).map(|e| e.weight.x).fold(1.0, f32::min);
    assert_eq!(last, 1.0 / 512.0);
}

/// A glass ball (n = 1.5) holding a concentric water ball (n = 1.33): at each of the
/// four interfaces Snell's law holds with the indices of the media on both sides.
/// Fresnel off and no mirror term, so the path is a single chain of refractions.
#[test]
fn nested_dielectrics_refract_with_the_enclosing_index() {
    let mut w = world();
    let clear =
        |ior| Material { transparency: Vec3::ONE, ior, fresnel: FresnelMode::Off, ..Material::lambert(Vec3::ZERO) };
    let glass = w.add_material(clear(1.5)).unwrap();
    let water = w.add_material(clear(1.33)).unwrap();
    w.add_object(Geometry::Sphere(Sphere::new(Vec3::ZERO, 2.0).unwrap()), glass);
    w.add_object(Geometry::Sphere(Sphere::new(Vec3::ZERO, 1.0).unwrap()), water);
    let ray = Ray::new(Vec3::new(0.6, 0.2, 5.0), -Vec3::Z);
    let (_, stats, events) = trace(&w, RenderSettings::default(), ray);
    assert_eq!(stats.reflection, 0);
    let chain: Vec<&RayEvent> = events.iter().collect();
    let indices = [(1.0, 1.5), (1.5, 1.33), (1.33, 1.5), (1.5, 1.0)];
    assert_eq!(chain.len(), 5, "camera ray, 3 refractions inside, 1 out");
    for (k, (n1, n2)) in indices.into_iter().enumerate() {
        let Outcome::Surface { hit, .. } = chain[k].outcome else { panic!("interface {k}") };
        let n = hit.normal.as_dvec3();
        let (a, b) = (chain[k].ray.dir.as_dvec3().normalize(), chain[k + 1].ray.dir.as_dvec3().normalize());
        let (s1, s2) = (a.cross(n).length(), b.cross(n).length());
        eprintln!("nested media, interface {k}: Snell residual {:.2} u", (n1 * s1 - n2 * s2).abs() / U);
        // refract's result is unit and Snell-exact to a few roundings: measured ≤ 0.3u.
        assert!((n1 * s1 - n2 * s2).abs() < 4.0 * U, "interface {k}: {n1}·{s1} vs {n2}·{s2}");
        // Coplanar with the normal.
        assert!(a.cross(n).normalize().dot(b.cross(n).normalize()) > 1.0 - 16.0 * U);
    }
    assert_eq!(chain[4].outcome, Outcome::Miss);
}

/// A ray entering the top of a glass cube steeply meets a side face beyond the
/// critical angle: total internal reflection, the reflected direction the mirror
/// image of the incident one, and no refraction ray there.
#[test]
fn total_internal_reflection_inside_a_cube() {
    let mut w = world();
    let glass = w.add_material(Material::glass(1.5)).unwrap();
    w.add_object(Geometry::mesh(box_mesh(Vec3::ZERO, Vec3::ONE), AccelKind::Brute), glass);
    // 60° from the vertical, entering at (0.5, 1, 0.5): inside sin θ' = 0.577, the
    // side x = 1 is met at 54.7° from its normal, past asin(1/1.5) = 41.8°.
    let th = 60f32.to_radians();
    let d = Vec3::new(th.sin(), -th.cos(), 0.0);
    let ray = Ray::new(Vec3::new(0.5, 1.0, 0.5) - d * 2.0, d);
    let settings = RenderSettings { max_depth: 3, ..RenderSettings::default() };
    let (_, stats, events) = trace(&w, settings, ray);
    assert!(stats.total_internal_reflection >= 1);
    let inside = events.iter().find(|e| e.kind == RayKind::Refraction && e.depth == 1).unwrap();
    let tir = events.iter().find(|e| e.kind == RayKind::Reflection && e.depth == 2).expect("TIR ray");
    let expected = inside.ray.dir * Vec3::new(-1.0, 1.0, 1.0);
    assert!(angle(tir.ray.dir, expected) < 8.0 * U);
    assert!(tir.ray.origin.x < 1.0, "the TIR ray stays inside");
    assert!(!events.iter().any(|e| e.kind == RayKind::Refraction && e.depth == 2 && e.ray.origin.x > 1.0));
}

/// Mesh vertex normals are the shading normals: a flat quad whose vertex normals
/// all lean 30° gives the Lambert value of the leaning normal.
#[test]
fn mesh_vertex_normals_shade() {
    let lean = Vec3::new(30f32.to_radians().sin(), 30f32.to_radians().cos(), 0.0);
    let quad = TriangleMesh::new(
        vec![
            Vec3::new(-5.0, 0.0, -5.0),
            Vec3::new(5.0, 0.0, -5.0),
            Vec3::new(5.0, 0.0, 5.0),
            Vec3::new(-5.0, 0.0, 5.0),
        ],
        vec![[0, 2, 1], [0, 3, 2]],
    )
    .unwrap()
    .with_normals(vec![lean; 4])
    .unwrap();
    let mut w = world();
    let m = w.add_material(Material::lambert(Vec3::ONE)).unwrap();
    w.add_object(Geometry::mesh(quad, AccelKind::Brute), m);
    let lp = Vec3::new(2.0, 2.0, 0.0);
    w.add_light(Light::point(lp, Vec3::ONE).unwrap());
    let (c, _, events) =
        trace(&w, RenderSettings::default(), Ray::new(Vec3::new(0.0, 3.0, 1.0), Vec3::new(0.0, -3.0, -1.0)));
    let Outcome::Surface { point, hit, .. } = events[0].outcome else { panic!() };
    assert!(hit.normal.abs().y > 0.999, "geometric normal ±y");
    let v = lp.as_dvec3() - point.as_dvec3();
    let expected = v.normalize().dot(lean.as_dvec3()) / v.length_squared() / std::f64::consts::PI;
    eprintln!("leaning vertex normals: {:.1} u", (c.x as f64 / expected - 1.0).abs() / U);
    assert!((c.x as f64 - expected).abs() < 8.0 * U * expected, "{} vs {expected}", c.x); // measured 0.1u
}

/// Shading under a transform is in world space: a unit sphere scaled by (2, 1, 1)
/// and moved is the ellipsoid (x−c)²/4 + (y−c)² + (z−c)² = 1, whose normal is
/// ∇F ∝ ((x−c)/4, y−c, z−c). The Lambert value uses that normal, not the scaled
/// object-space one.
#[test]
fn shading_under_a_transform_uses_the_world_normal() {
    let centre = Vec3::new(0.3, -0.2, 0.1);
    let t = Transform::scale(Vec3::new(2.0, 1.0, 1.0)).unwrap().then(&Transform::translate(centre).unwrap()).unwrap();
    let ball = Instance::new(Geometry::Sphere(Sphere::new(Vec3::ZERO, 1.0).unwrap()), t);
    let mut w = world();
    let m = w.add_material(Material::lambert(Vec3::ONE)).unwrap();
    w.add_object(Geometry::Instance(Box::new(ball)), m);
    let lp = Vec3::new(3.0, 4.0, 5.0);
    w.add_light(Light::point(lp, Vec3::splat(30.0)).unwrap());
    let mut checked = 0;
    for (i, j) in [(4, 4), (6, 5), (3, 6), (5, 2)] {
        let ray = camera().ray(i, j);
        let (c, _, events) = trace(&w, RenderSettings::default(), ray);
        let Outcome::Surface { point, .. } = events[0].outcome else { continue };
        let q = (point - centre).as_dvec3();
        let n = DVec3::new(q.x / 4.0, q.y, q.z).normalize();
        let v = lp.as_dvec3() - point.as_dvec3();
        let cos = v.normalize().dot(n);
        if cos <= 0.0 {
            continue;
        }
        let expected = cos / v.length_squared() * 30.0 / std::f64::consts::PI;
        // The hit point's own error (a few u of the scale) moves the normal by as
        // much; measured ≤ 3.3u.
        eprintln!("ellipsoid pixel ({i}, {j}): {:.1} u", (c.x as f64 / expected - 1.0).abs() / U);
        assert!((c.x as f64 - expected).abs() < 16.0 * U * expected, "pixel ({i}, {j}): {} vs {expected}", c.x);
        checked += 1;
    }
    assert!(checked >= 3);
}

/// Skip what a scene doesn't need: no area-light work without area lights, no
/// shadow ray toward a light behind the surface, no refraction ray at opaque
/// surfaces, no reflection ray without a mirror term; each counted.
#[test]
fn skipped_rays_are_counted() {
    let mut w = world();
    let m = w.add_material(Material::lambert(Vec3::splat(0.5))).unwrap();
    w.add_object(Geometry::Plane(Plane::new(Vec3::ZERO, Vec3::Y).unwrap()), m);
    w.add_light(Light::point(Vec3::new(0.0, 2.0, 0.0), Vec3::ONE).unwrap());
    w.add_light(Light::point(Vec3::new(0.0, -2.0, 0.0), Vec3::ONE).unwrap()); // under the floor
    let ray = Ray::new(Vec3::new(0.0, 3.0, 3.0), Vec3::new(0.0, -1.0, -1.0));
    let (_, stats, _) = trace(&w, RenderSettings::default(), ray);
    assert_eq!(stats.emitter_tests, 0, "no area lights: no emitter test");
    assert_eq!(stats.shadow_area, 0);
    assert_eq!(stats.shadow_point, 1);
    assert_eq!(stats.skipped_shadow_behind, 1);
    assert_eq!(stats.skipped_refraction_opaque, 1);
    assert_eq!(stats.skipped_reflection_none, 1);
    assert_eq!(stats.saved(), 3);
    // An area light under the floor: all its n² samples are culled at once.
    w.add_light(Light::disk(Vec3::new(0.0, -1.0, 0.0), Vec3::Y, 0.5, Vec3::ONE, false).unwrap());
    let settings = RenderSettings { area: AreaSampling::Grid { n: 4 }, ..RenderSettings::default() };
    let (_, stats, _) = trace(&w, settings, ray);
    assert_eq!(stats.shadow_area, 0);
    assert_eq!(stats.skipped_shadow_behind, 1 + 16);
    assert_eq!(stats.emitter_tests, 1);
}

/// The image does not depend on how it is cut into blocks (threads render tiles).
#[test]
fn tiling_does_not_change_the_image() {
    let mut w = world();
    let m = w.add_material(Material::lambert(Vec3::splat(0.5))).unwrap();
    let g = w.add_material(Material::glass(1.5)).unwrap();
    w.add_object(Geometry::Plane(Plane::new(Vec3::new(0.0, -1.0, 0.0), Vec3::Y).unwrap()), m);
    w.add_object(Geometry::Sphere(Sphere::new(Vec3::ZERO, 0.8).unwrap()), g);
    w.add_light(Light::disk(Vec3::new(0.0, 3.0, 0.0), -Vec3::Y, 1.0, Vec3::splat(3.0), false).unwrap());
    w.settings.spp = 4;
    w.settings.area = AreaSampling::Stratified { n: 2 };
    w.accelerate(AccelKind::Auto);
    let cam = camera();
    let whole = lancer::render::render(&w, &cam).unwrap().0;
    let wt = Whitted::new(&w);
    let mut stats = RayStats::default();
    for (x0, y0, bw, bh) in [(0, 0, 4, 3), (4, 0, 5, 3), (0, 3, 9, 6)] {
        let mut block = vec![Vec3::ZERO; (bw * bh) as usize];
        wt.render_block(&cam, (x0, y0, bw, bh), &mut block, &mut stats);
        for dy in 0..bh {
            for dx in 0..bw {
                assert_eq!(block[(dy * bw + dx) as usize], whole.get(x0 + dx, y0 + dy));
            }
        }
    }
}
