//! The general quadric F(p) = pᵀAp + bᵀp + c, A symmetric: ten coefficients.

use super::Shape;
use super::bounding_sphere::BoundingSphere;
use super::box_clamp::clamp_t_to_box;
use super::implicit::{Implicit, normal_from_gradient, normal_from_gradient_f64};
use crate::numeric::{Real, solve_quadratic_half_b_f64};
use crate::{Aabb, Hit, Ray};
use glam::{DMat3, DVec3, Vec3};

/// f64 unit roundoff u₆₄ = 2⁻⁵³.
const U64: f64 = f64::EPSILON / 2.0;

/// The general quadric surface
///
/// A·x² + B·y² + C·z² + D·xy + E·xz + F·yz + G·x + H·y + I·z + J = 0,
///
/// (POV-Ray's order of the ten coefficients `[A, B, C, D, E, F, G, H, I, J]`),
/// optionally clipped to a box: hits outside it are not reported.
///
/// - Implicit function: the given F, multiplied by a positive power of two and
///   evaluated in a frame q = s·p scaled by a power of two that brings the
///   shape's size near 1 (so that no coefficient under- or overflows at any
///   scale); normals are ∇F normalised, toward increasing F (flip the signs of
///   all coefficients to flip them).
/// - Surface parameters: none natural: u = v = 0.
/// - Bounds: the clip box if any; the ellipsoid's box if A is definite (and the
///   surface not empty); infinite otherwise (the accelerators then test it with
///   every ray).
/// - The quick reject: the bounding sphere of a finite box.
///
/// # Error bound
///
/// F is rewritten at construction, in f64, about the quadric's centre m
/// (−½A⁻¹b when A is invertible, else the clip box's centre, else the origin):
/// F(p) = δᵀAδ + b_mᵀδ + k_m, δ = p − m, and kept in f64 (never rounded to f32:
/// with a clip box far larger than the quadric, the scale follows the box and
/// A/s², b_m/s, k_m span more than f32's range — a quadric clipped to a box of
/// 3·10²⁵ lost b and k to underflow and reported hits 10²¹ away from its
/// surface; found by the `shapes` fuzz target). The ray origin is moved to the
/// point of the ray closest to m before the coefficients a = dᵀAd,
/// h = dᵀ(Aδ + b_m/2), c = F(o) are formed, all in f64 from the f32 inputs
/// (u₆₄ = 2⁻⁵³ per rounding), then the discriminant h² − ac and the q-form
/// roots; t is rounded once to f32. So the exact point at the returned t lies
/// within about u·|t·d| ≤ u·(|o − m| + L) of the surface (m the centre, L the
/// size, distance measured as |F|/|∇F|; `tests/quadrics.rs` asserts
/// 8u·(|o − m| + L), the former f32 kernel's bound, and prints the measured
/// maximum), and a ray whose line dips 4u·(|o − m| + L) inside the surface is
/// never missed. Hit points also lie in `bounds()` (checked, within 8u₆₄ of
/// their magnitude).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quadric {
    coefficients: [f32; 10],
    /// In q = s·p, about the centre m (`center`, in q): G = δᵀ·a·δ + b·δ + c,
    /// δ = q − m; f64.
    a: DMat3,
    b: DVec3,
    c: f64,
    s: f64,
    center: DVec3,
    /// The clip box in q.
    clip: Option<(DVec3, DVec3)>,
    /// `bounds` in q: every hit point lies in it.
    box_lo: DVec3,
    box_hi: DVec3,
    reject: Option<BoundingSphere>,
    bounds: Aabb,
}

impl Quadric {
    /// The quadric of the ten coefficients (the order above), clipped to `clip`
    /// if given. `None` if a coefficient is not finite, A, b are all zero, or
    /// the clip box is empty or not finite.
    ///
    /// ```
    /// use lancer::{Quadric, Ray, Shape, glam::Vec3};
    /// // The unit sphere: x² + y² + z² − 1 = 0.
    /// let s = Quadric::new([1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0], None).unwrap();
    /// let hit = s.intersect(&Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z)).unwrap();
    /// assert_eq!((hit.t, hit.normal), (4.0, Vec3::Z));
    /// // A hyperbolic paraboloid (saddle) y = x² − z², clipped to a box.
    /// let clip = lancer::Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0));
    /// let saddle = Quadric::new([1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0], Some(clip)).unwrap();
    /// let hit = saddle.intersect(&Ray::new(Vec3::new(0.5, 5.0, 0.0), -Vec3::Y)).unwrap();
    /// assert_eq!(hit.t, 4.75);
    /// ```
    pub fn new(coefficients: [f64; 10], clip: Option<Aabb>) -> Option<Quadric> {
        if coefficients.iter().any(|c| !c.is_finite()) || coefficients[..9].iter().all(|&c| c == 0.0) {
            return None;
        }
        if let Some(b) = clip
            && (!b.is_finite() || b.is_empty())
        {
            return None;
        }
        let [ca, cb, cc, cd, ce, cf, cg, ch, ci, cj] = coefficients;
        let a = DMat3::from_cols(
            DVec3::new(ca, cd / 2.0, ce / 2.0),
            DVec3::new(cd / 2.0, cb, cf / 2.0),
            DVec3::new(ce / 2.0, cf / 2.0, cc),
        );
        let b = DVec3::new(cg, ch, ci);
        let amax = abs_max(&a);
        // The centre m: −½A⁻¹b when A is invertible (and the point finite), else
        // the clip box's centre, else the origin; rounded to f32, the point the
        // kernel expands F about. F(p) = δᵀAδ + b_mᵀδ + k_m with δ = p − m,
        // b_m = ∇F(m), k_m = F(m), formed in f64 from the given coefficients: a
        // quadric far from the origin then loses nothing to the rounding of its
        // coefficients (written about the origin, a sphere of radius r at
        // distance D keeps only ~u·D²/r² of its radius).
        let det = a.determinant();
        let centre = (amax > 0.0 && det.abs() > 1e-12 * amax * amax * amax)
            .then(|| a.inverse() * (b * -0.5))
            .filter(|m| m.is_finite() && m.abs().max_element() < f32::MAX as f64 / 4.0);
        // With a clip box, the centre is clamped into it: every hit lies in the
        // box, so the kernel's δ stays within its diagonal (a near-singular A
        // put −½A⁻¹b 10³⁷ away from a clip box at 10¹⁹, and the origin shift
        // toward it cancelled σ ≈ −τ_c of that size: hits 10¹⁷ outside the
        // box; found by the `shapes` fuzz target).
        let m32 = match (centre, clip) {
            (Some(m), Some(bx)) => m.as_vec3().clamp(bx.min, bx.max),
            (Some(m), None) => m.as_vec3(),
            (None, Some(bx)) => bx.center(),
            (None, None) => Vec3::ZERO,
        };
        let m = m32.as_dvec3();
        let bm = b + a * m * 2.0;
        let km = m.dot(a * m) + b.dot(m) + cj;
        // A length L for the scale: the clip box's, else one from the ratios of
        // the centred coefficients (√(|k|/|A|), |b_m|/|A|, |k|/|b_m|), else 1.
        let bmax = bm.abs().max_element();
        let length = match clip {
            Some(bx) => (bx.extent().max_element() as f64 * 0.5).max(f64::MIN_POSITIVE),
            None => {
                let mut l = 0.0f64;
                if amax > 0.0 && km != 0.0 {
                    l = l.max((km.abs() / amax).sqrt());
                }
                if amax > 0.0 && bmax > 0.0 {
                    l = l.max(bmax / amax);
                }
                if amax == 0.0 && bmax > 0.0 && km != 0.0 {
                    l = l.max(km.abs() / bmax);
                }
                if l > 0.0 && l.is_finite() { l } else { 1.0 }
            }
        };
        let s = f64_pow2_recip(length);
        // In q = s·p: G(q) = δᵀ(A/s²)δ + (b_m/s)ᵀδ + k_m, δ = q − s·m; then one
        // power of two for all (exact in f64, whose range holds every one of
        // them for f32 coefficients).
        let (aq, bq, cq) = (a * (1.0 / (s * s)), bm * (1.0 / s), km);
        let big = abs_max(&aq).max(bq.abs().max_element()).max(cq.abs());
        let k = f64_pow2_recip(big);
        let (aq, bq, cq) = (aq * k, bq * k, cq * k);
        let center = m * s;
        if !(aq.is_finite() && bq.is_finite() && cq.is_finite() && center.is_finite() && s.is_finite()) {
            return None;
        }
        let clip_q = clip.map(|bx| (bx.min.as_dvec3() * s, bx.max.as_dvec3() * s));
        let mut q_box = match ellipsoid_box(&aq, bq, cq) {
            Some(Some((lo, hi))) => Some((lo + center, hi + center)),
            Some(None) => None,
            None => Some((DVec3::NEG_INFINITY, DVec3::INFINITY)),
        };
        if let (Some((lo, hi)), Some((clo, chi))) = (q_box, clip_q) {
            let (lo, hi) = (lo.max(clo), hi.min(chi));
            q_box = (lo.cmple(hi).all()).then_some((lo, hi));
        }
        // Object-space bounds: the q box unscaled (exact), padded by 16u of its
        // size and position, rounded outwards; empty for an empty surface,
        // infinite when any side is.
        let bounds = match q_box {
            None => Aabb::EMPTY,
            Some((lo, hi)) if lo.is_finite() && hi.is_finite() => {
                let (lo, hi) = (lo / s, hi / s);
                let pad = (hi - lo + lo.abs().max(hi.abs())) * (16.0 * f32::EPSILON as f64);
                Aabb::around_f64(lo - pad, hi + pad)
            }
            Some(_) => Aabb::INFINITE,
        };
        let reject = q_box.and_then(|(lo, hi)| BoundingSphere::around(&Aabb::around_f64(lo, hi)));
        let (box_lo, box_hi) = if bounds.is_empty() {
            (DVec3::INFINITY, DVec3::NEG_INFINITY)
        } else {
            (bounds.min.as_dvec3() * s, bounds.max.as_dvec3() * s)
        };
        Some(Quadric {
            coefficients: coefficients.map(|x| x as f32),
            a: aq,
            b: bq,
            c: cq,
            s,
            center,
            clip: clip_q,
            box_lo,
            box_hi,
            reject,
            bounds,
        })
    }

    /// The ten coefficients as given (rounded to f32), in the order above.
    pub fn coefficients(&self) -> [f32; 10] {
        self.coefficients
    }

    /// The quick conservative reject (the bounding sphere of finite bounds).
    pub fn may_hit(&self, ray: &Ray) -> bool {
        let sd = ray.dir.abs().max_element().pow2_recip() as f64;
        self.may_hit_q(ray.origin.as_dvec3() * self.s, ray.dir.as_dvec3() * sd)
    }

    /// The quick reject in q, f64 (d scaled as in `first`).
    #[inline(always)]
    fn may_hit_q(&self, o: DVec3, d: DVec3) -> bool {
        self.reject.as_ref().is_none_or(|sphere| sphere.may_hit_f64(o, d))
    }

    /// G at δ = q − m (f64).
    #[inline]
    fn g(&self, delta: DVec3) -> f64 {
        delta.dot(self.a * delta) + self.b.dot(delta) + self.c
    }

    /// The closest hit: (t, the hit point's δ = q − m).
    #[inline]
    fn first(&self, ray: &Ray) -> Option<(f32, DVec3)> {
        if !ray.is_valid() || self.bounds.is_empty() {
            return None;
        }
        // q(τ) = o + τ·d with o = s·origin, d = sd·dir (exact in f64): t = τ·sd/s.
        let sd = ray.dir.abs().max_element().pow2_recip() as f64;
        let d = ray.dir.as_dvec3() * sd;
        let o = ray.origin.as_dvec3() * self.s;
        if !o.is_finite() || !self.may_hit_q(o, d) {
            return None;
        }
        let k = sd / self.s;
        // δ = q − m: the origin relative to the centre, moved to the point of
        // the ray closest to it.
        let rel = o - self.center;
        let tc = -rel.dot(d) / d.length_squared();
        let o = rel + d * tc;
        let ad = self.a * d;
        let a = d.dot(ad);
        let h = o.dot(ad) + 0.5 * self.b.dot(d);
        let c = self.g(o);
        let (s0, s1) = solve_quadratic_half_b_f64(a, h, c)?;
        // The bounds in the ray's frame, for the clamp below.
        let (lo, hi) =
            (self.bounds.min.as_dvec3() - ray.origin.as_dvec3(), self.bounds.max.as_dvec3() - ray.origin.as_dvec3());
        let inv_dir = ray.dir.as_dvec3().recip();
        for sigma in [s0, s1] {
            // t clamped to the ray's slab interval with the bounds (box_clamp.rs):
            // tc + σ cancels where the hit is far nearer the origin than the point
            // of the ray closest to the centre (fuzzed: a quadric clipped to the
            // single point 0, 15 units from its centre, seen from 7.3·10⁻⁹ away,
            // got t = 0, the origin as its hit point).
            let t = clamp_t_to_box(lo, hi, inv_dir, (tc + sigma) * k) as f32;
            if !ray.contains(t) {
                continue;
            }
            let delta = o + d * sigma;
            let q = delta + self.center;
            if !q.is_finite() || self.clip.is_some_and(|(lo, hi)| !(q.cmpge(lo).all() && q.cmple(hi).all())) {
                continue;
            }
            // In the bounds, within the rounding of q = m + o + d·σ.
            let e = (o.abs() + (d * sigma).abs() + self.center.abs()) * (8.0 * U64);
            if !((q + e).cmpge(self.box_lo).all() && (q - e).cmple(self.box_hi).all()) {
                continue;
            }
            return Some((t, delta));
        }
        None
    }
}

/// 2^−⌊log₂ x⌋ for a positive f64 (clamped to the normal range).
fn f64_pow2_recip(x: f64) -> f64 {
    x.pow2_recip()
}

fn abs_max(a: &DMat3) -> f64 {
    a.x_axis.abs().max_element().max(a.y_axis.abs().max_element()).max(a.z_axis.abs().max_element())
}

/// The box of G(δ) = δᵀAδ + bᵀδ + c = 0 when A is definite: the ellipsoid
/// (δ − m)ᵀA(δ − m) = −G(m) about m = −½A⁻¹b, half-extents √(−G(m)·(A⁻¹)ᵢᵢ)
/// (A made positive definite by the sign of G), padded by 1e-6 relative for the
/// f64 rounding of this computation; `Some(None)` when −G(m) has the wrong sign
/// (no surface); `None` when A is not definite (or the box is not finite).
fn ellipsoid_box(a: &DMat3, b: DVec3, c: f64) -> Option<Option<(DVec3, DVec3)>> {
    // Sylvester's criterion for ±A.
    let minors = |a: &DMat3| {
        let m1 = a.x_axis.x;
        let m2 = a.x_axis.x * a.y_axis.y - a.x_axis.y * a.y_axis.x;
        (m1, m2, a.determinant())
    };
    let (m1, m2, m3) = minors(a);
    let sign = if m1 > 0.0 && m2 > 0.0 && m3 > 0.0 {
        1.0
    } else if m1 < 0.0 && m2 > 0.0 && m3 < 0.0 {
        -1.0
    } else {
        return None;
    };
    let (a, b, c) = (*a * sign, b * sign, c * sign);
    let m = a.inverse() * (b * -0.5);
    let gm = 0.5 * b.dot(m) + c; // G(m) with A·m = −b/2
    if !(gm < 0.0) {
        return Some(None);
    }
    let inv = a.inverse();
    let h = DVec3::new(inv.x_axis.x, inv.y_axis.y, inv.z_axis.z) * -gm;
    let h = DVec3::new(h.x.max(0.0).sqrt(), h.y.max(0.0).sqrt(), h.z.max(0.0).sqrt()) * (1.0 + 1e-6);
    let (lo, hi) = (m - h, m + h);
    (lo.is_finite() && hi.is_finite()).then_some(Some((lo, hi)))
}

impl Shape for Quadric {
    /// The a posteriori distance of p plus the stated band 8u·(|p − m| + L),
    /// L ≤ 2/s (s brings the size into [1, 2)).
    fn spawn_error(&self, p: Vec3, _hit: &Hit) -> Option<f32> {
        let s = self.s;
        let rel = (p.as_dvec3() * s - self.center).length();
        let band = 8.0 * crate::numeric::UNIT_ROUNDOFF as f64 * (rel + 2.0) / s;
        super::implicit_spawn_error(self, p, band)
    }

    fn bounds(&self) -> Aabb {
        self.bounds
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let (t, q) = self.first(ray)?;
        let normal = normal_from_gradient_f64(self.a * q * 2.0 + self.b)
            .unwrap_or_else(|| normal_from_gradient(-ray.dir).unwrap_or(Vec3::Y));
        Some(Hit { t, prim: 0, u: 0.0, v: 0.0, normal })
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.first(ray).is_some()
    }
}

impl Implicit for Quadric {
    /// G in f64, rounded once.
    #[inline]
    fn value(&self, p: Vec3) -> f32 {
        self.value_f64(p.as_dvec3()) as f32
    }

    #[inline]
    fn gradient(&self, p: Vec3) -> Vec3 {
        self.gradient_f64(p.as_dvec3()).as_vec3()
    }

    fn value_f64(&self, p: DVec3) -> f64 {
        self.g(p * self.s - self.center)
    }

    fn gradient_f64(&self, p: DVec3) -> DVec3 {
        let delta = p * self.s - self.center;
        (self.a * delta * 2.0 + self.b) * self.s
    }

    fn value_error(&self, p: Vec3) -> f32 {
        // The final rounding to f32 (u·|G|) plus the f64 evaluation's: δᵀ(Aδ)
        // 3 + 3 roundings per term, then b·δ and c, and δ's own subtraction:
        // γ₆₄(11) of the sum of the magnitudes of every term; rounded up.
        let q = (p.as_dvec3() * self.s - self.center).abs();
        let abs_a = DMat3::from_cols(self.a.x_axis.abs(), self.a.y_axis.abs(), self.a.z_axis.abs());
        let mag = q.dot(abs_a * q) + self.b.abs().dot(q) + self.c.abs();
        crate::aabb::round_up(
            crate::numeric::UNIT_ROUNDOFF as f64 * self.value_f64(p.as_dvec3()).abs() + 12.0 * U64 * mag,
        )
    }
}
