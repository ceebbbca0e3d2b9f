//! The triangle a bounce or shadow ray leaves from, refused in the lanes of a
//! leaf block: [`WatertightRay::decide`]'s early refusal (the exact plane t at
//! most t_min, `plane_t_at_most`) for four or eight triangles at once, from the
//! same f32 values, before any lane reaches the scalar remainder.
//!
//! Almost every bounce and shadow ray passes the edge test of the triangle it
//! starts on, and of those behind it on its line; one lane at a time, each cost
//! the scalar remainder's gathers, branches and f64 bound. Here the same f32
//! estimate is formed lane by lane, and its error bound evaluated in f32 with
//! its terms enlarged, so that a lane refused here is one the scalar remainder
//! refuses: the answers are unchanged, bit for bit, only reached sooner.
//! Measured (callgrind, whole query, with the overflow test of df257b6):
//! bunny shadow rays 1210 → 1161 instructions per ray, bounce rays
//! 1252 → 1204; camera rays (t_min = 0, not refused) 531 → 546, from the code
//! around it.

use super::WatertightRay;
use super::triangle::TINY;
use super::triangle4::Edges;
use crate::numeric::gamma;
use core::ops::{Add, Mul, Sub};
use glam::Vec4;

/// The lane operations of the refusal, for four lanes (glam's `Vec4`) or eight
/// (AVX, `F8` in `triangle8.rs`); each the IEEE-754 operation lane by lane.
pub(crate) trait Lanes<const N: usize>:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self>
{
    fn load(row: &[f32; N]) -> Self;
    fn splat(x: f32) -> Self;
    fn abs(self) -> Self;
    /// The larger of each pair (either, where both are equal; no lane here is NaN
    /// where it matters, see [`WatertightRay::refuse_behind`]).
    fn max(self, other: Self) -> Self;
    fn min(self, other: Self) -> Self;
    /// −self in the lanes where `sign` is negative, self elsewhere.
    fn negate_where_negative(self, sign: Self) -> Self;
    /// The bit mask of the lanes where self < other (false for NaN).
    fn lt(self, other: Self) -> u32;
    /// The bit mask of the lanes where self ≤ other (false for NaN).
    fn le(self, other: Self) -> u32;
}

impl Lanes<4> for Vec4 {
    #[inline(always)]
    fn load(row: &[f32; 4]) -> Vec4 {
        Vec4::from_array(*row)
    }
    #[inline(always)]
    fn splat(x: f32) -> Vec4 {
        Vec4::splat(x)
    }
    #[inline(always)]
    fn abs(self) -> Vec4 {
        Vec4::abs(self)
    }
    #[inline(always)]
    fn max(self, other: Vec4) -> Vec4 {
        Vec4::max(self, other)
    }
    #[inline(always)]
    fn min(self, other: Vec4) -> Vec4 {
        Vec4::min(self, other)
    }
    #[inline(always)]
    fn negate_where_negative(self, sign: Vec4) -> Vec4 {
        Vec4::select(sign.cmplt(Vec4::ZERO), -self, self)
    }
    #[inline(always)]
    fn lt(self, other: Vec4) -> u32 {
        self.cmplt(other).bitmask()
    }
    #[inline(always)]
    fn le(self, other: Vec4) -> u32 {
        self.cmple(other).bitmask()
    }
}

/// 1 − 2⁻²⁰: the margin of the final comparison (see [`WatertightRay::refuse_behind`]).
const MARGIN: f32 = 1.0 - 1.0 / 1_048_576.0;

impl WatertightRay {
    /// Whether [`refuse_behind`](Self::refuse_behind) applies to this ray: the
    /// scalar remainder's own conditions for its early refusal, t_min > 0 and a
    /// normal 1/d_kz.
    #[inline(always)]
    pub(crate) fn refuses_behind(&self) -> bool {
        self.t_min > 0.0 && self.sz.is_normal()
    }

    /// `kept` (lanes of `e` whose edge signs are not mixed) without the lanes
    /// whose exact plane t is shown to be at most t_min: those
    /// [`decide`](Self::decide) refuses. Only where
    /// [`refuses_behind`](Self::refuses_behind).
    ///
    /// A lane is refused where the scalar remainder takes its early refusal and
    /// `plane_t_at_most` holds. Its conditions are formed lane by lane from the
    /// same f32 values by the same operations (so the same roundings): no edge
    /// function below `TINY` (not rescaled), det = (e₀ + e₁) + e₂, zᵢ = sz·depthᵢ,
    /// ts = (e₀z₀ + e₁z₁) + e₂z₂, both negated where det < 0, ts finite and
    /// ts ≤ t_min·det. (Where det is 0 or not finite the remainder refuses the
    /// lane anyway; where det and ts are finite no input of the lane is NaN or
    /// infinite, so the maxima below are those of the scalar bound.)
    ///
    /// The bound is `plane_t_at_most`'s in f32, each γₙ replaced by γₙ₊₁ (at
    /// least 7/6 of it for n ≤ 6), the underflow term 2⁻¹⁵¹ by 2⁻¹²⁶, and the
    /// margin 1 − 10⁻¹² by 1 − 2⁻²⁰. Each of its quantities is a sum of
    /// products of non-negative values in which every product holds a γ or the
    /// underflow term, so its exact value here is at least 7/6 of the one there.
    /// Where dts or ddet overflows, the comparisons fail and nothing is
    /// refused; where t_min·(det − ddet) does, fl(ts + dts) ≤ +∞ would hold for
    /// any ts, so that lane is not refused either (found in review: t_min
    /// 2.7·10¹⁰, det 1.5·10²⁸, a triangle the scalar test hits). Otherwise each
    /// f32 value is at least (1 − 2⁻¹⁸) of its exact value: at most 17
    /// roundings deep along any product, and each sum holds 2⁻¹²⁶, against
    /// which the 2⁻¹⁵⁰ of a subnormal product is 2⁻²⁴. That exceeds the f64
    /// bound's value, its own rounding included (below 2⁻⁴⁸). So ddet here ≥
    /// ddet there, likewise dts, and then det > ddet and fl(ts + dts) ≤
    /// fl(t_min·(det − ddet)·(1 − 2⁻²⁰)) here imply the f64 comparisons there:
    /// the f32 roundings of the final sum and products are below 2⁻²²
    /// relative, inside the margin, or, where t_min·(det − ddet) is subnormal,
    /// 2⁻¹⁵⁰ absolute, inside dts here − dts there ≥ 6/7·2⁻¹²⁶.
    #[inline(always)]
    pub(crate) fn refuse_behind<const N: usize, L: Lanes<N>>(&self, kept: u32, e: &Edges<N>) -> u32 {
        debug_assert!(self.refuses_behind());
        let [e0, e1, e2] = e.e.each_ref().map(L::load);
        let sz = L::splat(self.sz);
        let z = e.depth.each_ref().map(|d| sz * L::load(d));
        let det = e0 + e1 + e2;
        let ts = e0 * z[0] + e1 * z[1] + e2 * z[2];
        let (ts, det) = (ts.negate_where_negative(det), det.negate_where_negative(det));
        let t_min = L::splat(self.t_min);
        let (e0, e1, e2) = (e0.abs(), e1.abs(), e2.abs());
        let unscaled = L::splat(TINY).le(e0.min(e1).min(e2));
        let estimate = ts.le(t_min * det) & ts.abs().lt(L::splat(f32::INFINITY));
        let candidates = kept & unscaled & estimate;
        // Most blocks a ray keeps lanes of hold no candidate (the hits ahead).
        if candidates == 0 {
            return kept;
        }
        let max3 = |a: L, b: L, c: L| a.abs().max(b.abs()).max(c.abs());
        let s = e.sheared.each_ref().map(L::load);
        let x = max3(s[0], s[2], s[4]);
        let y = max3(s[1], s[3], s[5]);
        let zs = max3(z[0], z[1], z[2]);
        let zu = max3(L::load(&e.depth[0]), L::load(&e.depth[1]), L::load(&e.depth[2]));
        let em = e0.max(e1).max(e2);
        let g = |n: i32| L::splat(gamma(n + 1));
        let (under, two, six) = (L::splat(f32::MIN_POSITIVE), L::splat(2.0), L::splat(6.0));
        let dx = g(6) * (x + two * zu) + under;
        let dy = g(6) * (y + two * zu) + under;
        // The scalar bound's sums, factored: x·dy + y·dx + dx·dy and
        // γ₃·E·Z + E·dz + Z·de + de·dz.
        let de = two * (g(2) * (x * y) + x * dy + dx * (y + dy) + under);
        let dz = g(4) * zs + under;
        let dts = six * (em * (g(3) * zs + dz) + de * (zs + dz) + under);
        let ddet = six * (g(2) * em + de);
        let bound = t_min * (det - ddet) * L::splat(MARGIN);
        let finite = bound.lt(L::splat(f32::INFINITY));
        let refused = candidates & ddet.lt(det) & finite & (ts + dts).le(bound);
        kept & !refused
    }

    /// [`refuse_behind`](Self::refuse_behind) on one block's four lanes.
    #[inline(always)]
    pub(crate) fn refuse_behind4(&self, kept: u32, e: &Edges<4>) -> u32 {
        self.refuse_behind::<4, Vec4>(kept, e)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::super::triangle4::Coords4;
    use crate::Ray;
    use crate::render::Pcg32;
    use crate::shape::WatertightRay;
    use glam::Vec3;

    /// A magnitude 2^k for k in lo..hi.
    fn scale(rng: &mut Pcg32, lo: i32, hi: i32) -> f32 {
        ((lo + (rng.next_u32() % (hi - lo) as u32) as i32) as f32).exp2()
    }

    fn unit(rng: &mut Pcg32) -> Vec3 {
        Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5).normalize_or(Vec3::X)
    }

    /// A ray and four triangles it crosses near t_min: the point of each at
    /// t_min·(1 + δ), δ = 0 or ±2⁻ᵏ (k 3..40), on a triangle of size 2⁻²⁰..2²⁰
    /// around it, often seen at a grazing angle; the first one holding the
    /// origin itself (a bounce ray's start) in a quarter of the cases.
    pub(crate) fn near_t_min(rng: &mut Pcg32) -> (Ray, [[Vec3; 3]; 4]) {
        let s = scale(rng, -20, 20);
        let o = Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5) * s * 4.0;
        let d = unit(rng) * scale(rng, -4, 4);
        let t_min = s * 1e-4 * (0.5 + rng.next_f32());
        let tris = core::array::from_fn(|i| {
            let delta = match rng.next_u32() % 4 {
                0 => 0.0,
                1 => scale(rng, -40, -3),
                2 => -scale(rng, -40, -3),
                _ => rng.next_f32() * 2.0 - 1.0,
            };
            let t = if i == 0 && rng.next_u32().is_multiple_of(4) { 0.0 } else { t_min * (1.0 + delta) };
            let p = o + d * t;
            // Two edge directions; one nearly along the ray in half the cases.
            let a = unit(rng);
            let b = if rng.next_u32().is_multiple_of(2) {
                (d.normalize() + unit(rng) * 1e-3).normalize()
            } else {
                unit(rng)
            };
            let size = s * scale(rng, -8, 2);
            let (u, v) = (rng.next_f32(), rng.next_f32() * 0.9);
            // p = v0 + u'·a + v'·b inside the triangle (v0, v0 + size·a, v0 + size·b).
            let v0 = p - (a * u * (1.0 - v) + b * v) * size * 0.5;
            [v0, v0 + a * size, v0 + b * size]
        });
        (Ray::with_interval(o, d, t_min, f32::INFINITY), tris)
    }

    /// Found in review: t_min·(det − ddet) overflowed f32 (t_min 2.7·10¹⁰, det
    /// 1.5·10²⁸), so fl(ts + dts) ≤ +∞ refused a triangle the scalar test hits
    /// at t = 2.688413·10¹⁰ (its f64 dts, 9·10⁴³, shows nothing).
    #[test]
    fn an_overflowed_bound_refuses_nothing() {
        let v = |b: [u32; 3]| Vec3::from_array(b.map(f32::from_bits));
        let tri = [
            v([0xda36ca1c, 0x5a8e7b7b, 0xdc5c920a]),
            v([0x56794fcb, 0xd601b2a0, 0x50cd675d]),
            v([0xd685f88d, 0x560b60ec, 0x50c18283]),
        ];
        let ray = Ray::with_interval(
            Vec3::ZERO,
            v([0x3d53e85f, 0xbda63218, 0x3f800000]),
            f32::from_bits(0x50c84d2f),
            f32::INFINITY,
        );
        let w = WatertightRay::new(&ray).unwrap();
        assert!(w.intersect(tri[0], tri[1], tri[2]).is_some());
        let (kept, edges) = w.edges4(&block(&[tri; 4]));
        assert_eq!(w.refuse_behind4(kept, &edges), kept);
    }

    /// Whether the scalar remainder ([`WatertightRay::decide`]) takes its early
    /// refusal for `lane` of `e`: not rescaled, det finite and not 0, and
    /// `ends_by_t_min`.
    fn takes_early(w: &WatertightRay, e: &super::Edges<4>, lane: usize) -> bool {
        let ee = e.e.map(|x| x[lane]);
        let det = ee[0] + ee[1] + ee[2];
        ee.iter().all(|x| x.abs() >= super::TINY)
            && det != 0.0
            && det.is_finite()
            && w.ends_by_t_min(e.depth.map(|d| d[lane]), e.sheared.map(|s| s[lane]), ee, det)
    }

    /// An f32 over the whole range, log-uniform, either sign, sometimes 0 or
    /// subnormal.
    fn any_f32(rng: &mut Pcg32) -> f32 {
        let sign = if rng.next_u32().is_multiple_of(2) { 1.0 } else { -1.0 };
        sign * match rng.next_u32() % 32 {
            0 => 0.0,
            1 => f32::from_bits(rng.next_u32() % 0x0080_0000),
            _ => f32::from_bits(rng.next_u32() % 0x7f80_0000),
        }
    }

    /// The lane values themselves, not from triangles (after the review's
    /// search): edge functions, depths and sheared coordinates of one lane
    /// drawn around a common magnitude from 2⁻¹⁴⁰ to 2¹²⁰, any sz, and t_min
    /// found by bisection at the least value where the lane is refused, then
    /// its next 4 steps and the values around f32::MAX / det. At each, the
    /// scalar early refusal must hold. Without the finiteness test it finds the
    /// overflow of `an_overflowed_bound_refuses_nothing` (tried). (A bound with
    /// γₙ for γₙ₊₁, which the argument does not cover, needs millions of cases
    /// to be caught: the review's search, not this test.)
    #[test]
    fn refusal_thresholds_are_within_the_scalar_ones() {
        use super::super::triangle4::Edges;
        let mut rng = Pcg32::new(17, 9);
        let (mut thresholds, mut checked) = (0, 0);
        let pow2 = |rng: &mut Pcg32, lo: i32, hi: i32| scale(rng, lo, hi) as f64;
        for _ in 0..16_000 {
            let dz = any_f32(&mut rng).abs().max(1e-37);
            let dir = Vec3::new(dz * (rng.next_f32() * 2.0 - 1.0), dz * (rng.next_f32() * 2.0 - 1.0), dz);
            let Some(mut w) = WatertightRay::new(&Ray::with_interval(Vec3::ZERO, dir, 1.0, f32::INFINITY)) else {
                continue;
            };
            if !w.sz.is_normal() {
                continue;
            }
            let base = pow2(&mut rng, -126, 120) * f64::from(scale(&mut rng, -14, 1));
            let spread = (rng.next_u32() % 40) as i32;
            let mut e = Edges::<4> { sheared: [[0.0; 4]; 6], depth: [[0.0; 4]; 3], e: [[0.0; 4]; 3] };
            for lane in 0..4 {
                let near = |rng: &mut Pcg32, spread: i32| {
                    if rng.next_u32().is_multiple_of(16) {
                        any_f32(rng)
                    } else {
                        (base * pow2(rng, -spread, spread + 1) * (rng.next_f32() as f64 * 2.0 - 1.0)) as f32
                    }
                };
                for k in 0..6 {
                    e.sheared[k][lane] = near(&mut rng, spread);
                }
                let zb = pow2(&mut rng, -126, 127);
                for k in 0..3 {
                    e.depth[k][lane] = if rng.next_u32().is_multiple_of(8) {
                        any_f32(&mut rng)
                    } else {
                        (zb * (1.0 + (rng.next_f32() as f64 * 2.0 - 1.0) * pow2(&mut rng, -30, 1))) as f32
                    };
                }
                let sign = if rng.next_u32().is_multiple_of(2) { 1.0 } else { -1.0 };
                let eb = pow2(&mut rng, -100, 127);
                for k in 0..3 {
                    let m = if rng.next_u32().is_multiple_of(8) {
                        any_f32(&mut rng).abs()
                    } else {
                        (eb * pow2(&mut rng, -spread.min(30), 1) * rng.next_f32() as f64) as f32
                    };
                    e.e[k][lane] = sign * m;
                }
            }
            for lane in 0..4 {
                let refused = |w: &mut WatertightRay, bits: u32| {
                    w.t_min = f32::from_bits(bits);
                    w.refuse_behind4(1 << lane, &e) == 0
                };
                let (mut lo, mut hi) = (1u32, f32::MAX.to_bits());
                if !refused(&mut w, hi) {
                    continue;
                }
                if refused(&mut w, lo) {
                    hi = lo;
                }
                while hi - lo > 1 {
                    let mid = lo + (hi - lo) / 2;
                    if refused(&mut w, mid) { hi = mid } else { lo = mid }
                }
                thresholds += 1;
                let det = (e.e[0][lane] + e.e[1][lane] + e.e[2][lane]).abs();
                let over = (f32::MAX / det).to_bits();
                let near_max = [f32::MAX.to_bits(), over, over + 1, over + 2, over + 64];
                for bits in (hi..hi + 4).chain(near_max).filter(|&b| b >= hi && b <= f32::MAX.to_bits()) {
                    if !refused(&mut w, bits) {
                        continue;
                    }
                    assert!(
                        takes_early(&w, &e, lane),
                        "lane refused at t_min {bits:#010x}, not by the scalar test: {:?} sz {}",
                        e.e.map(|x| x[lane]),
                        w.sz
                    );
                    checked += 1;
                }
            }
        }
        assert!(thresholds > 2_500 && checked > 12_000, "the search must find thresholds: {thresholds}, {checked}");
    }

    pub(crate) fn block(tris: &[[Vec3; 3]; 4]) -> Coords4 {
        let mut v: Coords4 = [[[0.0; 4]; 3]; 3];
        for (lane, t) in tris.iter().enumerate() {
            for (j, vertex) in t.iter().enumerate() {
                for k in 0..3 {
                    v[j][k][lane] = vertex[k];
                }
            }
        }
        v
    }

    /// Every lane the refusal drops is one the scalar remainder's early refusal
    /// takes (so the answers cannot change), and nearly all of those on the
    /// triangle the ray leaves from: on rays that cross triangles at and near
    /// t_min, from 2⁻²⁰ to 2²⁰ in scale. The near cases reach the scalar test,
    /// where a bound too small (tried: without its error terms) drops lanes the
    /// scalar test keeps.
    #[test]
    fn a_lane_refused_is_a_lane_the_scalar_test_refuses() {
        let mut rng = Pcg32::new(11, 3);
        let (mut refused, mut early, mut clear, mut near_hits) = (0, 0, 0, 0);
        for _ in 0..100_000 {
            let (ray, tris) = near_t_min(&mut rng);
            let Some(w) = WatertightRay::new(&ray) else { continue };
            if !w.refuses_behind() {
                continue;
            }
            let (kept, edges) = w.edges4(&block(&tris));
            let left = w.refuse_behind4(kept, &edges);
            assert_eq!(left & !kept, 0, "only kept lanes are left");
            for (lane, t) in tris.iter().enumerate() {
                if kept & (1 << lane) == 0 {
                    continue;
                }
                let scalar_early = takes_early(&w, &edges, lane);
                if left & (1 << lane) == 0 {
                    assert!(scalar_early, "lane {lane} refused, but not by the scalar test: {t:?} {w:?}");
                    assert_eq!(w.intersect(t[0], t[1], t[2]), None);
                    refused += 1;
                }
                // The triangles the rays leave from (the plane t in f64 within
                // t_min / 16 of 0) must nearly all be refused here too.
                let [a, b, c] = t.map(|p| p.as_dvec3());
                let n = (b - a).cross(c - a);
                let t_plane = (a - ray.origin.as_dvec3()).dot(n) / ray.dir.as_dvec3().dot(n);
                if scalar_early && t_plane.abs() <= ray.t_min as f64 / 16.0 {
                    early += 1;
                    clear += usize::from(left & (1 << lane) == 0);
                }
                near_hits += usize::from(w.intersect(t[0], t[1], t[2]).is_some_and(|h| h.0 < ray.t_min * 1.01));
            }
        }
        assert!(refused > 20_000 && clear * 100 >= early * 95, "the refusal must fire: {refused}, {clear} of {early}");
        assert!(near_hits > 5_000, "hits just beyond t_min must be tested: {near_hits}");
    }
}
