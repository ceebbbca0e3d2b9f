//! Target `torus`: the ring torus (the quartic solved by the guaranteed bracketed
//! root finder with the factored F's signs) against arbitrary rays, alone and
//! under an arbitrary transform.
//!
//! Checked: the `Shape` contract ([`crate::contract`]); and the bound `Torus`
//! documents, with E = u·(R + r) (`src/shape/torus.rs`, "The quartic, and its
//! error bound"):
//!
//! - **sound**: the exact point o + t·d at a returned t lies within
//!   |D − r| ≤ 24·E + u·|t|·|d| of the surface (D the distance to the core
//!   circle, in f64);
//! - **complete**: a line that starts certainly outside the tube (D − r beyond
//!   that bound at the start of its interval inside the bounding sphere) and
//!   dips deeper than the bound into it before t_max is hit, no later than the
//!   deep point.

use crate::contract::{Expect, U, check_query};
use crate::input::{magnitude, moderate, ray_at};
use crate::shapes::transform;
use arbitrary::{Result, Unstructured};
use lancer::glam::{DVec3, Vec3};
use lancer::{Instance, Ray, Torus};

/// The documented bound's factor of E.
pub const MARGIN: f64 = 24.0;

/// Panics if the torus decoded from `data` breaks its contract for a ray.
pub fn check(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let _ = run(&mut u);
}

fn run(u: &mut Unstructured) -> Result<()> {
    let scale = if u.ratio(1u8, 4u8)? { magnitude(u, 20)? } else { magnitude(u, 3)? };
    let big = scale;
    let ratio = match u.int_in_range(0u8..=3)? {
        0 => 1.0 - 10f32.powi(-u.int_in_range(1..=7)?),
        1 => 10f32.powi(-u.int_in_range(1..=7)?),
        _ => 0.05 + 0.9 * moderate(u)?.abs() / 8.0,
    };
    let Some(torus) = Torus::new(big, big * ratio) else { return Ok(()) };
    let what = format!("Torus::new({big:e}, {:e})", big * ratio);
    let under = if u.ratio(1u8, 4u8)? { transform(u, scale)? } else { None };
    for _ in 0..8 {
        // Aim at points of the tube: on the core circle, the outer equator, the top.
        let phi = moderate(u)? * core::f32::consts::PI;
        let target = match u.int_in_range(0u8..=2)? {
            0 => Vec3::new(phi.cos(), 0.0, phi.sin()) * big,
            1 => Vec3::new(phi.cos(), 0.0, phi.sin()) * (big + torus.minor()),
            _ => Vec3::new(phi.cos() * big, torus.minor(), phi.sin() * big),
        };
        let ray = ray_at(u, target, big)?;
        match &under {
            None => {
                let hit = check_query(&torus, &ray, Expect { barycentric: false, in_bounds: true }, &what);
                check_bound(&torus, &ray, hit.map(|h| h.t), &what);
            }
            Some((xf, desc)) => {
                let inst = Instance::new(torus, *xf);
                check_query(&inst, &ray, Expect::default(), &format!("Instance<{what}> by {desc}"));
            }
        }
        if u.is_empty() {
            break;
        }
    }
    Ok(())
}

/// D − r at the f64 point o + t·d (torus frame: centred, axis y).
fn phi(torus: &Torus, o: DVec3, d: DVec3, t: f64) -> f64 {
    let p = o + d * t;
    let rho = (p.x * p.x + p.z * p.z).sqrt();
    ((rho - torus.major() as f64).powi(2) + p.y * p.y).sqrt() - torus.minor() as f64
}

fn check_bound(torus: &Torus, ray: &Ray, hit: Option<f32>, what: &str) {
    if !ray.is_valid() {
        return;
    }
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let (big, small) = (torus.major() as f64, torus.minor() as f64);
    let e = U * (big + small);
    // t itself is an f32: rounded by u·|t|, or by half the subnormal spacing
    // 2⁻¹⁵⁰ when it is that small (a huge direction: t ≈ 10⁻⁴² was seen).
    let bound = |t: f64| MARGIN * e + (U * t.abs() + f64::from(f32::from_bits(1)) / 2.0) * d.length();
    if let Some(t) = hit {
        let t = t as f64;
        let off = phi(torus, o, d, t);
        assert!(off.abs() <= bound(t), "false hit: D − r = {off:e} > {:e} at t = {t:e}: {what} {ray:?}", bound(t));
    }
    // Completeness, on the bounding sphere's chord.
    let (a, h, c) = (d.dot(d), o.dot(d), o.dot(o) - (big + small) * (big + small));
    let disc = h * h - a * c;
    if !(disc > 0.0 && a.is_finite() && a > 0.0) {
        return;
    }
    let (t_in, t_out) = ((-h - disc.sqrt()) / a, (-h + disc.sqrt()) / a);
    // A crossing beyond ±f32::MAX cannot be reported as an f32 t: unscored.
    let big_t = f32::MAX as f64;
    let (t0, t1) = (t_in.max(ray.t_min as f64).max(-big_t), t_out.min(ray.t_max as f64).min(big_t));
    if t0.partial_cmp(&t1) != Some(core::cmp::Ordering::Less) || !t0.is_finite() || phi(torus, o, d, t0) <= bound(t0) {
        return;
    }
    // The deepest of 256 samples along the chord.
    let (mut deep_t, mut deep) = (t0, f64::INFINITY);
    for k in 1..256 {
        let t = t0 + (t1 - t0) * k as f64 / 256.0;
        let v = phi(torus, o, d, t) + bound(t);
        if v < deep {
            (deep_t, deep) = (t, v);
        }
    }
    if deep >= 0.0 {
        return;
    }
    let first_deep = (1..256)
        .map(|k| t0 + (t1 - t0) * k as f64 / 256.0)
        .find(|&t| phi(torus, o, d, t) + bound(t) < 0.0)
        .unwrap_or(deep_t);
    match hit {
        Some(t) => assert!(
            (t as f64) <= first_deep + 4.0 * U * first_deep.abs(),
            "late hit t = {t:e}: the line is inside the tube by more than the bound at {first_deep:e}: {what} {ray:?}"
        ),
        None => panic!(
            "false miss: the line is inside the tube by {:e} beyond the bound at t = {first_deep:e}: {what} {ray:?}",
            -deep
        ),
    }
}
