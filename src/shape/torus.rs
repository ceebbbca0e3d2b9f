//! The torus: a quartic in t, solved by the guaranteed bracketed root finder
//! with its signs taken from the factored F (or, for comparison, by the same
//! solver on the expanded quartic alone, or by Ferrari's closed form).

use super::Shape;
use super::implicit::{Implicit, normal_from_gradient};
use crate::float::{atan2, sqrt};
use crate::numeric::{Real, Roots, ferrari_quartic_roots, polynomial_roots_in, polynomial_roots_in_with};
use crate::{Aabb, Hit, Ray};
use glam::{DVec3, Vec3};

/// Which quartic solver a torus intersection uses: the kernel's, and the two
/// weaker forms kept for comparison (the accuracy harness and the benches run
/// each through [`Torus::intersect_with`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum QuarticSolver {
    /// [`ferrari_quartic_roots`] on the expanded quartic: the closed form, fast
    /// but fragile (no bracket, absolute "is zero" thresholds).
    Ferrari,
    /// [`polynomial_roots_in`] on the expanded quartic: every root bracketed by
    /// a sign change of the *quartic's* Horner value, so within the quartic's
    /// rounding (of the size of Σ|kᵢ||σ|ⁱ, the bounding sphere's fourth power).
    BracketedExpanded,
    /// [`polynomial_roots_in_with`]: the same structure from the quartic's
    /// coefficients, every sign from the factored F along the ray — each root
    /// bracketed to 2 ulps by a sign change of F itself.
    BracketedFactored,
    /// [`QuarticSolver::BracketedFactored`] in f64 from the ray's f32 values,
    /// t rounded once to f32 (the kernel's choice). In f32, the coefficients
    /// formed at the bounding sphere's entry carry errors of u·(R + r)⁴, which
    /// can exceed the quartic's depth between two roots far from the entry (a
    /// near-horn torus lost both roots of a line 6× the f32 bound inside its
    /// tube, found by the `torus` fuzz target); in f64 the same construction is
    /// 2²⁹ times finer at about the same cost.
    #[default]
    BracketedFactoredF64,
}

impl QuarticSolver {
    /// Every solver, the kernel's last (the `…Variant::ALL` convention of
    /// [`crate::variants`]).
    pub const ALL: [QuarticSolver; 4] = [
        QuarticSolver::Ferrari,
        QuarticSolver::BracketedExpanded,
        QuarticSolver::BracketedFactored,
        QuarticSolver::BracketedFactoredF64,
    ];

    /// A stable name for tables.
    pub fn name(self) -> &'static str {
        match self {
            QuarticSolver::Ferrari => "ferrari",
            QuarticSolver::BracketedExpanded => "bracketed-expanded",
            QuarticSolver::BracketedFactored => "bracketed-factored",
            QuarticSolver::BracketedFactoredF64 => "bracketed-factored-f64",
        }
    }
}

/// The ring torus (|p|² + R² − r²)² = 4R²(x² + z²): the circle of radius R in
/// the object's xz-plane swept by a disk of radius r < R, symmetric about the y
/// axis, centred at the object's origin.
///
/// - Implicit function: F(p) = s⁴·[(ρ − R)² + y² − r²]·[(ρ + R)² + y² − r²] with
///   ρ = √(x² + z²) and s the power of two bringing R into [1, 2): the two
///   factors of (|p|² + R² − r²)² − 4R²ρ². The first, g₁ = D² − r² (D the
///   distance to the core circle), is the well-conditioned one near the
///   surface; the second is ≥ R² − r² > 0 everywhere. Negative inside the
///   tube, normals outward.
/// - Surface parameters: u = φ/2π, φ = atan2(z, x) in [0, 2π) around the y
///   axis; v = ψ/2π, ψ = atan2(y, ρ − R) in [0, 2π) around the tube (0 on the
///   outer equator, ¼ on top).
/// - Bounds: |x|, |z| ≤ R + r, |y| ≤ r. The quick reject is the bounding sphere
///   of radius R + r, which also gives the chord the quartic is solved on.
///
/// # The quartic, and its error bound
///
/// The ray is taken to the frame q = s·p (exact) with its direction scaled by a
/// power of two (exact; no unit-direction assumption), and its origin is
/// **advanced to the entry t₀ of the bounding sphere** (or to the start of the
/// ray's interval inside it) by one fused multiply-add per coordinate before
/// the coefficients of P(σ) = F(o′ + σ·d) are formed: o′ lies within u·|o′| ≤
/// E of the exact line, E = u·(R + r), however far the camera is, and the
/// coefficients are of the torus's size, not of its distance.
///
/// The bracketed solver ([`QuarticSolver::BracketedFactored`]) takes the monotone
/// pieces from the quartic's derivatives and every sign from g₁·g₂ evaluated
/// at the rounded point o′ + σ·d (one FMA per coordinate), so each returned
/// root is bracketed to 2u·|σ| by a computed sign change of F, with F's own
/// rounding bound (≈ 2r·(4u·ρ + 3u·r), see [`Implicit::value_error`]) instead of
/// the quartic's. Adding the roundings of o′, of the point and of the
/// bracket, the exact point o + t·d at the returned t lies within
///
/// |D − r| ≤ 24·E + u·|t|·|d|
///
/// of the surface (the last term: the rounding of t itself to f32), and a ray
/// whose line dips deeper than that into the tube is hit. `tests/torus.rs`
/// asserts both against an f64 reference that never forms the quartic. Measured
/// there over 10⁶ rays per camera (random tori, R in [10⁻², 10³], r/R in
/// [0.05, 0.9]): at 3R, 0 false misses and 0 false hits, t error p50 / p99 /
/// max 0.4 / 2.0 / 97 ulp (the max at grazing incidence, where t is
/// ill-conditioned), |D − r| ≤ 1.97·(E + u·|t|·|d|); at 100R, 0 and 0,
/// 0.2 / 0.5 / 3.6 ulp, ≤ 1.00. The same solver with the quartic's own signs
/// ([`QuarticSolver::BracketedExpanded`]) gives 8 and 12 false hits and points
/// up to 54 of those units away; Ferrari misses 0.9% of the clear hits.
///
/// The kernel ([`QuarticSolver::BracketedFactoredF64`]) runs that construction
/// and solver in f64 from the ray's f32 values and rounds t once: every u above
/// becomes 2⁻⁵³ but for t's own rounding, so the bound holds with room, and it
/// also holds where the f32 coefficients' error u·(R + r)⁴ exceeds the
/// quartic's depth between two roots far from the entry (a near-horn torus, a
/// line parallel to its axis: both roots lost in f32).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Torus {
    major: f32,
    minor: f32,
    /// s: q = s·p.
    s: f32,
    /// R·s, r·s (exact).
    rq: f32,
    rrq: f32,
}

/// The quartic of a ray in a torus's scaled frame: P(σ) = Σ kᵢσⁱ = F(o′ + σ·d)
/// with τ = t₀ + σ the parameter of the scaled ray and t = τ·`scale` the ray's
/// own; roots outside [σ_min, σ_max] (the bounding sphere's chord, clipped to
/// the ray's interval, widened by its rounding) are not the torus's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorusQuartic<T> {
    /// k₀ … k₄, ascending.
    pub coefficients: [T; 5],
    /// The search interval in σ.
    pub sigma_min: T,
    /// The search interval in σ.
    pub sigma_max: T,
    /// The origin's advance t₀ (in τ).
    pub t0: T,
    /// t = τ·scale.
    pub scale: f64,
    /// o′: the advanced origin, in the scaled frame.
    pub origin: [T; 3],
    /// d: the scaled direction (largest component in [1, 2)).
    pub dir: [T; 3],
    /// R, r in the scaled frame.
    pub radii: [T; 2],
}

impl<T: Real> TorusQuartic<T> {
    /// The point o′ + σ·d of the scaled frame (one rounding per coordinate).
    #[inline]
    pub fn point(&self, sigma: T) -> [T; 3] {
        let (o, d) = (self.origin, self.dir);
        [d[0].mul_add(sigma, o[0]), d[1].mul_add(sigma, o[1]), d[2].mul_add(sigma, o[2])]
    }

    /// F at [`TorusQuartic::point`]`(σ)` from the factored form, and a bound on
    /// its rounding: the same function as P(σ), evaluated without the
    /// quartic's cancellation.
    #[inline]
    pub fn factored_value(&self, sigma: T) -> (T, T) {
        factored_value(self.radii[0], self.radii[1], self.point(sigma))
    }

    /// The ray parameter t of σ: (t₀ + σ)·scale, in f64 (exact sum of two
    /// floats, one rounding of the product).
    #[inline]
    pub fn t(&self, sigma: T) -> f64 {
        (self.t0.to_f64() + sigma.to_f64()) * self.scale
    }

    /// The roots σ in [σ_min, σ_max], ascending, by `solver`.
    pub fn roots(&self, solver: QuarticSolver) -> Roots<T> {
        let (lo, hi) = (self.sigma_min, self.sigma_max);
        let all = match solver {
            QuarticSolver::Ferrari => ferrari_quartic_roots(&self.coefficients),
            QuarticSolver::BracketedExpanded => polynomial_roots_in(&self.coefficients, lo, hi),
            QuarticSolver::BracketedFactored | QuarticSolver::BracketedFactoredF64 => {
                polynomial_roots_in_with(&self.coefficients, lo, hi, |s| self.factored_value(s))
            }
        };
        let mut out = Roots::new();
        for &s in all.as_slice() {
            if s >= lo && s <= hi {
                out.push(s);
            }
        }
        out
    }
}

#[inline(always)]
fn dot<T: Real>(a: [T; 3], b: [T; 3]) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// g₁ = (ρ − R)² + y² − r², g₂ = (ρ + R)² + y² − r², and ρ, at `q`.
#[inline(always)]
fn factors<T: Real>(big: T, small: T, q: [T; 3]) -> (T, T, T) {
    let rho = (q[0] * q[0] + q[2] * q[2]).sqrt();
    let (r2, y2) = (small * small, q[1] * q[1]);
    ((rho - big) * (rho - big) + y2 - r2, (rho + big) * (rho + big) + y2 - r2, rho)
}

/// (ĝ₁·ĝ₂, e) with |ĝ₁·ĝ₂ − g₁g₂| ≤ e, g₁, g₂ exact at the (rounded) point q.
///
/// ρ̂ carries γ(3) relative (two squares, a sum, a root); ρ̂ − R then an
/// absolute error δ ≤ γ(4)·ρ (Sterbenz: exact near the surface, where ρ ≈ R),
/// and its square 2|ρ − R|·δ + δ² plus the square's own rounding; y², r² and
/// the two sums add γ(3) of the magnitudes: e₁. g₂'s terms are all of one sign
/// but for −r², so γ(10) of the magnitudes bounds it: e₂. The product adds
/// e₁|g₂| + |g₁|e₂ + e₁e₂ and one rounding; the bound's own evaluation is
/// covered by the final factor.
#[inline(always)]
fn factored_value<T: Real>(big: T, small: T, q: [T; 3]) -> (T, T) {
    let (g1, g2, rho) = factors(big, small, q);
    let (r2, y2) = (small * small, q[1] * q[1]);
    let a = (rho - big).abs();
    let delta = T::gamma(4) * rho;
    let e1 = T::from_f64(2.0) * a * delta + delta * delta + T::gamma(3) * (a * a + y2 + r2);
    let b = rho + big;
    let e2 = T::gamma(10) * (b * b + y2 + r2);
    let v = g1 * g2;
    let e = (e1 * (g2.abs() + e2) + g1.abs() * e2 + T::UNIT_ROUNDOFF * v.abs()) * (T::ONE + T::gamma(8));
    (v, e)
}

/// The quartic for origin `o` and direction `d` in the scaled frame (R = `big`,
/// r = `small`), for τ in (τ_min, τ_max); `None` if the line misses the
/// bounding sphere (conservatively: by more than its rounding) or the interval
/// misses the chord.
#[inline]
fn ray_quartic<T: Real>(
    big: T,
    small: T,
    o: [T; 3],
    d: [T; 3],
    tau_min: T,
    tau_max: T,
    scale: f64,
) -> Option<TorusQuartic<T>> {
    let two = T::from_f64(2.0);
    let four = T::from_f64(4.0);
    // The bounding sphere, radius R + r, by the sphere's stable forms (RT Gems
    // ch. 7), its radius widened by the rounding of the perpendicular offset
    // (≤ γ(4)|o|, doubled) so that the reject is conservative.
    let a = dot(d, d);
    let h = dot(o, d);
    let ha = h / a;
    let l = [o[0] - d[0] * ha, o[1] - d[1] * ha, o[2] - d[2] * ha];
    let omax = o[0].abs().max(o[1].abs()).max(o[2].abs());
    let reach = (big + small) * (T::ONE + T::gamma(4)) + T::gamma(8) * two * omax;
    let disc = a * (reach * reach - dot(l, l));
    if !(disc >= T::ZERO) || !disc.is_finite() {
        return None;
    }
    let c = dot(o, o) - reach * reach;
    let q = -(h + disc.sqrt().copysign(h));
    let (e0, e1) = if q == T::ZERO { (T::ZERO, T::ZERO) } else { (c / q, q / a) };
    let (enter, exit) = if e0 <= e1 { (e0, e1) } else { (e1, e0) };
    let lo = enter.max(tau_min);
    let hi = exit.min(tau_max);
    if !(lo <= hi) {
        return None;
    }
    // Advance the origin to the entry (or the start of the interval), with one
    // rounding per coordinate (a fused multiply-add): o' is then within u·|o'|
    // of the exact point of the line at t₀, however far the origin was — the
    // product d·t₀ rounded on its own would move it off the line by u·|o|.
    let t0 = lo;
    let o = [d[0].mul_add(t0, o[0]), d[1].mul_add(t0, o[1]), d[2].mul_add(t0, o[2])];
    let (b2, r2) = (big * big, small * small);
    // G = |p|² + R² − r² = a σ² + 2hσ + c, and ρ² = eσ² + 2fσ + g:
    // P = G² − 4R²ρ².
    let h = dot(o, d);
    let c = dot(o, o) + (b2 - r2);
    let e = d[0] * d[0] + d[2] * d[2];
    let f = o[0] * d[0] + o[2] * d[2];
    // P(0) = F(o') from the factored form (no cancellation of G² and 4R²ρ²).
    let (g1, g2, rho) = factors(big, small, o);
    let four_b2 = four * b2;
    let k =
        [g1 * g2, four * (h * c) - two * four_b2 * f, four * h * h + two * a * c - four_b2 * e, four * a * h, a * a];
    // σ from 0 to the chord's end, widened by the rounding of o' (u·|o'| along
    // the ray, in τ units) — roots outside the ray's interval are dropped later.
    let slack = T::gamma(8) * (big + small + rho + o[1].abs()) / a.sqrt();
    Some(TorusQuartic {
        coefficients: k,
        sigma_min: -slack,
        sigma_max: hi - lo + slack,
        t0,
        scale,
        origin: o,
        dir: d,
        radii: [big, small],
    })
}

impl Torus {
    /// The torus of major radius `major` (R) and minor radius `minor` (r);
    /// `None` unless 0 < r < R, both finite.
    ///
    /// ```
    /// use lancer::{Ray, Shape, Torus, glam::Vec3};
    /// let ring = Torus::new(2.0, 0.5).unwrap();
    /// // Along the x axis from outside: the outer equator at x = 2.5.
    /// let hit = ring.intersect(&Ray::new(Vec3::new(5.0, 0.0, 0.0), -Vec3::X)).unwrap();
    /// assert!((hit.t - 2.5).abs() < 1e-6);
    /// assert!((hit.normal - Vec3::X).length() < 1e-6);
    /// // Down the axis: through the hole.
    /// assert!(ring.intersect(&Ray::new(Vec3::new(0.0, 5.0, 0.0), -Vec3::Y)).is_none());
    /// ```
    pub fn new(major: f32, minor: f32) -> Option<Torus> {
        if !(major.is_finite() && minor.is_finite() && minor > 0.0 && minor < major) {
            return None;
        }
        let s = major.pow2_recip();
        Some(Torus { major, minor, s, rq: major * s, rrq: minor * s })
    }

    /// R.
    pub fn major(&self) -> f32 {
        self.major
    }

    /// r.
    pub fn minor(&self) -> f32 {
        self.minor
    }

    /// The quick conservative reject: false only if the ray's line certainly
    /// misses the bounding sphere (radius R + r) or its interval misses the
    /// sphere's chord.
    pub fn may_hit(&self, ray: &Ray) -> bool {
        self.quartic(ray).is_some()
    }

    /// The ray's quartic in the scaled frame, for running any solver on it (the
    /// accuracy harness does); `None` when the quick reject rejects the ray.
    pub fn quartic(&self, ray: &Ray) -> Option<TorusQuartic<f32>> {
        if !ray.is_valid() {
            return None;
        }
        let sd = ray.dir.abs().max_element().pow2_recip();
        let d = ray.dir * sd;
        let o = ray.origin * self.s;
        if !o.is_finite() {
            return None;
        }
        // τ = t·s/sd. The interval's conversion need not be rounded outward:
        // the σ range is widened by its slack, and the roots are checked against
        // the ray's own interval after unscaling.
        let scale = sd as f64 / self.s as f64;
        let tau = |t: f32| (t as f64 / scale) as f32;
        ray_quartic(self.rq, self.rrq, o.to_array(), d.to_array(), tau(ray.t_min), tau(ray.t_max), scale)
    }

    /// The ray's roots (all of them on the chord, ascending, as ray parameters
    /// t, not yet clipped to the ray's interval) by `solver`.
    pub fn roots_with(&self, ray: &Ray, solver: QuarticSolver) -> Roots<f32> {
        let mut out = Roots::new();
        if solver == QuarticSolver::BracketedFactoredF64 {
            for &t in self.roots_f64(ray).as_slice() {
                out.push(t as f32);
            }
        } else if let Some(q) = self.quartic(ray) {
            for &sigma in q.roots(solver).as_slice() {
                out.push(q.t(sigma) as f32);
            }
        }
        out.sort();
        out
    }

    /// The ray's quartic as [`Torus::quartic`] builds it, in f64 from the ray's
    /// f32 values (the scalings are powers of two: exact in either precision).
    pub fn quartic_f64(&self, ray: &Ray) -> Option<TorusQuartic<f64>> {
        if !ray.is_valid() {
            return None;
        }
        let sd = ray.dir.abs().max_element().pow2_recip() as f64;
        let s = self.s as f64;
        let d = (ray.dir.as_dvec3() * sd).to_array();
        let o = (ray.origin.as_dvec3() * s).to_array();
        if !o.iter().all(|x| x.is_finite()) {
            return None;
        }
        let scale = sd / s;
        let tau = |t: f32| t as f64 / scale;
        ray_quartic(self.rq as f64, self.rrq as f64, o, d, tau(ray.t_min), tau(ray.t_max), scale)
    }

    /// The closest hit by `solver` (the [`Shape`] methods use
    /// [`QuarticSolver::BracketedFactored`]).
    #[inline]
    pub fn intersect_with(&self, ray: &Ray, solver: QuarticSolver) -> Option<Hit> {
        let (t, p) = if solver == QuarticSolver::BracketedFactoredF64 {
            Self::first_root(&self.quartic_f64(ray)?, ray, solver)?
        } else {
            Self::first_root(&self.quartic(ray)?, ray, solver)?
        };
        self.hit_at(t, p, ray)
    }

    /// The first root of `q` by `solver` whose t (rounded to f32) lies in the
    /// ray's interval, and its scaled-frame point from the advanced origin
    /// (within a few E of the surface; not ray.at(t), off by u·|o|, the
    /// camera's distance).
    #[inline]
    fn first_root<T: Real>(q: &TorusQuartic<T>, ray: &Ray, solver: QuarticSolver) -> Option<(f32, Vec3)> {
        let roots = q.roots(solver);
        let (sigma, t) = roots.as_slice().iter().map(|&s| (s, q.t(s) as f32)).find(|&(_, t)| ray.contains(t))?;
        let [x, y, z] = q.point(sigma);
        Some((t, Vec3::new(x.to_f64() as f32, y.to_f64() as f32, z.to_f64() as f32)))
    }

    /// The hit record at t with the scaled-frame point p.
    #[inline]
    fn hit_at(&self, t: f32, p: Vec3, ray: &Ray) -> Option<Hit> {
        let normal = normal_from_gradient(self.gradient_scaled(p))
            .or_else(|| normal_from_gradient(self.analytic_normal_scaled(p)))
            .or_else(|| normal_from_gradient(-ray.dir))
            .unwrap_or(Vec3::Y);
        let rho = sqrt(p.x * p.x + p.z * p.z);
        let turn = |a: f32| {
            let a = if a < 0.0 { a + core::f32::consts::TAU } else { a };
            (a / core::f32::consts::TAU).min(1.0 - f32::EPSILON / 2.0)
        };
        let (u, v) = (turn(atan2(p.z, p.x)), turn(atan2(p.y, rho - self.rq)));
        Some(Hit { t, prim: 0, u, v, normal })
    }

    /// The ray's roots in f64 from its f32 values, as ray parameters t: the
    /// kernel's ([`QuarticSolver::BracketedFactoredF64`]) before their rounding
    /// to f32.
    pub fn roots_f64(&self, ray: &Ray) -> Roots<f64> {
        let mut out = Roots::new();
        let Some(q) = self.quartic_f64(ray) else {
            return out;
        };
        for &sigma in q.roots(QuarticSolver::BracketedFactored).as_slice() {
            out.push(q.t(sigma));
        }
        out
    }

    /// The analytic normal: from the point's nearest point on the core circle,
    /// (p − R·(x, 0, z)/ρ) normalised (+y on the axis, where it is undefined).
    pub fn analytic_normal(&self, p: Vec3) -> Vec3 {
        normal_from_gradient(self.analytic_normal_scaled(p * self.s)).unwrap_or(Vec3::Y)
    }

    /// q − R·(x, 0, z)/ρ in the scaled frame (not normalised).
    #[inline]
    fn analytic_normal_scaled(&self, q: Vec3) -> Vec3 {
        let rho = sqrt(q.x * q.x + q.z * q.z);
        if rho == 0.0 {
            return Vec3::Y;
        }
        q - Vec3::new(q.x, 0.0, q.z) * (self.rq / rho)
    }

    /// ∇F/s in the scaled frame: g₂∇g₁ + g₁∇g₂.
    #[inline]
    fn gradient_scaled(&self, q: Vec3) -> Vec3 {
        let (g1, g2, rho) = factors(self.rq, self.rrq, q.to_array());
        let big = self.rq;
        let radial = if rho > 0.0 { Vec3::new(q.x / rho, 0.0, q.z / rho) } else { Vec3::ZERO };
        let d1 = radial * (2.0 * (rho - big)) + Vec3::new(0.0, 2.0 * q.y, 0.0);
        let d2 = radial * (2.0 * (rho + big)) + Vec3::new(0.0, 2.0 * q.y, 0.0);
        d1 * g2 + d2 * g1
    }
}

impl Shape for Torus {
    /// The a posteriori distance of p plus the stated band 24·u·(R + r) (the
    /// t-rounding term of the bound is zero for the root at the origin).
    fn spawn_error(&self, p: Vec3, _hit: &Hit) -> Option<f32> {
        let band = 24.0 * crate::numeric::UNIT_ROUNDOFF as f64 * (self.major as f64 + self.minor as f64);
        super::implicit_spawn_error(self, p, band)
    }

    fn bounds(&self) -> Aabb {
        let (big, small) = (self.major, self.minor);
        let pad = 16.0 * f32::EPSILON * (big + small);
        let e = Vec3::new(big + small, small, big + small) + Vec3::splat(pad);
        Aabb { min: -e, max: e }
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        self.intersect_with(ray, QuarticSolver::BracketedFactoredF64)
    }

    fn occluded(&self, ray: &Ray) -> bool {
        let Some(q) = self.quartic_f64(ray) else { return false };
        q.roots(QuarticSolver::BracketedFactoredF64).as_slice().iter().any(|&s| ray.contains(q.t(s) as f32))
    }
}

impl Implicit for Torus {
    #[inline]
    fn value(&self, p: Vec3) -> f32 {
        let (g1, g2, _) = factors(self.rq, self.rrq, (p * self.s).to_array());
        g1 * g2
    }

    /// ∇F = g₂∇g₁ + g₁∇g₂ with ∇g₁,₂ = 2(ρ ∓ R)(x, 0, z)/ρ + (0, 2y, 0): no
    /// cancellation of large terms near the surface (where g₁ ≈ 0).
    #[inline]
    fn gradient(&self, p: Vec3) -> Vec3 {
        self.gradient_scaled(p * self.s) * self.s
    }

    fn value_f64(&self, p: DVec3) -> f64 {
        let (g1, g2, _) = factors(self.rq as f64, self.rrq as f64, (p * self.s as f64).to_array());
        g1 * g2
    }

    fn gradient_f64(&self, p: DVec3) -> DVec3 {
        let s = self.s as f64;
        let q = p * s;
        let big = self.rq as f64;
        let (g1, g2, rho) = factors(big, self.rrq as f64, q.to_array());
        let radial = if rho > 0.0 { DVec3::new(q.x / rho, 0.0, q.z / rho) } else { DVec3::ZERO };
        let d1 = radial * (2.0 * (rho - big)) + DVec3::new(0.0, 2.0 * q.y, 0.0);
        let d2 = radial * (2.0 * (rho + big)) + DVec3::new(0.0, 2.0 * q.y, 0.0);
        (d1 * g2 + d2 * g1) * s
    }

    fn value_error(&self, p: Vec3) -> f32 {
        factored_value(self.rq, self.rrq, (p * self.s).to_array()).1
    }
}
