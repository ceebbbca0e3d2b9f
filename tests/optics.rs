//! Reflection, refraction and Fresnel (src/optics) against f64 references.
//!
//! Inputs: unit vectors built in f64 and rounded to f32 (so |v| = 1 within 1u,
//! u = 2⁻²⁴), refractive indices in [1, 3] with the common ones (air, water, glass,
//! diamond) drawn often, cosines of incidence uniform on [0, 1] plus values down
//! to 2⁻²⁴ (near grazing) and near 1. Every error is measured in f64 from the f32
//! inputs and outputs and compared with a bound stated in u; the sweep tests print
//! the largest error seen as a fraction of its bound.

use glam::{DVec3, Vec3};
use lancer::optics::{
    fresnel_dielectric, fresnel_schlick, reflect, refract, sin2_transmitted, total_internal_reflection,
};
use proptest::prelude::*;

/// The unit roundoff of f32.
const U: f64 = f32::EPSILON as f64 / 2.0;

// ---------------------------------------------------------------------------
// Inputs
// ---------------------------------------------------------------------------

/// A small deterministic generator for the sweeps (splitmix64).
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
    fn index(&mut self) -> f32 {
        const COMMON: [f32; 5] = [1.0, 1.333, 1.5, 1.7, 2.42];
        match self.next_u64() % 3 {
            0 => COMMON[(self.next_u64() % 5) as usize],
            _ => self.range(1.0, 3.0) as f32,
        }
    }
    fn cosine(&mut self) -> f64 {
        match self.next_u64() % 4 {
            0 => self.range(-24.0, 0.0).exp2(),
            1 => 1.0 - self.range(-24.0, 0.0).exp2(),
            _ => self.f64(),
        }
    }
}

/// An orthonormal pair perpendicular to the unit `n` (f64).
fn perpendiculars(n: DVec3) -> (DVec3, DVec3) {
    let helper = if n.x.abs() < 0.6 { DVec3::X } else { DVec3::Y };
    let t = n.cross(helper).normalize();
    (t, n.cross(t))
}

/// A unit vector from the sphere coordinates (z, φ), rounded to f32.
fn unit(z: f64, phi: f64) -> Vec3 {
    let s = (1.0 - z * z).max(0.0).sqrt();
    DVec3::new(s * phi.cos(), s * phi.sin(), z).normalize().as_vec3()
}

/// The unit direction arriving at a surface of normal `n` with cos θ₁ = `cos_i`
/// (measured against the normal's back side, i.e. travelling against `n`), azimuth
/// `phi`, rounded to f32.
fn incident(n: Vec3, cos_i: f64, phi: f64) -> Vec3 {
    let n = n.as_dvec3().normalize();
    let (t, b) = perpendiculars(n);
    let s = (1.0 - cos_i * cos_i).max(0.0).sqrt();
    (-cos_i * n + s * (phi.cos() * t + phi.sin() * b)).normalize().as_vec3()
}

/// One refraction case: incident direction, normal (either side), n₁, n₂.
#[derive(Clone, Copy, Debug)]
struct Case {
    i: Vec3,
    n: Vec3,
    n1: f32,
    n2: f32,
}

impl Case {
    fn random(rng: &mut Rng) -> Case {
        let n = unit(rng.range(-1.0, 1.0), rng.range(0.0, std::f64::consts::TAU));
        let i = incident(n, rng.cosine(), rng.range(0.0, std::f64::consts::TAU));
        // The normal faces the incident side or the far side at random.
        let n = if rng.next_u64() & 1 == 0 { n } else { -n };
        Case { i, n, n1: rng.index(), n2: rng.index() }
    }
}

fn index_strategy() -> impl Strategy<Value = f32> {
    prop_oneof![
        1 => Just(1.0f32),
        1 => Just(1.333f32),
        1 => Just(1.5f32),
        1 => Just(2.42f32),
        4 => 1.0f32..3.0,
    ]
}

fn cosine_strategy() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.0f64..=1.0,
        1 => (-24.0f64..0.0).prop_map(f64::exp2),
        1 => (-24.0f64..0.0).prop_map(|e| 1.0 - e.exp2()),
    ]
}

/// cos θ_c = √(1 − (n₂/n₁)²), the critical angle's cosine (n₁ > n₂), in f64.
fn critical_cos(n1: f64, n2: f64) -> f64 {
    (1.0 - (n2 / n1).powi(2)).sqrt()
}

prop_compose! {
    /// A random case; one in four (when n₁ > n₂) is placed within ±8 ulps of the
    /// critical angle.
    fn case_strategy()(z in -1.0f64..1.0, phi in 0.0f64..std::f64::consts::TAU, cos_i in cosine_strategy(),
                       psi in 0.0f64..std::f64::consts::TAU, flip: bool, n1 in index_strategy(),
                       n2 in index_strategy(), near_critical in 0u8..4, ulps in -8i32..=8) -> Case {
        let n = unit(z, phi);
        let cos_i = if near_critical == 0 && n1 > n2 {
            critical_cos(n1 as f64, n2 as f64) * (1.0 + ulps as f64 * 2.0 * U)
        } else {
            cos_i
        };
        let i = incident(n, cos_i, psi);
        Case { i, n: if flip { -n } else { n }, n1, n2 }
    }
}

// ---------------------------------------------------------------------------
// f64 references
// ---------------------------------------------------------------------------

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// sin of the angle between `a` and the line of `n`, from the cross product.
fn sin_to(a: DVec3, n: DVec3) -> f64 {
    a.cross(n).length() / (a.length() * n.length())
}

/// |cos| of the angle between `a` and the line of `n`.
fn cos_to(a: DVec3, n: DVec3) -> f64 {
    a.dot(n).abs() / (a.length() * n.length())
}

/// The exact unpolarised Fresnel reflectance in f64 (1 on total internal reflection).
fn fresnel64(cos_i: f64, n1: f64, n2: f64) -> f64 {
    let cos_i = cos_i.abs().min(1.0);
    let sin2_t = (n1 / n2).powi(2) * (1.0 - cos_i * cos_i);
    if sin2_t > 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// cos θ₂ in f64 for the f32 inputs (None on total internal reflection).
fn cos_t64(cos_i: f64, n1: f64, n2: f64) -> Option<f64> {
    let sin2_t = (n1 / n2).powi(2) * (1.0 - cos_i * cos_i);
    (sin2_t <= 1.0).then(|| (1.0 - sin2_t).sqrt())
}

// ---------------------------------------------------------------------------
// The properties, each returning (error, bound) pairs: the test passes when
// error ≤ bound, and the sweep reports both the largest error in u and the largest
// error as a fraction of its bound
// ---------------------------------------------------------------------------

/// Worst of: Snell's law, unit length, coplanarity, for one refraction.
///
/// Bounds (first-order error analysis of t = η·i + (η·cos θ₁ − cos θ₂)·n, η = n₁/n₂):
/// - the tangential part of t is η·(i − (i·n)n) up to the rounding of η (1u) and of
///   the final multiply-add (≤ u·(η + |c| + 1) with |c| ≤ η + 1); the normal part comes
///   from cos θ₂ = √(1 − sin²θ₂), whose error does not enter t × n;
/// - |t|² − 1 equals the error of the normal component times 2cos θ₂, which is
///   dominated by the rounded cos θ₁ = −i·n (≤ 3u) scaled by η·|c| ≤ η(η + 1), plus
///   the rounding of sin²θ₂ = η²(1 − cos²θ₁) (≤ (2 + 6)·η²u/2 after the √) and of
///   |i|, |n| (1u each, times η²): so ||t| − 1| ≤ (8η² + 4η + 4)·u;
/// - Snell: |n₁ sin θ₁ − n₂ sin θ₂| ≤ u·(4n₁ + 2n₂) + n₁·||t| − 1|, the last term
///   from normalising t when measuring its angle;
/// - coplanarity: the triple product (i × n)·t sees only the rounding error of t,
///   ≤ u·(2η + 3).
fn refraction_errors(c: Case) -> Option<[(f64, f64); 4]> {
    let t = refract(c.i, c.n, c.n1, c.n2)?;
    let (n1, n2) = (c.n1 as f64, c.n2 as f64);
    let eta = n1 / n2;
    let (i, n, t) = (d(c.i), d(c.n), d(t));
    let unit_bound = (8.0 * eta * eta + 4.0 * eta + 4.0) * U;
    let unit_err = (t.length() - 1.0).abs();
    let snell_err = (n1 * sin_to(i, n) - n2 * sin_to(t, n)).abs();
    let snell_bound = U * (4.0 * n1 + 2.0 * n2) + n1 * unit_bound;
    let coplanar_err = i.cross(n).dot(t).abs() / (i.length() * n.length() * t.length());
    let coplanar_bound = U * (2.0 * eta + 3.0);
    // It leaves on the far side: its component along the far-side normal is
    // cos θ₂ ≥ 0 up to the rounding of t (it is ~0 at the critical angle, and for
    // n₁ ≈ n₂ at grazing incidence, where cos θ₂ itself rounds to 0).
    let far = if c.i.dot(c.n) <= 0.0 { -n } else { n };
    let side_err = (-t.dot(far)).max(0.0);
    Some([
        (snell_err, snell_bound),
        (unit_err, unit_bound),
        (coplanar_err, coplanar_bound),
        (side_err, U * (2.0 * eta + 4.0)),
    ])
}

fn check_refraction(c: Case) -> Result<(), TestCaseError> {
    if let Some(e) = refraction_errors(c) {
        let what = ["Snell's law", "unit length", "coplanarity", "leaving on the far side"];
        for (name, (err, bound)) in what.iter().zip(e) {
            prop_assert!(err <= bound, "{}: error {} > bound {} for {:?}", name, err, bound, c);
        }
    }
    Ok(())
}

/// Reflection: unit, coplanar, angle of reflection = angle of incidence.
///
/// r = i − 2(i·n)n: each component carries ≤ 3u·(|i_k| + 2|i·n||n_k|) of rounding,
/// so |r| − 1, the triple product and cos θᵣ − cos θᵢ are each ≤ 6u (plus 2u for the
/// unit-length errors of the inputs).
fn reflection_errors(c: Case) -> [(f64, f64); 3] {
    let r = reflect(c.i, c.n);
    let (i, n, r) = (d(c.i), d(c.n), d(r));
    let bound = 8.0 * U;
    let unit_err = (r.length() - 1.0).abs();
    let coplanar_err = i.cross(n).dot(r).abs() / (i.length() * n.length() * r.length());
    // Same angle to the normal, and on the other side of the surface from i.
    let angle_err = (r.dot(n) / (r.length() * n.length()) + i.dot(n) / (i.length() * n.length())).abs();
    [(unit_err, bound), (coplanar_err, bound), (angle_err, bound)]
}

/// Reversibility: refracting −t back from n₂ into n₁ through the same normal gives
/// −i.
///
/// The forward result carries an angular error of a few ulps (Snell's bound above);
/// the way back multiplies an angle error of t by dθ₁/dθ₂ = n₂cos θ₂ / (n₁cos θ₁),
/// unbounded as θ₁ → 90°. So |back + i| ≤ 32u·(1 + η + 1/η)·(1 + 1/cos θ₁), with the
/// constant from the sum of the forward bounds and one more refraction.
///
/// At grazing incidence (n₁ < n₂) the way back starts at the critical angle: its
/// sin²θ₁ = 1 − cos²θ₁ carries the rounding of t (≤ 8u·(1 + 1/η²)), so total internal
/// reflection on the way back is legitimate when cos²θ₁ is below that; the second
/// value returned is (cos²θ₁, that band) when the way back gives `None`.
fn reversal_error(c: Case) -> Option<((f64, f64), (f64, f64))> {
    let t = refract(c.i, c.n, c.n1, c.n2)?;
    // A refracted direction lying in the surface (at the critical angle, within the
    // far-side rounding bound) has no side: the way back may then refract either
    // way, so reversibility is not defined for it.
    let far = if c.i.dot(c.n) <= 0.0 { -c.n } else { c.n };
    if t.dot(far) <= 0.0 {
        return None;
    }
    let back = refract(-t, c.n, c.n2, c.n1);
    let cos1 = cos_to(d(c.i), d(c.n));
    let eta = c.n1 as f64 / c.n2 as f64;
    let bound = 32.0 * U * (1.0 + eta + 1.0 / eta) * (1.0 + 1.0 / cos1);
    let tir_band = 8.0 * U * (1.0 + 1.0 / (eta * eta));
    Some(match back {
        Some(b) => (((d(b) + d(c.i)).length(), bound), (0.0, tir_band)),
        None => ((0.0, bound), (cos1 * cos1, tir_band)),
    })
}

/// The exact Fresnel form against its f64 evaluation on the same f32 inputs.
///
/// The f32 kernel rounds η², cos²θ₁, 1 − cos²θ₁ and sin²θ₂ = η²(1 − cos²θ₁): at most
/// δ = 6η²u absolute in sin²θ₂. cos θ₂ = √(1 − sin²θ₂) turns that into an error of
/// min(δ / cos θ₂, √δ) (+2u relative for its own rounding): the reflectance is
/// ill-conditioned where cos²θ₂ is comparable to u, i.e. at the critical angle and,
/// for n₁ ≈ n₂, at grazing incidence — there a 1u change of an index moves R by
/// O(1), so no method on f32 inputs does better. R depends on cos θ₂ through
/// ρ = cos θ₂ / cos θ₁ in r_s = (n₁ − n₂ρ)/(n₁ + n₂ρ) and r_p = (n₂ − n₁ρ)/(n₂ + n₁ρ);
/// |∂r_s/∂cos θ₂| = 2n₁n₂cos θ₁ / (n₁cos θ₁ + n₂cos θ₂)² ≤ min(1/(2cos θ₂), 2n₂/(n₁cos θ₁))
/// (AM–GM, or dropping the n₂cos θ₂ term), likewise r_p, and |∂R/∂r| ≤ |r| ≤ 1. The
/// rest (two quotients, two squares, the mean) is ≤ 16u. So
/// |R₃₂ − R₆₄| ≤ 16u + Δcos θ₂ · (A_s + A_p) with A the two minima.
fn fresnel_bound(cos_i: f64, n1: f64, n2: f64) -> f64 {
    let eta = n1 / n2;
    let delta = 6.0 * eta * eta * U;
    let ct = cos_t64(cos_i, n1, n2).unwrap_or(0.0);
    let dct = if ct > 0.0 { (delta / ct).min(delta.sqrt()) } else { delta.sqrt() } + 2.0 * U * ct;
    let a = |na: f64, nb: f64| {
        let far = 2.0 * nb / (na * cos_i);
        if ct > 0.0 { (0.5 / ct).min(far) } else { far }
    };
    16.0 * U + dct * (a(n1, n2) + a(n2, n1))
}

fn fresnel_error(cos_i: f32, n1: f32, n2: f32) -> (f64, f64) {
    let r32 = fresnel_dielectric(cos_i, n1, n2) as f64;
    let (c, a, b) = (cos_i.abs().min(1.0) as f64, n1 as f64, n2 as f64);
    ((r32 - fresnel64(c, a, b)).abs(), fresnel_bound(c, a, b))
}

/// refract is None exactly when the shared predicate sin²θ₂ > 1 holds; then both
/// Fresnel forms return 1. Outside it they return 1 only where the reflectance is 1
/// or indistinguishable from it on f32 inputs: where cos θ₂ rounds to 0 (sin²θ₂ is
/// exactly 1: the critical angle, or grazing incidence for n₁ ≈ n₂, where refract
/// still returns the grazing direction), where the exact R is within 4u of 1, or
/// for Schlick where the cosine it raises to the 5th power is below 2u.
fn check_tir_consistency(c: Case) -> Result<(), TestCaseError> {
    let cos = c.i.dot(c.n); // the value refract computes internally (up to sign)
    let sin2 = sin2_transmitted(cos, c.n1, c.n2);
    let tir = total_internal_reflection(cos, c.n1, c.n2);
    prop_assert_eq!(tir, sin2 > 1.0);
    let t = refract(c.i, c.n, c.n1, c.n2);
    prop_assert_eq!(t.is_none(), tir, "refract {:?} but TIR = {} for {:?}", t, tir, c);
    let (rf, rs) = (fresnel_dielectric(cos, c.n1, c.n2), fresnel_schlick(cos, c.n1, c.n2));
    if tir {
        prop_assert_eq!((rf, rs), (1.0, 1.0), "TIR but Fresnel {} / Schlick {} for {:?}", rf, rs, c);
    } else {
        let exact = fresnel64(cos as f64, c.n1 as f64, c.n2 as f64);
        if rf == 1.0 {
            prop_assert!(sin2 == 1.0 || exact >= 1.0 - 4.0 * U, "no TIR, exact R = {exact}, f32 says 1 for {c:?}");
        }
        if rs == 1.0 {
            let cos_s = if c.n1 > c.n2 { (1.0 - sin2 as f64).sqrt() } else { cos.abs() as f64 };
            prop_assert!(cos_s <= 2.0 * U, "no TIR, Schlick says 1 at cos {cos_s} for {c:?}");
        }
    }
    // The predicate itself is right up to its own rounding, ≤ 6η²u in sin²θ₂ (see
    // `fresnel_bound`): a case clearly on one side of the critical angle in f64 is
    // classified the same way in f32.
    let eta2 = (c.n1 as f64 / c.n2 as f64).powi(2);
    let s64 = eta2 * (1.0 - (cos as f64).powi(2));
    if (s64 - 1.0).abs() > 6.0 * eta2 * U {
        prop_assert_eq!(tir, s64 > 1.0, "sin²θ₂ = {} (f64) for {:?}", s64, c);
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

fn check_all(pairs: &[(f64, f64)], what: &str, c: &Case) -> Result<(), TestCaseError> {
    for &(err, bound) in pairs {
        prop_assert!(err <= bound, "{}: error {} > bound {} for {:?}", what, err, bound, c);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    #[test]
    fn refraction_obeys_snell_and_is_unit_and_coplanar(c in case_strategy()) {
        check_refraction(c)?;
    }

    #[test]
    fn reflection_is_unit_coplanar_and_mirrors_the_angle(c in case_strategy()) {
        check_all(&reflection_errors(c), "reflection", &c)?;
        // And it stays on the incident side — where that side is decided: r·n =
        // −i·n up to ~3u·|i| of rounding, so at grazing incidence (|i·n| within
        // 8u) its sign is noise (a proptest case had i·n ≈ 10⁻⁸).
        let r = reflect(c.i, c.n);
        prop_assert!(r.dot(c.n) * c.i.dot(c.n) <= 0.0 || c.i.dot(c.n).abs() <= 8.0 * f32::EPSILON);
    }

    #[test]
    fn refraction_is_reversible(c in case_strategy()) {
        if let Some((back, tir)) = reversal_error(c) {
            check_all(&[back], "reversal", &c)?;
            check_all(&[tir], "total internal reflection on the way back", &c)?;
        }
    }

    #[test]
    fn flipping_the_normal_changes_nothing(c in case_strategy()) {
        // At exact grazing incidence (i·n = 0) the incident side is undefined, so the
        // refracted direction may follow the normal's side; every other case is
        // bit-identical.
        prop_assume!(c.i.dot(c.n) != 0.0);
        let (a, b) = (refract(c.i, c.n, c.n1, c.n2), refract(c.i, -c.n, c.n1, c.n2));
        prop_assert_eq!(a, b);
        prop_assert_eq!(reflect(c.i, c.n), reflect(c.i, -c.n));
        let cos = c.i.dot(c.n);
        prop_assert_eq!(fresnel_dielectric(cos, c.n1, c.n2), fresnel_dielectric(-cos, c.n1, c.n2));
        prop_assert_eq!(fresnel_schlick(cos, c.n1, c.n2), fresnel_schlick(-cos, c.n1, c.n2));
    }

    #[test]
    fn refract_and_fresnel_share_the_tir_predicate(c in case_strategy()) {
        check_tir_consistency(c)?;
    }

    #[test]
    fn fresnel_matches_the_exact_formula_in_f64(cos in cosine_strategy(), n1 in index_strategy(),
                                                 n2 in index_strategy()) {
        let cos = cos as f32;
        let r = fresnel_dielectric(cos, n1, n2);
        prop_assert!((0.0..=1.0).contains(&r), "R = {}", r);
        let (err, bound) = fresnel_error(cos, n1, n2);
        prop_assert!(err <= bound, "R({}, {}, {}) = {} is {} from the f64 value (bound {})", cos, n1, n2, r, err, bound);
        let s = fresnel_schlick(cos, n1, n2);
        prop_assert!((0.0..=1.0).contains(&s), "Schlick = {}", s);
    }

    /// Any f32 bit patterns for the indices, the cosine and the directions: no
    /// panic, refract gives None or a finite direction, both reflectances stay in
    /// [0, 1] (never NaN).
    #[test]
    fn arbitrary_indices_never_panic(n1_bits: u32, n2_bits: u32, cos_bits: u32, z in -1.0f64..1.0,
                                     phi in 0.0f64..std::f64::consts::TAU, cos_i in 0.0f64..=1.0) {
        let (n1, n2, cos) = (f32::from_bits(n1_bits), f32::from_bits(n2_bits), f32::from_bits(cos_bits));
        let n = unit(z, phi);
        let i = incident(n, cos_i, phi);
        if let Some(t) = refract(i, n, n1, n2) {
            prop_assert!(n1 > 0.0 && n2 > 0.0 && n1.is_finite() && n2.is_finite());
            prop_assert!(t.is_finite(), "{} for {} {}", t, n1, n2);
        }
        let any = Vec3::new(f32::from_bits(n1_bits ^ cos_bits), f32::from_bits(cos_bits), f32::from_bits(n2_bits));
        for (a, b) in [(any, n), (i, any), (any, any)] {
            if let Some(t) = refract(a, b, 1.0, 1.5) {
                prop_assert!(t.is_finite(), "{} for {} {}", t, a, b);
            }
        }
        for r in [fresnel_dielectric(cos, n1, n2), fresnel_schlick(cos, n1, n2)] {
            prop_assert!((0.0..=1.0).contains(&r), "{} for cos {} n {} {}", r, cos, n1, n2);
        }
    }
}

#[test]
fn invalid_indices_give_none() {
    let n = Vec3::Y;
    let i = Vec3::new(0.6, -0.8, 0.0);
    let bad = [0.0, -0.0, -1.0, -1.5, f32::NAN, -f32::NAN, f32::INFINITY, f32::NEG_INFINITY, f32::MIN];
    for &b in &bad {
        assert_eq!(refract(i, n, b, 1.5), None, "n1 = {b}");
        assert_eq!(refract(i, n, 1.5, b), None, "n2 = {b}");
        assert_eq!(refract(i, n, b, b), None, "n1 = n2 = {b}");
    }
    // A valid pair still refracts (the test above is not vacuous).
    assert!(refract(i, n, 1.0, 1.5).is_some());
    // NaN directions give None too, never a NaN direction: sin²θ₂ is NaN for a NaN
    // cosine, as its documentation says, and NaN fails the `sin²θ₂ ≤ 1` test.
    assert!(sin2_transmitted(f32::NAN, 1.0, 1.5).is_nan());
    assert!(!total_internal_reflection(f32::NAN, 1.0, 1.5));
    assert_eq!(refract(Vec3::NAN, n, 1.0, 1.5), None);
    assert_eq!(refract(i, Vec3::NAN, 1.0, 1.5), None);
    assert_eq!(refract(Vec3::new(f32::NAN, -1.0, 0.0), n, 1.0, 1.5), None);
    // Infinite directions too (cos θ₁ = ∞ used to pass as sin²θ₂ = 0 and give NaN).
    assert_eq!(refract(Vec3::new(0.0, f32::NEG_INFINITY, 0.0), n, 1.0, 1.5), None);
    assert_eq!(refract(i, Vec3::new(0.0, f32::INFINITY, 0.0), 1.0, 1.5), None);
}

/// At normal incidence R = ((n₁ − n₂)/(n₁ + n₂))²: the kernel rounds n₁ − n₂,
/// n₁ + n₂, the quotient, two squares and the mean, ≤ 8u relative (the difference
/// is exact by Sterbenz's lemma when the indices are within a factor 2).
#[test]
fn fresnel_at_normal_incidence() {
    let mut rng = Rng(7);
    let mut worst = 0.0f64;
    for _ in 0..20_000 {
        let (n1, n2) = (rng.index(), rng.index());
        let exact = ((n1 as f64 - n2 as f64) / (n1 as f64 + n2 as f64)).powi(2);
        for cos in [1.0f32, -1.0] {
            let r = fresnel_dielectric(cos, n1, n2) as f64;
            if exact == 0.0 {
                assert_eq!(r, 0.0, "matched indices {n1} reflect {r}");
            } else {
                let rel = (r - exact).abs() / exact;
                worst = worst.max(rel / U);
                assert!(rel <= 8.0 * U, "R(1, {n1}, {n2}) = {r}, exact {exact}: {} u", rel / U);
            }
            // Schlick is exact there by construction (R₀): same bound.
            let s = fresnel_schlick(cos, n1, n2) as f64;
            assert!((s - exact).abs() <= 8.0 * U * exact, "Schlick R₀ = {s}, exact {exact}");
        }
    }
    // The known values.
    assert!((fresnel_dielectric(1.0, 1.0, 1.5) - 0.04).abs() <= 8.0 * 0.04 * U as f32);
    assert!((fresnel_dielectric(1.0, 1.5, 1.0) - 0.04).abs() <= 8.0 * 0.04 * U as f32);
    eprintln!("normal incidence: worst relative error {worst:.2} u (bound 8 u)");
}

/// R → 1 at grazing incidence: R(0) = 1 exactly, and for small cos θ₁ (first order
/// in cos θ₁, from r_s ≈ −1 + 2n₁cos θ₁/(n₂cos θ₂), r_p ≈ −1 + 2n₂cos θ₁/(n₁cos θ₂))
/// 1 − R ≈ 2cos θ₁·(n₁/n₂ + n₂/n₁)/cos θ₂, and R does not decrease as θ₁ → 90°
/// (past Brewster's angle both r_s² and r_p² grow).
#[test]
fn fresnel_tends_to_one_at_grazing() {
    for (n1, n2) in [(1.0f32, 1.333f32), (1.0, 1.5), (1.333, 1.5), (1.0, 2.42), (1.5, 1.0), (1.333, 1.0)] {
        assert_eq!(fresnel_dielectric(0.0, n1, n2), 1.0, "{n1} → {n2}");
        assert_eq!(fresnel_schlick(0.0, n1, n2), 1.0, "{n1} → {n2}");
        if n1 > n2 {
            continue; // grazing incidence from the denser side is total reflection
        }
        let (a, b) = (n1 as f64, n2 as f64);
        let ct0 = (1.0 - (a / b).powi(2)).sqrt(); // cos θ₂ at grazing incidence
        let mut previous = 0.0f32;
        for k in 0..=30 {
            let cos = 0.25f32 * 0.5f32.powi(k); // from below Brewster's cosine (≥ 0.31)
            let r = fresnel_dielectric(cos, n1, n2);
            assert!(r >= previous - 2.0 * U as f32, "R not increasing towards grazing: {previous} then {r}");
            previous = r;
            let slope = 2.0 * (a / b + b / a) / ct0;
            let c = cos as f64;
            // The first-order value, with its second-order remainder (≤ slope²c²,
            // generous) and the rounding bound of `fresnel_bound`.
            let predicted = 1.0 - slope * c;
            let slack = (slope * c).powi(2) + fresnel_bound(c, a, b);
            assert!(
                (r as f64 - predicted).abs() <= slack,
                "R({cos}, {n1}, {n2}) = {r}, expected {predicted} ± {slack}"
            );
        }
        assert!(previous >= 1.0 - 1e-7, "R at cos θ = 2⁻³² is {previous}");
    }
}

/// Schlick's approximation against the exact form, over the whole range without
/// total internal reflection, for air, water (1.333) and glass (1.5, 1.7). Measured
/// as max |S₃₂ − R₆₄| over 20 001 evenly spaced cosines (an f64 scan of 200 001 gives
/// the same to 3 digits; the largest error is where the larger angle's cosine is
/// ≈ 0.1): air/water 0.0592, air/glass 0.0357, air/flint 0.0320, water/glass 0.1770
/// (R₀ is tiny there and Schlick's (1 − cos θ)⁵ rises too early). The stated bounds
/// round those up; the same in both directions, since the kernel uses the larger
/// angle's cosine.
#[test]
fn schlick_is_close_to_the_exact_form() {
    let pairs = [(1.0f32, 1.333f32, 0.060), (1.0, 1.5, 0.036), (1.0, 1.7, 0.033), (1.333, 1.5, 0.18)];
    for (a, b, bound) in pairs {
        for (n1, n2) in [(a, b), (b, a)] {
            let mut worst = 0.0f64;
            for k in 0..=20_000 {
                let cos = k as f32 / 20_000.0;
                if total_internal_reflection(cos, n1, n2) {
                    continue;
                }
                let exact = fresnel64(cos as f64, n1 as f64, n2 as f64);
                let err = (fresnel_schlick(cos, n1, n2) as f64 - exact).abs();
                worst = worst.max(err);
            }
            eprintln!("Schlick {n1} → {n2}: worst |S − R| = {worst:.4} (bound {bound})");
            assert!(worst <= bound, "Schlick {n1} → {n2}: {worst} > {bound}");
            // And it is not trivially loose: the error reaches half the bound.
            assert!(worst >= bound / 2.0, "Schlick {n1} → {n2}: {worst} ≪ {bound}, tighten");
        }
    }
}

/// Around the critical angle, ulp by ulp. The predicate sin²θ₂ > 1 is monotone in
/// cos θ₁ (every rounding is), so bisection over f32 bit patterns finds the kernel's
/// own critical cosine c*, the smallest f32 cosine without total internal
/// reflection. c* must lie within the predicate's rounding of the exact
/// cos θ_c = √(1 − (n₂/n₁)²): sin²θ₂ is off by ≤ 6η²u and ∂sin²θ₂/∂cos θ₁ = −2η²cos θ₁,
/// so |c* − cos θ_c| ≤ 3u / cos θ_c (+1 ulp). Then for every f32 cosine within ±16
/// ulps of c*: refract, both Fresnel forms and the predicate agree, and the
/// refracted direction still meets the Snell, unit and coplanarity bounds. The
/// incident direction is (√(1 − c²), −c, 0) against the normal ±y, so the kernel's
/// cos θ₁ = −i·n is exactly c; rotated frames near the critical angle are covered by
/// `case_strategy`.
#[test]
fn the_critical_angle_ulp_by_ulp() {
    let mut rng = Rng(99);
    let mut pairs = vec![(1.5f32, 1.0f32), (1.333, 1.0), (2.42, 1.0), (1.5, 1.333), (1.7, 1.5), (1.0001, 1.0)];
    for _ in 0..200 {
        let (a, b) = (rng.index(), rng.index());
        if a > b {
            pairs.push((a, b));
        }
    }
    let mut worst = 0.0f64;
    for (n1, n2) in pairs {
        let (mut lo, mut hi) = (0u32, 1.0f32.to_bits()); // TIR at lo, not at hi
        assert!(total_internal_reflection(0.0, n1, n2) && !total_internal_reflection(1.0, n1, n2));
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if total_internal_reflection(f32::from_bits(mid), n1, n2) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let c_star = f32::from_bits(hi);
        let exact = critical_cos(n1 as f64, n2 as f64);
        let ulp = f32::from_bits(hi + 1) as f64 - c_star as f64;
        let err = (c_star as f64 - exact).abs();
        let bound = 3.0 * U / exact + ulp;
        worst = worst.max(err / bound);
        assert!(err <= bound, "{n1} → {n2}: kernel's critical cosine {c_star}, exact {exact}, bound {bound}");
        let mut switches = 0;
        let mut last = None;
        for bits in hi - 16..=hi + 16 {
            let c = f32::from_bits(bits);
            let i = Vec3::new((1.0 - c as f64 * c as f64).sqrt() as f32, -c, 0.0);
            assert_eq!(-i.dot(Vec3::Y), c);
            let case = Case { i, n: Vec3::Y, n1, n2 };
            let tir = total_internal_reflection(c, n1, n2);
            assert_eq!(tir, bits < hi);
            for n in [Vec3::Y, -Vec3::Y] {
                let case = Case { n, ..case };
                check_tir_consistency(case).unwrap_or_else(|e| panic!("{e}"));
                check_refraction(case).unwrap_or_else(|e| panic!("{e}"));
            }
            if last.is_some_and(|l| l != tir) {
                switches += 1;
            }
            last = Some(tir);
        }
        assert_eq!(switches, 1, "{n1} → {n2}: the predicate flips more than once near c* = {c_star}");
    }
    eprintln!("kernel critical cosine vs exact: worst {worst:.3} of the bound 3u/cos θ_c + 1 ulp");
}

#[test]
fn sweep_reports_the_largest_errors() {
    const NAMES: [&str; 12] = [
        "Snell",
        "refract unit",
        "refract coplanar",
        "refract far side",
        "reflect unit",
        "reflect coplanar",
        "reflect angle",
        "reversal",
        "reversal TIR band",
        "Fresnel exact",
        "reversal (cos≥1/8)",
        "Fresnel (cos≥1/8)",
    ];
    let mut rng = Rng(0x1a2b_3c4d);
    let mut worst_u = [0.0f64; 12];
    let mut worst_ratio = [0.0f64; 12];
    let mut record = |k: usize, (err, bound): (f64, f64)| {
        worst_u[k] = worst_u[k].max(err / U);
        worst_ratio[k] = worst_ratio[k].max(err / bound);
    };
    for _ in 0..200_000 {
        let c = Case::random(&mut rng);
        if let Some(e) = refraction_errors(c) {
            for (k, pair) in e.into_iter().enumerate() {
                record(k, pair);
            }
        }
        for (k, pair) in reflection_errors(c).into_iter().enumerate() {
            record(4 + k, pair);
        }
        if let Some((back, tir)) = reversal_error(c) {
            record(7, back);
            record(8, tir);
            // The same, away from grazing incidence and transmission, where the
            // bound is a plain multiple of u.
            let cos1 = cos_to(d(c.i), d(c.n));
            if cos_t64(cos1, c.n1 as f64, c.n2 as f64).is_some_and(|ct| ct >= 0.125) && cos1 >= 0.125 {
                record(10, back);
            }
        }
        let cos = rng.cosine() as f32;
        let fresnel = fresnel_error(cos, c.n1, c.n2);
        record(9, fresnel);
        if cos_t64(cos as f64, c.n1 as f64, c.n2 as f64).is_some_and(|ct| ct >= 0.125) && cos >= 0.125 {
            record(11, fresnel);
        }
    }
    for k in 0..NAMES.len() {
        eprintln!("{:>18}: worst {:10.3} u = {:.3} of its bound", NAMES[k], worst_u[k], worst_ratio[k]);
    }
    assert!(worst_ratio.iter().all(|&w| w <= 1.0), "{worst_ratio:?}");
}
