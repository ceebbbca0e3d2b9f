//! Eight triangles against one watertight ray at once: [`edges4`]'s
//! translation, shear and edge functions on two blocks of four in the eight
//! AVX lanes, operation for operation, so each lane's values are the four-lane
//! test's (and so the scalar test's) bit for bit. A leaf of five to eight
//! triangles is then one pass, as a leaf of four is with SSE.
//!
//! [`edges4`]: WatertightRay::edges4

use super::WatertightRay;
use super::behind::Lanes;
use super::triangle4::{Coords4, Edges};
use core::arch::x86_64::*;
use core::ops::{Add, Mul, Sub};

/// Eight AVX lanes for [`WatertightRay::refuse_behind`]. Made only in
/// [`WatertightRay::refuse_behind8`], which runs only where the CPU has AVX;
/// its operations are inlined there (each `#[inline(always)]` into that AVX
/// function), so the intrinsics below run only there.
#[derive(Clone, Copy)]
struct F8(__m256);

macro_rules! avx {
    ($e:expr) => {
        // SAFETY: an `F8` exists only inside `refuse_behind8`, on a CPU with AVX
        // (see `F8`).
        F8(unsafe { $e })
    };
}

impl Add for F8 {
    type Output = F8;
    #[inline(always)]
    fn add(self, o: F8) -> F8 {
        avx!(_mm256_add_ps(self.0, o.0))
    }
}

impl Sub for F8 {
    type Output = F8;
    #[inline(always)]
    fn sub(self, o: F8) -> F8 {
        avx!(_mm256_sub_ps(self.0, o.0))
    }
}

impl Mul for F8 {
    type Output = F8;
    #[inline(always)]
    fn mul(self, o: F8) -> F8 {
        avx!(_mm256_mul_ps(self.0, o.0))
    }
}

impl Lanes<8> for F8 {
    #[inline(always)]
    fn load(row: &[f32; 8]) -> F8 {
        avx!(_mm256_loadu_ps(row.as_ptr()))
    }
    #[inline(always)]
    fn splat(x: f32) -> F8 {
        avx!(_mm256_set1_ps(x))
    }
    #[inline(always)]
    fn abs(self) -> F8 {
        avx!(_mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0))
    }
    #[inline(always)]
    fn max(self, o: F8) -> F8 {
        avx!(_mm256_max_ps(self.0, o.0))
    }
    #[inline(always)]
    fn min(self, o: F8) -> F8 {
        avx!(_mm256_min_ps(self.0, o.0))
    }
    #[inline(always)]
    fn negate_where_negative(self, sign: F8) -> F8 {
        let neg = _mm256_cmp_ps::<_CMP_LT_OQ>;
        avx!(_mm256_xor_ps(self.0, _mm256_and_ps(neg(sign.0, _mm256_setzero_ps()), _mm256_set1_ps(-0.0))))
    }
    #[inline(always)]
    fn lt(self, o: F8) -> u32 {
        // SAFETY: as in `avx!`.
        unsafe { _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(self.0, o.0)) as u32 }
    }
    #[inline(always)]
    fn le(self, o: F8) -> u32 {
        // SAFETY: as in `avx!`.
        unsafe { _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(self.0, o.0)) as u32 }
    }
}

impl WatertightRay {
    /// The edge functions of the triangles of the blocks `lo` (lanes 0–3) and
    /// `hi` (lanes 4–7), and the mask of the lanes the scalar test would not
    /// reject by their signs, as [`edges4`](Self::edges4) forms them.
    #[target_feature(enable = "avx")]
    #[inline]
    pub(crate) fn edges8(&self, lo: &Coords4, hi: &Coords4) -> (u32, Edges<8>) {
        let ([kx, ky, kz], o, [sx, sy]) = self.shear();
        let (sx, sy) = (_mm256_set1_ps(sx), _mm256_set1_ps(sy));
        let row = |b: &[f32; 4]| {
            // SAFETY: a `[f32; 4]` is 16 readable bytes (an unaligned load).
            unsafe { _mm_loadu_ps(b.as_ptr()) }
        };
        let rel = |j: usize, k: usize, o: f32| {
            _mm256_sub_ps(_mm256_set_m128(row(&hi[j][k]), row(&lo[j][k])), _mm256_set1_ps(o))
        };
        let vertex = |j: usize| {
            let (x, y, z) = (rel(j, kx, o[0]), rel(j, ky, o[1]), rel(j, kz, o[2]));
            (_mm256_sub_ps(x, _mm256_mul_ps(sx, z)), _mm256_sub_ps(y, _mm256_mul_ps(sy, z)), z)
        };
        let (ax, ay, az) = vertex(0);
        let (bx, by, bz) = vertex(1);
        let (cx, cy, cz) = vertex(2);
        let cross =
            |p: __m256, q: __m256, r: __m256, s: __m256| _mm256_sub_ps(_mm256_mul_ps(p, q), _mm256_mul_ps(r, s));
        let e0 = cross(cx, by, cy, bx);
        let e1 = cross(ax, cy, ay, cx);
        let e2 = cross(bx, ay, by, ax);
        let zero = _mm256_setzero_ps();
        let lt = |e: __m256| _mm256_cmp_ps::<_CMP_LT_OQ>(e, zero);
        let gt = |e: __m256| _mm256_cmp_ps::<_CMP_GT_OQ>(e, zero);
        let neg = _mm256_or_ps(_mm256_or_ps(lt(e0), lt(e1)), lt(e2));
        let pos = _mm256_or_ps(_mm256_or_ps(gt(e0), gt(e1)), gt(e2));
        let mask = !(_mm256_movemask_ps(_mm256_and_ps(neg, pos)) as u32) & 0xff;
        // SAFETY: __m256 and [f32; 8] have the same size, and any bits are valid.
        let lanes = |v: __m256| unsafe { core::mem::transmute::<__m256, [f32; 8]>(v) };
        let edges = Edges {
            sheared: [ax, ay, bx, by, cx, cy].map(lanes),
            depth: [az, bz, cz].map(lanes),
            e: [e0, e1, e2].map(lanes),
        };
        (mask, edges)
    }

    /// [`refuse_behind`](Self::refuse_behind) on the eight lanes of
    /// [`edges8`](Self::edges8).
    #[target_feature(enable = "avx")]
    #[inline]
    pub(crate) fn refuse_behind8(&self, kept: u32, e: &Edges<8>) -> u32 {
        self.refuse_behind::<8, F8>(kept, e)
    }
}

#[cfg(test)]
mod tests {
    use super::super::triangle4::tests::coord;
    use super::super::triangle4::{Coords4, Edges};
    use crate::Ray;
    use crate::render::Pcg32;
    use crate::shape::WatertightRay;
    use glam::Vec3;

    /// Every value of `lane`, as bits.
    fn lane_bits<const N: usize>(e: &Edges<N>, lane: usize) -> [u32; 12] {
        let mut out = [0; 12];
        for (o, rows) in out.iter_mut().zip(e.sheared.iter().chain(&e.depth).chain(&e.e)) {
            *o = rows[lane].to_bits();
        }
        out
    }

    /// The eight-lane test of two blocks gives, lane for lane, the four-lane
    /// test's mask and values of each block, bit for bit (so the scalar test's
    /// answers, which `the_four_lane_test_is_the_scalar_test` checks): a block
    /// swapped into the wrong half, or a lane formed differently, fails.
    #[test]
    fn the_eight_lane_test_is_two_four_lane_tests() {
        if !std::is_x86_feature_detected!("avx") {
            return;
        }
        let mut rng = Pcg32::new(8, 3);
        let mut kept = 0;
        for _ in 0..50_000 {
            let p: [Vec3; 5] = core::array::from_fn(|_| Vec3::new(coord(&mut rng), coord(&mut rng), coord(&mut rng)));
            let block = |rng: &mut Pcg32| -> Coords4 {
                let mut v = [[[0.0; 4]; 3]; 3];
                for lane in 0..4 {
                    for row in &mut v {
                        let q = p[(rng.next_u32() % 5) as usize];
                        for k in 0..3 {
                            row[k][lane] = q[k];
                        }
                    }
                }
                v
            };
            let (lo, hi) = (block(&mut rng), block(&mut rng));
            let o = Vec3::new(coord(&mut rng), coord(&mut rng), coord(&mut rng));
            let target = p[0].lerp(p[1], rng.next_f32()).lerp(p[2], rng.next_f32() * 0.5);
            let Some(w) = WatertightRay::new(&Ray::new(o, target - o)) else { continue };
            // SAFETY: AVX was detected above.
            let (mask8, e8) = unsafe { w.edges8(&lo, &hi) };
            for (half, v) in [lo, hi].iter().enumerate() {
                let (mask4, e4) = w.edges4(v);
                assert_eq!((mask8 >> (4 * half)) & 0xf, mask4, "mask of block {half}: {v:?} {w:?}");
                for lane in 0..4 {
                    assert_eq!(lane_bits(&e8, 4 * half + lane), lane_bits(&e4, lane), "lane {lane} of block {half}");
                }
            }
            kept += mask8.count_ones();
        }
        assert!(kept > 20_000, "the cases must keep lanes: {kept}");
    }

    /// The eight-lane refusal of two blocks is the four-lane refusal of each,
    /// lane for lane (the same operations on the same values), on rays that
    /// cross the triangles at and near t_min (`behind.rs`'s cases): a lane of
    /// the wrong half, or an operation of the AVX lanes unlike `Vec4`'s, fails.
    #[test]
    fn the_eight_lane_refusal_is_two_four_lane_refusals() {
        use super::super::behind::tests::{block, near_t_min};
        if !std::is_x86_feature_detected!("avx") {
            return;
        }
        let mut rng = Pcg32::new(8, 5);
        let mut refused = 0;
        for _ in 0..50_000 {
            let (ray, lo) = near_t_min(&mut rng);
            let (_, hi) = near_t_min(&mut rng);
            let Some(w) = WatertightRay::new(&ray) else { continue };
            if !w.refuses_behind() {
                continue;
            }
            let (lo, hi) = (block(&lo), block(&hi));
            // SAFETY: AVX was detected above.
            let (mask8, e8) = unsafe { w.edges8(&lo, &hi) };
            let left8 = unsafe { w.refuse_behind8(mask8, &e8) };
            let ((mask_lo, e_lo), (mask_hi, e_hi)) = (w.edges4(&lo), w.edges4(&hi));
            let left4 = w.refuse_behind4(mask_lo, &e_lo) | w.refuse_behind4(mask_hi, &e_hi) << 4;
            assert_eq!(left8, left4, "{w:?}");
            refused += (mask8 & !left8).count_ones();
        }
        assert!(refused > 20_000, "the cases must be refused: {refused}");
    }
}
