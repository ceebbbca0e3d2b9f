//! The triangle, with the watertight test of Woop, Benthin & Wald, "Watertight
//! Ray/Triangle Intersection" (JCGT 2013).
//!
//! The ray is mapped to a space where it is the +z axis from the origin (a
//! permutation and a shear, computed once per ray); the triangle's vertices are
//! sheared the same way and the hit is decided by the signs of three 2D edge
//! functions. A shared edge gives both triangles exactly opposite edge functions
//! (the same products subtracted in the other order), so a ray through an edge or a
//! vertex cannot slip between two triangles; edge functions that round to exactly 0
//! are recomputed in f64, where the products are exact.

use super::Shape;
use super::box_clamp::{box_interval, clamp_into};
use crate::numeric::Real;
use crate::{Aabb, Hit, Ray};
use glam::{DVec3, Vec3, Vec4};

/// A ray's axis permutation (kx, ky, kz) in the watertight test: kz the axis of
/// the direction's largest component, kx, ky the others in the order that keeps
/// the winding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Axes {
    Yzx,
    Zyx,
    Zxy,
    Xzy,
    Xyz,
    Yxz,
}

/// `f::<KX, KY, KZ>(args)` with the constant axes of the permutation `axes`
/// (an [`Axes`]): the one place that maps each permutation to its constants.
macro_rules! with_axes {
    ($axes:expr, $($f:ident)::+ ($($arg:expr),* $(,)?)) => {
        match $axes {
            $crate::shape::Axes::Yzx => $($f)::+::<1, 2, 0>($($arg),*),
            $crate::shape::Axes::Zyx => $($f)::+::<2, 1, 0>($($arg),*),
            $crate::shape::Axes::Zxy => $($f)::+::<2, 0, 1>($($arg),*),
            $crate::shape::Axes::Xzy => $($f)::+::<0, 2, 1>($($arg),*),
            $crate::shape::Axes::Xyz => $($f)::+::<0, 1, 2>($($arg),*),
            $crate::shape::Axes::Yxz => $($f)::+::<1, 0, 2>($($arg),*),
        }
    };
}

/// 2⁻¹⁰⁰: below it a product may have underflowed f32 (it then carries up to
/// 2⁻¹⁵⁰ absolute, any relative error), so an edge function's sign says nothing
/// and is formed again in f64 (fuzzed: a sliver 10⁻⁴³ high seen at a grazing
/// angle from 2·10⁻³ beside it was accepted on products of 10⁻⁴⁶ rounded to 0
/// or to the least subnormal).
pub(super) const TINY: f32 = 7.888_609e-31;

/// A ray prepared for the watertight test: the axis permutation and the shear.
#[derive(Clone, Copy, Debug)]
pub struct WatertightRay {
    origin: Vec3,
    dir: Vec3,
    /// 1/dir in f64, for the clamp of t to the triangle's box.
    inv_dir: DVec3,
    kx: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    pub(super) sz: f32,
    /// Interval of the original ray.
    pub t_min: f32,
    /// Interval of the original ray.
    pub t_max: f32,
}

impl WatertightRay {
    /// Prepares `ray`; `None` for an invalid ray ([`Ray::is_valid`]).
    #[inline]
    pub fn new(ray: &Ray) -> Option<WatertightRay> {
        if !ray.is_valid() {
            return None;
        }
        let d = ray.dir;
        let a = d.abs();
        // kz: the dimension where the direction is largest (x only where
        // strictly largest, then y where it exceeds z, else z); kx, ky the next
        // two cyclically, swapped to keep the winding when the ray goes towards
        // −z. As index arithmetic on an array, not branches: for bounce rays both
        // choices are coin tosses, one or two mispredicted branches per ray.
        let x_big = (a.x > a.y) & (a.x > a.z);
        let kz = usize::from(!x_big) * (1 + usize::from(!(a.y > a.z)));
        let (kx, ky) = ((kz + 1) % 3, (kz + 2) % 3);
        let d3 = d.to_array();
        let dz = d3[kz];
        let (kx, ky) = if dz < 0.0 { (ky, kx) } else { (kx, ky) };
        let (dx, dy) = (d3[kx], d3[ky]);
        let sz = 1.0 / dz;
        Some(WatertightRay {
            origin: ray.origin,
            dir: d,
            inv_dir: d.as_dvec3().recip(),
            kx,
            kz,
            sx: dx * sz,
            sy: dy * sz,
            sz,
            t_min: ray.t_min,
            t_max: ray.t_max,
        })
    }

    /// The hit `(t, u, v)` with the triangle (v0, v1, v2) in the open interval, with
    /// barycentrics p = (1−u−v)·v0 + u·v1 + v·v2. Both faces count.
    #[inline(always)]
    pub fn intersect(&self, v0: Vec3, v1: Vec3, v2: Vec3) -> Option<(f32, f32, f32)> {
        // The permutation as constants: indexing a Vec3 by a run-time axis is a
        // `match` per access (twelve per triangle, measured 40% of the test's
        // instructions); one branch on the ray's permutation, the same every
        // triangle of the ray and so predicted, selects a copy with fixed axes.
        with_axes!(self.axes(), WatertightRay::intersect_axes(self, v0, v1, v2))
    }

    /// The ray's axis permutation (kx, ky, kz), for callers that test many
    /// triangles with one ray and pick the copy of
    /// [`intersect_axes`](Self::intersect_axes) once for all of them.
    #[inline(always)]
    pub(crate) fn axes(&self) -> Axes {
        match (self.kz, self.kx) {
            (0, 1) => Axes::Yzx,
            (0, _) => Axes::Zyx,
            (1, 2) => Axes::Zxy,
            (1, _) => Axes::Xzy,
            (_, 0) => Axes::Xyz,
            _ => Axes::Yxz,
        }
    }

    /// The permutation (kx, ky, kz), the origin's coordinates on those axes and
    /// the shear (sx, sy): what a test of many triangles at once needs of the ray.
    /// The axes come as array indices below 3 (`min(2)`: they are, and the
    /// compiler then checks no bounds where they index).
    #[inline(always)]
    pub(crate) fn shear(&self) -> ([usize; 3], [f32; 3], [f32; 2]) {
        let (kx, kz) = (self.kx.min(2), self.kz.min(2));
        let ky = (3usize.wrapping_sub(kx).wrapping_sub(kz)).min(2);
        let o = self.origin.to_array();
        ([kx, ky, kz], [o[kx], o[ky], o[kz]], [self.sx, self.sy])
    }

    /// [`WatertightRay::intersect`] with the axes `KX`, `KY`, `KZ`, which must be
    /// those of [`axes`](Self::axes).
    #[inline(always)]
    pub(crate) fn intersect_axes<const KX: usize, const KY: usize, const KZ: usize>(
        &self,
        v0: Vec3,
        v1: Vec3,
        v2: Vec3,
    ) -> Option<(f32, f32, f32)> {
        let (kx, ky, kz) = (KX, KY, KZ);
        let a = v0 - self.origin;
        let b = v1 - self.origin;
        let c = v2 - self.origin;
        let ax = a[kx] - self.sx * a[kz];
        let ay = a[ky] - self.sy * a[kz];
        let bx = b[kx] - self.sx * b[kz];
        let by = b[ky] - self.sy * b[kz];
        let cx = c[kx] - self.sx * c[kz];
        let cy = c[ky] - self.sy * c[kz];

        let e0 = cx * by - cy * bx; // opposite v0
        let e1 = ax * cy - ay * cx; // opposite v1
        let e2 = bx * ay - by * ax; // opposite v2
        // Bitwise, not short-circuit: one branch instead of up to six, whose
        // outcomes change from triangle to triangle (mispredicted branches per
        // bounce ray on `suzanne` 21.5 → 18.1 in callgrind's model; 3–14% more
        // rays per second though it executes 4% more instructions). Rounding is
        // monotone, so strictly mixed f32 signs are mixed in f64 too: this comes
        // before `decide`'s f64 recomputation of tiny edge functions, as in the
        // four-lane test (`edges4`).
        if ((e0 < 0.0) | (e1 < 0.0) | (e2 < 0.0)) & ((e0 > 0.0) | (e1 > 0.0) | (e2 > 0.0)) {
            return None;
        }
        self.decide::<false>([v0, v1, v2], [a[kz], b[kz], c[kz]], [ax, ay, bx, by, cx, cy], [e0, e1, e2])
    }

    /// The rest of [`WatertightRay::intersect_axes`] from its f32 values: the
    /// vertices `v`, their depths (vᵢ − o)_kz, the sheared (x, y) of each and
    /// the edge functions `e` opposite each, whose signs the caller found not
    /// strictly mixed. Shared with the four-lane test
    /// ([`super::triangle4`]), which forms these values lane by lane the same way.
    ///
    /// `ANY_HIT`: only whether there is a hit is asked (the occlusion query).
    /// Whether the answer is `Some` is then the same, but a hit whose t must lie
    /// inside the ray's interval is answered without forming t, and its values
    /// are not the hit's: t is the f32 entry of the triangle's box, u = v = 0.
    #[inline(always)]
    pub(crate) fn decide<const ANY_HIT: bool>(
        &self,
        v: [Vec3; 3],
        depth: [f32; 3],
        sheared: [f32; 6],
        e: [f32; 3],
    ) -> Option<(f32, f32, f32)> {
        let [v0, v1, v2] = v;
        let [ax, ay, bx, by, cx, cy] = sheared;
        let [mut e0, mut e1, mut e2] = e;
        let mut rescaled = false;
        if (e0.abs() < TINY) | (e1.abs() < TINY) | (e2.abs() < TINY) {
            // f32·f32 is exact in f64 and cannot underflow there: the sign of each
            // edge function is then exact, and a shared edge gets exactly opposite
            // values in both triangles. The signs decide here, in f64: scaled by one
            // power of two to bring the largest into [1, 2) before rounding to f32
            // (so that the ratios (u, v) keep their bits), an edge function 2⁻¹⁵⁰
            // of the largest rounds to 0 (fuzzed: a ray 2·10⁻⁴² beside a vertex,
            // its two edge functions ±9·10⁻³⁵ beside one of 3·10¹⁵, both rounded to
            // 0 and read as a hit on the vertex).
            let f = |p: f32, q: f32, r: f32, s: f32| p as f64 * q as f64 - r as f64 * s as f64;
            let (f0, f1, f2) = (f(cx, by, cy, bx), f(ax, cy, ay, cx), f(bx, ay, by, ax));
            if (f0 < 0.0 || f1 < 0.0 || f2 < 0.0) && (f0 > 0.0 || f1 > 0.0 || f2 > 0.0) {
                return None;
            }
            let scale = f0.abs().max(f1.abs()).max(f2.abs()).pow2_recip();
            (e0, e1, e2) = ((f0 * scale) as f32, (f1 * scale) as f32, (f2 * scale) as f32);
            rescaled = true;
        }
        // The signs are not strictly mixed here: the callers refused those, and
        // f64 signs that are not mixed stay so (or 0) scaled and rounded to f32.
        debug_assert!(!(((e0 < 0.0) | (e1 < 0.0) | (e2 < 0.0)) & ((e0 > 0.0) | (e1 > 0.0) | (e2 > 0.0))));
        let det = e0 + e1 + e2;
        // An overflowed det (coordinates near 1e19 and beyond) has no usable
        // reciprocal: a miss rather than a hit at a meaningless t.
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        // The triangle a bounce or shadow ray leaves from (its origin on it, t ≈ 0
        // below t_min) refused before any f64 work, where the f32 watertight t and
        // a bound of its rounding show the exact t of the plane to be at most
        // t_min ([`plane_t_at_most`]). The same answer as below, unless the f64 t
        // formed there is above t_min by its own rounding: then the exact one's.
        // Not with rescaled edge functions (their f32 bound does not apply), nor
        // with a subnormal 1/d_kz (its rounding is not relative), nor where the
        // depth sum overflowed (found in review: −∞ for a true sum 2·10¹¹ > 0).
        // (The leaves of the wide BVH take this refusal in SIMD lanes first:
        // `behind.rs`.)
        if !rescaled && self.refuses_behind() && self.ends_by_t_min(depth, sheared, [e0, e1, e2], det) {
            return None;
        }
        // The hit's t ends clamped into the ray's slab interval with the triangle's
        // box (`hit_t`): where that interval is not empty and lies outside the
        // ray's, so does t, and the plane t need not be formed (the triangle a
        // bounce or shadow ray leaves from, at t ≈ 0 < t_min; one behind the
        // closest hit so far). The same answer, earlier: rounding to f32 is
        // monotone and t_min, t_max are f32.
        let o = self.origin.as_dvec3();
        let (pa, pb, pc) = (v0.as_dvec3() - o, v1.as_dvec3() - o, v2.as_dvec3() - o);
        let corners = (pa.min(pb).min(pc), pa.max(pb).max(pc));
        let interval = box_interval(corners.0, corners.1, self.inv_dir);
        if interval.0 <= interval.1 && (interval.1 <= self.t_min as f64 || interval.0 >= self.t_max as f64) {
            return None;
        }
        // The final t is that interval's clamp of a t that is not NaN (the plane
        // t has den ≠ 0; the watertight t falls back to a finite f64 one),
        // rounded to f32; rounding is monotone, so t ∈ [f32(enter), f32(leave)].
        // Where that lies inside (t_min, t_max), so does t: a shadow ray's
        // occluder between its two ends needs no plane t (the f64 normal, dot
        // products and division below).
        let inside =
            |(enter, leave): (f64, f64)| enter <= leave && (enter as f32) > self.t_min && (leave as f32) < self.t_max;
        if ANY_HIT && inside(interval) {
            return Some((interval.0 as f32, 0.0, 0.0));
        }
        let inv_det = 1.0 / det;
        let (w, u, v) = if inv_det.is_normal() {
            (e0 * inv_det, e1 * inv_det, e2 * inv_det)
        } else {
            // A subnormal det (a triangle of area ~10⁻⁴⁰ in the sheared frame), whose
            // 1/det overflows, or one beyond 2¹²⁶ (vertices near f32::MAX), whose
            // 1/det is subnormal and keeps few bits (fuzzed: u = 1 + 2⁻²², v = 4·10⁻⁹
            // from 1/det = 3.5·10⁻³⁹): the ratios in f64, where 1/det is normal.
            let det = det as f64;
            ((e0 as f64 / det) as f32, (e1 as f64 / det) as f32, (e2 as f64 / det) as f32)
        };
        let t = self.hit_t(v0, v1, v2, (pa, pb, pc), corners, interval, || {
            // t as the barycentric average of the vertices' depths, not Σ eᵢ·zᵢ / det:
            // that sum underflows (tiny triangles, very long directions) even when t
            // itself is a normal float, and then rounds to a wrong t, even to 0.
            let [az, bz, cz] = depth.map(|d| self.sz * d);
            let t = w * az + u * bz + v * cz;
            if t.is_finite() { t as f64 } else { self.depth_average_f64([v0, v1, v2], [w, u, v]) }
        });
        if !(t > self.t_min && t < self.t_max) {
            return None;
        }
        Some((t, u, v))
    }

    /// [`decide`](Self::decide)'s early refusal, where
    /// [`refuses_behind`](Self::refuses_behind) and the edge functions `e` (sum
    /// `det`, finite and not 0) are not rescaled: whether the f32 estimate of the
    /// plane t is at most t_min and [`plane_t_at_most`] shows the exact one is.
    #[inline(always)]
    pub(super) fn ends_by_t_min(&self, depth: [f32; 3], sheared: [f32; 6], e: [f32; 3], det: f32) -> bool {
        let [ax, ay, bx, by, cx, cy] = sheared;
        let z = depth.map(|d| self.sz * d);
        let ts = e[0] * z[0] + e[1] * z[1] + e[2] * z[2];
        let (ts, dd) = if det < 0.0 { (-ts, -det) } else { (ts, det) };
        // The f32 estimate first: most triangles a ray crosses are beyond t_min.
        ts <= self.t_min * dd
            && ts.is_finite()
            && plane_t_at_most(self.t_min, e, ts, dd, [[ax, bx, cx], [ay, by, cy], z, depth])
    }

    /// The watertight t, Σ baryᵢ·(vᵢ − o)_kz / d_kz, in f64: for depths that
    /// overflowed f32 (a direction of 10⁻²⁰ against vertices near 10¹⁹: ∞ − ∞
    /// gave a NaN t and a false miss of a ray whose t is 10³⁸, found in review);
    /// from the f32 inputs they cannot overflow f64. Out of line: it is rare, and
    /// inlined it cost the hot test 5% more instructions.
    #[cold]
    #[inline(never)]
    fn depth_average_f64(&self, v: [Vec3; 3], bary: [f32; 3]) -> f64 {
        let kz = self.kz;
        let depth = |p: Vec3| (p[kz] as f64 - self.origin[kz] as f64) / self.dir[kz] as f64;
        bary[0] as f64 * depth(v[0]) + bary[1] as f64 * depth(v[1]) + bary[2] as f64 * depth(v[2])
    }

    /// The hit's t from the triangle's plane in f64, t = n·(v − o) / n·d, or
    /// `watertight_t()` where the plane is not determined in f64 (a cap sliver, or
    /// the ray in the plane: see below); either clamped to the triangle's box.
    ///
    /// Why not the barycentric average of the sheared depths: that t carries the
    /// f32 translation to the origin (u·‖vᵢ − o‖ per coordinate) times the depth
    /// slope across the triangle. A needle 7.7·10⁶ long and 50 wide seen from
    /// 7·10⁷ away got a t 10⁵ units off the triangle (fuzz finding
    /// `shapes/crash-c2cdfd1b…`). From the f32 inputs in f64 the differences are
    /// exact or within 2⁻⁵³, nothing over- or underflows, and t's relative error is
    /// a few 2⁻⁵³ over cos θ and over the sine of the triangle's largest angle. The
    /// hit/miss decision stays the watertight edge test's; only t comes from here,
    /// in every accelerator alike (they all call this test), so closest-hit orders
    /// hits by this t everywhere.
    ///
    /// `p` are the vertices relative to the origin in f64, `corners` their box and
    /// `interval` its [`box_interval`] with the ray.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn hit_t(
        &self,
        v0: Vec3,
        v1: Vec3,
        v2: Vec3,
        p: (DVec3, DVec3, DVec3),
        corners: (DVec3, DVec3),
        interval: (f64, f64),
        watertight_t: impl FnOnce() -> f64,
    ) -> f32 {
        let (a, b, c) = (v0.as_dvec3(), v1.as_dvec3(), v2.as_dvec3());
        // n from the two shorter edges, at the vertex opposite the longest one
        // (the largest angle, ≥ 60°): the same exact normal from any vertex, but
        // the edges carry one f64 rounding each (f32 differences are exact unless
        // their exponents are 29+ apart), so n's direction is good to about
        // 2⁻⁵²·‖e₁‖‖e₂‖/‖n‖ = 2⁻⁵²/sin(angle), smallest there. A needle
        // (8·10⁵ long, 10⁻² wide, fuzzed) formed at its tip has 2⁻⁵²·10⁸; a
        // sliver 10⁻²⁸ wide beside a vertex at 7 (fuzzed) formed at the far
        // vertex had no normal left at all.
        let (ab, bc, ca) = (b - a, c - b, a - c);
        let (lab, lbc, lca) = (ab.length_squared(), bc.length_squared(), ca.length_squared());
        let (e1, e2, l1l2) = if lab >= lbc && lab >= lca {
            (ca, -bc, lca * lbc)
        } else if lbc >= lca {
            (ab, -ca, lab * lca)
        } else {
            (bc, -ab, lbc * lab)
        };
        let n = e1.cross(e2);
        // t is then good to about n's error over cos θ = |n·d|/‖n‖‖d‖: together
        // 2⁻⁵²·‖e₁‖‖e₂‖‖d‖/|n·d| = 2⁻⁵²/(sin·cos). Where that exceeds 2⁻²⁰ (16
        // f32 ulps) the plane is not determined in f64: a ray in the triangle's
        // plane (fuzzed: the plane t was 10¹⁹ for a ray along an edge) or a cap
        // sliver (its largest angle within 2⁻³² of 180°, a segment to f64). The
        // watertight t, a barycentric average of the vertices' depths, stays there.
        // Elsewhere the plane t is the better of the two, also for grazing rays,
        // where both lose accuracy as 1/cos θ, the f64 one from 2²⁹ times smaller
        // roundings. Squared lengths of f32 data cannot overflow or underflow f64.
        let d = self.dir.as_dvec3();
        let den = n.dot(d);
        let (pa, pb, pc) = p;
        let t = if den * den < l1l2 * d.length_squared() * (1.0 / 18_446_744_073_709_551_616.0) {
            watertight_t()
        } else {
            // The plane's offset from the vertex nearest the origin: n·(v − o) is the
            // same for every vertex, but its rounding grows with ‖v − o‖ (fuzzed: a
            // ray from a vertex, t_min > 0, got t = 91 of rounding noise from the far
            // vertex, where the true t is 0).
            let (da, db, dc) = (pa.length_squared(), pb.length_squared(), pc.length_squared());
            let near = if da <= db && da <= dc {
                pa
            } else if db <= dc {
                pb
            } else {
                pc
            };
            n.dot(near) / den
        };
        // Every point of the triangle lies in its box: a t beyond the ray's slab
        // interval is one the edge test accepted within its rounding, or a grazing
        // ray's (fuzzed: a ray 10⁻⁸ off an edge's line, its plane t 10¹⁹, twice the
        // vertices' depths; a triangle seen from 10⁴ sizes away, its plane point 22
        // tolerances beside the box; a sliver of aspect 10¹², whose plane f64 does
        // not determine, its watertight t 50% off).
        clamp_into(interval, corners.0, corners.1, self.inv_dir, t) as f32
    }
}

/// Whether the exact t where the ray meets the triangle's plane is at most
/// `t_min` (> 0), from the f32 values of the watertight test: the edge functions
/// `e` (of one sign, as the test accepted them), their sum `det` and the depth
/// sum `ts` = Σ eᵢ·zᵢ, both negated where det < 0, and `v` = the sheared x, y,
/// scaled depth z and unscaled depth (v − o)_kz of the three vertices.
///
/// In the sheared frame the ray is the z axis and t* = Σ e*ᵢ·z*ᵢ / Σ e*ᵢ
/// exactly (barycentric coordinates of the origin's projection). The rounding of
/// each f32 value, with u = 2⁻²⁴, γₙ = nu/(1 − nu) (Higham) and |sx|, |sy| ≤ 1
/// (kz is the direction's largest axis): the translation and shear put at most
/// δx = γ₆·(max|x| + 2·max|z_u|) on a sheared x (δy likewise), the depth scale
/// δz = γ₄·max|z|; then δe = 2·(γ₂·X·Y + X·δy + Y·δx + δx·δy) on an edge
/// function, 3·(γ₃·E·Z + E·δz + Z·δe + δe·δz) on ts and 3·(γ₂·E + δe) on det
/// (X, Y, Z, E the largest magnitudes; pbrt-v4's conservative triangle t,
/// §6.8.7, adds these terms the same way). A product that underflows is off
/// by up to 2⁻¹⁵⁰ absolute, not relative: that is added where a product
/// enters (the shear's, the depth scale's, the edge functions' and the depth
/// sum's; f32 sums that underflow are exact). Found in review: a triangle
/// 10⁻¹⁴ wide seen along a direction of length 10⁶ had every eᵢ·zᵢ round to 0
/// and was refused at t_min = 10⁻²¹ below its t = 10⁻²⁰. The caller excludes a
/// non-finite ts and a subnormal 1/d_kz. Both bounds are doubled for the
/// neglected second-order terms, and formed in f64, where they neither
/// overflow nor underflow and round far below the margin. Then, where det
/// exceeds its bound, t* ≤ (ts + δts) / (det − δdet) ≤ t_min.
#[inline(always)]
fn plane_t_at_most(t_min: f32, e: [f32; 3], ts: f32, det: f32, v: [[f32; 3]; 4]) -> bool {
    /// Half the least f32 subnormal: the absolute error of an underflowed product.
    const UNDER: f64 = 7.006_492_321_624_085e-46;
    // The four rows' largest magnitudes in the lanes of one vector (15–18 fewer
    // instructions per bunny bounce or shadow ray than twelve scalar abs/max,
    // measured on the whole query). Lane maxima equal
    // the scalar ones: no value here is NaN (the caller's det and ts are
    // finite, and a NaN or infinite sheared coordinate or depth would have
    // made one of them NaN or infinite).
    let column = |j: usize| Vec4::new(v[0][j], v[1][j], v[2][j], v[3][j]).abs();
    let [x, y, z, zu] = column(0).max(column(1)).max(column(2)).to_array().map(f64::from);
    let em = e[0].abs().max(e[1].abs()).max(e[2].abs()) as f64;
    let g = |n: i32| crate::numeric::gamma(n) as f64;
    let dx = g(6) * (x + 2.0 * zu) + UNDER;
    let dy = g(6) * (y + 2.0 * zu) + UNDER;
    let de = 2.0 * (g(2) * x * y + x * dy + y * dx + dx * dy + UNDER);
    let dz = g(4) * z + UNDER;
    let dts = 6.0 * (g(3) * em * z + em * dz + z * de + de * dz + UNDER);
    let ddet = 6.0 * (g(2) * em + de);
    let det = det as f64;
    det > ddet && ts as f64 + dts <= t_min as f64 * (det - ddet) * (1.0 - 1e-12)
}

/// The unit normal (v1−v0)×(v2−v0), computed again in f64 when the f32 cross product
/// vanishes, overflows or has a subnormal squared length (needles, huge or tiny
/// coordinates: a subnormal length² has too few bits to normalise by), and the unit
/// `−ray_dir` if even that is zero (a triangle with no area that the edge test still
/// reported).
#[inline]
pub(crate) fn triangle_normal(v0: Vec3, v1: Vec3, v2: Vec3, ray_dir: Vec3) -> Vec3 {
    let n = (v1 - v0).cross(v2 - v0);
    if n.length_squared() >= f32::MIN_POSITIVE
        && let Some(n) = n.try_normalize()
    {
        return n;
    }
    let (a, b, c) = (v0.as_dvec3(), v1.as_dvec3(), v2.as_dvec3());
    let n: DVec3 = (b - a).cross(c - a);
    n.try_normalize().map(|n| n.as_vec3()).unwrap_or_else(|| (-ray_dir.as_dvec3()).normalize_or(DVec3::Z).as_vec3())
}

/// A single triangle (both faces hit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// Vertices; the normal follows their winding.
    pub v: [Vec3; 3],
}

impl Triangle {
    /// The triangle with vertices `a`, `b`, `c`.
    ///
    /// ```
    /// use lancer::{Ray, Shape, Triangle, glam::Vec3};
    /// let tri = Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y);
    /// let hit = tri.intersect(&Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z)).unwrap();
    /// assert_eq!((hit.t, hit.u, hit.v), (1.0, 0.25, 0.25));
    /// assert_eq!(hit.normal, Vec3::Z);
    /// ```
    pub fn new(a: Vec3, b: Vec3, c: Vec3) -> Triangle {
        Triangle { v: [a, b, c] }
    }
}

/// [`Shape::spawn_error`] of a triangle: p's f64 distance to its plane, plus
/// the watertight test's band for a ray from p, γ(16)·max|vᵢ − p| (the
/// translated, sheared vertices carry a few roundings of their size) and
/// γ(2)·|p| (the translation itself).
pub(crate) fn triangle_spawn_error(v: [Vec3; 3], p: Vec3) -> Option<f32> {
    let [a, b, c] = v.map(|x| x.as_dvec3());
    let q = p.as_dvec3();
    let n = (b - a).cross(c - a);
    let len = n.length();
    if !(len > 0.0) || !len.is_finite() {
        return None;
    }
    let dist = ((q - a).dot(n) / len).abs();
    let reach = (a - q).length().max((b - q).length()).max((c - q).length());
    let band = crate::numeric::gamma(16) as f64 * reach + crate::numeric::gamma(2) as f64 * q.abs().max_element();
    super::bound_f32(dist + band)
}

impl Shape for Triangle {
    fn spawn_error(&self, p: Vec3, _hit: &Hit) -> Option<f32> {
        triangle_spawn_error(self.v, p)
    }

    fn bounds(&self) -> Aabb {
        Aabb::from_points(self.v)
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let [a, b, c] = self.v;
        let (t, u, v) = WatertightRay::new(ray)?.intersect(a, b, c)?;
        let normal = triangle_normal(a, b, c, ray.dir);
        Some(Hit { t, prim: 0, u, v, normal })
    }
}
