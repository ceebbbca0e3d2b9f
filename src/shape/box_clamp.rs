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
/// ray is nearest the box in the max norm between the last slab it enters and the
/// first it leaves: with entry `a` on an axis of slope `|d_i|` and exit `b < a` on
/// one of slope `|d_j|`, the distances `|d_i|·(a − t)` and `|d_j|·(t − b)` are equal at
/// `t = (|d_i|·a + |d_j|·b) / (|d_i| + |d_j|)`.
#[inline(always)]
pub(crate) fn clamp_t_to_box(lo: DVec3, hi: DVec3, inv_d: DVec3, t: f64) -> f64 {
    let (mut enter, mut leave) = (f64::NEG_INFINITY, f64::INFINITY);
    let (mut inv_enter, mut inv_leave) = (1.0, 1.0);
    for k in 0..3 {
        let ik = inv_d[k];
        if ik.is_infinite() {
            continue;
        }
        let (t0, t1) = if ik > 0.0 { (lo[k] * ik, hi[k] * ik) } else { (hi[k] * ik, lo[k] * ik) };
        if t0 > enter {
            (enter, inv_enter) = (t0, ik.abs());
        }
        if t1 < leave {
            (leave, inv_leave) = (t1, ik.abs());
        }
    }
    if enter <= leave {
        t.clamp(enter, leave)
    } else {
        // |d_i| = 1/|inv_i|: the weighted mean above, multiplied through by both.
        (enter * inv_leave + leave * inv_enter) / (inv_enter + inv_leave)
    }
}

#[cfg(test)]
mod tests {
    use super::clamp_t_to_box;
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
        let t = clamp_t_to_box(lo, hi, DVec3::new(1.0, 1.0, 0.0).recip(), 5.0);
        assert_eq!(t, -0.5);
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
}
