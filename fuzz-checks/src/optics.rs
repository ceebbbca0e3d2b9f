//! Target `optics`: reflect, refract and the Fresnel forms with arbitrary vectors
//! and indices.
//!
//! Always: no panic; `refract` returns `None` or a finite vector; both Fresnel
//! forms return a number in [0, 1]; refract and Fresnel share the TIR predicate.
//! For unit inputs and indices in [10⁻⁶, 10⁶]: the error bounds derived in
//! `tests/optics.rs` (Snell, unit length, coplanarity, leaving on the far side;
//! reflection unit, coplanar, mirrored angle; exact Fresnel against f64).

use crate::contract::U;
use crate::input::{wild_f32, wild_vec3};
use arbitrary::{Result, Unstructured};
use lancer::glam::{DVec3, Vec3};
use lancer::optics::{
    fresnel_dielectric, fresnel_schlick, reflect, refract, sin2_transmitted, total_internal_reflection,
};

/// Panics if an optics routine breaks its contract for inputs from `data`.
pub fn check(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let _ = run(&mut u);
}

fn run(u: &mut Unstructured) -> Result<()> {
    while !u.is_empty() {
        let (i, n) = (wild_vec3(u)?, wild_vec3(u)?);
        let (n1, n2) = (index(u)?, index(u)?);
        // Arbitrary vectors: only the defined answers.
        any_input(i, n, n1, n2);
        // The same directions made unit (in f64, then rounded).
        let (Some(iu), Some(nu)) = (unit(i), unit(n)) else { continue };
        any_input(iu, nu, n1, n2);
        if (1e-6..=1e6).contains(&n1) && (1e-6..=1e6).contains(&n2) {
            unit_input(iu, nu, n1, n2);
        }
    }
    Ok(())
}

/// An index: usually a common one or moderate, sometimes wild.
fn index(u: &mut Unstructured) -> Result<f32> {
    const COMMON: [f32; 6] = [1.0, 1.000293, 1.333, 1.5, 1.7, 2.42];
    Ok(match u.int_in_range(0u8..=3)? {
        0 => COMMON[u.choose_index(COMMON.len())?],
        1 => 1.0 + u.int_in_range(0u16..=u16::MAX)? as f32 / 16384.0,
        _ => wild_f32(u)?,
    })
}

fn unit(v: Vec3) -> Option<Vec3> {
    if !v.is_finite() {
        return None;
    }
    v.as_dvec3().try_normalize().map(|d| d.as_vec3())
}

fn any_input(i: Vec3, n: Vec3, n1: f32, n2: f32) {
    let _ = reflect(i, n);
    let t = refract(i, n, n1, n2);
    assert!(t.is_none_or(|t| t.is_finite()), "refract gave {t:?} for {i} {n} {n1} {n2}");
    let cos = i.dot(n);
    for (name, r) in
        [("fresnel_dielectric", fresnel_dielectric(cos, n1, n2)), ("fresnel_schlick", fresnel_schlick(cos, n1, n2))]
    {
        assert!((0.0..=1.0).contains(&r), "{name}({cos}, {n1}, {n2}) = {r}");
    }
    let tir = total_internal_reflection(cos, n1, n2);
    assert_eq!(tir, sin2_transmitted(cos, n1, n2) > 1.0);
    if tir {
        assert_eq!(fresnel_dielectric(cos, n1, n2), 1.0, "TIR but Fresnel < 1: {cos} {n1} {n2}");
        assert_eq!(fresnel_schlick(cos, n1, n2), 1.0, "TIR but Schlick < 1: {cos} {n1} {n2}");
    }
}

fn sin_to(a: DVec3, n: DVec3) -> f64 {
    a.cross(n).length() / (a.length() * n.length())
}

/// The bounds of `tests/optics.rs` (derivations there).
fn unit_input(iv: Vec3, nv: Vec3, n1f: f32, n2f: f32) {
    let what = (iv, nv, n1f, n2f);
    let (i, n) = (iv.as_dvec3(), nv.as_dvec3());
    let (n1, n2) = (n1f as f64, n2f as f64);
    let eta = n1 / n2;
    // Reflection: unit, coplanar, same angle, each within 8u.
    let r = reflect(iv, nv).as_dvec3();
    let bound = 8.0 * U;
    assert!((r.length() - 1.0).abs() <= bound, "reflect not unit: {what:?} -> {r}");
    assert!(i.cross(n).dot(r).abs() / r.length() <= bound, "reflect not coplanar: {what:?} -> {r}");
    assert!((r.dot(n) / r.length() + i.dot(n)).abs() <= bound, "reflect angle: {what:?} -> {r}");
    // Refraction and TIR.
    let cos = iv.dot(nv);
    let tir = total_internal_reflection(cos, n1f, n2f);
    let t = refract(iv, nv, n1f, n2f);
    assert_eq!(t.is_none(), tir, "refract {t:?} but TIR = {tir} for {what:?}");
    if let Some(t) = t {
        let t = t.as_dvec3();
        let unit_bound = (8.0 * eta * eta + 4.0 * eta + 4.0) * U;
        assert!((t.length() - 1.0).abs() <= unit_bound, "refract not unit: {what:?} -> {t}");
        let snell = (n1 * sin_to(i, n) - n2 * sin_to(t, n)).abs();
        assert!(snell <= U * (4.0 * n1 + 2.0 * n2) + n1 * unit_bound, "Snell off by {snell}: {what:?} -> {t}");
        assert!(i.cross(n).dot(t).abs() / t.length() <= U * (2.0 * eta + 3.0), "refract not coplanar: {what:?}");
        let far = if cos <= 0.0 { -n } else { n };
        assert!(-t.dot(far) <= U * (2.0 * eta + 4.0), "refracted back to the incident side: {what:?} -> {t}");
    }
    // Exact Fresnel against f64 (`fresnel_bound` of tests/optics.rs).
    let c = (cos.abs().min(1.0)) as f64;
    let sin2_t = eta * eta * (1.0 - c * c);
    let r32 = fresnel_dielectric(cos, n1f, n2f) as f64;
    if sin2_t <= 1.0 && !tir {
        let ct = (1.0 - sin2_t).sqrt();
        let rs = (n1 * c - n2 * ct) / (n1 * c + n2 * ct);
        let rp = (n2 * c - n1 * ct) / (n2 * c + n1 * ct);
        let exact = 0.5 * (rs * rs + rp * rp);
        let delta = 6.0 * eta * eta * U;
        let dct = if ct > 0.0 { (delta / ct).min(delta.sqrt()) } else { delta.sqrt() } + 2.0 * U * ct;
        let a = |na: f64, nb: f64| {
            let far = 2.0 * nb / (na * c);
            if ct > 0.0 { (0.5 / ct).min(far) } else { far }
        };
        let bound = 16.0 * U + dct * (a(n1, n2) + a(n2, n1));
        if exact.is_finite() {
            assert!((r32 - exact).abs() <= bound, "Fresnel {r32} vs f64 {exact} (bound {bound}): {what:?}");
        }
    }
    // The TIR predicate is right up to its rounding (≤ 6η²u in sin²θ₂).
    let s64 = eta * eta * (1.0 - (cos as f64).powi(2));
    if (s64 - 1.0).abs() > 6.0 * eta * eta * U {
        assert_eq!(tir, s64 > 1.0, "TIR misclassified: sin²θ₂ = {s64} (f64) for {what:?}");
    }
}
