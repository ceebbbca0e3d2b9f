//! The quartic solvers on the 24 hard cases of Orellana & De Michele, "Algorithm
//! 1010: Boosting Efficiency in Solving Quartic Equations with No Compromise in
//! Accuracy" (ACM TOMS 46(2), 2020, Table 1): widely spread roots, clustered
//! roots, multiple roots, complex pairs of very different sizes. Both solvers run
//! in f64 (the cases need its range: roots up to 10¹⁵⁴).
//!
//! The coefficients are formed from the nominal roots in double-double and rounded
//! to f64, as O&DM form them in multiprecision. The reference real roots are those
//! of the *rounded* polynomial, found in double-double (sign changes of p located
//! on a dense logarithmic grid and bisected; double roots as sign changes of p′
//! where p vanishes), so that the solvers' own error is measured; the error against
//! the nominal roots (O&DM's figure, which includes the rounding of the
//! coefficients) is printed too.
//!
//! Asserted for the guaranteed solver (`polynomial_roots`), per the bound in
//! `src/numeric/polynomial_roots.rs`:
//! - every returned root x̂ has a residual |p(x̂)|/S(x̂) ≤ 2·(γ(9) + 2u·|x̂p′(x̂)|/S(x̂))
//!   (S = Σ|cᵢ||x|ⁱ): it lies within 2u|x̂| of a point where rounding hides p's sign;
//! - every simple reference root x* is found, within 2·(2u + γ(9)·κ(x*)) relative
//!   (κ the root's condition number), when that is below 10⁻³.
//!
//! Ferrari's failures are counted and printed, not asserted away:
//! `cargo test --test quartic -- --nocapture` prints the table.

mod common;

use common::dd::{Dd, DdPoly, bisect};
use lancer::numeric::{Real, Roots, ferrari_quartic_roots, polynomial_roots, polynomial_roots_in};
use proptest::prelude::*;

const U: f64 = f64::EPSILON / 2.0;

struct Case {
    id: u32,
    what: &'static str,
    /// Nominal roots (re, im) as decimals; empty for the cases given by coefficients.
    roots: Vec<(Dd, Dd)>,
    coeffs: [f64; 5],
}

/// A nominal root (re, im).
type Root = (Dd, Dd);

fn d(s: &str) -> Dd {
    Dd::parse(s)
}

/// The monic polynomial with the given roots (conjugate pairs as real quadratic
/// factors x² − 2re·x + re² + im²), in double-double, rounded to f64.
fn from_roots(roots: &[(Dd, Dd)]) -> [f64; 5] {
    let mut poly = vec![Dd::ONE]; // ascending
    let mul = |poly: &Vec<Dd>, factor: &[Dd]| -> Vec<Dd> {
        let mut out = vec![Dd::ZERO; poly.len() + factor.len() - 1];
        for (i, &a) in poly.iter().enumerate() {
            for (j, &b) in factor.iter().enumerate() {
                out[i + j] = out[i + j] + a * b;
            }
        }
        out
    };
    let mut i = 0;
    while i < roots.len() {
        let (re, im) = roots[i];
        if im.is_zero() {
            poly = mul(&poly, &[-re, Dd::ONE]);
            i += 1;
        } else {
            // The conjugate follows in the list.
            poly = mul(&poly, &[re * re + im * im, Dd::new(-2.0) * re, Dd::ONE]);
            i += 2;
        }
    }
    let mut c = [0.0; 5];
    for (k, v) in poly.iter().enumerate() {
        c[k] = v.to_f64();
    }
    c
}

fn cases() -> Vec<Case> {
    let z = Dd::ZERO;
    let real = |xs: &[&str]| xs.iter().map(|s| (d(s), z)).collect::<Vec<_>>();
    let pair = |re: &str, im: &str| vec![(d(re), d(im)), (d(re), -d(im))];
    let cat = |a: Vec<(Dd, Dd)>, b: Vec<(Dd, Dd)>| a.into_iter().chain(b).collect::<Vec<_>>();
    let mut list: Vec<(u32, &'static str, Vec<Root>)> = vec![
        (1, "real, spread 1e9..1", real(&["1E9", "1E6", "1E3", "1"])),
        (2, "real, clustered 2..2.003", real(&["2.003", "2.002", "2.001", "2"])),
        (3, "real, 1e53..1e47", real(&["1E53", "1E50", "1E49", "1E47"])),
        (4, "real, 1e14, 2, 1, -1", real(&["1E14", "2", "1", "-1"])),
        (5, "real, -2e7, 1e7, 1, -1", real(&["-2E7", "1E7", "1", "-1"])),
        (6, "1e7, -1e6, 1 +- i", cat(real(&["1E7", "-1E6"]), pair("1", "1"))),
        (7, "-7, -4, -1e6 +- 1e5 i", cat(real(&["-7", "-4"]), pair("-1E6", "1E5"))),
        (8, "1e8, 11, 1e3 +- i", cat(real(&["1E8", "11"]), pair("1E3", "1"))),
        (9, "1e7 +- 1e6 i, 1 +- 2i", cat(pair("1E7", "1E6"), pair("1", "2"))),
        (10, "1e4 +- 3i, -7 +- 1e3 i", cat(pair("1E4", "3"), pair("-7", "1E3"))),
        (11, "1.001 +- 4.998i, 1 +- 5.001i", cat(pair("1.001", "4.998"), pair("1.000", "5.001"))),
        (12, "1e3 +- 3i, 1e3 +- i", cat(pair("1E3", "3"), pair("1E3", "1"))),
        (13, "2 +- 1e4 i, 1 +- 1e3 i", cat(pair("2", "1E4"), pair("1", "1E3"))),
        (14, "1000 quadruple", real(&["1000", "1000", "1000", "1000"])),
        (15, "1000 triple, 2^-48", {
            let mut r = real(&["1000", "1000", "1000"]);
            r.push((Dd::new(2f64.powi(-48)), z));
            r
        }),
        (16, "1e16 +- 1e7 i, 1 +- 0.1i", cat(pair("1E16", "1E7"), pair("1", "0.1"))),
        (17, "real, 1e4, 10001, 10010, 10100", real(&["10000", "10001", "10010", "10100"])),
        (18, "4e5 +- 3e2 i, 3e4 +- 7e3 i", cat(pair("4E5", "3E2"), pair("3E4", "7E3"))),
        (19, "1e44, 1e30 double, 1", real(&["1E44", "1E30", "1E30", "1.0"])),
        (20, "1e14, 1e7 double, 1", real(&["1E14", "1E7", "1E7", "1.0"])),
        (21, "1e15, 1e7 double, 1", real(&["1E15", "1E7", "1E7", "1.0"])),
        (22, "1e154, 1e152, 10, 1", real(&["1E154", "1E152", "10.0", "1.0"])),
    ];
    let mut out: Vec<Case> = list
        .drain(..)
        .map(|(id, what, roots)| {
            let coeffs = from_roots(&roots);
            Case { id, what, roots, coeffs }
        })
        .collect();
    // 23: O&DM's ill-conditioned case, given by its coefficients.
    out.push(Case {
        id: 23,
        what: "x^4 + x^3 + x^2 + 3/8 x + 0.001",
        roots: vec![],
        coeffs: [0.001, 0.375, 1.0, 1.0, 1.0],
    });
    // 24: roots 1, 1/S and ±S for S = 1e30, from the coefficients.
    let s = d("1E30");
    let inv = Dd::ONE / s;
    let c24 = [-s, s * s + s, inv - s * s, -(Dd::ONE + inv), Dd::ONE];
    out.push(Case {
        id: 24,
        what: "1, 1e-30, +-1e30",
        roots: vec![(Dd::ONE, z), (inv, z), (s, z), (-s, z)],
        coeffs: c24.map(|x| x.to_f64()),
    });
    out
}

/// The real roots of the rounded polynomial in double-double, with multiplicity
/// (1 for a sign change, 2 for an even root found as an extremum where p vanishes).
fn reference_roots(c: &[f64; 5], hints: &[f64]) -> Vec<(f64, u32)> {
    let p = DdPoly { c: c.to_vec() };
    let dp = p.derivative();
    let mut grid: Vec<f64> = vec![0.0];
    for k in -2500..=8000 {
        let x = 10f64.powf(k as f64 / 50.0);
        grid.push(x);
        grid.push(-x);
    }
    let mut sorted_hints: Vec<f64> = hints.to_vec();
    sorted_hints.sort_by(f64::total_cmp);
    for w in sorted_hints.windows(2) {
        grid.push(0.5 * (w[0] + w[1]));
    }
    for &h in hints {
        for j in 2..14 {
            let e = 10f64.powi(-j);
            grid.push(h * (1.0 + e));
            grid.push(h * (1.0 - e));
        }
    }
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    let mut out: Vec<(f64, u32)> = Vec::new();
    let mut prev: Option<(f64, i32, i32)> = None;
    for &x in &grid {
        let s = p.ratios(Dd::new(x)).1;
        let sd = dp.ratios(Dd::new(x)).1;
        if s == 0 {
            out.push((x, 1));
        }
        if let Some((x0, s0, sd0)) = prev {
            if s0 != 0 && s != 0 && s0 != s {
                out.push((bisect(&p, Dd::new(x0), Dd::new(x)).to_f64(), 1));
            } else if s0 == s && s != 0 && sd0 != 0 && sd != 0 && sd0 != sd {
                // An extremum without a sign change: a double root if p vanishes
                // there to double-double precision.
                let e = bisect(&dp, Dd::new(x0), Dd::new(x));
                let (ratio, _, _) = p.ratios(e);
                if ratio.abs() <= 1e-28 {
                    out.push((e.to_f64(), 2));
                }
            }
        }
        prev = Some((x, s, sd));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// What one solver did on one case.
struct Outcome {
    found: Vec<f64>,
    /// Max relative error against the reference roots (each reference root to the
    /// nearest found one), over the well-conditioned simple roots; None if none.
    err_exact: Option<f64>,
    /// Max relative error against the nominal real roots (O&DM's measure).
    err_nominal: Option<f64>,
    /// Well-conditioned simple reference roots not found within 1e-3.
    missed: usize,
    /// Found roots whose residual breaks the guaranteed solver's bound.
    spurious: usize,
}

fn rel(a: f64, b: f64) -> f64 {
    if b == 0.0 { a.abs() } else { ((a - b) / b).abs() }
}

fn nearest(found: &[f64], x: f64) -> Option<f64> {
    found.iter().copied().min_by(|a, b| rel(*a, x).total_cmp(&rel(*b, x)))
}

fn residual_ok(p: &DdPoly, x: f64) -> bool {
    let (ratio, _, t) = p.ratios(Dd::new(x));
    ratio.abs() <= 2.0 * (<f64 as Real>::gamma(9) + 2.0 * U * t.abs())
}

fn assess(case: &Case, reference: &[(f64, u32)], found: Roots<f64>) -> Outcome {
    let p = DdPoly { c: case.coeffs.to_vec() };
    let found = found.as_slice().to_vec();
    let mut err_exact: Option<f64> = None;
    let mut missed = 0;
    for &(x, mult) in reference {
        let kappa = p.condition(x);
        if mult != 1 || <f64 as Real>::gamma(9) * kappa > 1e-3 {
            continue;
        }
        match nearest(&found, x) {
            Some(y) if rel(y, x) < 1e-3 => err_exact = Some(err_exact.unwrap_or(0.0).max(rel(y, x))),
            _ => missed += 1,
        }
    }
    let nominal: Vec<f64> = case.roots.iter().filter(|(_, im)| im.is_zero()).map(|(re, _)| re.to_f64()).collect();
    let err_nominal = if nominal.is_empty() || found.is_empty() {
        None
    } else {
        Some(nominal.iter().map(|&x| rel(nearest(&found, x).unwrap(), x)).fold(0.0, f64::max))
    };
    let spurious = found.iter().filter(|&&x| !residual_ok(&p, x)).count();
    Outcome { found, err_exact, err_nominal, missed, spurious }
}

fn fmt(e: Option<f64>) -> String {
    e.map(|e| format!("{e:.1e}")).unwrap_or_else(|| "-".into())
}

#[test]
fn orellana_de_michele_table() {
    println!(
        "| case | roots | real roots (reference) | guaranteed: found, err vs exact, err vs nominal | ferrari: found, err vs exact, err vs nominal, failures |"
    );
    println!("|---|---|---|---|---|");
    let mut ferrari_failures = 0;
    for case in cases() {
        let hints: Vec<f64> = case.roots.iter().map(|(re, _)| re.to_f64()).collect();
        let reference = reference_roots(&case.coeffs, &hints);
        let p = DdPoly { c: case.coeffs.to_vec() };
        let g = assess(&case, &reference, polynomial_roots(&case.coeffs));
        let f = assess(&case, &reference, ferrari_quartic_roots(&case.coeffs));
        // Multiple roots come back from the reference as clusters of sign changes
        // within its own rounding: shown as distinct values within 1e-6.
        let mut distinct: Vec<f64> = Vec::new();
        for &(x, _) in &reference {
            if distinct.last().is_none_or(|&y| rel(x, y) > 1e-6) {
                distinct.push(x);
            }
        }
        let ref_count =
            format!("{:?}", distinct.iter().map(|x| format!("{x:.4e}")).collect::<Vec<_>>()).replace('"', "");
        let failures = f.missed + f.spurious;
        ferrari_failures += (failures > 0) as u32;
        println!(
            "| {} | {} | {} | {}, {}, {} | {}, {}, {}, {} |",
            case.id,
            case.what,
            ref_count,
            g.found.len(),
            fmt(g.err_exact),
            fmt(g.err_nominal),
            f.found.len(),
            fmt(f.err_exact),
            fmt(f.err_nominal),
            if failures == 0 { "none".to_string() } else { format!("{} missed, {} spurious", f.missed, f.spurious) }
        );
        // The guarantee, root by root.
        for &x in &g.found {
            assert!(residual_ok(&p, x), "case {}: root {x:e} breaks the residual bound", case.id);
        }
        for &(x, mult) in &reference {
            let kappa = p.condition(x);
            let bound = 2.0 * (2.0 * U + <f64 as Real>::gamma(9) * kappa);
            if mult != 1 || bound > 1e-3 {
                continue;
            }
            let y = nearest(&g.found, x);
            assert!(
                y.is_some_and(|y| rel(y, x) <= bound),
                "case {}: root {x:e} (kappa {kappa:.1e}) found as {y:?}, bound {bound:.1e}",
                case.id
            );
        }
        assert_eq!(g.missed, 0, "case {}", case.id);
    }
    println!("ferrari failed on {ferrari_failures} of 24 cases");
}

/// The nominal roots that the rounding of the coefficients leaves simple and well
/// conditioned are those of the rounded polynomial to within u·κ: the reference
/// itself is checked against O&DM's statement of the cases.
#[test]
fn reference_agrees_with_the_nominal_roots() {
    for case in cases().iter().filter(|c| c.id <= 22) {
        let hints: Vec<f64> = case.roots.iter().map(|(re, _)| re.to_f64()).collect();
        let reference = reference_roots(&case.coeffs, &hints);
        let p = DdPoly { c: case.coeffs.to_vec() };
        let real: Vec<f64> = case.roots.iter().filter(|(_, im)| im.is_zero()).map(|(re, _)| re.to_f64()).collect();
        for &x in &real {
            let kappa = p.condition(x);
            if kappa * U > 1e-6 || real.iter().filter(|&&y| y == x).count() > 1 {
                continue; // multiple or badly conditioned: the rounding moves it
            }
            let r = reference.iter().map(|r| r.0).min_by(|a, b| rel(*a, x).total_cmp(&rel(*b, x)));
            assert!(r.is_some_and(|r| rel(r, x) <= 4.0 * U * kappa.max(1.0)), "case {}: {x:e} vs {r:?}", case.id);
        }
        let expected: usize = real.len();
        let got: u32 = reference.iter().map(|r| r.1).sum();
        if real.iter().all(|&x| real.iter().filter(|&&y| y == x).count() == 1) {
            assert_eq!(got as usize, expected, "case {}: {reference:?}", case.id);
        }
    }
}

// ---------------------------------------------------------------------------
// Random quartics with known, separated real roots, in f32 and f64.

fn from_real_roots<T: Real>(r: [f64; 4], scale: f64) -> [T; 5] {
    // Expanded in double-double would be exact-er; f64 then rounded to T is
    // enough here: the test measures against the roots of the *rounded*
    // coefficients through the residual, not against r.
    let e1 = r[0] + r[1] + r[2] + r[3];
    let e2 = r[0] * r[1] + r[0] * r[2] + r[0] * r[3] + r[1] * r[2] + r[1] * r[3] + r[2] * r[3];
    let e3 = r[0] * r[1] * r[2] + r[0] * r[1] * r[3] + r[0] * r[2] * r[3] + r[1] * r[2] * r[3];
    let e4 = r[0] * r[1] * r[2] * r[3];
    [e4, -e3, e2, -e1, 1.0].map(|x| T::from_f64(x * scale))
}

fn check_guarantee<T: Real>(c: &[T; 5], lo: T, hi: T) -> Result<Roots<T>, TestCaseError> {
    let roots = polynomial_roots_in(c, lo, hi);
    let p = DdPoly { c: c.iter().map(|x| x.to_f64()).collect() };
    let u = T::UNIT_ROUNDOFF.to_f64();
    let g = T::gamma(9).to_f64();
    for &x in roots.as_slice() {
        let (ratio, _, t) = p.ratios(Dd::new(x.to_f64()));
        prop_assert!(ratio.abs() <= 2.0 * (g + 2.0 * u * t.abs()), "root {x:?} of {c:?}: residual {ratio:e}");
        prop_assert!(x >= lo && x <= hi);
    }
    Ok(roots)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Every returned root keeps the residual bound; every root separated from
    /// its neighbours by more than 1e-3 relative is found.
    #[test]
    fn random_real_roots_f32(
        r0 in -100.0f64..100.0, gaps in proptest::array::uniform3(1e-2f64..50.0), scale in 1e-3f64..1e3,
    ) {
        let r = [r0, r0 + gaps[0], r0 + gaps[0] + gaps[1], r0 + gaps[0] + gaps[1] + gaps[2]];
        let c = from_real_roots::<f32>(r, scale);
        let roots = check_guarantee(&c, -1e3, 1e3)?;
        let p = DdPoly { c: c.iter().map(|&x| x as f64).collect() };
        for &x in &r {
            let kappa = p.condition(x);
            let bound = 2.0 * (2.0 * (f32::EPSILON as f64 / 2.0) + <f32 as Real>::gamma(9) as f64 * kappa);
            // Against the nominal root: add the coefficients' own rounding to f32,
            // which moves the root by up to u·κ.
            let bound = bound + 2.0 * (f32::EPSILON as f64 / 2.0) * kappa;
            if bound > 1e-2 { continue; }
            let y = roots.as_slice().iter().map(|&y| y as f64).min_by(|a, b| (a - x).abs().total_cmp(&(b - x).abs()));
            prop_assert!(y.is_some_and(|y| (y - x).abs() <= bound * x.abs().max(1e-30) + 1e-30),
                "root {x} (kappa {kappa:.1e}) not found within {bound:.1e}: {roots:?}");
        }
    }

    #[test]
    fn random_real_roots_f64(
        r0 in -1e6f64..1e6, gaps in proptest::array::uniform3(1e-3f64..1e6), scale in 1e-30f64..1e30,
    ) {
        let r = [r0, r0 + gaps[0], r0 + gaps[0] + gaps[1], r0 + gaps[0] + gaps[1] + gaps[2]];
        let c = from_real_roots::<f64>(r, scale);
        check_guarantee(&c, -1e8, 1e8)?;
    }

    /// Any coefficients at all (with NaN and infinities): no panic, no NaN root,
    /// roots inside the interval.
    #[test]
    fn arbitrary_coefficients(c in proptest::array::uniform5(proptest::num::f32::ANY)) {
        let roots = polynomial_roots(&c);
        for &x in roots.as_slice() { prop_assert!(x.is_finite()); }
        let roots = polynomial_roots_in(&c, -1.0, 1.0);
        for &x in roots.as_slice() { prop_assert!((-1.0..=1.0).contains(&x)); }
        let f = ferrari_quartic_roots(&c);
        prop_assert!(f.len() <= 4);
    }
}
