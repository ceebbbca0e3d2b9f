//! The general quadric the textbook way, against the kernel's [`Quadric`]
//! (centred expansion, origin moved near the shape) and the specialised
//! [`Ellipsoid`](crate::Ellipsoid).
//!
//! The textbook form keeps the ten coefficients about the *world* origin,
//! F(p) = pᵀAp + gᵀp + j, and substitutes the ray directly: a = dᵀAd,
//! b = 2·oᵀAd + gᵀd, c = F(o). For a shape of size L whose centre m lies at
//! |m| from the origin, j ≈ mᵀAm already rounds by u·|m|²/L² relative to the
//! shape's own term 1 (a sphere of radius 1 at |m| = 10³ keeps ~4 of its 24
//! bits of radius in j), and c = F(o) cancels terms of size |o|²/L²: the
//! far-away sphere's problem twice over, before any solve. Solving the same
//! rounded coefficients by the kernel's stable quadratic
//! ([`coefficient_qform_roots`]) repairs only the solve. The kernel's
//! [`Quadric`] rewrites F about its centre in f64 at construction and moves
//! the ray origin to the point closest to the centre before forming a, b, c.

use super::sphere::first_in_interval;
use crate::float::sqrt;
use crate::numeric::solve_quadratic;
use crate::{Quadric, Ray};
use glam::{Mat3, Vec3};

/// The textbook quadric variants, weakest first. (The kernel's own forms are
/// shapes: [`Quadric`] for the general quadric, [`Ellipsoid`](crate::Ellipsoid)
/// and the axial quadrics for the specialised ones.)
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum QuadricVariant {
    /// [`textbook_roots`]: world-origin coefficients, plain discriminant,
    /// (−b ∓ √Δ)/2a.
    Textbook,
    /// [`coefficient_qform_roots`]: world-origin coefficients, the kernel's
    /// stable quadratic (Kahan's discriminant, q-form).
    CoefficientQform,
}

impl QuadricVariant {
    /// Every variant.
    pub const ALL: [QuadricVariant; 2] = [QuadricVariant::Textbook, QuadricVariant::CoefficientQform];

    /// A short stable name.
    pub fn name(self) -> &'static str {
        match self {
            QuadricVariant::Textbook => "textbook",
            QuadricVariant::CoefficientQform => "coeff-kahan-qform",
        }
    }

    /// Both roots `t0 ≤ t1`, unclipped, or `None`.
    #[inline]
    pub fn roots(self, quadric: &TextbookQuadric, ray: &Ray) -> Option<(f32, f32)> {
        match self {
            QuadricVariant::Textbook => textbook_roots(quadric, ray),
            QuadricVariant::CoefficientQform => coefficient_qform_roots(quadric, ray),
        }
    }

    /// The first root in the ray's open interval, or `None`.
    ///
    /// ```
    /// use lancer::variants::{QuadricVariant, TextbookQuadric};
    /// use lancer::{Ray, glam::Vec3};
    /// // x² + y² + z² − 1 = 0.
    /// let q = TextbookQuadric::new([1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
    /// let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
    /// for v in QuadricVariant::ALL {
    ///     assert_eq!(v.first_hit(&q, &ray), Some(4.0), "{}", v.name());
    /// }
    /// ```
    #[inline]
    pub fn first_hit(self, quadric: &TextbookQuadric, ray: &Ray) -> Option<f32> {
        first_in_interval(self.roots(quadric, ray), ray)
    }
}

/// A quadric stored as its ten f32 coefficients about the world origin
/// (POV-Ray's order, as [`Quadric::new`]): A·x² + B·y² + C·z² + D·xy + E·xz +
/// F·yz + G·x + H·y + I·z + J = 0, unclipped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextbookQuadric {
    /// The symmetric matrix (halves of D, E, F off the diagonal).
    pub a: Mat3,
    /// (G, H, I).
    pub g: Vec3,
    /// J.
    pub j: f32,
}

impl TextbookQuadric {
    /// From the ten coefficients (see [`Quadric::new`] for the kernel's).
    pub fn new(k: [f32; 10]) -> TextbookQuadric {
        let [a, b, c, d, e, f, g, h, i, j] = k;
        let a = Mat3::from_cols(
            Vec3::new(a, d / 2.0, e / 2.0),
            Vec3::new(d / 2.0, b, f / 2.0),
            Vec3::new(e / 2.0, f / 2.0, c),
        );
        TextbookQuadric { a, g: Vec3::new(g, h, i), j }
    }

    /// The ray's quadratic a·t² + b·t + c, formed at the world origin.
    #[inline]
    pub fn coefficients(&self, ray: &Ray) -> (f32, f32, f32) {
        let (o, d) = (ray.origin, ray.dir);
        let ad = self.a * d;
        let a = d.dot(ad);
        let b = 2.0 * o.dot(ad) + self.g.dot(d);
        let c = o.dot(self.a * o) + self.g.dot(o) + self.j;
        (a, b, c)
    }
}

/// World-origin coefficients, plain b² − 4ac, t = (−b ∓ √Δ)/2a (the linear
/// root when a = 0).
#[inline]
pub fn textbook_roots(quadric: &TextbookQuadric, ray: &Ray) -> Option<(f32, f32)> {
    if !ray.is_valid() {
        return None;
    }
    let (a, b, c) = quadric.coefficients(ray);
    if !(a.is_finite() && b.is_finite() && c.is_finite()) {
        return None;
    }
    if a == 0.0 {
        if b == 0.0 {
            return None;
        }
        let t = -c / b;
        return Some((t, t));
    }
    let discrim = b * b - 4.0 * a * c;
    if !(discrim >= 0.0) || !discrim.is_finite() {
        return None;
    }
    let root = sqrt(discrim);
    let (t0, t1) = ((-b - root) / (2.0 * a), (-b + root) / (2.0 * a));
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

/// World-origin coefficients solved by the kernel's [`solve_quadratic`].
#[inline]
pub fn coefficient_qform_roots(quadric: &TextbookQuadric, ray: &Ray) -> Option<(f32, f32)> {
    if !ray.is_valid() {
        return None;
    }
    let (a, b, c) = quadric.coefficients(ray);
    solve_quadratic(a, b, c)
}

/// The ten coefficients (POV-Ray's order) of the axis-aligned ellipsoid with
/// centre `m` and semi-axes `axes`, in f64 from the f32 parameters:
/// Σ (xᵢ − mᵢ)²/aᵢ² − 1 expanded. Give them to [`Quadric::new`] (the kernel)
/// or round them to f32 for [`TextbookQuadric::new`].
pub fn ellipsoid_coefficients(m: Vec3, axes: Vec3) -> [f64; 10] {
    let (m, a) = (m.as_dvec3(), axes.as_dvec3());
    let w = glam::DVec3::ONE / (a * a);
    let g = -2.0 * m * w;
    let j = (m * m * w).element_sum() - 1.0;
    [w.x, w.y, w.z, 0.0, 0.0, 0.0, g.x, g.y, g.z, j]
}

/// The kernel's general quadric of [`ellipsoid_coefficients`] (for the
/// harness's kernel row), `None` when [`Quadric::new`] refuses them.
pub fn kernel_ellipsoid_quadric(m: Vec3, axes: Vec3) -> Option<Quadric> {
    Quadric::new(ellipsoid_coefficients(m, axes), None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agree_on_an_exact_case_and_refuse_invalid_rays() {
        let k = ellipsoid_coefficients(Vec3::new(1.0, 2.0, 3.0), Vec3::new(2.0, 1.0, 4.0));
        let q = TextbookQuadric::new(k.map(|x| x as f32));
        let ray = Ray::new(Vec3::new(1.0, 2.0, 13.0), Vec3::new(0.0, 0.0, -2.0));
        for v in QuadricVariant::ALL {
            assert_eq!(v.roots(&q, &ray), Some((3.0, 7.0)), "{}", v.name());
            assert_eq!(v.first_hit(&q, &Ray { t_min: 5.0, ..ray }), Some(7.0));
            assert_eq!(v.roots(&q, &Ray { dir: Vec3::ZERO, ..ray }), None);
            assert_eq!(v.roots(&q, &Ray { origin: Vec3::NAN, ..ray }), None);
        }
        let kernel = kernel_ellipsoid_quadric(Vec3::new(1.0, 2.0, 3.0), Vec3::new(2.0, 1.0, 4.0)).unwrap();
        use crate::Shape;
        assert_eq!(kernel.intersect(&ray).map(|h| h.t), Some(3.0));
    }

    #[test]
    fn the_textbook_form_loses_a_sphere_far_from_the_world_origin() {
        // A unit sphere 10⁵ from the origin, rays from 10 radii aimed within
        // 1.4 r of the centre (about half hit): j = |m|² − 1 ≈ 10¹⁰ has an ulp
        // of 1024, and c = F(o) sums terms of that size to ≈ 99, so c is noise
        // and the textbook form decides hit or miss by it; the kernel never errs
        // (its margin, 4u·11 ≈ 3·10⁻⁶ r, is hit with probability ~10⁻⁵).
        use crate::Shape;
        use crate::reference::{Verdict, ellipsoid};
        let m = Vec3::new(1e5, 0.0, 0.0);
        let k = ellipsoid_coefficients(m, Vec3::ONE);
        let q = TextbookQuadric::new(k.map(|x| x as f32));
        let kernel = Quadric::new(k, None).unwrap();
        let (mut textbook, mut kern, mut decided) = (0, 0, 0);
        let mut seed = 99u32;
        let mut next = || {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 8) as f32 / (1 << 24) as f32 - 0.5
        };
        for _ in 0..1000 {
            let o = m + Vec3::new(0.0, 0.0, 10.0);
            let ray = Ray::new(o, m + Vec3::new(next(), next(), 0.0) * 2.8 - o);
            let hit = match ellipsoid(m, Vec3::ONE, &ray).verdict {
                Verdict::Hit => true,
                Verdict::Miss => false,
                Verdict::TooClose => continue,
            };
            decided += 1;
            textbook += (QuadricVariant::Textbook.first_hit(&q, &ray).is_some() != hit) as u32;
            kern += (kernel.intersect(&ray).is_some() != hit) as u32;
        }
        assert!(decided > 990, "{decided}");
        assert!(textbook > 200, "{textbook}");
        assert_eq!(kern, 0);
    }
}
