//! Affine transforms, kept with their inverse.

use crate::Ray;
use glam::{Affine3A, DAffine3, DMat3, DVec3, Mat3, Vec3};

/// An invertible affine map, object space → world space, stored with its inverse
/// (computed in f64, then rounded: at most ½ ulp per entry beyond the exact inverse).
///
/// Rays go to object space by the inverse *without* renormalising the direction,
/// so a hit's `t` is the same number in both spaces; normals come back by the
/// inverse transpose, which keeps them perpendicular under non-uniform scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    fwd: Affine3A,
    inv: Affine3A,
    /// Inverse transpose of the linear part, for normals.
    normal_matrix: Mat3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform::IDENTITY
    }
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Transform =
        Transform { fwd: Affine3A::IDENTITY, inv: Affine3A::IDENTITY, normal_matrix: Mat3::IDENTITY };

    /// From an f64 affine map; `None` if it is singular or not finite.
    pub fn from_daffine(m: DAffine3) -> Option<Transform> {
        let det = m.matrix3.determinant();
        if !m.is_finite() || det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv = m.inverse();
        if !inv.is_finite() {
            return None;
        }
        let fwd32 = Affine3A::from_mat3_translation(m.matrix3.as_mat3(), m.translation.as_vec3());
        let inv32 = Affine3A::from_mat3_translation(inv.matrix3.as_mat3(), inv.translation.as_vec3());
        if !fwd32.is_finite() || !inv32.is_finite() || fwd32.matrix3.determinant() == 0.0 {
            return None;
        }
        Some(Transform { fwd: fwd32, inv: inv32, normal_matrix: inv.matrix3.transpose().as_mat3() })
    }

    /// From an f32 affine map (the inverse still computed in f64).
    pub fn from_affine(m: Affine3A) -> Option<Transform> {
        Transform::from_daffine(DAffine3::from_mat3_translation(
            Mat3::from(m.matrix3).as_dmat3(),
            Vec3::from(m.translation).as_dvec3(),
        ))
    }

    /// From a row-major 3×4 matrix `[r0 | t0, r1 | t1, r2 | t2]` (the scene file's
    /// `matrix`).
    pub fn from_rows(m: [f64; 12]) -> Option<Transform> {
        let linear =
            DMat3::from_cols(DVec3::new(m[0], m[4], m[8]), DVec3::new(m[1], m[5], m[9]), DVec3::new(m[2], m[6], m[10]));
        Transform::from_daffine(DAffine3::from_mat3_translation(linear, DVec3::new(m[3], m[7], m[11])))
    }

    /// Translation by `t`; `None` if `t` is not finite.
    pub fn translate(t: Vec3) -> Option<Transform> {
        Transform::from_daffine(DAffine3::from_translation(t.as_dvec3()))
    }

    /// Scale by `s` per axis; `None` if a factor is zero or not finite.
    pub fn scale(s: Vec3) -> Option<Transform> {
        Transform::from_daffine(DAffine3::from_scale(s.as_dvec3()))
    }

    /// Rotation by `degrees` about `axis` (right-handed); `None` for a zero axis.
    pub fn rotate(axis: Vec3, degrees: f64) -> Option<Transform> {
        let axis = axis.as_dvec3().try_normalize()?;
        Transform::from_daffine(DAffine3::from_axis_angle(axis, degrees.to_radians()))
    }

    /// `self` applied first, then `then` (a point p maps to then(self(p))), composed
    /// in f64; `None` if the product overflows f32 or rounds to a singular map.
    pub fn then(&self, then: &Transform) -> Option<Transform> {
        let a = daffine(&self.fwd);
        let b = daffine(&then.fwd);
        Transform::from_daffine(b * a)
    }

    /// The inverse map.
    pub fn inverse(&self) -> Transform {
        Transform { fwd: self.inv, inv: self.fwd, normal_matrix: Mat3::from(self.fwd.matrix3).transpose() }
    }

    /// The forward (object → world) map.
    pub fn matrix(&self) -> &Affine3A {
        &self.fwd
    }

    /// The inverse (world → object) map.
    pub fn inverse_matrix(&self) -> &Affine3A {
        &self.inv
    }

    /// Object-space point to world space.
    #[inline]
    pub fn point(&self, p: Vec3) -> Vec3 {
        self.fwd.transform_point3(p)
    }

    /// Object-space direction to world space (no translation, no renormalising).
    #[inline]
    pub fn vector(&self, v: Vec3) -> Vec3 {
        self.fwd.transform_vector3(v)
    }

    /// Object-space normal to world space by the inverse transpose, renormalised.
    #[inline]
    pub fn normal(&self, n: Vec3) -> Vec3 {
        renormalised(self.normal_matrix, n)
    }

    /// World-space normal back to object space (by the transpose of the forward
    /// linear part), renormalised.
    #[inline]
    pub fn normal_to_object(&self, n: Vec3) -> Vec3 {
        renormalised(Mat3::from(self.fwd.matrix3).transpose(), n)
    }

    /// A world-space ray in object space: same `t` interval, direction *not*
    /// renormalised, so hit parameters carry over unchanged. The origin is
    /// mapped by [`Transform::point_to_object_f64`] and rounded once: within
    /// u·|o′| of its exact image (o′ the object-space origin), where the f32
    /// product would be off by ~u·‖M⁻¹‖·|o| — for an object far from the world
    /// origin, the cancellation of the inverse's translation against M⁻¹·o
    /// would cost its whole distance in ulps.
    #[inline]
    pub fn ray_to_object(&self, ray: &Ray) -> Ray {
        Ray {
            origin: self.point_to_object_f64(ray.origin).as_vec3(),
            t_min: ray.t_min,
            dir: self.inv.transform_vector3(ray.dir),
            t_max: ray.t_max,
        }
    }

    /// World point to object space by the (f32) inverse, in f64: the products
    /// of f32 entries and coordinates are exact, the three sums per coordinate
    /// within γ₆₄(3) of the sum of the terms' magnitudes.
    #[inline]
    pub fn point_to_object_f64(&self, p: Vec3) -> DVec3 {
        let m = &self.inv.matrix3;
        let p = p.as_dvec3();
        let (x, y, z) =
            (Vec3::from(m.x_axis).as_dvec3(), Vec3::from(m.y_axis).as_dvec3(), Vec3::from(m.z_axis).as_dvec3());
        x * p.x + y * p.y + z * p.z + Vec3::from(self.inv.translation).as_dvec3()
    }
}

fn daffine(m: &Affine3A) -> DAffine3 {
    DAffine3::from_mat3_translation(Mat3::from(m.matrix3).as_dmat3(), Vec3::from(m.translation).as_dvec3())
}

/// m·n normalised, computed in f64: products of f32 values neither overflow nor
/// underflow there, so the result is unit within 2u whatever the matrix's scale
/// (in f32 a matrix with entries of 10³⁸ and 10⁻⁴² gave a "unit" normal 21u short,
/// found by the `torus` fuzz target). `n` itself if m·n is zero or not finite.
#[inline]
fn renormalised(m: Mat3, n: Vec3) -> Vec3 {
    (m.as_dmat3() * n.as_dvec3()).try_normalize().map_or(n, |v| v.as_vec3())
}
