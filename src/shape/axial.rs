//! The kernel the axial quadrics share (cylinder, cone, paraboloid, hyperboloids):
//! surfaces of revolution about the y axis,
//!
//! F(p) = x² + z² − (α·y² + β·y + γ),  y_min ≤ y ≤ y_max,
//!
//! with optional flat caps at y_min and y_max. Rays are intersected in a scaled
//! frame q = s·p (s a power of two bringing the shape's size near 1: exact),
//! with the ray origin moved first to the point of the ray closest to the
//! shape's centre, so that the coefficients of the quadratic in t are formed
//! from a point near the shape (no cancellation of |o|² terms for distant
//! origins). All of it is evaluated in f64 from the f32 inputs and the f64
//! parameters (α, β, γ are never rounded to f32: for a needle or a flat shape,
//! (a/c)² and γ·s² leave the f32 range — a two-sheet hyperboloid of a = 3.5e-30,
//! c = 3.5e12 became the zero-radius cylinder α = γ = 0 and reported hits where
//! there was no surface; found by the `shapes` fuzz target), and t is rounded
//! to f32 once at the end. The direction is scaled to a largest component in
//! [1, 2) (exact), so every product the kernel forms stays far inside f64's
//! range for any f32 input (origins up to 2⁻¹²⁶·f32::MAX from a shape of size
//! 2⁻¹²⁶ are 2²⁵⁴ in q: their squares are 2⁵⁰⁸).
//!
//! # Error bound
//!
//! Moving the origin rounds it by ≤ u₆₄·|o − c| per coordinate (c the centre,
//! u₆₄ = 2⁻⁵³), the coefficients carry a few roundings of u₆₄, the discriminant
//! h² − a·c cancels only near tangency, and the roots are the q-form. So the
//! returned t is the f64 root (a few u₆₄ relative, times the root's
//! conditioning near tangency) rounded once to f32: the exact point o + t·d at
//! the returned t lies within about u·|t·d| ≤ u·(|o − c| + L) of the surface
//! (L = the shape's size, u = 2⁻²⁴). `tests/quadrics.rs` asserts 8u·(|o − c| +
//! L) (the bound of the former f32 kernel), measured as |F(p)| / |∇F(p)| in
//! f64, and prints the measured maximum; a ray whose exact line passes at
//! least 4u·(|o − c| + L) inside the surface (away from tangency) is never
//! missed (in f64 the kernel resolves about 16u₆₄·(|o − c| + L)).
//!
//! # Rims and the box
//!
//! The side accepts y within 8u₆₄ of its magnitude beyond [y_min, y_max] and the
//! caps ρ² within 8u₆₄ beyond their radius, so that a ray through a rim of a
//! capped shape hits the side or a cap (possibly both: the nearer wins), never
//! neither: closed capped shapes do not leak at their rims. Every hit point
//! must also lie in `bounds()` (within the same 8u₆₄ of its magnitude): for a
//! flat shape (a paraboloid of y extent 10⁻¹³ of its radius) a y band of any
//! width relative to the ray's position is a wide band in ρ (the side
//! ρ² = β·y magnifies it by β/2ρ), and rounding may put an end just off the
//! surface (a two-sheet hyperboloid touching y_max at its vertex), which the
//! y extent of the bounds then leaves out; the box check rejects those points
//! rather than report a hit outside the bounds. The bounds are padded by 16u of
//! their size and position, far wider than the f64 bands, so no hit that the
//! side or a cap accepts near a rim is lost to it (but on the flat shapes).

use super::bounding_sphere::BoundingSphere;
use crate::numeric::{Real, solve_quadratic_half_b_f64};
use crate::{Aabb, Ray};
use glam::{DVec3, Vec3};

/// f64 unit roundoff u₆₄ = 2⁻⁵³.
const U64: f64 = f64::EPSILON / 2.0;

/// Primitive ids of an axial quadric: the side, then the caps if it has them.
pub(crate) const SIDE: u32 = 0;
/// The cap at y_min.
pub(crate) const CAP_MIN: u32 = 1;
/// The cap at y_max.
pub(crate) const CAP_MAX: u32 = 2;

/// The shared axial kernel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Axial {
    /// s: q = s·p.
    s: f32,
    /// F in q: qx² + qz² − (alpha·qy² + beta·qy + gamma), in f64.
    alpha: f64,
    beta: f64,
    gamma: f64,
    /// The y range in q (±∞ allowed).
    y_min: f64,
    y_max: f64,
    caps: bool,
    /// ρ² of the caps in q (at y_min, y_max).
    cap_r2: [f64; 2],
    /// The point rays are shifted toward (the q box centre), and for a
    /// cylinder (ρ constant: F does not depend on y) the axis segment instead:
    /// x = z = 0, y in [axis_lo, axis_hi].
    center: DVec3,
    cylinder: bool,
    axis_lo: f64,
    axis_hi: f64,
    /// `bounds` in q: every hit point lies in it.
    box_lo: DVec3,
    box_hi: DVec3,
    /// Quick reject for finite shapes, in q.
    reject: Option<BoundingSphere>,
    /// Object-space bounds.
    bounds: Aabb,
}

/// A hit of the kernel: t, the primitive (SIDE, CAP_MIN, CAP_MAX), and the hit
/// point in q (f64).
#[derive(Clone, Copy, Debug)]
pub(crate) struct AxialHit {
    pub t: f32,
    pub prim: u32,
    pub q: DVec3,
}

impl Axial {
    /// F = x² + z² − (α·y² + β·y + γ) on [y_min, y_max] (object space, f64
    /// parameters), `size` the characteristic length for the scale. `None` if a
    /// parameter is not finite (the bounds may be ±∞), the range is empty, or
    /// the surface is empty over it (ρ² < 0 at both finite ends: α ≥ 0 makes
    /// ρ² convex, so it is negative in between too — a range in the gap of the
    /// two-sheet hyperboloid). α ≥ 0 is assumed (every user has it).
    #[allow(clippy::too_many_arguments)]
    pub fn new(alpha: f64, beta: f64, gamma_: f64, y_min: f64, y_max: f64, caps: bool, size: f64) -> Option<Axial> {
        if !(alpha.is_finite() && beta.is_finite() && gamma_.is_finite() && size.is_finite() && size > 0.0) {
            return None;
        }
        if y_min.is_nan() || y_max.is_nan() || !(y_min < y_max) || alpha < 0.0 {
            return None;
        }
        let s = (size as f32).max(f32::MIN_POSITIVE).pow2_recip() as f64;
        // In q: exact scalings by powers of two (f64 has the range for them).
        let (a, b, g) = (alpha, beta * s, gamma_ * s * s);
        let (y0, y1) = (y_min * s, y_max * s);
        if !(b.is_finite() && g.is_finite() && y0 < y1) {
            return None;
        }
        let rho2 = |y: f64| (a * y * y + b * y + g).max(0.0);
        let raw = |y: f64| a * y * y + b * y + g;
        let constant = a == 0.0 && b == 0.0;
        if constant && g < 0.0 {
            return None;
        }
        if !constant && y0.is_finite() && y1.is_finite() && raw(y0) < 0.0 && raw(y1) < 0.0 {
            return None;
        }
        let cap_r2 = [if y0.is_finite() { rho2(y0) } else { 0.0 }, if y1.is_finite() { rho2(y1) } else { 0.0 }];
        // The largest ρ² over the range: α ≥ 0, so at an end, or at the vertex
        // of ρ²(y) if it lies inside (never a maximum then). Infinite with an
        // infinite end unless ρ² is constant (the cylinder).
        let rho_max = if constant {
            g.max(0.0).sqrt()
        } else if y0.is_infinite() || y1.is_infinite() {
            f64::INFINITY
        } else {
            rho2(y0).max(rho2(y1)).sqrt()
        };
        let (ylo, yhi) = if y0.is_finite() && y1.is_finite() && !constant {
            // Where ρ² < 0 there is no surface (the gap of the two-sheet
            // hyperboloid, y < 0 of the paraboloid): tighten the y extent.
            tighten(a, b, g, y0, y1)
        } else {
            (y0, y1)
        };
        let (q_lo, q_hi) = (DVec3::new(-rho_max, ylo, -rho_max), DVec3::new(rho_max, yhi, rho_max));
        let (axis_lo, axis_hi) = (ylo, yhi);
        let center = if q_lo.is_finite() && q_hi.is_finite() { (q_lo + q_hi) * 0.5 } else { DVec3::ZERO };
        let reject = BoundingSphere::around(&Aabb::around_f64(q_lo, q_hi));
        // Object-space bounds: the q box unscaled (exact in f64), padded by 16u
        // of its size and position (the hit points' rounding, as the sphere's
        // box), rounded outwards; the finite axes only of an unbounded box.
        let (mut lo, mut hi) = (q_lo / s, q_hi / s);
        for axis in 0..3 {
            if lo[axis].is_finite() && hi[axis].is_finite() {
                let pad = (hi[axis] - lo[axis] + lo[axis].abs().max(hi[axis].abs())) * (16.0 * f32::EPSILON as f64);
                lo[axis] -= pad;
                hi[axis] += pad;
            }
        }
        let bounds = Aabb::around_f64(lo, hi);
        Some(Axial {
            s: s as f32,
            alpha: a,
            beta: b,
            gamma: g,
            y_min: y0,
            y_max: y1,
            caps,
            cap_r2,
            center,
            cylinder: constant,
            axis_lo,
            axis_hi,
            box_lo: bounds.min.as_dvec3() * s,
            box_hi: bounds.max.as_dvec3() * s,
            reject,
            bounds,
        })
    }

    /// The scale s of q = s·p.
    pub fn scale(&self) -> f32 {
        self.s
    }

    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    pub fn primitive_count(&self) -> u32 {
        if self.caps { 3 } else { 1 }
    }

    pub fn has_caps(&self) -> bool {
        self.caps
    }

    /// The quick reject: false only if the ray certainly misses the bounding
    /// sphere (always true for unbounded shapes).
    #[inline]
    pub fn may_hit(&self, ray: &Ray) -> bool {
        let sd = ray.dir.abs().max_element().pow2_recip() as f64;
        self.may_hit_q(ray.origin.as_dvec3() * self.s as f64, ray.dir.as_dvec3() * sd)
    }

    /// The quick reject in q, f64 (d scaled as in `intersect`).
    #[inline(always)]
    fn may_hit_q(&self, o: DVec3, d: DVec3) -> bool {
        self.reject.as_ref().is_none_or(|sphere| sphere.may_hit_f64(o, d))
    }

    /// [`crate::Shape::spawn_error`]: p's distance from the side (a posteriori,
    /// from F) or from its cap plane (f64), plus the stated band
    /// 8u·(|p − c| + L) (c the point rays are shifted toward, L ≤ 2/s; for a
    /// finite cylinder |p − c| is bounded by twice the box diagonal).
    pub fn spawn_error(&self, p: Vec3, prim: u32) -> Option<f32> {
        let s = self.s as f64;
        let q = p.as_dvec3() * s;
        let dist_q = if prim == SIDE {
            let g = self.gradient_q_f64(q).length();
            2.0 * (self.value_q_f64(q).abs() + self.value_error_q_f64(q)) / g
        } else {
            let y = if prim == CAP_MIN { self.y_min } else { self.y_max };
            (q.y - y).abs()
        };
        let mut rel = q - self.center;
        let reach = match (&self.reject, self.cylinder) {
            // A finite cylinder shifts the origin to the ray's point nearest its
            // axis segment (`axis_shift`): inside the q box (D its diagonal) when
            // that point lies on the segment, else within D of an end, so any
            // hit point p lies within 2D = 4·(bounding radius) of it.
            (Some(sphere), true) => 4.0 * sphere.radius as f64,
            // An infinite cylinder: only the distance from the axis counts.
            (None, true) => {
                rel.y = 0.0;
                rel.length()
            }
            // Every other shape: the shift is to the point nearest the centre,
            // so |p − shifted origin| ≤ |p − c|.
            (_, false) => rel.length(),
        };
        let band_q = 8.0 * crate::numeric::UNIT_ROUNDOFF as f64 * (reach + 2.0);
        super::bound_f32((dist_q + band_q) / s)
    }

    /// F in q at a q-space point: evaluated in f64, rounded once.
    #[inline]
    pub fn value_q(&self, q: Vec3) -> f32 {
        self.value_q_f64(q.as_dvec3()) as f32
    }

    /// Its rounding bound: the final rounding to f32 (u·|F|) plus the f64
    /// evaluation's 5 roundings over the sum of the magnitudes, rounded up.
    #[inline]
    pub fn value_error_q(&self, q: Vec3) -> f32 {
        let q = q.as_dvec3();
        crate::aabb::round_up(
            crate::numeric::UNIT_ROUNDOFF as f64 * self.value_q_f64(q).abs() + self.value_error_q_f64(q),
        )
    }

    /// γ₆₄(5) of the sum of the magnitudes of F's terms (the f64 evaluation).
    fn value_error_q_f64(&self, q: DVec3) -> f64 {
        let mag = q.x * q.x + q.z * q.z + (self.alpha * q.y * q.y).abs() + (self.beta * q.y).abs() + self.gamma.abs();
        6.0 * U64 * mag
    }

    /// ∇F in q (f64, rounded once).
    #[inline]
    pub fn gradient_q(&self, q: Vec3) -> Vec3 {
        self.gradient_q_f64(q.as_dvec3()).as_vec3()
    }

    /// F in q from an f64 q-space point (the kernel's f64 parameters).
    pub fn value_q_f64(&self, q: DVec3) -> f64 {
        q.x * q.x + q.z * q.z - (self.alpha * q.y * q.y + self.beta * q.y + self.gamma)
    }

    pub fn gradient_q_f64(&self, q: DVec3) -> DVec3 {
        DVec3::new(2.0 * q.x, -(2.0 * self.alpha * q.y + self.beta), 2.0 * q.z)
    }

    /// Whether q (with rounding bands `e` per coordinate) lies in the q box of
    /// the bounds.
    #[inline(always)]
    fn in_box(&self, q: DVec3, e: DVec3) -> bool {
        (q + e).cmpge(self.box_lo).all() && (q - e).cmple(self.box_hi).all()
    }

    /// The closest hit in the ray's interval.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<AxialHit> {
        if !ray.is_valid() {
            return None;
        }
        // τ in the scaled frame: q(τ) = o + τ·d with o = s·origin, d = sd·dir
        // (both exact in f64), so t = τ·sd/s.
        let s = self.s as f64;
        let sd = ray.dir.abs().max_element().pow2_recip() as f64;
        let d = ray.dir.as_dvec3() * sd;
        let o = ray.origin.as_dvec3() * s;
        if !o.is_finite() || !self.may_hit_q(o, d) {
            return None;
        }
        let k = sd / s;
        // Move the origin to the point of the ray closest to the centre; for a
        // cylinder, to (about) the point closest to its axis segment, where
        // every side hit lies within the radius: the shift then rounds the
        // origin by u₆₄·(distance to the axis), never by u₆₄·(the length). (The
        // centre shift failed for needle cylinders in f32: a ray crossing one
        // far from its middle moved by half the length along the ray, and the
        // quadratic, formed from an origin hundreds of radii away, gave false
        // hits; found by the `shapes` fuzz target.)
        let tc = if self.cylinder { self.axis_shift(o, d) } else { -(o - self.center).dot(d) / d.length_squared() };
        let o = o + d * tc;
        let mut best: Option<AxialHit> = None;
        let consider = |sigma: f64, prim: u32, q: DVec3, best: &mut Option<AxialHit>| {
            let t = ((tc + sigma) * k) as f32;
            if ray.contains(t) && best.is_none_or(|b| t < b.t) {
                *best = Some(AxialHit { t, prim, q });
            }
        };
        // The side.
        let (al, be) = (self.alpha, self.beta);
        let a = d.x * d.x + d.z * d.z - al * d.y * d.y;
        let h = o.x * d.x + o.z * d.z - al * o.y * d.y - 0.5 * be * d.y;
        let c = self.value_q_f64(o);
        if let Some((s0, s1)) = solve_quadratic_half_b_f64(a, h, c) {
            for sigma in [s0, s1] {
                let q = o + d * sigma;
                // Rounding of q = o + d·σ (and of o's shift) per coordinate.
                let e = (o.abs() + (d * sigma).abs()) * (8.0 * U64);
                if q.y >= self.y_min - e.y && q.y <= self.y_max + e.y && q.is_finite() && self.in_box(q, e) {
                    consider(sigma, SIDE, q, &mut best);
                }
            }
        }
        // The caps.
        if self.caps && d.y != 0.0 {
            for (prim, y, r2) in [(CAP_MIN, self.y_min, self.cap_r2[0]), (CAP_MAX, self.y_max, self.cap_r2[1])] {
                if !y.is_finite() || r2 == 0.0 {
                    continue;
                }
                let sigma = (y - o.y) / d.y;
                let mut q = o + d * sigma;
                q.y = y;
                let rho2 = q.x * q.x + q.z * q.z;
                let mag = o.x.abs().max(o.z.abs()) + (d.x * sigma).abs().max((d.z * sigma).abs());
                let band = 8.0 * U64 * (r2 + 2.0 * mag * mag);
                let e = (o.abs() + (d * sigma).abs()) * (8.0 * U64);
                if rho2 <= r2 + band && rho2.is_finite() && band.is_finite() && self.in_box(q, e) {
                    consider(sigma, prim, q, &mut best);
                }
            }
        }
        best
    }
}

impl Axial {
    /// τ of the point of q(τ) = o + τ·d closest to the axis line, moved to the
    /// closest point to the nearer end of the axis segment when it falls
    /// beyond one (or, for a ray parallel to the axis, the segment's point
    /// nearest the origin).
    #[inline]
    fn axis_shift(&self, o: DVec3, d: DVec3) -> f64 {
        let dxz = d.x * d.x + d.z * d.z;
        let (lo, hi) = (self.axis_lo, self.axis_hi);
        if dxz > 0.0 {
            let tc = -(o.x * d.x + o.z * d.z) / dxz;
            let y = o.y + d.y * tc;
            if y >= lo && y <= hi {
                return tc;
            }
            let end = if y < lo { lo } else { hi };
            if end.is_finite() {
                return -(o - DVec3::new(0.0, end, 0.0)).dot(d) / d.length_squared();
            }
            return tc;
        }
        let y = o.y.clamp(lo, hi);
        if y.is_finite() { -(o - DVec3::new(0.0, y, 0.0)).dot(d) / d.length_squared() } else { 0.0 }
    }
}

/// The y extent of the surface on [y0, y1]: where ρ²(y) = α y² + β y + γ ≥ 0.
fn tighten(a: f64, b: f64, g: f64, y0: f64, y1: f64) -> (f64, f64) {
    let rho2 = |y: f64| a * y * y + b * y + g;
    if rho2(y0) >= 0.0 && rho2(y1) >= 0.0 {
        // Both ends on the surface; a gap in between (two sheets) does not
        // shrink the extent.
        return (y0, y1);
    }
    // One end (or both) off the surface: the roots of ρ² bound it.
    let roots: [f64; 2] = if a == 0.0 {
        if b == 0.0 {
            return (y0, y1);
        }
        [-g / b, -g / b]
    } else {
        let disc = b * b - 4.0 * a * g;
        if disc < 0.0 {
            return (y0, y1);
        }
        let q = -0.5 * (b + disc.sqrt().copysign(b));
        let (r0, r1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, g / q) };
        [r0.min(r1), r0.max(r1)]
    };
    let mut lo = y0;
    let mut hi = y1;
    if rho2(y0) < 0.0 {
        // The surface starts at the first root above y0.
        lo = roots.iter().copied().filter(|&r| r >= y0).fold(y1, f64::min);
    }
    if rho2(y1) < 0.0 {
        hi = roots.iter().copied().filter(|&r| r <= y1).fold(y0, f64::max);
    }
    if lo > hi { (y0, y1) } else { (lo, hi) }
}

impl Axial {
    /// The hit record: the gradient normal on the side (the normal-from-gradient
    /// path, in f64 at the kernel's f64 point), ∓y on the caps; (u, v) as each
    /// shape documents: u = φ/2π with φ = atan2(z, x) in [0, 2π); on the side
    /// v = (y − y_min)/(y_max − y_min) when both ends are finite, else v = y
    /// (object space); on a cap v = ρ/ρ_cap in [0, 1].
    #[inline]
    pub fn hit_record(&self, h: AxialHit, ray_dir: Vec3) -> crate::Hit {
        let q = h.q;
        // atan2 of the pair scaled by a power of two (exact; no underflow to 0).
        let m = q.x.abs().max(q.z.abs());
        let k = if m > 0.0 && m.is_finite() { m.pow2_recip() } else { 1.0 };
        let mut phi = crate::float::atan2((q.z * k) as f32, (q.x * k) as f32);
        if phi < 0.0 {
            phi += core::f32::consts::TAU;
        }
        let u = (phi / core::f32::consts::TAU).min(1.0 - f32::EPSILON / 2.0);
        let (normal, v) = match h.prim {
            SIDE => {
                let n = super::implicit::normal_from_gradient_f64(self.gradient_q_f64(q))
                    .unwrap_or_else(|| super::normal_from_gradient(-ray_dir).unwrap_or(Vec3::Y));
                let v = if self.y_min.is_finite() && self.y_max.is_finite() {
                    ((q.y - self.y_min) / (self.y_max - self.y_min)).clamp(0.0, 1.0) as f32
                } else {
                    (q.y / self.s as f64) as f32
                };
                (n, v)
            }
            CAP_MIN | CAP_MAX => {
                let r2 = self.cap_r2[(h.prim - 1) as usize];
                let rho = crate::float::sqrt_f64(q.x * q.x + q.z * q.z);
                let v = (rho / crate::float::sqrt_f64(r2)).min(1.0) as f32;
                (if h.prim == CAP_MIN { -Vec3::Y } else { Vec3::Y }, v)
            }
            _ => (Vec3::Y, 0.0),
        };
        crate::Hit { t: h.t, prim: h.prim, u, v: if v.is_nan() { 0.0 } else { v }, normal }
    }
}

/// `Shape` and `Implicit` for a wrapper with a `kernel: Axial` field. The
/// implicit function is the kernel's F in the scaled frame, F(p) = F_q(s·p)
/// = s²·(x² + z² − (α y² + β y + γ)).
macro_rules! axial_shape {
    ($name:ident) => {
        impl $crate::Shape for $name {
            fn bounds(&self) -> $crate::Aabb {
                self.kernel.bounds()
            }

            fn intersect(&self, ray: &$crate::Ray) -> Option<$crate::Hit> {
                self.kernel.intersect(ray).map(|h| self.kernel.hit_record(h, ray.dir))
            }

            fn occluded(&self, ray: &$crate::Ray) -> bool {
                self.kernel.intersect(ray).is_some()
            }

            fn primitive_count(&self) -> u32 {
                self.kernel.primitive_count()
            }

            fn spawn_error(&self, p: glam::Vec3, hit: &$crate::Hit) -> Option<f32> {
                self.kernel.spawn_error(p, hit.prim)
            }
        }

        impl $crate::Implicit for $name {
            #[inline]
            fn value(&self, p: glam::Vec3) -> f32 {
                self.kernel.value_q(p * self.kernel.scale())
            }
            #[inline]
            fn gradient(&self, p: glam::Vec3) -> glam::Vec3 {
                self.kernel.gradient_q(p * self.kernel.scale()) * self.kernel.scale()
            }
            fn value_f64(&self, p: glam::DVec3) -> f64 {
                self.kernel.value_q_f64(p * self.kernel.scale() as f64)
            }
            fn gradient_f64(&self, p: glam::DVec3) -> glam::DVec3 {
                let s = self.kernel.scale() as f64;
                self.kernel.gradient_q_f64(p * s) * s
            }
            fn value_error(&self, p: glam::Vec3) -> f32 {
                self.kernel.value_error_q(p * self.kernel.scale())
            }
        }
    };
}
pub(crate) use axial_shape;
