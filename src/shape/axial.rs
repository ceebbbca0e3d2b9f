//! The kernel the axial quadrics share (cylinder, cone, paraboloid, hyperboloids):
//! surfaces of revolution about the y axis,
//!
//! F(p) = x² + z² − (α·y² + β·y + γ),  y_min ≤ y ≤ y_max,
//!
//! with optional flat caps at y_min and y_max. Rays are intersected in a scaled
//! frame q = s·p (s a power of two bringing the shape's size near 1: exact, and
//! it keeps every square in range at any scale), with the ray origin moved first
//! to the point of the ray closest to the shape's centre, so that the
//! coefficients of the quadratic in t are formed from a point near the shape
//! (no cancellation of |o|² terms for distant origins).
//!
//! # Error bound
//!
//! Moving the origin rounds it by ≤ u·|o − c| per coordinate (c the centre);
//! the coefficients then carry a few roundings of terms of the size of the shape,
//! the discriminant is Kahan's difference of products (≤ 1.5 ulp) and the roots
//! the q-form. So the exact point o + t·d at the returned t lies within
//! 8u·(|o − c| + L) of the surface (L = the shape's size), measured as
//! |F(p)| / |∇F(p)| in f64 by `tests/quadrics.rs` (which prints the measured
//! maximum), and a ray whose exact line passes at least 4u·(|o − c| + L) inside
//! the surface (away from tangency) is never missed.
//!
//! # Rims
//!
//! The side accepts y within a few ulps beyond [y_min, y_max] and the caps ρ
//! within a few ulps beyond their radius, so that a ray through a rim of a
//! capped shape hits the side or a cap (possibly both: the nearer wins), never
//! neither: closed capped shapes do not leak at their rims.

use super::bounding_sphere::BoundingSphere;
use crate::numeric::{Real, gamma, solve_quadratic_half_b};
use crate::{Aabb, Ray};
use glam::{DVec3, Vec3};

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
    /// F in q: qx² + qz² − (alpha·qy² + beta·qy + gamma).
    alpha: f32,
    beta: f32,
    gamma: f32,
    /// The y range in q (±∞ allowed).
    y_min: f32,
    y_max: f32,
    caps: bool,
    /// ρ² of the caps in q (at y_min, y_max).
    cap_r2: [f32; 2],
    /// The point rays are shifted toward (the q box centre), and for a
    /// cylinder (ρ constant: F does not depend on y) the axis segment instead:
    /// x = z = 0, y in [axis_lo, axis_hi].
    center: Vec3,
    cylinder: bool,
    axis_lo: f32,
    axis_hi: f32,
    /// Quick reject for finite shapes, in q.
    reject: Option<BoundingSphere>,
    /// Object-space bounds.
    bounds: Aabb,
}

/// A hit of the kernel: t, the primitive (SIDE, CAP_MIN, CAP_MAX), and the hit
/// point in object space (rounded).
#[derive(Clone, Copy, Debug)]
pub(crate) struct AxialHit {
    pub t: f32,
    pub prim: u32,
    pub p: Vec3,
}

impl Axial {
    /// F = x² + z² − (α·y² + β·y + γ) on [y_min, y_max] (object space, f64
    /// parameters), `size` the characteristic length for the scale. `None` if a
    /// parameter is not finite (the bounds may be ±∞), the range is empty, or the
    /// scaled parameters leave the f32 range. α ≥ 0 is assumed (every user has it).
    #[allow(clippy::too_many_arguments)]
    pub fn new(alpha: f64, beta: f64, gamma_: f64, y_min: f64, y_max: f64, caps: bool, size: f64) -> Option<Axial> {
        if !(alpha.is_finite() && beta.is_finite() && gamma_.is_finite() && size.is_finite() && size > 0.0) {
            return None;
        }
        if y_min.is_nan() || y_max.is_nan() || !(y_min < y_max) || alpha < 0.0 {
            return None;
        }
        let s = (size as f32).max(f32::MIN_POSITIVE).pow2_recip() as f64;
        let (a, b, g) = (alpha as f32, (beta * s) as f32, (gamma_ * s * s) as f32);
        let (y0, y1) = ((y_min * s) as f32, (y_max * s) as f32);
        if !(a.is_finite() && b.is_finite() && g.is_finite()) || y0.is_nan() || y1.is_nan() || !(y0 < y1) {
            return None;
        }
        let rho2 = |y: f32| {
            let y = y as f64;
            (a as f64 * y * y + b as f64 * y + g as f64).max(0.0)
        };
        let cap_r2 = [rho2(y0) as f32, rho2(y1) as f32];
        // The largest ρ² over the range: α ≥ 0, so at an end, or at the vertex
        // of ρ²(y) if it lies inside (never a maximum then). Infinite with an
        // infinite end unless ρ² is constant (the cylinder).
        let constant = a == 0.0 && b == 0.0;
        let rho_max = if constant {
            (g.max(0.0) as f64).sqrt()
        } else if y0.is_infinite() || y1.is_infinite() {
            f64::INFINITY
        } else {
            rho2(y0).max(rho2(y1)).sqrt()
        };
        let (ylo, yhi) = if y0.is_finite() && y1.is_finite() && !constant {
            // Where ρ² < 0 there is no surface (the gap of the two-sheet
            // hyperboloid, y < 0 of the paraboloid): tighten the y extent.
            let (lo, hi) = tighten(a as f64, b as f64, g as f64, y0 as f64, y1 as f64);
            (lo, hi)
        } else {
            (y0 as f64, y1 as f64)
        };
        let q_box = Aabb {
            min: DVec3::new(-rho_max, ylo, -rho_max).as_vec3(),
            max: DVec3::new(rho_max, yhi, rho_max).as_vec3(),
        };
        let (axis_lo, axis_hi) = (q_box.min.y, q_box.max.y);
        let center = if q_box.is_finite() { q_box.center() } else { Vec3::ZERO };
        let reject = BoundingSphere::around(&q_box);
        // Object-space bounds: the q box unscaled, padded by 16u of its size and
        // position (the hit points' rounding, as the sphere's box).
        let inv_s = (1.0 / s) as f32;
        let mut bounds = Aabb { min: q_box.min * inv_s, max: q_box.max * inv_s };
        if bounds.is_finite() {
            let pad = (bounds.extent() + bounds.min.abs().max(bounds.max.abs())) * (16.0 * f32::EPSILON);
            bounds = Aabb { min: bounds.min - pad, max: bounds.max + pad };
        } else {
            // Unbounded in some axis: pad the finite axes only.
            for axis in 0..3 {
                if bounds.min[axis].is_finite() && bounds.max[axis].is_finite() {
                    let pad = (bounds.max[axis] - bounds.min[axis]
                        + bounds.min[axis].abs().max(bounds.max[axis].abs()))
                        * (16.0 * f32::EPSILON);
                    bounds.min[axis] -= pad;
                    bounds.max[axis] += pad;
                }
            }
        }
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
        match &self.reject {
            None => true,
            Some(sphere) => {
                let sd = ray.dir.abs().max_element().pow2_recip();
                sphere.may_hit(ray.origin * self.s, ray.dir * sd)
            }
        }
    }

    /// [`crate::Shape::spawn_error`]: p's distance from the side (a posteriori,
    /// from F) or from its cap plane (f64), plus the stated band
    /// 8u·(|p − c| + L) (c the point rays are shifted toward, L ≤ 2/s; for a
    /// finite cylinder |p − c| is bounded by twice the box diagonal).
    pub fn spawn_error(&self, p: Vec3, prim: u32) -> Option<f32> {
        let s = self.s as f64;
        let q = p * self.s;
        let dist_q = if prim == SIDE {
            let g = self.gradient_q(q).as_dvec3().length();
            2.0 * (self.value_q(q).abs() as f64 + self.value_error_q(q) as f64) / g
        } else {
            let y = if prim == CAP_MIN { self.y_min } else { self.y_max };
            (q.y as f64 - y as f64).abs()
        };
        let mut rel = q.as_dvec3() - self.center.as_dvec3();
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

    /// F in q at a q-space point, f32.
    #[inline]
    pub fn value_q(&self, q: Vec3) -> f32 {
        q.x * q.x + q.z * q.z - (self.alpha * q.y * q.y + self.beta * q.y + self.gamma)
    }

    /// Its rounding bound: 5 roundings over the sum of the magnitudes (γ(5)).
    #[inline]
    pub fn value_error_q(&self, q: Vec3) -> f32 {
        gamma(5) * (q.x * q.x + q.z * q.z + (self.alpha * q.y * q.y).abs() + (self.beta * q.y).abs() + self.gamma.abs())
    }

    /// ∇F in q.
    #[inline]
    pub fn gradient_q(&self, q: Vec3) -> Vec3 {
        Vec3::new(2.0 * q.x, -(2.0 * self.alpha * q.y + self.beta), 2.0 * q.z)
    }

    /// F in q from an f64 q-space point (the f32 parameters, in f64).
    pub fn value_q_f64(&self, q: DVec3) -> f64 {
        q.x * q.x + q.z * q.z - (self.alpha as f64 * q.y * q.y + self.beta as f64 * q.y + self.gamma as f64)
    }

    pub fn gradient_q_f64(&self, q: DVec3) -> DVec3 {
        DVec3::new(2.0 * q.x, -(2.0 * self.alpha as f64 * q.y + self.beta as f64), 2.0 * q.z)
    }

    /// The closest hit in the ray's interval.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<AxialHit> {
        if !ray.is_valid() || !self.may_hit(ray) {
            return None;
        }
        // τ in the scaled frame: q(τ) = o + τ·d with o = s·origin, d = sd·dir, so
        // t = τ·sd/s.
        let sd = ray.dir.abs().max_element().pow2_recip();
        let d = ray.dir * sd;
        let o = ray.origin * self.s;
        if !o.is_finite() {
            return None;
        }
        let unscale = |tau: f32| (tau as f64 * sd as f64 / self.s as f64) as f32;
        // Move the origin to the point of the ray closest to the centre; for a
        // cylinder, to (about) the point closest to its axis segment, where
        // every side hit lies within the radius: the shift then rounds the
        // origin by u·(distance to the axis), never by u·(the length). (The
        // centre shift failed for needle cylinders: a ray crossing one far from
        // its middle moved by half the length along the ray, and the quadratic,
        // formed from an origin hundreds of radii away, gave false hits; found
        // by the `shapes` fuzz target.)
        let tc = if self.cylinder { self.axis_shift(o, d) } else { -(o - self.center).dot(d) / d.length_squared() };
        let o = o + d * tc;
        let mut best: Option<AxialHit> = None;
        let consider = |sigma: f32, prim: u32, mut q: Vec3, best: &mut Option<AxialHit>| {
            let t = unscale(tc + sigma);
            if ray.contains(t) && best.is_none_or(|b| t < b.t) {
                if prim != SIDE {
                    q.y = if prim == CAP_MIN { self.y_min } else { self.y_max };
                }
                *best = Some(AxialHit { t, prim, p: q * (1.0 / self.s) });
            }
        };
        // The side.
        let (al, be) = (self.alpha, self.beta);
        let a = d.x * d.x + d.z * d.z - al * d.y * d.y;
        let h = o.x * d.x + o.z * d.z - al * o.y * d.y - 0.5 * be * d.y;
        let c = self.value_q(o);
        if let Some((s0, s1)) = solve_quadratic_half_b(a, h, c) {
            for sigma in [s0, s1] {
                let q = o + d * sigma;
                let band = 2.0 * f32::EPSILON * (o.y.abs() + (d.y * sigma).abs());
                if q.y >= self.y_min - band && q.y <= self.y_max + band && q.is_finite() {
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
                let q = o + d * sigma;
                let (x, z) = (q.x, q.z);
                let rho2 = x * x + z * z;
                let mag = o.x.abs().max(o.z.abs()) + (d.x * sigma).abs().max((d.z * sigma).abs());
                let band = 4.0 * f32::EPSILON * (r2 + 2.0 * mag * mag);
                if rho2 <= r2 + band && rho2.is_finite() && band.is_finite() {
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
    fn axis_shift(&self, o: Vec3, d: Vec3) -> f32 {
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
                return -(o - Vec3::new(0.0, end, 0.0)).dot(d) / d.length_squared();
            }
            return tc;
        }
        let y = o.y.clamp(lo, hi);
        if y.is_finite() { -(o - Vec3::new(0.0, y, 0.0)).dot(d) / d.length_squared() } else { 0.0 }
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
    /// path), ∓y on the caps; (u, v) as each shape documents: u = φ/2π with
    /// φ = atan2(z, x) in [0, 2π); on the side v = (y − y_min)/(y_max − y_min)
    /// when both ends are finite, else v = y (object space); on a cap
    /// v = ρ/ρ_cap in [0, 1].
    #[inline]
    pub fn hit_record(&self, h: AxialHit, ray_dir: Vec3) -> crate::Hit {
        let q = h.p * self.s;
        let mut phi = crate::float::atan2(q.z, q.x);
        if phi < 0.0 {
            phi += core::f32::consts::TAU;
        }
        let u = (phi / core::f32::consts::TAU).min(1.0 - f32::EPSILON / 2.0);
        let (normal, v) = match h.prim {
            SIDE => {
                let n = super::normal_from_gradient(self.gradient_q(q))
                    .unwrap_or_else(|| super::normal_from_gradient(-ray_dir).unwrap_or(Vec3::Y));
                let v = if self.y_min.is_finite() && self.y_max.is_finite() {
                    ((q.y - self.y_min) / (self.y_max - self.y_min)).clamp(0.0, 1.0)
                } else {
                    h.p.y
                };
                (n, v)
            }
            CAP_MIN | CAP_MAX => {
                let r2 = self.cap_r2[(h.prim - 1) as usize];
                let rho = crate::float::sqrt(q.x * q.x + q.z * q.z);
                let v = (rho / crate::float::sqrt(r2)).min(1.0);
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
