//! The hit parameter moved into the shape's box: the last step of a shape whose t
//! can stray from its surface by rounding.
//!
//! Every point of a shape lies in its box, so the exact t of a hit lies in the
//! interval where the ray crosses the box's three slabs. Clamping a computed t to
//! that interval (a convex set holding the exact value) never moves it farther from
//! the exact one, and it bounds the error of a grazing ray, whose t error is the
//! shape's own over cos θ: a triangle seen from 10⁴ of its sizes away at a grazing
//! angle had its plane point 22 tolerances beside its box (fuzz finding
//! `shapes/crash-a9bf656a…`), a polygon not planar to f32 had its fitted plane
//! leave the vertices' box. The shape's own test still decides hit or miss.

use glam::DVec3;

/// `t` clamped to the slab interval of the ray `o + t·d` with the box `[lo, hi]`,
/// both corners given relative to the origin (`lo − o`, `hi − o`, in f64), and
/// the direction by its reciprocal `inv_d = 1/d` (formed once per ray; axes
/// where `d` is 0, `inv_d` infinite, constrain nothing: t cannot move the point
/// along them). Multiplying by a constant is monotone, so each slab's two
/// quotients keep the corners' order; the interval holds the exact t up to f64
/// rounding, far below the f32 result's.
///
/// Where the slabs' intervals do not overlap (the shape's test accepted a ray
/// that passes beside the box, within that test's rounding), the t where the
/// ray is nearest the box in the max norm ([`nearest_beside`]). Such a hit is
/// kept, not refused: the f32 edge test of a triangle seen from R away accepts
/// rays up to about u·R²/L beside an edge of length L, and a ray that exactly
/// crosses the next triangle near the shared edge may be given to this one;
/// refusing it beside its box opened gaps (the watertightness tests leaked with
/// a refusal at f64 precision).
#[inline(always)]
pub(crate) fn clamp_t_to_box(lo: DVec3, hi: DVec3, inv_d: DVec3, t: f64) -> f64 {
    clamp_into(box_interval(lo, hi, inv_d), lo, hi, inv_d, t)
}

/// The slab interval `(enter, leave)` of [`clamp_t_to_box`] (empty, enter > leave,
/// where the ray passes beside the box): a caller may read it first to refuse a
/// hit whose t, clamped into it, must fall outside the ray's interval.
#[inline(always)]
pub(crate) fn box_interval(lo: DVec3, hi: DVec3, inv_d: DVec3) -> (f64, f64) {
    // The three axes written out: a loop over k indexed the vectors by a run-time
    // axis, a `match` per access (measured 30 instructions per triangle hit).
    let slab = |lo: f64, hi: f64, ik: f64| {
        if ik.is_infinite() { (f64::NEG_INFINITY, f64::INFINITY) } else { slab_interval(lo, hi, ik) }
    };
    let (x0, x1) = slab(lo.x, hi.x, inv_d.x);
    let (y0, y1) = slab(lo.y, hi.y, inv_d.y);
    let (z0, z1) = slab(lo.z, hi.z, inv_d.z);
    (f64::NEG_INFINITY.max(x0).max(y0).max(z0), f64::INFINITY.min(x1).min(y1).min(z1))
}

/// The interval of t where the ray is in one slab `[lo, hi]` (relative to the
/// origin) of an axis with the finite reciprocal direction `ik`: multiplying by
/// a constant is monotone, so the sign of `ik` orders the two ends.
#[inline(always)]
fn slab_interval(lo: f64, hi: f64, ik: f64) -> (f64, f64) {
    if ik > 0.0 { (lo * ik, hi * ik) } else { (hi * ik, lo * ik) }
}

/// `t` clamped into `interval` (from [`box_interval`] of the same box and ray),
/// or the nearest point beside the box where the interval is empty.
#[inline(always)]
pub(crate) fn clamp_into(interval: (f64, f64), lo: DVec3, hi: DVec3, inv_d: DVec3, t: f64) -> f64 {
    let (enter, leave) = interval;
    if enter <= leave { t.clamp(enter, leave) } else { nearest_beside(lo, hi, inv_d) }
}

/// The t minimising the max-norm distance of `o + t·d` from the box, for a ray
/// that misses it: f(t) = maxₖ |dₖ|·dist(t, [t0ₖ, t1ₖ]) is convex and piecewise
/// linear, so its minimum lies where a falling piece |dᵢ|·(t0ᵢ − t) meets a
/// rising one |dⱼ|·(t − t1ⱼ), at t = (|dᵢ|·t0ᵢ + |dⱼ|·t1ⱼ) / (|dᵢ| + |dⱼ|);
/// the best of those nine. Taking only the last slab entered and the first left
/// is not enough: a third axis whose slab the ray enters almost as late, at a
/// very different slope, can be left 10²⁸ beside (fuzzed: a polygon 0.03 wide, a
/// ray from 4·10²⁸ away with slopes 10⁻¹⁶, 10⁻¹⁰ and 0.04).
#[cold]
#[inline(never)]
fn nearest_beside(lo: DVec3, hi: DVec3, inv_d: DVec3) -> f64 {
    // Per axis: the slab's interval and |inv_d| = 1/|d| (the pieces' slopes
    // divided through: |dᵢ|·x = x/|inv_i|).
    let mut slabs = [(0.0, 0.0, 0.0); 3];
    let mut n = 0;
    for k in 0..3 {
        let ik = inv_d[k];
        if !ik.is_infinite() {
            let (t0, t1) = slab_interval(lo[k], hi[k], ik);
            slabs[n] = (t0, t1, ik.abs());
            n += 1;
        }
    }
    let slabs = &slabs[..n];
    let distance = |t: f64| slabs.iter().fold(0.0f64, |m, &(t0, t1, w)| m.max((t0 - t).max(t - t1).max(0.0) / w));
    let mut best = (f64::INFINITY, 0.0);
    for &(t0, _, wi) in slabs.iter().filter(|s| s.0.is_finite()) {
        for &(_, t1, wj) in slabs.iter().filter(|s| s.1.is_finite()) {
            // (|dᵢ|·t0 + |dⱼ|·t1) / (|dᵢ| + |dⱼ|), multiplied through by |inv_i|·|inv_j|.
            let t = (t0 * wj + t1 * wi) / (wi + wj);
            let f = distance(t);
            if f < best.0 {
                best = (f, t);
            }
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::{clamp_t_to_box, nearest_beside};
    use glam::DVec3;

    #[test]
    fn a_t_inside_the_box_is_kept_and_one_beyond_it_is_moved_to_its_face() {
        let (lo, hi) = (DVec3::new(1.0, -1.0, -1.0), DVec3::new(3.0, 1.0, 1.0));
        let d = DVec3::new(2.0, 0.0, 0.0);
        assert_eq!(clamp_t_to_box(lo, hi, d.recip(), 1.0), 1.0);
        assert_eq!(clamp_t_to_box(lo, hi, d.recip(), 7.0), 1.5);
        assert_eq!(clamp_t_to_box(lo, hi, d.recip(), -7.0), 0.5);
        // Going the other way, the same box is behind the origin.
        assert_eq!(clamp_t_to_box(lo, hi, (-d).recip(), 0.0), -0.5);
    }

    #[test]
    fn a_ray_beside_the_box_gets_its_nearest_point() {
        // The unit box, a ray along (1, 1) through (2, 0): it leaves the x slab at
        // t = −1 and enters the y slab at t = 0; nearest (max norm) at t = −0.5,
        // the point (1.5, −0.5), half a unit from the corner (1, 0) on each axis.
        let (lo, hi) = (DVec3::new(-2.0, 0.0, -1.0), DVec3::new(-1.0, 1.0, 1.0));
        let inv = DVec3::new(1.0, 1.0, 0.0).recip();
        assert_eq!(clamp_t_to_box(lo, hi, inv, 5.0), -0.5);
        assert_eq!(nearest_beside(lo, hi, inv), -0.5);
    }

    #[test]
    fn a_point_box_pins_t() {
        // The general quadric finding: a box that is the single point 0, a ray along
        // −y from 7.3·10⁻⁹ above it; its t cancelled to 0.
        let o = DVec3::new(0.0, 7.3183593e-9, 0.0);
        let d = DVec3::new(0.0, -1.1274579e19, 0.0);
        let t = clamp_t_to_box(-o, -o, d.recip(), 0.0);
        assert!(((o + d * t).length()) < 1e-24, "{t}");
    }

    /// The max-norm distance of o + t·d from the box (corners relative to o).
    fn distance(lo: DVec3, hi: DVec3, d: DVec3, t: f64) -> f64 {
        let p = d * t;
        (lo - p).max(p - hi).max(DVec3::ZERO).max_element()
    }

    #[test]
    fn the_nearest_point_beside_the_box_weighs_all_three_axes() {
        // The polygon finding: a box 0.03 wide at the origin, a ray from 4·10²⁸
        // away whose y and z slabs it enters near t = 10³⁰ at slopes 7·10⁻¹⁶ and
        // 0.04, and whose x slab it leaves at t = 5·10⁷. The last-entered and
        // first-left axes alone gave t = 2.3·10²⁴, 4·10²⁸ beside the box in z.
        let o = DVec3::new(0.0, -6.996094e14, -4.3247073e28);
        let d = DVec3::new(-3.032715e-10, 6.9960935e-16, 0.043247074);
        let (lo, hi) = (DVec3::splat(-0.0159) - o, DVec3::splat(0.0157) - o);
        let t = clamp_t_to_box(lo, hi, d.recip(), 1.0);
        // Nearest at about 1.0·10³⁰: then x is 3·10²⁰ beside the box.
        assert!(distance(lo, hi, d, t) < 4e20, "t = {t:e}: {:e} beside", distance(lo, hi, d, t));
    }

    #[test]
    fn the_point_beside_the_box_is_no_farther_than_a_ternary_search_finds() {
        // f(t) is convex: a ternary search finds its minimum to f64 precision.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            // A value in [-1, 1) times a magnitude 10^-3..10^3.
            let unit = (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0;
            let mag = 10f64.powi(((state >> 5) % 7) as i32 - 3);
            unit * mag
        };
        let mut beside = 0;
        for _ in 0..20_000 {
            let (a, b) = (DVec3::new(next(), next(), next()), DVec3::new(next(), next(), next()));
            let (lo, hi) = (a.min(b), a.max(b));
            let d = DVec3::new(next(), next(), next());
            let (mut l, mut r) = (-1e12, 1e12);
            for _ in 0..400 {
                let (m1, m2) = (l + (r - l) / 3.0, r - (r - l) / 3.0);
                if distance(lo, hi, d, m1) <= distance(lo, hi, d, m2) {
                    r = m2;
                } else {
                    l = m1;
                }
            }
            let want = distance(lo, hi, d, l);
            if want == 0.0 {
                continue;
            }
            let got = distance(lo, hi, d, nearest_beside(lo, hi, d.recip()));
            assert!(got <= want * (1.0 + 1e-9) + 1e-12 * (lo.abs().max(hi.abs()).max_element()), "{got:e} > {want:e}");
            beside += 1;
        }
        assert!(beside > 5_000, "the cases must include rays beside the box: {beside}");
    }
}
