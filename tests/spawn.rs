//! Secondary rays spawned from hit points (`SurfacePoint::spawn_ray`) never
//! re-hit the surface they leave.
//!
//! Subjects: triangles, spheres, general quadrics (ellipsoids given by their 10
//! coefficients), and instances (rotation, non-uniform scale, translation) of
//! ellipsoids, tori and spheres, plus tori in their own frame. Sizes are
//! log-uniform in [1e-3, 1e4] and each shape sits at a distance log-uniform in
//! [1, 1e5] sizes from the world origin (the f32 grid then is up to ~6e-3 of the
//! shape's size: the hard case). A primary ray from 1.5 to 1000 sizes away
//! hits the shape; from its hit point three rays are spawned: the reflection,
//! the refraction through to the other side (η = 1.5, or the mirror of the
//! reflection through the tangent plane on total internal reflection), and a
//! uniformly random direction (either hemisphere).
//!
//! Checked against exact f64 arithmetic on the shapes' own f32 parameters
//! (`Implicit::value_f64`, mapped through the instance's f32 inverse matrix
//! in f64; the triangle's plane in f64):
//!
//! - **side**: the spawned origin lies strictly on the side of the surface that
//!   its direction goes to (F has the sign of dir·n; the triangle's plane
//!   likewise);
//! - **no re-hit**: the kernel's hit of the spawned ray on the same shape, if
//!   any, is a real crossing: for a triangle there is none (any hit fails);
//!   for the curved shapes a hit within W of the origin fails unless F really
//!   changes sign along the exact line within 2W (sampled every size/4096: a
//!   grazing ray may legitimately meet a concave surface again that close, and
//!   far from the world origin the offset itself can carry the origin across
//!   a torus's small hole, to within reach of its far wall);
//!   W = min(1000·offset, size/20), at least 4·offset.
//!
//! `cargo test --release --test spawn -- --ignored --nocapture` runs 1.05·10⁶
//! spawned rays; the default run 3·10⁴.

mod common;

use common::Rng;
use glam::{DAffine3, DVec3, Vec3};
use lancer::optics::{reflect, refract};
use lancer::{
    Ellipsoid, Hit, Implicit, Instance, Quadric, Ray, Shape, Sphere, SurfacePoint, Torus, Transform, Triangle,
};

/// A subject: the shape, and F in f64 at a world point (exact arithmetic on
/// the f32 parameters; the sign is what counts), None for the flat triangle.
struct Subject {
    name: &'static str,
    shape: Box<dyn Shape>,
    /// F(world point) in f64; for triangles the signed distance to the plane.
    f: Box<dyn Fn(DVec3) -> f64>,
    flat: bool,
    center: DVec3,
    size: f64,
    /// How it was made, for failure reports.
    desc: String,
}

/// World → object in f64 with the instance's own f32 inverse matrix (the
/// instance's surface is exactly {p : inv·p ∈ S}).
fn to_object(t: &Transform) -> DAffine3 {
    let m = t.inverse_matrix();
    DAffine3::from_cols(
        Vec3::from(m.matrix3.x_axis).as_dvec3(),
        Vec3::from(m.matrix3.y_axis).as_dvec3(),
        Vec3::from(m.matrix3.z_axis).as_dvec3(),
        Vec3::from(m.translation).as_dvec3(),
    )
}

fn random_transform(rng: &mut Rng, scale: Vec3, center: Vec3) -> Transform {
    Transform::scale(scale)
        .unwrap()
        .then(&Transform::rotate(rng.unit(), rng.range(0.0, 360.0)).unwrap())
        .unwrap()
        .then(&Transform::translate(center).unwrap())
        .unwrap()
}

fn instanced<S: Shape + Implicit + Clone + core::fmt::Debug + 'static>(
    name: &'static str,
    s: S,
    xf: Transform,
    c: DVec3,
    size: f64,
) -> Subject {
    let m = to_object(&xf);
    let inner = s.clone();
    let desc = format!("{s:?} under {xf:?}");
    Subject {
        desc,
        name,
        shape: Box::new(Instance::new(s, xf)),
        f: Box::new(move |p| inner.value_f64(m.transform_point3(p))),
        flat: false,
        center: c,
        size,
    }
}

fn subject(rng: &mut Rng, kind: usize) -> Subject {
    let size = rng.log_uniform(1e-3, 1e4);
    let dist = if rng.below(8) == 0 { 0.0 } else { size * rng.log_uniform(1.0, 1e5) };
    let c = (rng.unit().as_dvec3() * dist).as_vec3();
    let cd = c.as_dvec3();
    let s32 = size as f32;
    let ratio = |rng: &mut Rng| rng.f32(0.5, 1.5);
    match kind {
        0 => {
            let v = [0, 1, 2].map(|_| (cd + rng.unit().as_dvec3() * size).as_vec3());
            let t = Triangle::new(v[0], v[1], v[2]);
            let [a, b, cc] = v.map(|x| x.as_dvec3());
            let n = (b - a).cross(cc - a);
            Subject {
                desc: format!("{t:?}"),
                name: "triangle",
                shape: Box::new(t),
                f: Box::new(move |p| (p - a).dot(n)),
                flat: true,
                center: cd,
                size,
            }
        }
        1 => {
            let s = Sphere::new(c, s32).unwrap();
            let (cc, r) = (s.center.as_dvec3(), s.radius as f64);
            Subject {
                desc: format!("{s:?}"),
                name: "sphere",
                shape: Box::new(s),
                f: Box::new(move |p| (p - cc).length() - r),
                flat: false,
                center: cd,
                size,
            }
        }
        2 => {
            // The ellipsoid (x−c)ᵀ diag(1/a²) (x−c) = 1 as a general quadric.
            let ax = DVec3::new(ratio(rng) as f64, ratio(rng) as f64, ratio(rng) as f64) * size;
            let k = DVec3::ONE / (ax * ax);
            let coeffs = [
                k.x,
                k.y,
                k.z,
                0.0,
                0.0,
                0.0,
                -2.0 * k.x * cd.x,
                -2.0 * k.y * cd.y,
                -2.0 * k.z * cd.z,
                (k * cd * cd).element_sum() - 1.0,
            ];
            let q = Quadric::new(coeffs, None).unwrap();
            let inner = q;
            Subject {
                desc: format!("{q:?}"),
                name: "quadric",
                shape: Box::new(q),
                f: Box::new(move |p| inner.value_f64(p)),
                flat: false,
                center: cd,
                size,
            }
        }
        3 => {
            let e = Ellipsoid::new(Vec3::ONE * s32).unwrap();
            let sc = Vec3::new(ratio(rng), ratio(rng), ratio(rng));
            let xf = random_transform(rng, sc, c);
            instanced("instance(ellipsoid)", e, xf, cd, size * 1.5)
        }
        4 => {
            let t = Torus::new(s32, s32 * rng.f32(0.05, 0.9)).unwrap();
            let sc = Vec3::new(ratio(rng), ratio(rng), ratio(rng));
            let xf = random_transform(rng, sc, c);
            instanced("instance(torus)", t, xf, cd, size * 2.0)
        }
        5 => {
            let t = Torus::new(s32, s32 * rng.f32(0.05, 0.9)).unwrap();
            let inner = t;
            Subject {
                desc: format!("{t:?}"),
                name: "torus",
                shape: Box::new(t),
                f: Box::new(move |p| inner.value_f64(p)),
                flat: false,
                center: DVec3::ZERO,
                size: size * 1.9,
            }
        }
        _ => {
            // A sphere under a non-uniform scale: an ellipsoid made by an instance.
            let e = Ellipsoid::new(Vec3::ONE * s32).unwrap();
            let sc = Vec3::new(1.0, ratio(rng), ratio(rng));
            let xf = random_transform(rng, sc, c);
            instanced("instance(sphere)", e, xf, cd, size * 1.5)
        }
    }
}

const KINDS: usize = 7;

#[derive(Default, Clone, Copy)]
struct Count {
    rays: usize,
    wrong_side: usize,
    rehits: usize,
    legit_near: usize,
}

/// The three spawned directions for a hit.
fn directions(rng: &mut Rng, ray: &Ray, hit: &Hit) -> [Vec3; 3] {
    let w = ray.dir.normalize();
    let n = hit.normal;
    let r = reflect(w, n);
    let through = refract(w, n, 1.0, 1.5).unwrap_or_else(|| r - n * (2.0 * r.dot(n)));
    [r, through, rng.unit()]
}

fn check(rng: &mut Rng, s: &Subject, counts: &mut Count) -> Option<String> {
    let from = s.center + rng.unit().as_dvec3() * s.size * rng.log_uniform(1.5, 1e3);
    let target = s.center + rng.unit().as_dvec3() * s.size * rng.range(0.0, 0.9);
    let ray = Ray::new(from.as_vec3(), (target - from).as_vec3());
    let hit = s.shape.intersect(&ray)?;
    let sp = SurfacePoint::new(&*s.shape, &ray, &hit);
    let mut failure = None;
    for dir in directions(rng, &ray, &hit) {
        counts.rays += 1;
        let spawned = sp.spawn_ray(dir);
        let o = spawned.origin.as_dvec3();
        let d = dir.as_dvec3();
        let f0 = (s.f)(o);
        let wants_positive = d.dot(hit.normal.as_dvec3()) >= 0.0;
        if !((f0 > 0.0 && wants_positive) || (f0 < 0.0 && !wants_positive)) {
            counts.wrong_side += 1;
            failure.get_or_insert(format!(
                "{}: spawned origin on the wrong side (F = {f0:e}, dir·n = {}): {sp:?} dir {dir:?} from {ray:?}",
                s.name,
                d.dot(hit.normal.as_dvec3())
            ));
            continue;
        }
        let Some(h2) = s.shape.intersect(&spawned) else { continue };
        let dist = h2.t as f64 * d.length();
        if s.flat {
            counts.rehits += 1;
            failure.get_or_insert(format!("{}: re-hit at distance {dist:e}: {sp:?} dir {dir:?}", s.name));
            continue;
        }
        let offset = (o - sp.p.as_dvec3()).length();
        let w = (1000.0 * offset).min(0.05 * s.size).max(4.0 * offset);
        if dist > w {
            continue;
        }
        // A real crossing within 2W of the exact line? Sampled every size/4096
        // (the shapes' features are ≥ size/40), at least 256 samples.
        let n = ((2.0 * w / (s.size / 4096.0)).ceil() as usize).clamp(256, 1 << 16);
        let span = 2.0 * w / d.length();
        let crosses = (1..=n).any(|i| (s.f)(o + d * (span * i as f64 / n as f64)).signum() != f0.signum());
        if crosses {
            counts.legit_near += 1;
        } else {
            counts.rehits += 1;
            failure.get_or_insert(format!(
                "{}: re-hit at distance {dist:e} (offset {offset:e}): {sp:?} dir {dir:?} hit {h2:?}, primary {ray:?}, {}",
                s.name, s.desc
            ));
        }
    }
    failure
}

fn run(spawned_rays: usize, seed: u64) {
    let mut rng = Rng(seed);
    let mut per_kind = [Count::default(); KINDS];
    let mut names = [""; KINDS];
    let mut failures = Vec::new();
    let mut total = 0;
    while total < spawned_rays {
        let kind = rng.below(KINDS);
        let s = subject(&mut rng, kind);
        names[kind] = s.name;
        if let Some(f) = check(&mut rng, &s, &mut per_kind[kind]) {
            failures.push(f);
        }
        total = per_kind.iter().map(|c| c.rays).sum();
    }
    println!("| subject | spawned rays | wrong side | re-hits | legitimate near hits |");
    println!("|---|---|---|---|---|");
    for (name, c) in names.iter().zip(&per_kind) {
        println!("| {name} | {} | {} | {} | {} |", c.rays, c.wrong_side, c.rehits, c.legit_near);
    }
    assert!(failures.is_empty(), "{} failures, first: {}", failures.len(), failures[0]);
    assert!(per_kind.iter().all(|c| c.rays > spawned_rays / (8 * KINDS)), "every subject sampled");
}

#[test]
fn spawned_rays_never_rehit() {
    run(30_000, 0x5ba3);
}

#[test]
#[ignore = "1.05e6 spawned rays: run in release with --ignored --nocapture"]
fn spawned_rays_never_rehit_large() {
    run(1_050_000, 0x5ba4);
}

#[test]
fn offsets_are_small() {
    // The offset is a few ulps of the point, not an epsilon: a unit sphere at
    // the origin, hit head on, spawns within 1e-5 of its surface.
    let s = Sphere::new(Vec3::ZERO, 1.0).unwrap();
    let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
    let hit = s.intersect(&ray).unwrap();
    let sp = SurfacePoint::new(&s, &ray, &hit);
    let o = sp.spawn_ray(Vec3::Z).origin;
    assert!(o.z > 1.0 && o.z < 1.0 + 1e-5, "{o:?} ({sp:?})");
    let inside = sp.spawn_ray(-Vec3::Z).origin;
    assert!(inside.z < 1.0 && inside.z > 1.0 - 1e-5, "{inside:?}");
    // Shadow rays toward a light end at the light.
    let shadow = sp.spawn_ray_to(Vec3::new(0.0, 0.0, 10.0));
    assert!(shadow.at(1.0).distance(Vec3::new(0.0, 0.0, 10.0)) < 1e-5 && s.intersect(&shadow).is_none());
}
