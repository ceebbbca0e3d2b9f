//! The ray: R(t) = origin + t·dir for t in the open interval (t_min, t_max).

use glam::{Vec3, Vec4};

/// A ray with a parametric interval. `dir` need not be unit length: `t` is measured
/// in units of `dir`, exactly as in the ray file format (design.md), so a transform
/// that does not renormalise `dir` leaves every `t` unchanged.
///
/// A hit counts when `t_min < t < t_max` (open at both ends, as the occlusion file
/// format states); `t_max` may be `+∞`.
///
/// The field order is the 32-byte record of the ray file: `ox oy oz t_min dx dy dz
/// t_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Ray {
    /// Where the ray starts (t = 0).
    pub origin: Vec3,
    /// Lower end of the valid interval (exclusive).
    pub t_min: f32,
    /// Direction, any non-zero length.
    pub dir: Vec3,
    /// Upper end of the valid interval (exclusive), possibly +∞.
    pub t_max: f32,
}

impl Ray {
    /// A ray over (0, +∞).
    ///
    /// ```
    /// use lancer::{Ray, glam::Vec3};
    /// let r = Ray::new(Vec3::ZERO, Vec3::new(0.0, 0.0, -2.0));
    /// assert_eq!(r.at(0.5), Vec3::new(0.0, 0.0, -1.0));
    /// ```
    #[inline]
    pub fn new(origin: Vec3, dir: Vec3) -> Ray {
        Ray { origin, t_min: 0.0, dir, t_max: f32::INFINITY }
    }

    /// A ray over (t_min, t_max).
    #[inline]
    pub fn with_interval(origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> Ray {
        Ray { origin, t_min, dir, t_max }
    }

    /// The segment from `from` to `to`, open at both ends (t in (0, 1)): the shadow
    /// ray's form.
    #[inline]
    pub fn segment(from: Vec3, to: Vec3) -> Ray {
        Ray { origin: from, t_min: 0.0, dir: to - from, t_max: 1.0 }
    }

    /// The point at parameter `t` (rounded: one multiply-add per coordinate).
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }

    /// Whether `t` lies in the open interval (t_min, t_max). NaN never does.
    #[inline(always)]
    pub fn contains(&self, t: f32) -> bool {
        t > self.t_min && t < self.t_max
    }

    /// Whether any hit is possible: finite origin and direction, a non-zero
    /// direction and a non-empty interval. Every intersection routine answers a miss
    /// for a ray that is not (the non-finite input policy).
    #[inline]
    pub fn is_valid(&self) -> bool {
        // In the lanes of two vectors, the record's two halves (one load each):
        // six `is_finite` and three comparisons with 0 were 38 instructions,
        // measured, and a scalar test of the bits 10–20 more per ray than this
        // (bunny rays, the whole query). |x| < ∞ is false for ±∞ and NaN; t_min
        // (may be −∞) and t_max (may be +∞) are masked out of it, and
        // t_min < t_max fails for a NaN t_min.
        let lo = Vec4::new(self.origin.x, self.origin.y, self.origin.z, self.t_min);
        let hi = Vec4::new(self.dir.x, self.dir.y, self.dir.z, self.t_max);
        let finite = (lo.abs().cmplt(Vec4::INFINITY) & hi.abs().cmplt(Vec4::INFINITY)).bitmask();
        let non_zero = hi.cmpne(Vec4::ZERO).bitmask();
        finite & 0b111 == 0b111 && non_zero & 0b111 != 0 && self.t_min < self.t_max
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_is_the_ray_record() {
        assert_eq!(core::mem::size_of::<Ray>(), 32);
        assert_eq!(core::mem::offset_of!(Ray, t_min), 12);
        assert_eq!(core::mem::offset_of!(Ray, dir), 16);
        assert_eq!(core::mem::offset_of!(Ray, t_max), 28);
    }

    #[test]
    fn validity() {
        let o = Vec3::ZERO;
        assert!(Ray::new(o, Vec3::X).is_valid());
        assert!(!Ray::new(o, Vec3::ZERO).is_valid());
        assert!(!Ray::new(Vec3::splat(f32::NAN), Vec3::X).is_valid());
        assert!(!Ray::new(o, Vec3::new(f32::INFINITY, 0.0, 0.0)).is_valid());
        assert!(!Ray::with_interval(o, Vec3::X, 1.0, 1.0).is_valid());
        assert!(!Ray::with_interval(o, Vec3::X, f32::NAN, 1.0).is_valid());
        assert!(Ray::with_interval(o, Vec3::X, f32::NEG_INFINITY, f32::INFINITY).is_valid());
        assert!(!Ray::new(o, Vec3::X).contains(f32::NAN));
        assert!(!Ray::new(o, Vec3::X).contains(0.0));
    }

    /// The bit test is the definition: finite origin and direction, a direction
    /// not ±0 in every component, t_min < t_max (so not NaN). Components from
    /// the edges of each class (largest finite, smallest subnormal, ±0, ±∞, NaNs
    /// with sign and payload bits) and random bits; a wrong mask or a missing
    /// component fails it.
    #[test]
    fn the_bit_test_of_validity_is_the_definition() {
        let reference = |r: &Ray| {
            r.origin.is_finite() && r.dir.is_finite() && r.dir != Vec3::ZERO && r.t_min < r.t_max && !r.t_min.is_nan()
        };
        let edges = [
            0.0,
            -0.0,
            f32::from_bits(1),
            -f32::from_bits(1),
            f32::MIN_POSITIVE,
            f32::MAX,
            f32::MIN,
            1.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            f32::from_bits(0xff80_0001),
            f32::from_bits(0x7fff_ffff),
        ];
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 32) as u32
        };
        let (mut valid, mut invalid) = (0, 0);
        for _ in 0..200_000 {
            let mut c = [0.0f32; 8];
            for x in &mut c {
                let r = next();
                *x = if r % 4 == 0 { f32::from_bits(next()) } else { edges[(r / 4) as usize % edges.len()] };
            }
            let r = Ray::with_interval(Vec3::new(c[0], c[1], c[2]), Vec3::new(c[4], c[5], c[6]), c[3], c[7]);
            assert_eq!(r.is_valid(), reference(&r), "{r:?}");
            if r.is_valid() { valid += 1 } else { invalid += 1 }
        }
        // Both answers are exercised, not only the common invalid one.
        assert!(valid > 1000 && invalid > 1000, "{valid} valid, {invalid} invalid");
    }
}
