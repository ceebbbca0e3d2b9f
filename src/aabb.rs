//! Axis-aligned bounding boxes and the conservative ray–slab test.
//!
//! The slab test follows Ize, "Robust BVH Ray Traversal" (JCGT 2013): the far
//! distance of each slab is scaled by 1 + 2γ(3), which bounds the rounding of
//! `(bound − origin) · inv_dir` so that a ray that touches a box in exact arithmetic
//! is never culled. pbrt-v4 (`Bounds3::IntersectP`) does the same.

use crate::numeric::gamma;
use crate::ray::Ray;
use glam::{Affine3A, DVec3, Vec3};

/// An axis-aligned box `[min, max]`. The empty box has `min = +∞`, `max = −∞`, so
/// that union and growth need no special case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: Vec3,
    /// Upper corner.
    pub max: Vec3,
}

impl Default for Aabb {
    fn default() -> Self {
        Aabb::EMPTY
    }
}

/// The largest f32 ≤ x (an f64 bound rounded down to f32).
pub(crate) fn round_down(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 > x { f.next_down() } else { f }
}

/// The smallest f32 ≥ x (an f64 bound rounded up to f32).
pub(crate) fn round_up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x { f.next_up() } else { f }
}

impl Aabb {
    /// The empty box: the identity of [`Aabb::union`].
    pub const EMPTY: Aabb = Aabb { min: Vec3::INFINITY, max: Vec3::NEG_INFINITY };

    /// The smallest f32 box containing the f64 box [lo, hi]: each bound rounded
    /// outwards, so the box is conservative.
    pub(crate) fn around_f64(lo: DVec3, hi: DVec3) -> Aabb {
        Aabb {
            min: Vec3::new(round_down(lo.x), round_down(lo.y), round_down(lo.z)),
            max: Vec3::new(round_up(hi.x), round_up(hi.y), round_up(hi.z)),
        }
    }

    /// The box of all space.
    pub const INFINITE: Aabb = Aabb { min: Vec3::NEG_INFINITY, max: Vec3::INFINITY };

    /// The box with corners `a` and `b` in any order.
    #[inline]
    pub fn new(a: Vec3, b: Vec3) -> Aabb {
        Aabb { min: a.min(b), max: a.max(b) }
    }

    /// The box around a set of points (empty for none).
    pub fn from_points<I: IntoIterator<Item = Vec3>>(points: I) -> Aabb {
        points.into_iter().fold(Aabb::EMPTY, Aabb::grow)
    }

    /// This box grown to contain `p`.
    #[inline]
    pub fn grow(self, p: Vec3) -> Aabb {
        Aabb { min: self.min.min(p), max: self.max.max(p) }
    }

    /// The smallest box containing both.
    #[inline]
    pub fn union(self, o: Aabb) -> Aabb {
        Aabb { min: self.min.min(o.min), max: self.max.max(o.max) }
    }

    /// The overlap of both (empty when they are disjoint).
    #[inline]
    pub fn intersection(self, o: Aabb) -> Aabb {
        Aabb { min: self.min.max(o.min), max: self.max.min(o.max) }
    }

    /// True when some coordinate has `min > max` (or is NaN).
    #[inline]
    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }

    /// True when both corners are finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.min.is_finite() && self.max.is_finite()
    }

    /// `max − min` (zero for the empty box).
    #[inline]
    pub fn extent(&self) -> Vec3 {
        if self.is_empty() { Vec3::ZERO } else { self.max - self.min }
    }

    /// The centre.
    #[inline]
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Surface area (0 for the empty box): the SAH's measure.
    #[inline]
    pub fn surface_area(&self) -> f32 {
        let e = self.extent();
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    /// The axis (0, 1, 2) of largest extent.
    #[inline]
    pub fn longest_axis(&self) -> usize {
        let e = self.extent();
        if e.x >= e.y && e.x >= e.z {
            0
        } else if e.y >= e.z {
            1
        } else {
            2
        }
    }

    /// Whether `p` lies in the closed box.
    #[inline]
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// The largest absolute coordinate of either corner: the scale against which
    /// rounding errors of points in the box are measured.
    #[inline]
    pub fn max_abs(&self) -> f32 {
        self.min.abs().max(self.max.abs()).max_element()
    }

    /// A conservative box of this box under an affine map: the eight corners mapped,
    /// then padded by γ(3) of their magnitude (each mapped coordinate is a dot
    /// product of three terms plus a translation).
    pub fn transformed(&self, m: &Affine3A) -> Aabb {
        if self.is_empty() {
            return Aabb::EMPTY;
        }
        let mut out = Aabb::EMPTY;
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            );
            out = out.grow(m.transform_point3(c));
        }
        let pad = (out.min.abs().max(out.max.abs()) + Vec3::from(m.translation).abs()) * gamma(4);
        Aabb { min: out.min - pad, max: out.max + pad }
    }

    /// The parametric overlap `(t_enter, t_exit)` of the ray with this box, clipped
    /// to `[t_min, t_max]`, or `None`. Conservative: never misses a box the exact
    /// ray touches (Ize 2013). An invalid ray ([`Ray::is_valid`]) or an empty box
    /// gives `None`. For the hot loop use [`SlabRay`].
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<(f32, f32)> {
        if !ray.is_valid() || self.is_empty() {
            return None;
        }
        SlabRay::new(ray).intersect(self, ray.t_min, ray.t_max)
    }
}

/// A ray prepared for many slab tests: origin and the reciprocal direction.
///
/// Zero (or subnormal) direction components get a huge finite reciprocal of the
/// right sign instead of ±∞, so `(bound − origin)·inv` is never `0·∞ = NaN`
/// (Embree's `rcp_safe` does the same). A component that is exactly ±0 is
/// handled apart: the ray stays in the slab for all t if its origin lies in the
/// closed slab, and never enters it otherwise. (The huge reciprocal alone would
/// give an origin *on* a face the interval (−∞, 0] or [0, +∞), by the sign of the
/// zero: a ray lying in a box's face plane would miss the box.) A component
/// that is non-zero but below 10⁻³⁰ gets the reciprocal ±10³⁰, smaller than its
/// true one by some factor k ≥ 1: that slab's true interval is k times the one
/// computed, so only an end of the computed interval that lies on the far side of
/// 0 from the other is kept (t_near > 0 stays a lower bound, t_far < 0 an upper
/// one) and the other end becomes ∓∞. (With the clamped reciprocal alone a ray
/// of direction 10⁻³² in y and 10⁻³⁰ in x left the slab at t = 10³⁰·Δy instead of
/// 6·10³¹·Δy and missed the boxes of hits at t = 10³⁰; found by the `accel` fuzz
/// target.)
#[derive(Clone, Copy, Debug)]
pub struct SlabRay {
    /// Ray origin.
    pub origin: Vec3,
    /// Safe reciprocal of the direction.
    pub inv_dir: Vec3,
    /// The axes where the direction is exactly ±0.
    pub(crate) parallel: glam::BVec3,
    /// The axes where it is non-zero but its reciprocal is clamped.
    pub(crate) tiny: glam::BVec3,
    /// Whether any axis is parallel or tiny (the per-box test then takes the
    /// slow path).
    any_parallel: bool,
}

/// |d| below this is treated as ±this in the reciprocal: 1/1e-30 = 1e30 stays finite.
pub(crate) const MIN_DIR: f32 = 1e-30;

/// Ize 2013's far-distance factor 1 + 2γ(3), and its mirror 1 − 2γ(4) for
/// negative far distances (see [`SlabRay::intersect`]).
pub(crate) const FAR_PAD: f32 = 1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);
pub(crate) const FAR_PAD_NEG: f32 = 1.0 - 2.0 * (4.0 * f32::EPSILON * 0.5) / (1.0 - 4.0 * f32::EPSILON * 0.5);

impl SlabRay {
    /// Prepares `ray` for slab tests.
    #[inline]
    pub fn new(ray: &Ray) -> SlabRay {
        let d = ray.dir;
        let safe = |x: f32| if x.abs() < MIN_DIR { MIN_DIR.copysign(x) } else { x };
        let inv_dir = Vec3::new(1.0 / safe(d.x), 1.0 / safe(d.y), 1.0 / safe(d.z));
        let parallel = d.cmpeq(Vec3::ZERO);
        let tiny = d.abs().cmplt(Vec3::splat(MIN_DIR)) & !parallel;
        SlabRay { origin: ray.origin, inv_dir, parallel, tiny, any_parallel: (parallel | tiny).any() }
    }

    /// The slab test against `[t_min, t_max]`: `(t_enter, t_exit)` of the overlap, or
    /// `None`.
    ///
    /// Preconditions, checked once per ray by the callers rather than per box: the
    /// ray is [valid](Ray::is_valid) and the box is not empty. Under them no NaN can
    /// arise (`inv_dir` is finite and non-zero); outside them the answer is
    /// unspecified but the call is still safe.
    #[inline(always)]
    pub fn intersect(&self, b: &Aabb, t_min: f32, t_max: f32) -> Option<(f32, f32)> {
        let t0 = (b.min - self.origin) * self.inv_dir;
        let t1 = (b.max - self.origin) * self.inv_dir;
        let mut near = t0.min(t1);
        // Ize 2013: 1 + 2γ(3) makes the far distances conservative — for t ≥ 0.
        // A negative far (rays with t_min < 0) must move toward +∞ instead:
        // 1 − 2γ(4) (the extra γ for the product's own rounding). (Scaling a
        // negative far by 1 + 2γ(3) shrank the slab: a ray along −x from
        // x = −8.6·10¹³, whose box distances round to one value, missed a hit at
        // t = −6·10⁻¹⁰; found by the `accel` fuzz target.)
        let pad = Vec3::select(t0.max(t1).cmplt(Vec3::ZERO), Vec3::splat(FAR_PAD_NEG), Vec3::splat(FAR_PAD));
        let mut far = t0.max(t1) * pad;
        if self.any_parallel {
            let inside = b.min.cmple(self.origin) & self.origin.cmple(b.max);
            if (self.parallel & !inside).any() {
                return None;
            }
            // Clamped reciprocals: keep only the ends that scaling by k ≥ 1
            // cannot move inward (see the type's documentation).
            near = Vec3::select(self.tiny & !near.cmpgt(Vec3::ZERO), Vec3::NEG_INFINITY, near);
            far = Vec3::select(self.tiny & !far.cmplt(Vec3::ZERO), Vec3::INFINITY, far);
            near = Vec3::select(self.parallel, Vec3::NEG_INFINITY, near);
            far = Vec3::select(self.parallel, Vec3::INFINITY, far);
        }
        let enter = near.max_element().max(t_min);
        let exit = far.min_element().min(t_max);
        if enter <= exit { Some((enter, exit)) } else { None }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_box_is_union_identity() {
        let b = Aabb::new(Vec3::ZERO, Vec3::ONE);
        assert_eq!(Aabb::EMPTY.union(b), b);
        assert!(Aabb::EMPTY.is_empty());
        assert_eq!(Aabb::EMPTY.surface_area(), 0.0);
        assert_eq!(b.surface_area(), 6.0);
    }

    #[test]
    fn axis_parallel_ray_on_a_face_plane_hits() {
        // Origin exactly on the x = 0 slab plane, direction parallel to it.
        let b = Aabb::new(Vec3::ZERO, Vec3::ONE);
        let r = Ray::new(Vec3::new(0.0, 0.5, -1.0), Vec3::Z);
        let (t0, t1) = b.intersect(&r).unwrap();
        assert!(t0 <= 1.0 && t1 >= 2.0);
        let away = Ray::new(Vec3::new(-0.1, 0.5, -1.0), Vec3::Z);
        assert!(b.intersect(&away).is_none());
    }

    #[test]
    fn rays_lying_in_a_face_plane_hit() {
        // Origins on the min and the max face of each axis, directions with +0 and −0
        // in that axis, and a flat box (min = max on that axis).
        let b = Aabb::new(Vec3::ZERO, Vec3::ONE);
        let flat = Aabb::new(Vec3::new(0.0, 0.0, 0.5), Vec3::new(1.0, 1.0, 0.5));
        for a in 0..3 {
            for face in [0.0f32, 1.0] {
                for zero in [0.0f32, -0.0] {
                    let (mut o, mut d) = (Vec3::splat(0.5), Vec3::ZERO);
                    let along = (a + 1) % 3;
                    o[a] = face;
                    o[along] = -2.0;
                    d[along] = 1.0;
                    d[a] = zero;
                    let (t0, t1) = b.intersect(&Ray::new(o, d)).unwrap_or_else(|| panic!("axis {a} face {face} {d:?}"));
                    assert!(t0 <= 2.0 && t1 >= 3.0, "axis {a} face {face}: ({t0}, {t1})");
                    // Just off the face: a miss.
                    o[a] = if face == 0.0 { -1e-7 } else { 1.0 + 1e-7 };
                    assert!(b.intersect(&Ray::new(o, d)).is_none());
                }
            }
        }
        let r = Ray::new(Vec3::new(-1.0, 0.5, 0.5), Vec3::new(1.0, 0.0, -0.0));
        let (t0, t1) = flat.intersect(&r).unwrap();
        assert!(t0 <= 1.0 && t1 >= 2.0);
        assert!(flat.intersect(&Ray::new(Vec3::new(-1.0, 0.5, 0.5f32.next_up()), Vec3::X)).is_none());
    }

    #[test]
    fn nan_rays_miss() {
        let b = Aabb::new(Vec3::ZERO, Vec3::ONE);
        assert!(b.intersect(&Ray::new(Vec3::splat(f32::NAN), Vec3::X)).is_none());
        assert!(b.intersect(&Ray::new(Vec3::splat(-1.0), Vec3::splat(f32::NAN))).is_none());
    }
}
