//! Transforms and instances (src/transform.rs, src/instance.rs) against f64
//! references and against equivalent world-space shapes.
//!
//! The invariant under test: a ray goes to object space by the inverse transform
//! *without* renormalising its direction, so a hit's `t` is the same number in
//! both spaces, and normals come back by the inverse transpose.
//!
//! Distributions: rotations uniform in axis and angle; per-axis scales in
//! ±[0.25, 4] (log-uniform, a sign flip one time in four; the uniform sphere scale
//! log-uniform in [1/8, 8]); shears in [−0.5, 0.5];
//! translations in [−50, 50]³; ray directions of length [0.1, 10] (never unit, so a
//! renormalising implementation fails). Errors are measured in f64 and compared in
//! units of u = 2⁻²⁴ times the scene scale S (the largest coordinate magnitude
//! involved) and, where the error passes through the linear map and its inverse,
//! the condition number κ = ‖M‖_F·‖M⁻¹‖_F.

use glam::{DAffine3, DMat3, DVec3, Vec3};
use lancer::{Hit, Instance, Ray, Shape, Sphere, Transform, Triangle, TriangleMesh};
use proptest::prelude::*;

/// The unit roundoff of f32.
const U: f64 = f32::EPSILON as f64 / 2.0;

// ---------------------------------------------------------------------------
// Inputs
// ---------------------------------------------------------------------------

/// A small deterministic generator (splitmix64) for the measuring sweeps and for
/// building cases from one proptest seed.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
    fn unit(&mut self) -> DVec3 {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f64::consts::TAU);
        let s = (1.0 - z * z).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    }
    fn vec(&mut self, r: f64) -> DVec3 {
        DVec3::new(self.range(-r, r), self.range(-r, r), self.range(-r, r))
    }
    /// Log-uniform in [0.25, 4], negative one time in four when `signed`.
    fn scale(&mut self, signed: bool) -> f64 {
        let s = self.range(-2.0, 2.0).exp2();
        if signed && self.next_u64() & 3 == 0 { -s } else { s }
    }
    /// Rounded to f32 and back: the values an f32 scene can hold.
    fn vec32(&mut self, r: f64) -> DVec3 {
        self.vec(r).as_vec3().as_dvec3()
    }
}

/// An affine map given exactly in f64: p ↦ m·p + t.
#[derive(Clone, Copy, Debug)]
struct Affine {
    m: DMat3,
    t: DVec3,
}

impl Affine {
    /// Rotation · scale · shear, plus translation; the entries are rounded to f32
    /// first, so that the f32 `Transform` holds exactly this map (its inverse is
    /// then the only rounded part).
    fn random(rng: &mut Rng, signed: bool, shear: bool) -> Affine {
        let rot = DMat3::from_axis_angle(rng.unit(), rng.range(0.0, std::f64::consts::TAU));
        let scale = DMat3::from_diagonal(DVec3::new(rng.scale(signed), rng.scale(signed), rng.scale(signed)));
        let mut sh = DMat3::IDENTITY;
        if shear {
            sh.y_axis.x = rng.range(-0.5, 0.5);
            sh.z_axis.x = rng.range(-0.5, 0.5);
            sh.z_axis.y = rng.range(-0.5, 0.5);
        }
        let m = rot * scale * sh;
        let m = DMat3::from_cols(
            m.x_axis.as_vec3().as_dvec3(),
            m.y_axis.as_vec3().as_dvec3(),
            m.z_axis.as_vec3().as_dvec3(),
        );
        Affine { m, t: rng.vec32(50.0) }
    }

    /// The row-major 3×4 layout of `Transform::from_rows`.
    fn rows(&self) -> [f64; 12] {
        let (m, t) = (self.m, self.t);
        [
            m.x_axis.x, m.y_axis.x, m.z_axis.x, t.x, //
            m.x_axis.y, m.y_axis.y, m.z_axis.y, t.y, //
            m.x_axis.z, m.y_axis.z, m.z_axis.z, t.z,
        ]
    }

    fn transform(&self) -> Transform {
        Transform::from_rows(self.rows()).expect("an invertible map")
    }

    fn point(&self, p: DVec3) -> DVec3 {
        self.m * p + self.t
    }

    fn inverse_point(&self, p: DVec3) -> DVec3 {
        self.m.inverse() * (p - self.t)
    }

    /// ‖M‖₂.
    fn norm(&self) -> f64 {
        norm2(self.m)
    }

    /// ‖M⁻¹‖₂.
    fn inverse_norm(&self) -> f64 {
        norm2(self.m.inverse())
    }

    /// κ₂ = ‖M‖₂·‖M⁻¹‖₂.
    fn kappa(&self) -> f64 {
        self.norm() * self.inverse_norm()
    }
}

/// The spectral norm: √ of the largest eigenvalue of MᵀM, by power iteration from
/// a few starts (the Rayleigh quotient converges quadratically; 100 steps are far
/// more than these well-separated 3×3 cases need).
fn norm2(m: DMat3) -> f64 {
    let mtm = m.transpose() * m;
    let mut best = 0.0f64;
    for start in [DVec3::new(1.0, 0.7, 0.3), DVec3::new(-0.2, 1.0, 0.5), DVec3::new(0.3, -0.4, 1.0)] {
        let mut x = start.normalize();
        for _ in 0..100 {
            x = (mtm * x).normalize();
        }
        best = best.max(x.dot(mtm * x));
    }
    best.sqrt()
}

/// Frobenius norm, an upper bound of ‖M‖₂ (for the layout test's scale only).
fn frobenius(m: DMat3) -> f64 {
    (m.x_axis.length_squared() + m.y_axis.length_squared() + m.z_axis.length_squared()).sqrt()
}

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// The exact parameter where the f32 ray (as given) meets the plane through
/// a, b, c (f64).
fn plane_t(ray: &Ray, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let n = (b - a).cross(c - a);
    n.dot(a - d(ray.origin)) / n.dot(d(ray.dir))
}

/// |cos| of the angle between the ray and the plane's normal.
fn plane_cos(ray: &Ray, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let n = (b - a).cross(c - a).normalize();
    n.dot(d(ray.dir).normalize()).abs()
}

// ---------------------------------------------------------------------------
// (a) A triangle under a random affine map vs the transformed triangle
// ---------------------------------------------------------------------------

#[derive(Debug)]
struct TriangleCase {
    map: Affine,
    v: [Vec3; 3],
    ray: Ray,
}

impl TriangleCase {
    fn random(rng: &mut Rng) -> TriangleCase {
        let map = Affine::random(rng, true, true);
        // An object triangle in [−1, 1]³ whose smallest height is ≥ 0.2.
        let v = loop {
            let v = [rng.vec32(1.0), rng.vec32(1.0), rng.vec32(1.0)];
            let area2 = (v[1] - v[0]).cross(v[2] - v[0]).length();
            let longest = (v[1] - v[0]).length().max((v[2] - v[1]).length()).max((v[0] - v[2]).length());
            if area2 / longest >= 0.2 {
                break v;
            }
        };
        let w = v.map(|p| map.point(p));
        // Aim at a point with every barycentric ≥ 0.05, from a point 1–20 units away
        // at |cos| ≥ 0.1 to the world-space normal.
        let target = loop {
            let (b1, b2) = (rng.range(0.05, 0.9), rng.range(0.05, 0.9));
            if b1 + b2 <= 0.95 {
                break w[0] * (1.0 - b1 - b2) + w[1] * b1 + w[2] * b2;
            }
        };
        let n = (w[1] - w[0]).cross(w[2] - w[0]).normalize();
        let from = loop {
            let e = rng.unit();
            if e.dot(n).abs() >= 0.1 {
                break e;
            }
        };
        let origin = target + from * rng.range(1.0, 20.0);
        let dir = (target - origin) * rng.range(0.1, 10.0) / (target - origin).length();
        TriangleCase { map, v: v.map(|p| p.as_vec3()), ray: Ray::new(origin.as_vec3(), dir.as_vec3()) }
    }

    /// The world-space triangle, exact in f64.
    fn world64(&self) -> [DVec3; 3] {
        self.v.map(|p| self.map.point(d(p)))
    }
}

/// Errors of the instance's t against: the shape hit by the inverse-transformed
/// ray (formed in f64 from the exact map, then rounded), the equivalent world
/// triangle (vertices mapped in f64, then rounded), and the exact f64 plane hit.
///
/// Bounds, first order; an error δ in a position along the plane's normal is an
/// error δ/(|d|·|cos α|) in t.
/// - Object space: both object rays round the same exact M⁻¹(o − T). The f64-formed
///   one is within ½u·|o_obj|; the instance's evaluates M⁻¹·o + (−M⁻¹T) with rounded
///   entries (½u) and one 3-term product plus a translation, whose partial sums are
///   as large as ‖M⁻¹‖(|o| + |T|) before cancelling to |o_obj|: ≤ 3u·‖M⁻¹‖(|o| + |T|).
///   The watertight test adds a few u of its own inputs' size. So
///   |Δt|·|d_obj|·|cos α_obj| ≤ 8u·S_obj, S_obj = ‖M⁻¹‖(|o| + |T|) + |o_obj| + 1.
/// - World space: M maps that object-space error back, amplified by at most
///   κ = ‖M‖·‖M⁻¹‖ relative to the world scale S = |o| + |T| + max|vertex|; the world
///   triangle's rounded vertices (½u·S) and its own test (≈ 4u·S) are smaller. So
///   |Δt|·|d|·|cos α| ≤ 8u·κ·S, for the instance against both the world triangle and
///   the exact f64 hit.
fn triangle_errors(c: &TriangleCase) -> Option<[(f64, f64); 3]> {
    let tri = Triangle::new(c.v[0], c.v[1], c.v[2]);
    let inst = Instance::new(tri, c.map.transform());
    let hit = inst.intersect(&c.ray)?;
    // 1. The inverse-transformed ray, formed independently in f64.
    let o_obj = c.map.inverse_point(d(c.ray.origin));
    let d_obj = c.map.m.inverse() * d(c.ray.dir);
    let local = Ray::new(o_obj.as_vec3(), d_obj.as_vec3());
    let local_hit = tri.intersect(&local)?;
    let [a, b, cc] = c.v.map(d);
    let cos_obj = plane_cos(&local, a, b, cc);
    let s_obj = c.map.inverse_norm() * (d(c.ray.origin).length() + c.map.t.length()) + o_obj.length() + 1.0;
    let e1 = ((hit.t - local_hit.t).abs() as f64, 8.0 * U * s_obj / (d_obj.length() * cos_obj));
    // 2. The world-space triangle.
    let w = c.world64();
    let world = Triangle::new(w[0].as_vec3(), w[1].as_vec3(), w[2].as_vec3());
    let world_hit = world.intersect(&c.ray)?;
    let cos = plane_cos(&c.ray, w[0], w[1], w[2]);
    let s = d(c.ray.origin).length() + c.map.t.length() + w.iter().map(|p| p.length()).fold(0.0, f64::max);
    let bound = 8.0 * U * c.map.kappa() * s / (d(c.ray.dir).length() * cos);
    let e2 = ((hit.t - world_hit.t).abs() as f64, bound);
    // 3. The exact hit.
    let e3 = ((hit.t as f64 - plane_t(&c.ray, w[0], w[1], w[2])).abs(), bound);
    Some([e1, e2, e3])
}

/// The instance's normal is the world triangle's winding normal, flipped when the
/// map reverses orientation (det M < 0): the inverse transpose of the object
/// normal. Bound: the object normal's rounding (a cross product of edges of a
/// triangle with heights ≥ 0.2 in a box of size 2, and a normalisation: ≤ 8u·10)
/// turned by at most κ, and the rounded inverse transpose with its normalisation
/// (≤ 8u): ≤ 80u·κ + 8u.
fn triangle_normal_error(c: &TriangleCase, hit: &Hit) -> (f64, f64) {
    let w = c.world64();
    let exact = (w[1] - w[0]).cross(w[2] - w[0]).normalize() * c.map.m.determinant().signum();
    ((d(hit.normal) - exact).length(), 80.0 * U * c.map.kappa() + 8.0 * U)
}

// ---------------------------------------------------------------------------
// (b) The unit sphere under uniform scale + rotation + translation vs Sphere(c, s)
// ---------------------------------------------------------------------------

#[derive(Debug)]
struct SphereCase {
    scale: f32,
    axis: Vec3,
    degrees: f64,
    center: Vec3,
    ray: Ray,
}

impl SphereCase {
    fn random(rng: &mut Rng) -> SphereCase {
        let scale = rng.range(-3.0, 3.0).exp2() as f32;
        let center = rng.vec32(50.0).as_vec3();
        let s = scale as f64;
        // Impact parameter ≤ 0.9 s (|cos α| ≥ 0.43 at the hit); the origin 0–20 radii
        // before the sphere's centre along the ray, so one in ~20 starts inside.
        let e = rng.unit();
        let (p, q) = perpendicular_pair(e);
        let (b, phi) = (0.9 * s * rng.f64().sqrt(), rng.range(0.0, std::f64::consts::TAU));
        let foot = d(center) + (p * phi.cos() + q * phi.sin()) * b;
        let origin = foot - e * s * rng.range(0.0, 20.0);
        let dir = e * rng.range(0.1, 10.0);
        SphereCase {
            scale,
            axis: rng.unit().as_vec3(),
            degrees: rng.range(-360.0, 360.0),
            center,
            ray: Ray::new(origin.as_vec3(), dir.as_vec3()),
        }
    }

    fn transform(&self) -> Transform {
        Transform::scale(Vec3::splat(self.scale))
            .unwrap()
            .then(&Transform::rotate(self.axis, self.degrees).unwrap())
            .unwrap()
            .then(&Transform::translate(self.center).unwrap())
            .unwrap()
    }
}

fn perpendicular_pair(e: DVec3) -> (DVec3, DVec3) {
    let helper = if e.x.abs() < 0.6 { DVec3::X } else { DVec3::Y };
    let p = e.cross(helper).normalize();
    (p, e.cross(p))
}

/// The roots of the f32 ray against the exact sphere, in f64 (stable form).
fn sphere_roots64(ray: &Ray, center: DVec3, radius: f64) -> Option<(f64, f64)> {
    let (o, dir) = (d(ray.origin), d(ray.dir));
    let f = o - center;
    let a = dir.length_squared();
    let h = f.dot(dir);
    let l = f - dir * (h / a);
    let disc = a * (radius * radius - l.length_squared());
    if disc < 0.0 {
        return None;
    }
    let q = -(h + disc.sqrt().copysign(h));
    let (t0, t1) = ((f.length_squared() - radius * radius) / q, q / a);
    Some((t0.min(t1), t0.max(t1)))
}

/// Instance vs `Sphere::new(c, s)` vs the exact root: t and normal.
///
/// Bounds. Sphere's documented bound (src/shape/sphere.rs) puts its hit point within
/// 8u·(|o − c| + r) of the surface; the instance adds the rounding of its object
/// ray, whose origin M⁻¹o − M⁻¹c is off by ≤ 4u·(|o| + |c|)/s in object units, i.e.
/// 4u·(|o| + |c|) in world units (κ = 1: a similarity amplifies nothing). A distance
/// δ off the surface is a t error δ/(|d|·cos α), cos α ≥ 0.43 here. So
/// |t − t_ref|·|d|·cos α ≤ 12u·S with S = |o − c| + |c| + s, and the two kernels'
/// t within twice that. The normal is the hit point's offset over the radius
/// (2.3·12u·S/s, the 2.3 for 1/cos α) plus its normalisation: ≤ 28u·S/s + 8u.
fn sphere_errors(c: &SphereCase) -> Option<[(f64, f64); 4]> {
    let inst = Instance::new(Sphere::new(Vec3::ZERO, 1.0).unwrap(), c.transform());
    let world = Sphere::new(c.center, c.scale).unwrap();
    let hi = inst.intersect(&c.ray)?;
    let hw = world.intersect(&c.ray)?;
    let (c64, s) = (d(c.center), c.scale as f64);
    let (t0, t1) = sphere_roots64(&c.ray, c64, s)?;
    let t_ref = if t0 > 0.0 { t0 } else { t1 };
    let p = d(c.ray.origin) + d(c.ray.dir) * t_ref;
    let n_ref = (p - c64) / s;
    let cos = n_ref.dot(d(c.ray.dir).normalize()).abs();
    let scale = (d(c.ray.origin) - c64).length() + c64.length() + s;
    let t_bound = 12.0 * U * scale / (d(c.ray.dir).length() * cos);
    let n_bound = 28.0 * U * scale / s + 8.0 * U;
    Some([
        ((hi.t as f64 - t_ref).abs(), t_bound),
        ((hw.t as f64 - t_ref).abs(), t_bound),
        ((hi.t - hw.t).abs() as f64, 2.0 * t_bound),
        ((d(hi.normal) - n_ref).length().max((d(hi.normal) - d(hw.normal)).length()), n_bound),
    ])
}

// ---------------------------------------------------------------------------
// (c) The unit sphere under non-uniform scale: an ellipsoid
// ---------------------------------------------------------------------------

#[derive(Debug)]
struct EllipsoidCase {
    map: Affine,
    ray: Ray,
}

impl EllipsoidCase {
    /// M = R·diag(a, b, c) (no shear, no reflection: the ellipsoid's semi-axes are
    /// the columns of M), a ray built in object space with impact parameter ≤ 0.9 and
    /// mapped to world space.
    fn random(rng: &mut Rng) -> EllipsoidCase {
        let map = Affine::random(rng, false, false);
        let e = rng.unit();
        let (p, q) = perpendicular_pair(e);
        let (b, phi) = (0.9 * rng.f64().sqrt(), rng.range(0.0, std::f64::consts::TAU));
        let o_obj = (p * phi.cos() + q * phi.sin()) * b - e * rng.range(0.0, 20.0);
        let origin = map.point(o_obj);
        let dir = map.m * e;
        let dir = dir / dir.length() * rng.range(0.1, 10.0);
        EllipsoidCase { map, ray: Ray::new(origin.as_vec3(), dir.as_vec3()) }
    }
}

/// The hit point lies on (x/a)² + (y/b)² + (z/c)² = 1 (in the ellipsoid's frame
/// y = Rᵀ(p − T)) and the normal is the normalised gradient R·(y₁/a², y₂/b², y₃/c²).
///
/// Bounds. The kernel works in object space, where its hit point is within
/// ε_obj = 8u·(|o_obj| + 1) of the unit sphere (Sphere's documented bound) plus
/// the object ray's rounding, ≤ 4u·‖M⁻¹‖(|o| + |T|) (see `triangle_errors`). The
/// world distance from the ellipsoid, estimated to first order as |F|/|∇F|, is at
/// most ‖M‖·ε_obj. The normal: the object normal is the normalised object hit point
/// (off by ≤ ε_obj/cos α_obj ≤ 2.3·ε_obj), and the inverse transpose turns an angle
/// error ε into at most κ·ε; the rounded normal matrix and the normalisation add 8u:
/// ≤ 2.3·κ·ε_obj + 8u.
fn ellipsoid_errors(c: &EllipsoidCase) -> Option<[(f64, f64); 2]> {
    let inst = Instance::new(Sphere::new(Vec3::ZERO, 1.0).unwrap(), c.map.transform());
    let hit = inst.intersect(&c.ray)?;
    let p = d(c.ray.origin) + d(c.ray.dir) * hit.t as f64;
    // The ellipsoid's frame: M = R·diag(a, b, c), so the column lengths are the
    // semi-axes and the normalised columns R.
    let axes = DVec3::new(c.map.m.x_axis.length(), c.map.m.y_axis.length(), c.map.m.z_axis.length());
    let rot = DMat3::from_cols(c.map.m.x_axis / axes.x, c.map.m.y_axis / axes.y, c.map.m.z_axis / axes.z);
    let y = rot.transpose() * (p - c.map.t);
    let f = (y / axes).length_squared() - 1.0;
    let grad_local = y / (axes * axes); // ½∇F in the ellipsoid's frame
    let distance = f.abs() / (2.0 * grad_local.length());
    let n_ref = (rot * grad_local).normalize();
    let o_obj = c.map.inverse_point(d(c.ray.origin));
    let eps_obj = 8.0 * U * (o_obj.length() + 1.0)
        + 4.0 * U * c.map.inverse_norm() * (d(c.ray.origin).length() + c.map.t.length());
    Some([
        (distance, c.map.norm() * eps_obj),
        ((d(hit.normal) - n_ref).length(), 2.3 * c.map.kappa() * eps_obj + 8.0 * U),
    ])
}

// ---------------------------------------------------------------------------
// A TriangleMesh instance vs the transformed mesh
// ---------------------------------------------------------------------------

/// The octahedron |x| + |y| + |z| = 1, outward winding.
fn octahedron() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let p = vec![Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    let mut tris = Vec::new();
    for (x, y, z) in [(0u32, 2u32, 4u32), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)] {
        tris.push([x, y, z]);
    }
    (p, tris)
}

#[derive(Debug)]
struct MeshCase {
    map: Affine,
    face: usize,
    ray: Ray,
}

impl MeshCase {
    /// A ray from outside the supporting plane of a random face, aimed at a point of
    /// that face with barycentrics ≥ 0.05: for a convex body that face is the first
    /// hit, and affine maps keep both convexity and the supporting planes.
    fn random(rng: &mut Rng) -> MeshCase {
        let map = Affine::random(rng, true, true);
        let (p, tris) = octahedron();
        let face = (rng.next_u64() % 8) as usize;
        let [a, b, c] = tris[face].map(|i| map.point(d(p[i as usize])));
        let target = loop {
            let (b1, b2) = (rng.range(0.05, 0.9), rng.range(0.05, 0.9));
            if b1 + b2 <= 0.95 {
                break a * (1.0 - b1 - b2) + b * b1 + c * b2;
            }
        };
        // The world face normal, pointing away from the body's centre (the image of
        // the origin).
        let mut n = (b - a).cross(c - a).normalize();
        if n.dot(a - map.t) < 0.0 {
            n = -n;
        }
        let from = loop {
            let e = rng.unit();
            if e.dot(n) >= 0.1 {
                break e;
            }
        };
        let origin = target + from * rng.range(1.0, 20.0);
        let dir = (target - origin) / (target - origin).length() * rng.range(0.1, 10.0);
        MeshCase { map, face, ray: Ray::new(origin.as_vec3(), dir.as_vec3()) }
    }
}

/// Same primitive, and t within the bound of `triangle_errors` (2) and (3).
fn mesh_errors(c: &MeshCase) -> Result<[(f64, f64); 2], String> {
    let (p, tris) = octahedron();
    let inst = Instance::new(TriangleMesh::new(p.clone(), tris.clone()).unwrap(), c.map.transform());
    let w: Vec<DVec3> = p.iter().map(|&v| c.map.point(d(v))).collect();
    let world = TriangleMesh::new(w.iter().map(|v| v.as_vec3()).collect(), tris.clone()).unwrap();
    let hi = inst.intersect(&c.ray).ok_or("the instance missed")?;
    let hw = world.intersect(&c.ray).ok_or("the world mesh missed")?;
    if (hi.prim, hw.prim) != (c.face as u32, c.face as u32) {
        return Err(format!("primitives {} (instance) and {} (world), aimed at {}", hi.prim, hw.prim, c.face));
    }
    let [a, b, cc] = tris[c.face].map(|i| w[i as usize]);
    let cos = plane_cos(&c.ray, a, b, cc);
    let s = d(c.ray.origin).length() + c.map.t.length() + w.iter().map(|p| p.length()).fold(0.0, f64::max);
    let bound = 8.0 * U * c.map.kappa() * s / (d(c.ray.dir).length() * cos);
    let t_ref = plane_t(&c.ray, a, b, cc);
    Ok([((hi.t as f64 - t_ref).abs(), bound), ((hi.t - hw.t).abs() as f64, 2.0 * bound)])
}

// ---------------------------------------------------------------------------
// Transform round trips
// ---------------------------------------------------------------------------

/// point(inverse.point(p)) ≈ p and inverse.point(point(p)) ≈ p.
///
/// Each direction is a matrix–vector product and a translation (≤ 3u of
/// ‖M‖·|x| + |t| per coordinate, plus the ½u-per-entry rounding of the inverse),
/// and the inner error is multiplied by the outer matrix: ≤ 8u·κ·(|p| + |t|)
/// (κ = ‖M‖₂·‖M⁻¹‖₂).
fn round_trip_error(map: &Affine, p: Vec3) -> (f64, f64) {
    let t = map.transform();
    let a = t.point(t.inverse().point(p));
    let b = t.inverse().point(t.point(p));
    let err = (d(a) - d(p)).length().max((d(b) - d(p)).length());
    (err, 8.0 * U * map.kappa() * (d(p).length() + map.t.length()))
}

/// Normals stay perpendicular to tangents: for n ⊥ t in object space,
/// normal(n)·vector(t) ≈ 0 relative to |vector(t)|. The inverse transpose is
/// rounded (½u per entry) and applied (3u), the vector too: ≤ 8u·κ (plus the 1u
/// non-orthogonality of the rounded inputs, also scaled by κ): 10u·κ.
fn normal_tangent_error(map: &Affine, n: DVec3, tangent: DVec3) -> (f64, f64) {
    let t = map.transform();
    let nw = d(t.normal(n.as_vec3()));
    let tw = d(t.vector(tangent.as_vec3()));
    ((nw.dot(tw) / tw.length()).abs(), 10.0 * U * map.kappa())
}

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

fn check(pairs: &[(f64, f64)], what: &str, case: &dyn std::fmt::Debug) -> Result<(), TestCaseError> {
    for (k, &(err, bound)) in pairs.iter().enumerate() {
        prop_assert!(err <= bound, "{} [{}]: error {} > bound {} for {:?}", what, k, err, bound, case);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    #[test]
    fn triangle_instance_t_matches_the_world_triangle(seed: u64) {
        let c = TriangleCase::random(&mut Rng(seed));
        let e = triangle_errors(&c).ok_or_else(|| TestCaseError::fail(format!("a miss for {c:?}")))?;
        check(&e, "triangle t", &c)?;
        let hit = Instance::new(Triangle::new(c.v[0], c.v[1], c.v[2]), c.map.transform()).intersect(&c.ray).unwrap();
        check(&[triangle_normal_error(&c, &hit)], "triangle normal", &c)?;
        prop_assert_eq!(hit.prim, 0);
    }

    #[test]
    fn sphere_instance_matches_sphere_new(seed: u64) {
        let c = SphereCase::random(&mut Rng(seed));
        let e = sphere_errors(&c).ok_or_else(|| TestCaseError::fail(format!("a miss for {c:?}")))?;
        check(&e, "sphere", &c)?;
    }

    #[test]
    fn ellipsoid_hits_lie_on_it_with_gradient_normals(seed: u64) {
        let c = EllipsoidCase::random(&mut Rng(seed));
        let e = ellipsoid_errors(&c).ok_or_else(|| TestCaseError::fail(format!("a miss for {c:?}")))?;
        check(&e, "ellipsoid", &c)?;
    }

    #[test]
    fn mesh_instance_matches_the_transformed_mesh(seed: u64) {
        let c = MeshCase::random(&mut Rng(seed));
        let e = mesh_errors(&c).map_err(|m| TestCaseError::fail(format!("{m} for {c:?}")))?;
        check(&e, "mesh", &c)?;
    }

    #[test]
    fn transform_round_trips(seed: u64) {
        let mut rng = Rng(seed);
        let map = Affine::random(&mut rng, true, true);
        let p = rng.vec32(100.0).as_vec3();
        check(&[round_trip_error(&map, p)], "round trip", &(map, p))?;
        let n = rng.unit();
        let (tangent, _) = perpendicular_pair(n);
        check(&[normal_tangent_error(&map, n, tangent * rng.range(0.1, 10.0))], "normal ⊥ tangent", &map)?;
    }
}

/// The t interval means the same in both spaces: clipping it just before or after
/// the world sphere's first root changes the instance's answer the same way.
#[test]
fn the_ray_interval_carries_over_unchanged() {
    let mut rng = Rng(5);
    let mut checked = 0;
    for _ in 0..2000 {
        let c = SphereCase::random(&mut rng);
        let inst = Instance::new(Sphere::new(Vec3::ZERO, 1.0).unwrap(), c.transform());
        let Some((t0, t1)) = sphere_roots64(&c.ray, d(c.center), c.scale as f64) else { continue };
        if t0 <= 0.0 {
            continue; // origin inside: only one root ahead
        }
        checked += 1;
        let (o, dir) = (c.ray.origin, c.ray.dir);
        // The roots are ≥ 0.01·(t1 − t0) apart from these cuts (cos α ≥ 0.43).
        let before = Ray::with_interval(o, dir, 0.0, (t0 - 0.01 * (t1 - t0)) as f32);
        assert_eq!(inst.intersect(&before), None, "{c:?}");
        assert!(!inst.occluded(&before));
        let between = Ray::with_interval(o, dir, (t0 + 0.01 * (t1 - t0)) as f32, f32::INFINITY);
        let h = inst.intersect(&between).expect("the far root");
        assert!((h.t as f64 - t1).abs() <= 1e-4 * t1, "{} vs {t1} for {c:?}", h.t);
        // The far root's normal faces along the ray (leaving the sphere).
        assert!(h.normal.dot(dir) > 0.0);
    }
    assert!(checked > 1000);
}

/// `from_rows` is the row-major [r0 | t0, r1 | t1, r2 | t2] matrix, and it matches
/// scale, then rotate, then translate composed with `then` (self first). The
/// composition multiplies the rounded f32 factors in f64 and rounds once more:
/// ≤ 3u of the largest entry per entry against the exact product (and the rounded
/// rotation's ½u), so entries agree within 4u·max|entry| and mapped points within
/// 8u·(‖M‖_F·|p| + |t|).
#[test]
fn from_rows_matches_the_composition() {
    let mut rng = Rng(11);
    let mut worst = 0.0f64;
    for _ in 0..5000 {
        let s = DVec3::new(rng.scale(true), rng.scale(true), rng.scale(true)).as_vec3();
        let axis = rng.unit().as_vec3();
        let degrees = rng.range(-360.0, 360.0);
        let tr = rng.vec32(50.0).as_vec3();
        let composed = Transform::scale(s)
            .unwrap()
            .then(&Transform::rotate(axis, degrees).unwrap())
            .unwrap()
            .then(&Transform::translate(tr).unwrap())
            .unwrap();
        // The same map written out: p ↦ R·(S·p) + t, R the exact f64 rotation.
        let rot = DMat3::from_axis_angle(d(axis).normalize(), degrees.to_radians());
        let m = rot * DMat3::from_diagonal(d(s));
        let exact = Affine { m, t: d(tr) };
        let rows = exact.rows();
        let from_rows = Transform::from_rows(rows).unwrap();
        let (a, b) = (composed.matrix(), from_rows.matrix());
        let largest = rows.iter().take(11).map(|x| x.abs()).fold(0.0, f64::max);
        for (i, (x, y)) in a.to_cols_array().iter().zip(b.to_cols_array()).enumerate() {
            let err = (*x as f64 - y as f64).abs();
            worst = worst.max(err / (U * largest));
            assert!(err <= 4.0 * U * largest, "entry {i}: {x} vs {y}");
        }
        // The layout: rows, translation last.
        let p = rng.vec32(10.0);
        let q = DVec3::new(
            rows[0] * p.x + rows[1] * p.y + rows[2] * p.z + rows[3],
            rows[4] * p.x + rows[5] * p.y + rows[6] * p.z + rows[7],
            rows[8] * p.x + rows[9] * p.y + rows[10] * p.z + rows[11],
        );
        let bound = 8.0 * U * (frobenius(m) * p.length() + d(tr).length());
        assert!((d(from_rows.point(p.as_vec3())) - q).length() <= bound);
        assert!((d(composed.point(p.as_vec3())) - q).length() <= bound);
    }
    eprintln!("composition vs from_rows: worst entry difference {worst:.2} u of the largest entry (bound 4 u)");
}

/// `a.then(b)` applies a first: the point maps to b(a(p)); the other order differs
/// by far more than rounding for maps that do not commute.
#[test]
fn then_applies_self_first() {
    let mut rng = Rng(3);
    for _ in 0..2000 {
        let (a, b) = (Affine::random(&mut rng, true, true), Affine::random(&mut rng, true, true));
        let (ta, tb) = (a.transform(), b.transform());
        let ab = ta.then(&tb).unwrap();
        let p = rng.vec32(10.0);
        let exact = b.point(a.point(p));
        let wrong = a.point(b.point(p));
        let scale = frobenius(b.m) * (frobenius(a.m) * p.length() + a.t.length()) + b.t.length();
        let err = (d(ab.point(p.as_vec3())) - exact).length();
        assert!(err <= 16.0 * U * scale, "{err} vs scale {scale}");
        // The sequential application agrees too.
        let seq = d(tb.point(ta.point(p.as_vec3())));
        assert!((seq - exact).length() <= 16.0 * U * scale);
        if (wrong - exact).length() > 1e-3 * scale {
            assert!((d(ab.point(p.as_vec3())) - wrong).length() > 1e-4 * scale);
        }
    }
}

/// Normals by the inverse transpose under a non-uniform scale: the kernel's normal
/// is perpendicular to mapped tangents, and mapping the normal like a vector (the
/// classic mistake) would not be: the test data can tell them apart.
#[test]
fn normals_use_the_inverse_transpose() {
    let t =
        Transform::scale(Vec3::new(4.0, 1.0, 0.25)).unwrap().then(&Transform::rotate(Vec3::Z, 30.0).unwrap()).unwrap();
    let n = Vec3::new(1.0, 1.0, 1.0).normalize();
    let tangent = Vec3::new(1.0, -1.0, 0.0);
    assert!(t.normal(n).dot(t.vector(tangent)).abs() <= 1e-6 * t.vector(tangent).length());
    assert!(t.vector(n).normalize().dot(t.vector(tangent)).abs() > 0.5);
    assert!((t.normal(n).length() - 1.0).abs() <= 4.0 * f32::EPSILON);
    // normal_to_object undoes normal.
    assert!((t.normal_to_object(t.normal(n)) - n).length() <= 4.0 * f32::EPSILON);
    // And the inverse transform's normals are the forward's undone.
    assert!((t.inverse().normal(t.normal(n)) - n).length() <= 4.0 * f32::EPSILON);
}

#[test]
fn singular_and_non_finite_matrices_are_rejected() {
    let id = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    assert!(Transform::from_rows(id).is_some());
    let mut cases: Vec<[f64; 12]> = vec![
        [0.0; 12],
        // A zero row.
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 1.0, 0.0],
        // Rank 2: the third column is the sum of the first two (exact in binary).
        [1.0, 2.0, 3.0, 0.0, 4.0, 5.0, 9.0, 0.0, 7.0, 8.0, 15.0, 0.0],
        // Rank 1.
        [1.0, 2.0, 3.0, 1.0, 2.0, 4.0, 6.0, 1.0, 3.0, 6.0, 9.0, 1.0],
        // Entries that overflow f32 (the f32 matrix would hold infinities).
        [1e39, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        // A scale whose inverse overflows f32.
        [1e-39, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
    ];
    for k in 0..12 {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut m = id;
            m[k] = bad;
            cases.push(m);
        }
    }
    for m in cases {
        assert!(Transform::from_rows(m).is_none(), "{m:?} accepted");
        let dm = DAffine3::from_mat3_translation(
            DMat3::from_cols(DVec3::new(m[0], m[4], m[8]), DVec3::new(m[1], m[5], m[9]), DVec3::new(m[2], m[6], m[10])),
            DVec3::new(m[3], m[7], m[11]),
        );
        assert!(Transform::from_daffine(dm).is_none(), "{m:?} accepted");
    }
    for s in [Vec3::new(0.0, 1.0, 1.0), Vec3::new(1.0, -0.0, 1.0), Vec3::new(1.0, 1.0, f32::NAN), Vec3::INFINITY] {
        assert!(Transform::scale(s).is_none(), "scale {s}");
    }
    assert!(Transform::rotate(Vec3::ZERO, 30.0).is_none());
    assert!(Transform::rotate(Vec3::X, f64::NAN).is_none());
    assert!(Transform::rotate(Vec3::NAN, 30.0).is_none());
    // Small but regular maps are fine.
    assert!(Transform::scale(Vec3::splat(1e-3)).is_some());
    assert!(Transform::rotate(Vec3::new(0.0, 0.0, 1e-30), 30.0).is_some());
}

/// The largest errors over 20 000 random cases of each kind, as fractions of the
/// bounds above (and in the units the bounds are written in).
#[test]
fn sweep_reports_the_largest_errors() {
    let mut rng = Rng(0xfeed);
    let mut report = Vec::new();
    let mut worst = |name: &'static str, pairs: &mut dyn Iterator<Item = (f64, f64)>| {
        let w = pairs.fold(0.0f64, |w, (e, b)| w.max(e / b));
        report.push((name, w));
    };
    let n = 20_000;
    let tri: Vec<_> = (0..n).map(|_| TriangleCase::random(&mut rng)).collect();
    let tri_e: Vec<_> = tri.iter().map(|c| triangle_errors(c).expect("a hit")).collect();
    worst("triangle: instance vs inverse-transformed ray", &mut tri_e.iter().map(|e| e[0]));
    worst("triangle: instance vs world triangle", &mut tri_e.iter().map(|e| e[1]));
    worst("triangle: instance vs exact f64", &mut tri_e.iter().map(|e| e[2]));
    worst(
        "triangle: normal",
        &mut tri.iter().map(|c| {
            let inst = Instance::new(Triangle::new(c.v[0], c.v[1], c.v[2]), c.map.transform());
            triangle_normal_error(c, &inst.intersect(&c.ray).unwrap())
        }),
    );
    let sph: Vec<_> = (0..n).map(|_| sphere_errors(&SphereCase::random(&mut rng)).expect("a hit")).collect();
    worst("sphere: instance t vs exact", &mut sph.iter().map(|e| e[0]));
    worst("sphere: Sphere::new t vs exact", &mut sph.iter().map(|e| e[1]));
    worst("sphere: normals", &mut sph.iter().map(|e| e[3]));
    let ell: Vec<_> = (0..n).map(|_| ellipsoid_errors(&EllipsoidCase::random(&mut rng)).expect("a hit")).collect();
    worst("ellipsoid: distance from surface", &mut ell.iter().map(|e| e[0]));
    worst("ellipsoid: normal vs gradient", &mut ell.iter().map(|e| e[1]));
    let mesh: Vec<_> = (0..n).map(|_| mesh_errors(&MeshCase::random(&mut rng)).expect("same face")).collect();
    worst("mesh: instance t vs exact", &mut mesh.iter().map(|e| e[0]));
    let rt: Vec<_> = (0..n)
        .map(|_| {
            let map = Affine::random(&mut rng, true, true);
            let p = rng.vec32(100.0).as_vec3();
            let nrm = rng.unit();
            let (tangent, _) = perpendicular_pair(nrm);
            [round_trip_error(&map, p), normal_tangent_error(&map, nrm, tangent)]
        })
        .collect();
    worst("round trip point", &mut rt.iter().map(|e| e[0]));
    worst("normal ⊥ mapped tangent", &mut rt.iter().map(|e| e[1]));
    for (name, w) in &report {
        eprintln!("{name:>46}: worst {w:.3} of its bound");
    }
    assert!(report.iter().all(|(_, w)| *w <= 1.0));
}
