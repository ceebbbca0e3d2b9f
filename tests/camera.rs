//! The lecture's pinhole camera (src/camera.rs, design.md "Ray generation") against
//! the lecture's formula evaluated independently in f64.
//!
//! The lecture: centre C, view direction w, up v, u = w × v; image plane at distance
//! d with extents l < r (along u), b < t (along v); resolution Nx × Ny; the corner
//! O = C + d·w + l·u + b·v; pixel centre P(i,j) = O + (i+½)·Δu·u + (j+½)·Δv·v with
//! Δu = (r − l)/Nx, Δv = (t − b)/Ny; ray R(t) = C + t·(P − C).
//!
//! Distributions: C in [−20, 20]³, view directions of length [0.1, 10], up at 1°–179°
//! from the view (generally not perpendicular to it), d in [0.1, 4], l in [−2, 0.5] and r − l
//! in [0.1, 4] (likewise b, t: off-centre planes included), Nx, Ny in [1, 2048].
//! Errors are measured in f64 in units of u = 2⁻²⁴ times the image-plane scale
//! E = d + |l| + |r| + |b| + |t| or, for points, the scene scale |C| + E.

use glam::{DVec3, Vec3};
use lancer::{Camera, CameraError};
use proptest::prelude::*;

/// The unit roundoff of f32.
const U: f64 = f32::EPSILON as f64 / 2.0;

/// A small deterministic generator (splitmix64).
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
    fn f32(&mut self, lo: f64, hi: f64) -> f32 {
        self.range(lo, hi) as f32
    }
    fn resolution(&mut self) -> u32 {
        match self.next_u64() % 4 {
            0 => 1 + (self.next_u64() % 4) as u32,
            _ => 1 + (self.next_u64() % 2048) as u32,
        }
    }
}

/// The lecture's inputs, as f32 values.
#[derive(Clone, Copy, Debug)]
struct Params {
    center: Vec3,
    view: Vec3,
    up: Vec3,
    d: f32,
    extents: (f32, f32, f32, f32),
    nx: u32,
    ny: u32,
}

impl Params {
    fn random(rng: &mut Rng) -> Params {
        let center = Vec3::new(rng.f32(-20.0, 20.0), rng.f32(-20.0, 20.0), rng.f32(-20.0, 20.0));
        let w = rng.unit();
        let view = (w * rng.range(0.1, 10.0)).as_vec3();
        // Up at 1°–179° from the view, any length.
        let up = loop {
            let e = rng.unit();
            if e.dot(w).abs() <= (1.0f64).to_radians().cos() {
                break (e * rng.range(0.1, 10.0)).as_vec3();
            }
        };
        let (l, b) = (rng.f32(-2.0, 0.5), rng.f32(-2.0, 0.5));
        let (r, t) = (l + rng.f32(0.1, 4.0), b + rng.f32(0.1, 4.0));
        Params {
            center,
            view,
            up,
            d: rng.f32(0.1, 4.0),
            extents: (l, r, b, t),
            nx: rng.resolution(),
            ny: rng.resolution(),
        }
    }

    fn camera(&self) -> Camera {
        Camera::new(self.center, self.view, self.up, self.d, self.extents, self.nx, self.ny).expect("valid parameters")
    }

    /// The frame in f64 from the inputs: w = view/|view|, u = w × up normalised (the
    /// lecture's u = w × v, with v the up vector made perpendicular to w), v = u × w.
    fn frame64(&self) -> (DVec3, DVec3, DVec3) {
        let w = self.view.as_dvec3().normalize();
        let u = w.cross(self.up.as_dvec3()).normalize();
        (u, u.cross(w), w)
    }

    /// The lecture's image point O + x·Δu·u + y·Δv·v in f64 (x = i + ½, y = j + ½ for
    /// the pixel centre P(i,j)).
    fn image_point64(&self, x: f64, y: f64) -> DVec3 {
        let (u, v, w) = self.frame64();
        let (l, r, b, t) = self.extents64();
        let (du, dv) = ((r - l) / self.nx as f64, (t - b) / self.ny as f64);
        let o = self.center.as_dvec3() + w * self.d as f64 + u * l + v * b;
        o + u * (x * du) + v * (y * dv)
    }

    fn extents64(&self) -> (f64, f64, f64, f64) {
        let (l, r, b, t) = self.extents;
        (l as f64, r as f64, b as f64, t as f64)
    }

    /// E = d + |l| + |r| + |b| + |t|.
    fn plane_scale(&self) -> f64 {
        let (l, r, b, t) = self.extents64();
        self.d as f64 + l.abs() + r.abs() + b.abs() + t.abs()
    }

    fn pixel_size(&self) -> (f64, f64) {
        let (l, r, b, t) = self.extents64();
        ((r - l) / self.nx as f64, (t - b) / self.ny as f64)
    }
}

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

// ---------------------------------------------------------------------------
// The properties, as (error, bound) pairs
// ---------------------------------------------------------------------------

/// The frame: u, v, w are the f64 frame rounded (½u per component: ≤ u in length),
/// hence unit and orthogonal within 2u, and u = w × v within 3u.
fn frame_errors(p: &Params) -> [(f64, f64); 4] {
    let cam = p.camera();
    let (u64, v64, w64) = p.frame64();
    let (u, v, w) = (d(cam.u), d(cam.v), d(cam.w));
    let against_f64 = (u - u64).length().max((v - v64).length()).max((w - w64).length());
    let unit = [u, v, w].iter().map(|x| (x.length() - 1.0).abs()).fold(0.0, f64::max);
    let ortho = u.dot(v).abs().max(v.dot(w).abs()).max(w.dot(u).abs());
    let right_handed = (w.cross(v) - u).length();
    [(against_f64, U), (unit, 2.0 * U), (ortho, 2.0 * U), (right_handed, 3.0 * U)]
}

/// ray(i, j) starts at C and reaches P(i, j) at t = 1.
///
/// The kernel forms the direction in camera coordinates, d·w + s_u·u + s_v·v with
/// s_u = l + (i + ½)·Δu: Δu = (r − l)/Nx rounds twice (2u), the product and the sum
/// once each, so s_u is within u·|l| + 4u·|r − l| ≤ 5u·(|l| + |r|); the frame's
/// rounding (≤ u each) and the three products and two sums add ≤ 4u·(d + |s_u| +
/// |s_v|). In all ≤ 10u·E, E = d + |l| + |r| + |b| + |t|, independent of |C| (the
/// origin is C exactly).
fn ray_error(p: &Params, cam: &Camera, i: u32, j: u32) -> (f64, f64) {
    let ray = cam.ray(i, j);
    assert_eq!(ray.origin, p.center);
    assert_eq!((ray.t_min, ray.t_max), (0.0, f32::INFINITY));
    let target = p.image_point64(i as f64 + 0.5, j as f64 + 0.5);
    ((d(ray.origin) + d(ray.dir) - target).length(), 10.0 * U * p.plane_scale())
}

/// The rounding error of `project` in pixels, for a point q (f32) of the image
/// plane: q itself and q − C (an f32 subtraction) each carry ≤ u·|q|, and the
/// camera's frame ≤ u·|q − C| in the three dot products; the perspective division by
/// the depth (≈ d) turns a position error δ into δ·(1 + (|s_u| + |s_v|)/d) on the
/// plane; then the quotient by Δu (f32-rounded, 2u relative) and the f32 result
/// (½u of the coordinate). So ≤ 4u·(|q| + |q − C|)·(1 + (|s_u| + |s_v|)/d)/Δu + 3u·(x + 1).
fn project_tolerance(p: &Params, q: DVec3, x: f64, axis_size: f64) -> f64 {
    let (l, r, b, t) = p.extents64();
    let reach = 1.0 + (l.abs().max(r.abs()) + b.abs().max(t.abs())) / p.d as f64;
    4.0 * U * (q.length() + (q - d(p.center)).length()) * reach / axis_size + 3.0 * U * (x.abs() + 1.0)
}

/// Coverage: a random point of the image rectangle, (x, y) in [0, Nx] × [0, Ny],
/// projects back to (x, y) within `project_tolerance`, lands in a pixel (i, j) of
/// the image, and lies within half a pixel, in each axis, of that pixel's centre
/// P(i, j) (plus the same tolerance). Returns the projection errors in pixels as
/// (error, bound) pairs and the pixel offsets as (|offset| − ½, tolerance).
fn coverage_errors(p: &Params, cam: &Camera, x: f64, y: f64) -> Result<[(f64, f64); 4], String> {
    let q64 = p.image_point64(x, y);
    let q = q64.as_vec3();
    let (px, py) = cam.project(q).ok_or("a point of the image plane is not in front")?;
    let (du, dv) = p.pixel_size();
    let (tx, ty) = (project_tolerance(p, q64, x, du), project_tolerance(p, q64, y, dv));
    let pixel = |c: f32, n: u32, tol: f64| -> Result<u32, String> {
        let c = c as f64;
        if c < -tol || c > n as f64 + tol {
            return Err(format!("projected coordinate {c} outside [0, {n}]"));
        }
        Ok((c.max(0.0).floor() as u32).min(n - 1))
    };
    let (i, j) = (pixel(px, p.nx, tx)?, pixel(py, p.ny, ty)?);
    // The offset from P(i, j) in the image plane, in pixels, in the lecture's frame.
    let (u, v, _) = p.frame64();
    let off = q64 - p.image_point64(i as f64 + 0.5, j as f64 + 0.5);
    let (ox, oy) = (off.dot(u) / du, off.dot(v) / dv);
    Ok([
        ((px as f64 - x).abs(), tx),
        ((py as f64 - y).abs(), ty),
        ((ox.abs() - 0.5).max(0.0), tx),
        ((oy.abs() - 0.5).max(0.0), ty),
    ])
}

/// project(pixel_center(i, j)) = (i + ½, j + ½). pixel_center rounds a sum of four
/// vectors in f32 (≤ 3u·(|C| + E)), one more term of the same size as q's rounding.
fn center_round_trip(p: &Params, cam: &Camera, i: u32, j: u32) -> Result<[(f64, f64); 2], String> {
    let c = cam.pixel_center(i, j);
    let (px, py) = cam.project(c).ok_or("a pixel centre is not in front")?;
    let (du, dv) = p.pixel_size();
    let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
    let q = d(c);
    let slack = |size: f64| 3.0 * U * (d(p.center).length() + p.plane_scale()) / size;
    Ok([
        ((px as f64 - x).abs(), project_tolerance(p, q, x, du) + slack(du)),
        ((py as f64 - y).abs(), project_tolerance(p, q, y, dv) + slack(dv)),
    ])
}

fn check(pairs: &[(f64, f64)], what: &str, p: &Params) -> Result<(), TestCaseError> {
    for (k, &(err, bound)) in pairs.iter().enumerate() {
        prop_assert!(err <= bound, "{} [{}]: error {} > bound {} for {:?}", what, k, err, bound, p);
    }
    Ok(())
}

fn random_pixel(rng: &mut Rng, p: &Params) -> (u32, u32) {
    ((rng.next_u64() % p.nx as u64) as u32, (rng.next_u64() % p.ny as u64) as u32)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn the_frame_is_the_lectures(seed: u64) {
        let p = Params::random(&mut Rng(seed));
        check(&frame_errors(&p), "frame", &p)?;
    }

    #[test]
    fn rays_pass_through_the_lectures_pixel_centres(seed: u64) {
        let mut rng = Rng(seed);
        let p = Params::random(&mut rng);
        let cam = p.camera();
        let corners = [(0, 0), (p.nx - 1, 0), (0, p.ny - 1), (p.nx - 1, p.ny - 1)];
        for (i, j) in corners.into_iter().chain((0..8).map(|_| random_pixel(&mut rng, &p))) {
            check(&[ray_error(&p, &cam, i, j)], "ray through P(i,j)", &p)?;
            prop_assert_eq!(cam.ray(i, j), cam.ray_through(i as f32 + 0.5, j as f32 + 0.5));
        }
    }

    #[test]
    fn the_rays_cover_the_image_plane(seed: u64) {
        let mut rng = Rng(seed);
        let p = Params::random(&mut rng);
        let cam = p.camera();
        for _ in 0..8 {
            let (x, y) = (rng.range(0.0, p.nx as f64), rng.range(0.0, p.ny as f64));
            let e = coverage_errors(&p, &cam, x, y).map_err(|m| TestCaseError::fail(format!("{m} for {p:?}")))?;
            check(&e, "coverage", &p)?;
            let (i, j) = random_pixel(&mut rng, &p);
            let e = center_round_trip(&p, &cam, i, j).map_err(|m| TestCaseError::fail(format!("{m} for {p:?}")))?;
            check(&e, "project(pixel_center)", &p)?;
        }
    }

    /// Any f32 bit patterns: never a panic; an accepted camera has a finite,
    /// orthonormal, right-handed frame.
    #[test]
    fn arbitrary_parameters_never_panic(bits in proptest::collection::vec(any::<u32>(), 14), nx in 0u32..4,
                                        ny in 0u32..4) {
        let f = |k: usize| f32::from_bits(bits[k]);
        let v = |k: usize| Vec3::new(f(k), f(k + 1), f(k + 2));
        let result = Camera::new(v(0), v(3), v(6), f(9), (f(10), f(11), f(12), f(13)), nx, ny);
        if let Ok(cam) = result {
            let (u, v, w) = (d(cam.u), d(cam.v), d(cam.w));
            prop_assert!(u.is_finite() && v.is_finite() && w.is_finite());
            for x in [u, v, w] {
                prop_assert!((x.length() - 1.0).abs() <= 2.0 * U);
            }
            prop_assert!(u.dot(v).abs() <= 2.0 * U && v.dot(w).abs() <= 2.0 * U && w.dot(u).abs() <= 2.0 * U);
            prop_assert!((w.cross(v) - u).length() <= 3.0 * U);
            let _ = cam.ray(0, 0);
            let _ = cam.project(cam.center + cam.w);
        }
        let _ = Camera::look_at(v(0), v(3), v(6), f(9), nx, ny);
    }
}

/// `up` need not be perpendicular to the view: v is up made orthogonal to w, in
/// the plane of up and w, on up's side; and v is up itself (normalised) when up is
/// already perpendicular.
#[test]
fn up_is_orthogonalised_within_its_plane() {
    let mut rng = Rng(21);
    for _ in 0..5000 {
        let p = Params::random(&mut rng);
        let cam = p.camera();
        let (v, up) = (d(cam.v), d(p.up).normalize());
        assert!(v.dot(up) > 0.0, "{p:?}");
        // v lies in span(view, up): its component along view × up (formed in f64
        // from the inputs; the f32 w would tilt that normal by u/sin(angle)) is the
        // rounding of v only.
        let out_of_plane = v.dot(d(p.view).cross(up).normalize()).abs();
        assert!(out_of_plane <= 2.0 * U, "{out_of_plane} for {p:?}");
        // A perpendicular up is kept (½u per component from the rounding, plus
        // the rounding of up itself: ≤ 2u).
        let (u64, v64, w64) = p.frame64();
        let perp = Camera::new(p.center, p.view, v64.as_vec3(), p.d, p.extents, p.nx, p.ny).unwrap();
        assert!((d(perp.v) - v64).length() <= 2.0 * U, "{} vs {v64}", perp.v);
        assert!((d(perp.u) - u64).length() <= 2.0 * U && (d(perp.w) - w64).length() <= 2.0 * U);
    }
}

/// The corner pixels' centres lie half a pixel inside the extents: in camera
/// coordinates ((P − C)·u, (P − C)·v, (P − C)·w), P(0, 0) is (l + Δu/2, b + Δv/2, d)
/// and P(Nx−1, Ny−1) is (r − Δu/2, t − Δv/2, d). Checked on the ray directions
/// (P − C exactly as the kernel forms it, within 10u·E: `ray_error`) and on
/// pixel_center (which adds C: 3u·(|C| + E) more).
#[test]
fn corner_pixels_are_half_a_pixel_inside() {
    let mut rng = Rng(77);
    for _ in 0..20_000 {
        let p = Params::random(&mut rng);
        let cam = p.camera();
        let (u, v, w) = p.frame64();
        let (l, r, b, t) = p.extents64();
        let (du, dv) = p.pixel_size();
        let e = p.plane_scale();
        for ((i, j), expect) in [
            ((0, 0), (l + du / 2.0, b + dv / 2.0)),
            ((p.nx - 1, p.ny - 1), (r - du / 2.0, t - dv / 2.0)),
            ((0, p.ny - 1), (l + du / 2.0, t - dv / 2.0)),
            ((p.nx - 1, 0), (r - du / 2.0, b + dv / 2.0)),
        ] {
            let dir = d(cam.ray(i, j).dir);
            let got = (dir.dot(u), dir.dot(v), dir.dot(w));
            let tol = 10.0 * U * e;
            assert!((got.0 - expect.0).abs() <= tol, "pixel ({i}, {j}) at s_u = {}, expected {}", got.0, expect.0);
            assert!((got.1 - expect.1).abs() <= tol, "pixel ({i}, {j}) at s_v = {}, expected {}", got.1, expect.1);
            assert!((got.2 - p.d as f64).abs() <= tol);
            let rel = d(cam.pixel_center(i, j)) - d(p.center);
            let tol = tol + 3.0 * U * (d(p.center).length() + e);
            assert!((rel.dot(u) - expect.0).abs() <= tol && (rel.dot(v) - expect.1).abs() <= tol);
        }
        // Row 0 is the bottom, column 0 the left (v and u grow up and right).
        if p.ny > 1 {
            assert!(d(cam.ray(0, p.ny - 1).dir).dot(v) > d(cam.ray(0, 0).dir).dot(v));
        }
        if p.nx > 1 {
            assert!(d(cam.ray(p.nx - 1, 0).dir).dot(u) > d(cam.ray(0, 0).dir).dot(u));
        }
    }
}

fn angle(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// look_at: the angle between the rays through the centres of the top and bottom
/// edges is the vertical field of view, the left–right angle is
/// 2·atan(tan(fov/2)·Nx/Ny), the aspect (r − l)/(t − b) is Nx/Ny, and w points at
/// the target.
///
/// Bound: to_radians, ×½ and tan round (tan within 1 ulp), so t = tan(fov/2) is
/// within 4u·t; 2·atan(t) then moves by 2/(1 + t²)·4u·t ≤ 4u. The f32 fov itself is
/// exact here (the test's reference uses the same f32 value), the conversion adds
/// u·fov. Each ray direction is within 10u·E of exact (`ray_error`), an angle of
/// 10u·E/|dir|, for two rays. So ≤ 4u·(1 + fov) + 20u·E/|dir| per angle.
#[test]
fn look_at_gives_the_field_of_view_and_aspect() {
    let mut rng = Rng(123);
    let mut worst = 0.0f64;
    for _ in 0..20_000 {
        let eye = Vec3::new(rng.f32(-20.0, 20.0), rng.f32(-20.0, 20.0), rng.f32(-20.0, 20.0));
        let target = eye + (rng.unit() * rng.range(0.1, 10.0)).as_vec3();
        let up = rng.unit().as_vec3();
        let fov = rng.f32(1.0, 179.0);
        let (nx, ny) = (rng.resolution(), rng.resolution());
        let Ok(cam) = Camera::look_at(eye, target, up, fov, nx, ny) else {
            // Only an up (nearly) parallel to the view may be refused.
            let w = d(target - eye).normalize();
            assert!(w.cross(d(up)).length() < 1e-6, "refused {eye} {target} {up}");
            continue;
        };
        assert_eq!(cam.distance, 1.0);
        let (l, r, b, t) = (cam.left as f64, cam.right as f64, cam.bottom as f64, cam.top as f64);
        assert_eq!((l, b), (-r, -t));
        let aspect = nx as f64 / ny as f64;
        assert!(((r - l) / (t - b) / aspect - 1.0).abs() <= 2.0 * U, "aspect {} vs {aspect}", (r - l) / (t - b));
        let w = d(target - eye).normalize();
        assert!((d(cam.w) - w).length() <= 2.0 * U);
        let e = 1.0 + 2.0 * (r + t);
        let fov_rad = (fov as f64).to_radians();
        let (cx, cy) = (nx as f32 * 0.5, ny as f32 * 0.5);
        let top = d(cam.ray_through(cx, ny as f32).dir);
        let bottom = d(cam.ray_through(cx, 0.0).dir);
        let tol = 4.0 * U * (1.0 + fov_rad) + 20.0 * U * e / top.length().min(bottom.length());
        let err = (angle(top, bottom) - fov_rad).abs();
        worst = worst.max(err / tol);
        assert!(err <= tol, "vertical fov {} vs {fov_rad}", angle(top, bottom));
        let left = d(cam.ray_through(0.0, cy).dir);
        let right = d(cam.ray_through(nx as f32, cy).dir);
        let hfov = 2.0 * ((fov_rad / 2.0).tan() * aspect).atan();
        let tol = 4.0 * U * (1.0 + hfov) + 20.0 * U * e / left.length().min(right.length());
        let err = (angle(left, right) - hfov).abs();
        worst = worst.max(err / tol);
        assert!(err <= tol, "horizontal fov {} vs {hfov}", angle(left, right));
    }
    eprintln!("look_at field of view: worst {worst:.3} of its bound");
}

#[test]
fn invalid_parameters_are_errors() {
    let (c, view, up, dist, ext) =
        (Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.3, -0.2, -1.0), Vec3::Y, 1.5, (-1.0, 1.0, -0.5, 0.5));
    let new = |c: Vec3, view: Vec3, up: Vec3, dist: f32, ext: (f32, f32, f32, f32), nx: u32, ny: u32| {
        Camera::new(c, view, up, dist, ext, nx, ny)
    };
    assert!(new(c, view, up, dist, ext, 4, 3).is_ok());
    assert_eq!(new(c, view, up, dist, ext, 0, 3), Err(CameraError::ZeroResolution));
    assert_eq!(new(c, view, up, dist, ext, 4, 0), Err(CameraError::ZeroResolution));
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        for k in 0..3 {
            let mut x = [0.0f32; 3];
            x[k] = bad;
            let poison = Vec3::from_array(x);
            assert_eq!(new(c + poison, view, up, dist, ext, 4, 3), Err(CameraError::NonFinite));
            assert_eq!(new(c, view + poison, up, dist, ext, 4, 3), Err(CameraError::NonFinite));
            assert_eq!(new(c, view, up + poison, dist, ext, 4, 3), Err(CameraError::NonFinite));
        }
        assert_eq!(new(c, view, up, bad, ext, 4, 3), Err(CameraError::NonFinite));
        assert_eq!(new(c, view, up, dist, (bad, 1.0, -0.5, 0.5), 4, 3), Err(CameraError::NonFinite));
        assert_eq!(new(c, view, up, dist, (-1.0, bad, -0.5, 0.5), 4, 3), Err(CameraError::NonFinite));
        assert_eq!(new(c, view, up, dist, (-1.0, 1.0, bad, 0.5), 4, 3), Err(CameraError::NonFinite));
        assert_eq!(new(c, view, up, dist, (-1.0, 1.0, -0.5, bad), 4, 3), Err(CameraError::NonFinite));
    }
    // l ≥ r, b ≥ t, d ≤ 0.
    for e in [(1.0, 1.0, -0.5, 0.5), (1.0, -1.0, -0.5, 0.5), (-1.0, 1.0, 0.5, 0.5), (-1.0, 1.0, 0.5, -0.5)] {
        assert_eq!(new(c, view, up, dist, e, 4, 3), Err(CameraError::EmptyImagePlane), "{e:?}");
    }
    for dist in [0.0, -0.0, -1.0] {
        assert_eq!(new(c, view, up, dist, ext, 4, 3), Err(CameraError::EmptyImagePlane));
    }
    // A zero view or up.
    assert_eq!(new(c, Vec3::ZERO, up, dist, ext, 4, 3), Err(CameraError::DegenerateFrame));
    assert_eq!(new(c, view, Vec3::ZERO, dist, ext, 4, 3), Err(CameraError::DegenerateFrame));
    // Up exactly parallel to the view, either way, any length, for many views: every
    // one must be refused (normalising the view first rounded it off the line of up
    // and let about half of these through with an arbitrary frame).
    let mut rng = Rng(8);
    for _ in 0..20_000 {
        let v = (rng.unit() * rng.range(0.01, 100.0)).as_vec3();
        for k in [1.0f32, -1.0, 2.0, -0.5, 0.125, 1024.0] {
            let up = v * k; // exact: k is a power of two (or ±1)
            assert_eq!(new(c, v, up, dist, ext, 4, 3), Err(CameraError::DegenerateFrame), "view {v}, up {up}");
        }
    }
    // The same through look_at, and its own checks.
    let eye = Vec3::new(0.0, 1.0, 5.0);
    assert!(Camera::look_at(eye, Vec3::ZERO, Vec3::Y, 45.0, 8, 6).is_ok());
    assert_eq!(Camera::look_at(eye, eye, Vec3::Y, 45.0, 8, 6), Err(CameraError::DegenerateFrame));
    assert_eq!(Camera::look_at(eye, Vec3::ZERO, -eye * 2.0, 45.0, 8, 6), Err(CameraError::DegenerateFrame));
    assert_eq!(Camera::look_at(eye, Vec3::ZERO, Vec3::Y, 45.0, 0, 6), Err(CameraError::ZeroResolution));
    assert_eq!(Camera::look_at(eye, Vec3::ZERO, Vec3::Y, 45.0, 8, 0), Err(CameraError::ZeroResolution));
    for fov in [0.0, -10.0, 180.0, 270.0, f32::NAN, f32::INFINITY] {
        assert!(Camera::look_at(eye, Vec3::ZERO, Vec3::Y, fov, 8, 6).is_err(), "fov {fov}");
    }
    assert_eq!(Camera::look_at(Vec3::NAN, Vec3::ZERO, Vec3::Y, 45.0, 8, 6), Err(CameraError::NonFinite));
}

/// The largest errors over random cameras, as fractions of the bounds above.
#[test]
fn sweep_reports_the_largest_errors() {
    let mut rng = Rng(0xca3e);
    let mut worst = [0.0f64; 5];
    let names = ["frame", "ray through P(i,j)", "project(q) vs (x, y)", "offset from P(i,j) − ½", "project(P(i,j))"];
    let mut in_u = 0.0f64;
    for _ in 0..20_000 {
        let p = Params::random(&mut rng);
        let cam = p.camera();
        for (e, b) in frame_errors(&p) {
            worst[0] = worst[0].max(e / b);
        }
        for _ in 0..4 {
            let (i, j) = random_pixel(&mut rng, &p);
            let (e, b) = ray_error(&p, &cam, i, j);
            worst[1] = worst[1].max(e / b);
            in_u = in_u.max(e / (U * p.plane_scale()));
            let (x, y) = (rng.range(0.0, p.nx as f64), rng.range(0.0, p.ny as f64));
            let c = coverage_errors(&p, &cam, x, y).expect("covered");
            worst[2] = worst[2].max((c[0].0 / c[0].1).max(c[1].0 / c[1].1));
            worst[3] = worst[3].max((c[2].0 / c[2].1).max(c[3].0 / c[3].1));
            for (e, b) in center_round_trip(&p, &cam, i, j).expect("in front") {
                worst[4] = worst[4].max(e / b);
            }
        }
    }
    for (name, w) in names.iter().zip(worst) {
        eprintln!("{name:>24}: worst {w:.3} of its bound");
    }
    eprintln!("ray through P(i,j): worst |C + D − P| = {in_u:.3} u·E");
    assert!(worst.iter().all(|&w| w <= 1.0), "{worst:?}");
}
