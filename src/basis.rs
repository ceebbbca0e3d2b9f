//! Orthonormal bases around a unit vector.

use glam::Vec3;

/// Two unit vectors `(t, b)` with `(t, b, n)` a right-handed orthonormal basis, for
/// unit `n`. Branch-free except for the sign: Duff et al., "Building an Orthonormal
/// Basis, Revisited" (JCGT 2017), which is continuous everywhere but on one
/// half-plane and exact to a few ulps.
///
/// ```
/// use lancer::{orthonormal_basis, glam::Vec3};
/// let n = Vec3::new(1.0, 2.0, 3.0).normalize();
/// let (t, b) = orthonormal_basis(n);
/// assert!(t.dot(n).abs() < 1e-6 && b.dot(n).abs() < 1e-6 && t.dot(b).abs() < 1e-6);
/// assert!((t.cross(b) - n).length() < 1e-6);
/// ```
#[inline]
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), Vec3::new(b, sign + n.y * n.y * a, -n.y))
}
