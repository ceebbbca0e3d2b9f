//! Four triangles against one watertight ray at once: the translation, shear and
//! edge functions of [`WatertightRay::intersect`] in four SIMD lanes (glam's
//! `Vec4`: SSE2 on x86-64, NEON on aarch64, else scalar), so that a leaf's
//! misses are told apart by one mask instead of one unpredictable branch per
//! triangle — Embree's
//! `Triangle4` leaves (Wald et al. 2014) with Woop et al.'s watertight test.
//!
//! Lane for lane these are the scalar test's operations on the same f32 values
//! (IEEE-754 rounds each the same in a lane as alone; Rust does not contract
//! to FMA), so a lane the mask leaves out is one the scalar test rejects by its
//! signs, and a lane kept is decided by the scalar test's own remainder
//! ([`WatertightRay::decide`]) from these values: the answers are the scalar
//! test's, bit for bit.

use super::WatertightRay;
use glam::{Vec3, Vec4};

/// Four triangles by coordinate: `v[vertex][axis][lane]`.
pub(crate) type Coords4 = [[[f32; 4]; 3]; 3];

/// The f32 values of the watertight test for `N` triangles (four, or eight:
/// two blocks in AVX lanes, see `triangle8.rs`), by lane.
pub(crate) struct Edges<const N: usize> {
    /// Sheared x, y of the vertices: ax, ay, bx, by, cx, cy.
    pub(super) sheared: [[f32; N]; 6],
    /// The vertices' depths (vᵢ − o)_kz.
    pub(super) depth: [[f32; N]; 3],
    /// Edge functions opposite each vertex.
    pub(super) e: [[f32; N]; 3],
}

/// [`Edges`] of one block.
pub(crate) type Edges4 = Edges<4>;

impl WatertightRay {
    /// The edge functions of the four triangles `v`, and the mask of the lanes
    /// the scalar test would not reject by their signs: all three of one sign,
    /// or zero. The axes index the block's rows at run time (plain loads; no
    /// copy per permutation is needed, nor a dispatch on it per leaf).
    #[inline(always)]
    pub(crate) fn edges4(&self, v: &Coords4) -> (u32, Edges4) {
        let ([kx, ky, kz], o, [sx, sy]) = self.shear();
        let (sx, sy) = (Vec4::splat(sx), Vec4::splat(sy));
        let rel = |j: usize, k: usize, o: f32| Vec4::from_array(v[j][k]) - Vec4::splat(o);
        let vertex = |j: usize| {
            let (x, y, z) = (rel(j, kx, o[0]), rel(j, ky, o[1]), rel(j, kz, o[2]));
            (x - sx * z, y - sy * z, z)
        };
        let (ax, ay, az) = vertex(0);
        let (bx, by, bz) = vertex(1);
        let (cx, cy, cz) = vertex(2);
        let e0 = cx * by - cy * bx;
        let e1 = ax * cy - ay * cx;
        let e2 = bx * ay - by * ax;
        // Rounding is monotone, so an f32 edge function has its exact sign (of
        // the f32 sheared values) or is 0: strictly mixed f32 signs are mixed
        // signs in the scalar test's f64 recomputation too, and it rejects them
        // either way (the lanes below its f64 threshold need no exception).
        let zero = Vec4::ZERO;
        let neg = e0.cmplt(zero) | e1.cmplt(zero) | e2.cmplt(zero);
        let pos = e0.cmpgt(zero) | e1.cmpgt(zero) | e2.cmpgt(zero);
        let mask = (!(neg & pos)).bitmask();
        let edges = Edges4 {
            sheared: [ax, ay, bx, by, cx, cy].map(<[f32; 4]>::from),
            depth: [az, bz, cz].map(<[f32; 4]>::from),
            e: [e0, e1, e2].map(<[f32; 4]>::from),
        };
        (mask, edges)
    }

    /// The scalar test's answer for `lane` of [`edges4`](Self::edges4) (or of
    /// `edges8`, `v` then the block of that lane, lane `lane % 4` in it;
    /// `ANY_HIT`: see [`decide`](Self::decide)).
    #[inline(always)]
    pub(crate) fn decide_lane<const ANY_HIT: bool, const N: usize>(
        &self,
        v: &Coords4,
        edges: &Edges<N>,
        lane: usize,
    ) -> Option<(f32, f32, f32)> {
        let vl = lane % 4;
        let vertex = |j: usize| Vec3::new(v[j][0][vl], v[j][1][vl], v[j][2][vl]);
        self.decide::<ANY_HIT>(
            [vertex(0), vertex(1), vertex(2)],
            edges.depth.map(|d| d[lane]),
            edges.sheared.map(|s| s[lane]),
            edges.e.map(|e| e[lane]),
        )
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::Coords4;
    use crate::Ray;
    use crate::render::Pcg32;
    use crate::shape::WatertightRay;
    use glam::Vec3;

    /// A coordinate: mostly moderate, sometimes 0, tiny, huge or a shared value.
    pub(in crate::shape) fn coord(rng: &mut Pcg32) -> f32 {
        let x = rng.next_f32() * 4.0 - 2.0;
        match rng.next_u32() % 16 {
            0 => 0.0,
            1 => x * 1e-38,
            2 => x * 1e30,
            3 => 1.0,
            4 => x * 1e-20,
            _ => x,
        }
    }

    fn four_lanes<const ANY_HIT: bool>(w: &WatertightRay, v: &Coords4) -> [Option<(u32, u32, u32)>; 4] {
        let (mask, edges) = w.edges4(v);
        core::array::from_fn(|lane| {
            if mask & (1 << lane) == 0 {
                return None;
            }
            w.decide_lane::<ANY_HIT, 4>(v, &edges, lane).map(|(t, u, v)| (t.to_bits(), u.to_bits(), v.to_bits()))
        })
    }

    /// The four-lane test answers as the scalar test, bit for bit, lane by lane:
    /// over random triangles (shared vertices, degenerate, tiny and huge) and rays
    /// aimed at their vertices, edges and insides, and random t intervals. A
    /// mask that dropped a hit lane, or lane values formed differently, fails.
    #[test]
    fn the_four_lane_test_is_the_scalar_test() {
        let mut rng = Pcg32::new(4, 7);
        let (mut hits, mut masked) = (0, 0);
        for _ in 0..100_000 {
            // Half the cases scaled by 2⁻⁶⁵..2⁻⁸⁰ (exactly), where the f32 products
            // underflow and the scalar test decides the signs again in f64.
            let scale =
                if rng.next_u32().is_multiple_of(2) { 1.0 } else { (-65.0 - (rng.next_u32() % 16) as f32).exp2() };
            let p: [Vec3; 6] =
                core::array::from_fn(|_| Vec3::new(coord(&mut rng), coord(&mut rng), coord(&mut rng)) * scale);
            let tris: [[Vec3; 3]; 4] =
                core::array::from_fn(|_| core::array::from_fn(|_| p[(rng.next_u32() % 6) as usize]));
            let mut v: Coords4 = [[[0.0; 4]; 3]; 3];
            for (lane, t) in tris.iter().enumerate() {
                for (j, vertex) in t.iter().enumerate() {
                    for k in 0..3 {
                        v[j][k][lane] = vertex[k];
                    }
                }
            }
            let target = tris[0][0].lerp(tris[0][1], rng.next_f32() * 1.2 - 0.1);
            let target = target.lerp(tris[0][2], if rng.next_u32().is_multiple_of(2) { 0.0 } else { rng.next_f32() });
            let o = Vec3::new(coord(&mut rng), coord(&mut rng), coord(&mut rng)) * scale;
            let t_min = if rng.next_u32().is_multiple_of(2) { 0.0 } else { rng.next_f32() * 1e-3 };
            // The target is at t = 1: a finite t_max sometimes cuts the hits off,
            // near them, for the occlusion query's interval shortcut.
            let t_max = if rng.next_u32().is_multiple_of(2) { f32::INFINITY } else { 0.5 + rng.next_f32() };
            let Some(w) = WatertightRay::new(&Ray::with_interval(o, target - o, t_min, t_max)) else {
                continue;
            };
            let got = four_lanes::<false>(&w, &v);
            let any = four_lanes::<true>(&w, &v);
            for (lane, t) in tris.iter().enumerate() {
                let want = w.intersect(t[0], t[1], t[2]).map(|(t, u, v)| (t.to_bits(), u.to_bits(), v.to_bits()));
                assert_eq!(got[lane], want, "lane {lane}: {t:?} {w:?}");
                assert_eq!(any[lane].is_some(), want.is_some(), "any hit, lane {lane}: {t:?} {w:?}");
                hits += usize::from(want.is_some());
            }
            masked += w.edges4(&v).0.count_zeros() as usize - 28;
        }
        assert!(hits > 30_000 && masked > 50_000, "the cases must hit and be masked: {hits} hits, {masked} masked");
    }
}
