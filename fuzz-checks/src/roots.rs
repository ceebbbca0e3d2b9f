//! Target `roots`: the stable quadratic and the guaranteed degree ≤ 4 solver.
//!
//! Quadratic (`solve_quadratic`, `solve_quadratic_half_b`): never a NaN root,
//! roots ordered; where no product can overflow or underflow (every non-zero
//! coefficient in [10⁻¹², 10¹²]) real roots exist exactly when the exact
//! discriminant (`reference::quadratic`) is ≥ 0 — Kahan's difference of products
//! is within 1.5 ulp *relative*, so its sign is exact — and each root is within
//! 8u of the reference (q-form: √Δ, a same-signed sum and one division each,
//! ≈ 4.3u, see `src/numeric/quadratic.rs`).
//!
//! Polynomials (`polynomial_roots`, `polynomial_roots_in`, f32): at most four
//! roots, finite, ascending, inside the interval; **sound** — each root x̂ is an
//! end of a bracket of width ≤ 2u·|x̂| (or two adjacent floats) over which the
//! computed p changes sign, so in f64 (whose evaluation of the f32 polynomial is
//! ~10⁹ times more accurate) p either changes sign within x̂ ± 3u·|x̂| or comes
//! within twice the f32 Horner bound of 0 there; **complete** — every root of the
//! f64 solver on the same coefficients whose predicted f32 error
//! 2u·|x| + γ(2n)·Σ|cᵢ||x|ⁱ/|p′(x)| (the module's guarantee) is well below its
//! distance to the other roots and the interval ends is matched by an f32 root
//! within twice that error.

use crate::contract::U;
use crate::input::{magnitude, moderate, wild_f32};
use arbitrary::{Result, Unstructured};
use lancer::numeric::{polynomial_roots, polynomial_roots_in, solve_quadratic, solve_quadratic_half_b};
use lancer::reference::quadratic;

/// Panics if a solver breaks its contract for coefficients from `data`.
pub fn check(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let _ = run(&mut u);
}

fn run(u: &mut Unstructured) -> Result<()> {
    while !u.is_empty() {
        let c = coefficients(u)?;
        check_quadratic(c[0], c[1], c[2]);
        let degree = u.int_in_range(1usize..=4)?;
        let coeffs = &c[..=degree];
        let (lo, hi) = match u.int_in_range(0u8..=3)? {
            0 => (f32::MIN, f32::MAX),
            1 => (-magnitude(u, 30)?, magnitude(u, 30)?),
            2 => (moderate(u)?, moderate(u)? + magnitude(u, 4)?),
            _ => (wild_f32(u)?, wild_f32(u)?),
        };
        check_polynomial(coeffs, Some((lo, hi)));
        check_polynomial(coeffs, None);
        // The f64 solver: the contract only (it is the reference above).
        let c64: Vec<f64> = coeffs.iter().map(|&x| x as f64).collect();
        for r in [polynomial_roots(&c64), polynomial_roots_in(&c64, lo as f64, hi as f64)] {
            let s = r.as_slice();
            assert!(s.len() <= 4 && s.iter().all(|x| x.is_finite()), "f64 roots {s:?} of {c64:?}");
            assert!(s.windows(2).all(|w| w[0] <= w[1]), "f64 roots not ascending: {s:?} of {c64:?}");
        }
    }
    Ok(())
}

/// Five coefficients (c[i] multiplies xⁱ): arbitrary, or expanded from up to four
/// chosen roots (multiple and clustered roots), rounded to f32.
fn coefficients(u: &mut Unstructured) -> Result<[f32; 5]> {
    if u.arbitrary()? {
        let mut c = [0.0f32; 5];
        for x in &mut c {
            *x = if u.ratio(1u8, 4u8)? { 0.0 } else { wild_f32(u)? };
        }
        return Ok(c);
    }
    let k = u.int_in_range(1usize..=4)?;
    let scale = magnitude(u, 10)?;
    let mut p = vec![(moderate(u)? as f64).max(1e-3) * magnitude(u, 6)? as f64];
    let mut last = moderate(u)? as f64 * scale as f64;
    for _ in 0..k {
        // A new root, or one near (or at) the previous one.
        let r = match u.int_in_range(0u8..=2)? {
            0 => moderate(u)? as f64 * scale as f64,
            1 => last,
            _ => last * (1.0 + moderate(u)? as f64 * 10f64.powi(-u.int_in_range(1..=12)?)),
        };
        last = r;
        // p ← p·(x − r)
        let mut next = vec![0.0; p.len() + 1];
        for (i, &a) in p.iter().enumerate() {
            next[i + 1] += a;
            next[i] -= a * r;
        }
        p = next;
    }
    let mut c = [0.0f32; 5];
    for (i, &a) in p.iter().enumerate() {
        c[i] = a as f32;
    }
    Ok(c)
}

/// Whether x is zero or in [10⁻¹², 10¹²] in magnitude.
fn safe(x: f32) -> bool {
    x == 0.0 || (1e-12..=1e12).contains(&x.abs())
}

fn check_quadratic(c: f32, b: f32, a: f32) {
    for (name, got, bb) in [
        ("solve_quadratic", solve_quadratic(a, b, c), b),
        ("solve_quadratic_half_b", solve_quadratic_half_b(a, b, c), 2.0 * b),
    ] {
        if let Some((t0, t1)) = got {
            assert!(!t0.is_nan() && !t1.is_nan() && t0 <= t1, "{name}({a}, {b}, {c}) = {got:?}");
        }
        if !(safe(a) && safe(b) && safe(c) && bb.is_finite()) {
            continue;
        }
        let want = quadratic(a, bb, c);
        match (want.and_then(|w| w.roots), got) {
            (None, None) => {}
            (Some((w0, w1)), Some((t0, t1))) => {
                let tol = |w: f64| 8.0 * U * w.abs() + 4.0 * f64::EPSILON * w.abs();
                assert!(
                    (t0 as f64 - w0).abs() <= tol(w0) && (t1 as f64 - w1).abs() <= tol(w1),
                    "{name}({a}, {b}, {c}) = {got:?}, reference ({w0}, {w1})"
                );
            }
            (w, g) => {
                // a = b = 0 has no isolated root in both; otherwise disagreement.
                panic!(
                    "{name}({a}, {b}, {c}) = {g:?}, reference {w:?} (discriminant {:?})",
                    want.map(|w| w.discriminant)
                )
            }
        }
    }
}

/// γ(k) of f32.
fn gamma32(k: u32) -> f64 {
    let k = k as f64;
    k * U / (1.0 - k * U)
}

fn eval64(c: &[f32], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci as f64)
}

/// Σ|cᵢ||x|ⁱ.
fn magnitude_sum(c: &[f32], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x.abs() + (ci as f64).abs())
}

fn check_polynomial(c: &[f32], interval: Option<(f32, f32)>) {
    let roots = match interval {
        Some((lo, hi)) => polynomial_roots_in(c, lo, hi),
        None => polynomial_roots(c),
    };
    let r = roots.as_slice();
    let what = format!("roots {r:?} of {c:?} in {interval:?}");
    assert!(r.len() <= 4 && r.iter().all(|x| x.is_finite()), "{what}");
    assert!(r.windows(2).all(|w| w[0] <= w[1]), "not ascending: {what}");
    if let Some((lo, hi)) = interval {
        assert!(r.iter().all(|&x| x >= lo && x <= hi), "outside the interval: {what}");
    }
    let n = c.iter().rposition(|&x| x != 0.0).unwrap_or(0) as u32;
    if n == 0 || c.iter().any(|x| !x.is_finite()) {
        assert!(r.is_empty(), "roots of a constant or non-finite polynomial: {what}");
        return;
    }
    // Horner's bound, plus underflow: each of the 2n operations may also lose
    // up to half the smallest subnormal (2⁻¹⁵⁰), amplified by the later
    // multiplications by x.
    let noise32 =
        |x: f64| gamma32(2 * n + 1) * magnitude_sum(c, x) + (2 * n) as f64 * 1.5e-45 * (1.0 + x.abs()).powi(n as i32);
    let noise64 = |x: f64| 4.0 * (2 * n + 1) as f64 * f64::EPSILON * magnitude_sum(c, x);
    // Soundness.
    for &x in r {
        let x = x as f64;
        let w = 3.0 * U * x.abs() + 3.0e-45;
        let pts = [x - w, x, x + w];
        let vals = pts.map(|p| eval64(c, p));
        let change = vals[0].signum() != vals[2].signum() || vals.contains(&0.0);
        let near = pts.iter().zip(vals).any(|(&p, v)| v.abs() <= 2.0 * noise32(p) + noise64(p));
        assert!(change || near, "x = {x} is no root: p = {vals:?} around it, noise {}: {what}", noise32(x));
    }
    // Completeness against the f64 solver.
    let c64: Vec<f64> = c.iter().map(|&x| x as f64).collect();
    let (lo, hi) = interval.map_or((f64::NEG_INFINITY, f64::INFINITY), |(a, b)| (a as f64, b as f64));
    let reference = match interval {
        Some(_) => polynomial_roots_in(&c64, lo, hi),
        None => polynomial_roots(&c64),
    };
    let refs = reference.as_slice();
    for (k, &x) in refs.iter().enumerate() {
        if !(x == 0.0 || (1e-30..=1e30).contains(&x.abs())) {
            continue;
        }
        let dp = c.iter().enumerate().skip(1).rev().fold(0.0, |acc, (i, &ci)| acc * x + i as f64 * ci as f64);
        if dp == 0.0 || !dp.is_finite() {
            continue;
        }
        // The guarantee's error, plus the underflow floor of the f32 evaluation
        // (below ~10⁻⁴⁴ every computed value is 0: a root can only be placed
        // where |p| rises above it).
        let floor = (2 * n) as f64 * 1.5e-45 * (1.0 + x.abs()).powi(n as i32);
        let err = 2.0 * U * x.abs() + (gamma32(2 * n) * magnitude_sum(c, x) + 2.0 * floor) / dp.abs() + 1e-44;
        let gap = refs
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != k)
            .map(|(_, &y)| (y - x).abs())
            .chain([(x - lo).abs(), (hi - x).abs()])
            .fold(f64::INFINITY, f64::min);
        // (NaN err or gap: no claim either.)
        if (16.0 * err).partial_cmp(&gap) != Some(core::cmp::Ordering::Less) {
            continue;
        }
        assert!(
            r.iter().any(|&y| (y as f64 - x).abs() <= 2.0 * err),
            "missed the root {x} (f64 solver, predicted f32 error {err:e}, gap {gap:e}): {what}"
        );
    }
}
