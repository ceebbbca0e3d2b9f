//! f64 references for the intersection routines, each with its own error bound,
//! so that a measurement can tell "the f32 routine is wrong" from "too close to
//! call": the accuracy harness (`lancer accuracy`) scores the variants of
//! [`crate::variants`] against these, and a testkit can reuse them.
//!
//! Every reference takes the *f32 inputs* of the routine it checks (so only the
//! routine's rounding is measured, not the rounding of a test's set-up), computes
//! in f64 and carries a running error bound: a rigorous first-order bound on the
//! rounding of the f64 evaluation, with the constants rounded up. A case whose
//! answer could flip within that bound — a ray within the bound of tangency, of a
//! triangle's edge, or a root within its bound of an interval end — is
//! [`Verdict::TooClose`] and left unscored.
//!
//! # Why f64 suffices
//!
//! The f64 unit roundoff is u₆₄ = 2⁻⁵³ = 2⁻²⁹·u (u = 2⁻²⁴, the f32 one). The bounds
//! below are small multiples of u₆₄ times the same magnitudes that scale an f32
//! routine's own error (|o − c| for the sphere's hit/miss decision, M·L for a
//! triangle's edge functions, |t| and the conditioning of the root for t). So the
//! too-close band is ~10⁸ times narrower than the band in which the f32 routines
//! themselves are uncertain, and a t error of a few f32 ulps is measured to
//! ~10⁻⁷ ulp at any distance/size ratio the harness uses (1 to 10⁵): e.g. at
//! |o − c|/r = 10⁵ the sphere's decision band is 16·u₆₄·|o − c| ≈ 2·10⁻¹⁰·r,
//! against the sphere's f32 forms' 2u·|o − c| ≈ 10⁻²·r (the kernel's, in f64, is
//! ~6u₆₄·|o − c|). Where f64 alone would not do —
//! the quadratic's discriminant, where b² and 4ac cancel completely — the
//! reference is exact instead (see [`discriminant`]). The bounds assume no f64
//! overflow or underflow, i.e. magnitudes within ~10⁻⁷⁰..10⁷⁰, which every f32
//! input satisfies except products of subnormals.

mod ellipsoid;
mod f32_bounds;
mod quadratic;
mod sphere;
mod torus;
mod triangle;

pub use ellipsoid::ellipsoid;
pub use f32_bounds::{is_primitive_hit, tie_tolerance, watertight_t_bound};
pub use quadratic::{QuadraticReference, discriminant, quadratic};
pub use sphere::sphere;
pub use torus::torus;
pub use triangle::{TriangleReference, triangle, triangle_patch};

/// The f64 unit roundoff 2⁻⁵³.
pub const U64: f64 = f64::EPSILON / 2.0;

/// What the reference says about one query.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Verdict {
    /// A hit, certainly (outside every error band).
    Hit,
    /// A miss, certainly.
    Miss,
    /// Within the reference's own error bound of the hit/miss boundary, or of
    /// choosing another root: not scored.
    TooClose,
}

/// A reference answer to a closest-hit query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// Hit, miss or too close to call.
    pub verdict: Verdict,
    /// The first root in the ray's open interval (meaningful for [`Verdict::Hit`];
    /// NaN otherwise).
    pub t: f64,
    /// An upper bound on |t − t_exact| (+∞ when the reference cannot bound it:
    /// hit/miss is scored, t is not).
    pub t_err: f64,
}

impl Reference {
    /// A certain miss.
    pub const MISS: Reference = Reference { verdict: Verdict::Miss, t: f64::NAN, t_err: 0.0 };
    /// Too close to call.
    pub const TOO_CLOSE: Reference = Reference { verdict: Verdict::TooClose, t: f64::NAN, t_err: f64::INFINITY };

    /// A certain hit at `t` within `t_err`.
    pub fn hit(t: f64, t_err: f64) -> Reference {
        Reference { verdict: Verdict::Hit, t, t_err }
    }

    /// The first of the ascending `roots` (each `(t, error bound)`) inside the
    /// open interval (t_min, t_max): a hit at the first root that lies clearly
    /// inside, a miss if every root is clearly outside, too close to call if a
    /// root before the first clearly inside one lies within its bound of an end
    /// of the interval (whether it counts is then undecided).
    ///
    /// ```
    /// use lancer::reference::{Reference, Verdict};
    /// let r = Reference::first_in_interval(&[(-1.0, 1e-9), (2.0, 1e-9)], 0.0, f64::INFINITY);
    /// assert_eq!((r.verdict, r.t), (Verdict::Hit, 2.0));
    /// let r = Reference::first_in_interval(&[(1e-12, 1e-9), (2.0, 1e-9)], 0.0, f64::INFINITY);
    /// assert_eq!(r.verdict, Verdict::TooClose);
    /// ```
    pub fn first_in_interval(roots: &[(f64, f64)], t_min: f64, t_max: f64) -> Reference {
        for &(t, err) in roots {
            if !(t.is_finite() && err.is_finite()) {
                return Reference::TOO_CLOSE;
            }
            let clearly_after_min = t - err > t_min;
            let clearly_before_max = t + err < t_max;
            if clearly_after_min && clearly_before_max {
                return Reference::hit(t, err);
            }
            let clearly_out = t + err <= t_min || t - err >= t_max;
            if !clearly_out {
                return Reference::TOO_CLOSE;
            }
        }
        Reference::MISS
    }
}

/// The spacing of f32 numbers at the magnitude of `x`: 2^(e − 23) for
/// 2^e ≤ |x| < 2^(e+1), and 2⁻¹⁴⁹ (the subnormal spacing) below 2⁻¹²⁶; +∞ for
/// non-finite `x`. This is the "ulp" in which the harness reports errors: an
/// error of 1 is one f32 step at the *exact* value.
///
/// ```
/// use lancer::reference::ulp_f32;
/// assert_eq!(ulp_f32(1.0), f32::EPSILON as f64);
/// assert_eq!(ulp_f32(1.999), f32::EPSILON as f64);
/// assert_eq!(ulp_f32(-2.0), 2.0 * f32::EPSILON as f64);
/// assert_eq!(ulp_f32(0.0), 2f64.powi(-149));
/// ```
pub fn ulp_f32(x: f64) -> f64 {
    let a = x.abs();
    if !a.is_finite() {
        return f64::INFINITY;
    }
    const MIN_NORMAL: f64 = 1.1754943508222875e-38; // 2⁻¹²⁶
    if a < MIN_NORMAL {
        return 1.401298464324817e-45; // 2⁻¹⁴⁹
    }
    // 2^floor(log2 a), from the f64 exponent bits (exact, no libm).
    let pow2 = f64::from_bits(a.to_bits() & 0x7ff0_0000_0000_0000);
    pow2 * f32::EPSILON as f64
}

/// |got − exact| in f32 ulps of `exact` ([`ulp_f32`]); +∞ if `got` is not finite.
///
/// ```
/// use lancer::reference::ulps;
/// assert_eq!(ulps(1.0 + f32::EPSILON, 1.0), 1.0);
/// assert_eq!(ulps(1.0, 1.0 + 0.5 * f32::EPSILON as f64), 0.5);
/// ```
pub fn ulps(got: f32, exact: f64) -> f64 {
    if !got.is_finite() {
        return f64::INFINITY;
    }
    (got as f64 - exact).abs() / ulp_f32(exact)
}
