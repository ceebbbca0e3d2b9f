//! Reference irradiance of a disk light partly hidden by a convex occluder, in f64:
//! the converged answer the area-light strategies are measured against (tests and
//! `lancer soft-shadows`).
//!
//! Configuration: a receiving point with its normal up (+y), a one-sided disk light
//! of radius R facing down at height H above it, and an opaque convex polygon in the
//! plane at height h (0 < h < H) between them. With the planes parallel, cos θ_p =
//! cos θ_x = H/r, so the irradiance is E = L·∫ H²/(H² + ρ²)² dA over the visible part
//! of the disk, ρ the distance in the light's plane from the point straight above
//! the receiver. Seen from the receiver, the occluder projects onto the light's
//! plane as a convex polygon scaled by H/h, and the visible part is the disk minus
//! that polygon.
//!
//! In polar coordinates (ρ, φ) about that foot point the radial integral is exact,
//! ∫ H²ρ/(H²+ρ²)² dρ = −H²/2(H²+ρ²), and the angular one is done by adaptive
//! Gauss–Legendre quadrature between the angles where the integrand has kinks
//! (polygon vertices, disk tangents, circle–edge crossings), each piece under a
//! smoothstep substitution that removes the square-root behaviour at its ends, to a
//! relative 1e-12.
//! [`disk_cap_irradiance`] is the closed form for the centred case, which the tests
//! hold the quadrature to.

use alloc::vec::Vec;
use core::f64::consts::{PI, TAU};
use libm::{acos, atan, atan2, cos, sin, sqrt};

/// The radial antiderivative: ∫ H²ρ/(H²+ρ²)² dρ = −H²/(2(H²+ρ²)).
#[inline]
fn radial(h2: f64, rho: f64) -> f64 {
    -0.5 * h2 / (h2 + rho * rho)
}

/// E/L of the whole, unoccluded disk for a receiver at horizontal offset `d` from
/// its axis (a closed form, e.g. Modest, Radiative Heat Transfer, configuration
/// "differential element to a parallel coaxial or offset disk"):
/// E/L = (π/2)·(1 − (H² + d² − R²)/√((H² + d² + R²)² − 4R²d²)).
pub fn disk_irradiance(height: f64, radius: f64, d: f64) -> f64 {
    let (h2, r2, d2) = (height * height, radius * radius, d * d);
    0.5 * PI * (1.0 - (h2 + d2 - r2) / sqrt((h2 + d2 + r2) * (h2 + d2 + r2) - 4.0 * r2 * d2))
}

/// E/L of the cap of a disk (radius R, height H, centred above the receiver)
/// beyond a chord at signed distance δ from its centre (δ ∈ [−R, R]): the visible
/// part of a disk light behind a straight edge parallel to it. Closed form:
/// E/L = φ₀·R²/(H²+R²) − k·atan(√(R²−δ²)/√(H²+δ²)), φ₀ = acos(δ/R), k = δ/√(H²+δ²),
/// for δ ≥ 0, and the whole disk's πR²/(H²+R²) minus the cap at −δ for δ < 0.
pub fn disk_cap_irradiance(height: f64, radius: f64, delta: f64) -> f64 {
    let (h2, r2) = (height * height, radius * radius);
    if delta < 0.0 {
        return PI * r2 / (h2 + r2) - disk_cap_irradiance(height, radius, -delta);
    }
    if delta >= radius {
        return 0.0;
    }
    let phi0 = acos(delta / radius);
    let s = sqrt(h2 + delta * delta);
    phi0 * r2 / (h2 + r2) - delta / s * atan(sqrt(r2 - delta * delta) / s)
}

/// The configuration of the module doc, in the receiver's frame: x and z are
/// horizontal coordinates relative to the receiving point.
#[derive(Clone, Debug, PartialEq)]
pub struct DiskOccluder<'a> {
    /// Height H of the light above the receiver.
    pub light_height: f64,
    /// Centre (x, z) of the light relative to the receiver.
    pub light_center: [f64; 2],
    /// Radius R of the light.
    pub radius: f64,
    /// Height h of the occluder's plane above the receiver (0 < h < H).
    pub occluder_height: f64,
    /// The occluder's vertices (x, z) relative to the receiver, convex, either
    /// orientation.
    pub occluder: &'a [[f64; 2]],
}

impl DiskOccluder<'_> {
    /// E/L at the receiver.
    pub fn irradiance(&self) -> f64 {
        let h2 = self.light_height * self.light_height;
        let scale = self.light_height / self.occluder_height;
        let mut poly: Vec<[f64; 2]> = self.occluder.iter().map(|v| [v[0] * scale, v[1] * scale]).collect();
        // Counter-clockwise, for the inside test below.
        let area2: f64 = (0..poly.len())
            .map(|i| {
                let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                a[0] * b[1] - a[1] * b[0]
            })
            .sum();
        if area2 < 0.0 {
            poly.reverse();
        }
        let c = self.light_center;
        let r = self.radius;
        let f = |phi: f64| -> f64 {
            let e = [cos(phi), sin(phi)];
            let Some((d0, d1)) = ray_disk(e, c, r) else { return 0.0 };
            let full = radial(h2, d1) - radial(h2, d0);
            match ray_convex(e, &poly) {
                Some((q0, q1)) => {
                    let (a, b) = (q0.max(d0), q1.min(d1));
                    if a < b { full - (radial(h2, b) - radial(h2, a)) } else { full }
                }
                None => full,
            }
        };
        // Break points: polygon vertices, disk tangents, circle–edge crossings.
        let mut breaks: Vec<f64> = poly.iter().map(|v| angle(v[1], v[0])).collect();
        let dc = sqrt(c[0] * c[0] + c[1] * c[1]);
        let base = angle(c[1], c[0]);
        if dc > r {
            let half = libm::asin(r / dc);
            breaks.push(wrap(base + half));
            breaks.push(wrap(base - half));
        }
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            for t in segment_circle(a, b, c, r) {
                breaks.push(angle(a[1] + t * (b[1] - a[1]), a[0] + t * (b[0] - a[0])));
            }
        }
        breaks.push(0.0);
        breaks.push(TAU);
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        let total = PI * r * r / (h2 + r * r);
        let tol = 1e-13 * total.max(1e-300);
        // On each piece φ = a + (b − a)·(3s² − 2s³): the chord lengths behave like
        // √(φ − φ_t) at a disk tangent, which Gauss–Legendre converges to slowly (the
        // plain bisection took 10⁶ subdivisions there); under this substitution the
        // integrand is s·√(3 − 2s)-like, analytic, and 8 points per piece suffice.
        breaks
            .windows(2)
            .map(|w| {
                let (a, len) = (w[0], w[1] - w[0]);
                let g = |s: f64| f(a + len * (s * s * (3.0 - 2.0 * s))) * len * 6.0 * s * (1.0 - s);
                adaptive(&g, 0.0, 1.0, gauss8(&g, 0.0, 1.0), tol * len, 40)
            })
            .sum()
    }
}

fn angle(y: f64, x: f64) -> f64 {
    wrap(atan2(y, x))
}

fn wrap(a: f64) -> f64 {
    let a = a % TAU;
    if a < 0.0 { a + TAU } else { a }
}

/// The interval of s ≥ 0 with s·e inside the disk (centre c, radius r).
fn ray_disk(e: [f64; 2], c: [f64; 2], r: f64) -> Option<(f64, f64)> {
    let b = e[0] * c[0] + e[1] * c[1];
    let disc = b * b - (c[0] * c[0] + c[1] * c[1] - r * r);
    if disc <= 0.0 {
        return None;
    }
    let q = sqrt(disc);
    let (s0, s1) = ((b - q).max(0.0), b + q);
    (s1 > s0).then_some((s0, s1))
}

/// The interval of s ≥ 0 with s·e inside the counter-clockwise convex polygon
/// (Cyrus–Beck clipping).
fn ray_convex(e: [f64; 2], poly: &[[f64; 2]]) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        // Inside: cross(b − a, p − a) ≥ 0; along the ray p = s·e.
        let (ex, ez) = (b[0] - a[0], b[1] - a[1]);
        let c0 = ex * (-a[1]) - ez * (-a[0]);
        let c1 = ex * e[1] - ez * e[0];
        if c1 == 0.0 {
            if c0 < 0.0 {
                return None;
            }
        } else {
            let s = -c0 / c1;
            if c1 > 0.0 { lo = lo.max(s) } else { hi = hi.min(s) }
        }
    }
    (lo < hi).then_some((lo, hi))
}

/// Parameters t ∈ [0, 1] where the segment a→b crosses the circle.
fn segment_circle(a: [f64; 2], b: [f64; 2], c: [f64; 2], r: f64) -> impl Iterator<Item = f64> {
    let d = [b[0] - a[0], b[1] - a[1]];
    let f = [a[0] - c[0], a[1] - c[1]];
    let qa = d[0] * d[0] + d[1] * d[1];
    let qb = 2.0 * (f[0] * d[0] + f[1] * d[1]);
    let qc = f[0] * f[0] + f[1] * f[1] - r * r;
    let disc = qb * qb - 4.0 * qa * qc;
    let roots = if disc >= 0.0 && qa > 0.0 {
        let q = sqrt(disc);
        [(-qb - q) / (2.0 * qa), (-qb + q) / (2.0 * qa)]
    } else {
        [f64::NAN; 2]
    };
    roots.into_iter().filter(|t| (0.0..=1.0).contains(t))
}

/// 8-point Gauss–Legendre on [a, b].
fn gauss8(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const X: [f64; 4] =
        [0.183_434_642_495_649_8, 0.525_532_409_916_329, 0.796_666_477_413_626_7, 0.960_289_856_497_536_3];
    const W: [f64; 4] =
        [0.362_683_783_378_362, 0.313_706_645_877_887_3, 0.222_381_034_453_374_5, 0.101_228_536_290_376_3];
    let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
    h * X.iter().zip(W).map(|(&x, w)| w * (f(m - h * x) + f(m + h * x))).sum::<f64>()
}

/// Bisects until the halves agree with the whole within the share of `tol` of the
/// interval.
fn adaptive(f: &impl Fn(f64) -> f64, a: f64, b: f64, whole: f64, tol: f64, depth: u32) -> f64 {
    let m = 0.5 * (a + b);
    let (l, r) = (gauss8(f, a, m), gauss8(f, m, b));
    if depth == 0 || (l + r - whole).abs() <= tol * (b - a) / TAU {
        return l + r;
    }
    adaptive(f, a, m, l, tol, depth - 1) + adaptive(f, m, b, r, tol, depth - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unoccluded_disk_matches_the_closed_forms() {
        let empty: [[f64; 2]; 3] = [[100.0, 100.0], [101.0, 100.0], [100.0, 101.0]];
        for (d, h, r) in [(0.0, 2.0, 1.0), (0.7, 1.0, 0.5), (3.0, 1.5, 1.0), (1.0, 1.0, 1.0)] {
            let setup = DiskOccluder {
                light_height: h,
                light_center: [d, 0.0],
                radius: r,
                occluder_height: h / 2.0,
                occluder: &empty,
            };
            let exact = disk_irradiance(h, r, d);
            assert!((setup.irradiance() - exact).abs() < 1e-11 * exact, "{d} {h} {r}");
        }
        // Coaxial: πR²/(H²+R²).
        assert!((disk_irradiance(2.0, 1.0, 0.0) - PI / 5.0).abs() < 1e-15);
    }

    #[test]
    fn half_plane_occluder_matches_the_cap_formula() {
        let (h, r, ho) = (2.0, 1.0, 1.0);
        for e in [-0.6, -0.3, -0.05, 0.0, 0.1, 0.25, 0.45, 0.6] {
            // Occluder: the half-plane x ≥ e at height ho (a big square), which hides
            // the light's part x ≥ e·H/h seen from the origin.
            let big = [[e, -50.0], [e + 100.0, -50.0], [e + 100.0, 50.0], [e, 50.0]];
            let setup = DiskOccluder {
                light_height: h,
                light_center: [0.0, 0.0],
                radius: r,
                occluder_height: ho,
                occluder: &big,
            };
            let delta = e * h / ho;
            let visible = PI * r * r / (h * h + r * r) - disk_cap_irradiance(h, r, delta);
            let got = setup.irradiance();
            assert!((got - visible).abs() < 1e-11, "e = {e}: {got} vs {visible}");
        }
        // The cap formula itself: 0 beyond the rim, half at the centre.
        assert_eq!(disk_cap_irradiance(2.0, 1.0, 1.0), 0.0);
        assert!((disk_cap_irradiance(2.0, 1.0, 0.0) - 0.5 * PI / 5.0).abs() < 1e-15);
    }

    #[test]
    fn umbra_and_full_light() {
        let sq = [[-10.0, -10.0], [10.0, -10.0], [10.0, 10.0], [-10.0, 10.0]];
        let setup = DiskOccluder {
            light_height: 2.0,
            light_center: [0.0, 0.0],
            radius: 1.0,
            occluder_height: 1.0,
            occluder: &sq,
        };
        assert!(setup.irradiance().abs() < 1e-15);
    }
}
