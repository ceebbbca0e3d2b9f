//! Double-double arithmetic (≈ 106 significant bits): the high-precision
//! reference for polynomial roots. Dekker (1971), Knuth's TwoSum, and the
//! FMA-based TwoProduct; the "sloppy" sum and division of Bailey's QD library,
//! whose relative error is a few 2⁻¹⁰⁶ (Joldes, Muller & Popescu 2017) — far
//! below anything an f64 or f32 solver can reach.

use core::cmp::Ordering;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// hi + lo with |lo| ≤ ulp(hi)/2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dd {
    pub hi: f64,
    pub lo: f64,
}

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[inline]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl Dd {
    pub const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };
    pub const ONE: Dd = Dd { hi: 1.0, lo: 0.0 };

    pub fn new(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    pub fn abs(self) -> Dd {
        if self.hi < 0.0 || (self.hi == 0.0 && self.lo < 0.0) { -self } else { self }
    }

    pub fn is_negative(self) -> bool {
        self.hi < 0.0 || (self.hi == 0.0 && self.lo < 0.0)
    }

    pub fn is_zero(self) -> bool {
        self.hi == 0.0 && self.lo == 0.0
    }

    /// 10ⁿ by binary powering (relative error a few 2⁻¹⁰⁶).
    pub fn pow10(n: i32) -> Dd {
        let mut base = Dd::new(10.0);
        let mut e = n.unsigned_abs();
        let mut acc = Dd::ONE;
        while e > 0 {
            if e & 1 == 1 {
                acc = acc * base;
            }
            base = base * base;
            e >>= 1;
        }
        if n < 0 { Dd::ONE / acc } else { acc }
    }

    /// A decimal such as "2.003", "1E154", "-1E6", to double-double precision.
    pub fn parse(s: &str) -> Dd {
        let s = s.trim();
        let (neg, s) = match s.strip_prefix('-') {
            Some(r) => (true, r),
            None => (false, s),
        };
        let (mant, exp) = match s.find(['e', 'E']) {
            Some(i) => (&s[..i], s[i + 1..].parse::<i32>().unwrap()),
            None => (s, 0),
        };
        let (int, frac) = match mant.find('.') {
            Some(i) => (&mant[..i], &mant[i + 1..]),
            None => (mant, ""),
        };
        let mut digits = Dd::ZERO;
        for ch in int.chars().chain(frac.chars()) {
            digits = digits * Dd::new(10.0) + Dd::new(ch.to_digit(10).unwrap() as f64);
        }
        let v = digits * Dd::pow10(exp - frac.len() as i32);
        if neg { -v } else { v }
    }
}

impl Add for Dd {
    type Output = Dd;
    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        Dd { hi, lo }
    }
}

impl Neg for Dd {
    type Output = Dd;
    fn neg(self) -> Dd {
        Dd { hi: -self.hi, lo: -self.lo }
    }
}

impl Sub for Dd {
    type Output = Dd;
    fn sub(self, o: Dd) -> Dd {
        self + -o
    }
}

impl Mul for Dd {
    type Output = Dd;
    fn mul(self, o: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, o.hi);
        let e = e + (self.hi * o.lo + self.lo * o.hi);
        let (hi, lo) = quick_two_sum(p, e);
        Dd { hi, lo }
    }
}

impl Div for Dd {
    type Output = Dd;
    fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self - o * Dd::new(q1);
        let q2 = r.hi / o.hi;
        let r = r - o * Dd::new(q2);
        let q3 = r.hi / o.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        Dd { hi, lo } + Dd::new(q3)
    }
}

impl PartialOrd for Dd {
    fn partial_cmp(&self, o: &Dd) -> Option<Ordering> {
        match self.hi.partial_cmp(&o.hi)? {
            Ordering::Equal => self.lo.partial_cmp(&o.lo),
            ord => Some(ord),
        }
    }
}

/// A real polynomial Σ cᵢ xⁱ with f64 coefficients, evaluated in double-double
/// without overflow: for |x| > 1 as xⁿ·r(1/x), r the reversed polynomial. Every
/// quantity returned is a scale-free ratio, so the whole f64 range is usable.
pub struct DdPoly {
    pub c: Vec<f64>,
}

impl DdPoly {
    pub fn degree(&self) -> usize {
        self.c.len() - 1
    }

    /// (s, m, t): p(x)/S(x), S(x) = Σ|cᵢ||x|ⁱ (so |p|/S is the relative size of the
    /// value against the terms it sums: Horner's error bound is γ(2n) of S), and
    /// x·p′(x)/S(x); m = p(x)'s sign (−1, 0, 1) exactly as the double-double value
    /// says.
    pub fn ratios(&self, x: Dd) -> (f64, i32, f64) {
        let n = self.degree();
        let (p, dp, s);
        if x.abs() <= Dd::ONE {
            let (mut a, mut d, mut m) = (Dd::ZERO, Dd::ZERO, Dd::ZERO);
            let ax = x.abs();
            for &c in self.c.iter().rev() {
                d = d * x + a;
                a = a * x + Dd::new(c);
                m = m * ax + Dd::new(c.abs());
            }
            (p, dp, s) = (a, d * x, m);
        } else {
            // p(x) = xⁿ r(y), x·p′(x) = xⁿ (n r(y) − y r′(y)), S(x) = |x|ⁿ R(|y|).
            let y = Dd::ONE / x;
            let ay = y.abs();
            let (mut r, mut dr, mut m) = (Dd::ZERO, Dd::ZERO, Dd::ZERO);
            for &c in self.c.iter() {
                dr = dr * y + r;
                r = r * y + Dd::new(c);
                m = m * ay + Dd::new(c.abs());
            }
            let sign = if x.is_negative() && n % 2 == 1 { -1.0 } else { 1.0 };
            let xn_sign = Dd::new(sign);
            (p, dp, s) = (r * xn_sign, (Dd::new(n as f64) * r - y * dr) * xn_sign, m);
        }
        let sign = if p.is_zero() {
            0
        } else if p.is_negative() {
            -1
        } else {
            1
        };
        ((p / s).to_f64(), sign, (dp / s).to_f64())
    }

    pub fn derivative(&self) -> DdPoly {
        DdPoly { c: (1..self.c.len()).map(|i| self.c[i] * i as f64).collect() }
    }

    /// The relative condition number of a root x: S(x)/|x·p′(x)|.
    pub fn condition(&self, x: f64) -> f64 {
        let (_, _, t) = self.ratios(Dd::new(x));
        1.0 / t.abs()
    }
}

/// Bisection in double-double between a and b (p(a), p(b) of opposite signs)
/// down to a relative width of 1e-30.
pub fn bisect(p: &DdPoly, mut a: Dd, mut b: Dd) -> Dd {
    let sa = p.ratios(a).1;
    for _ in 0..400 {
        let m = (a + b) * Dd::new(0.5);
        let sm = p.ratios(m).1;
        if sm == 0 {
            return m;
        }
        if sm == sa {
            a = m;
        } else {
            b = m;
        }
        if (b - a).abs().to_f64() <= 1e-30 * m.abs().to_f64() {
            break;
        }
    }
    (a + b) * Dd::new(0.5)
}
