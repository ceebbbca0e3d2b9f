//! The result of a closest-hit query.

use glam::Vec3;

/// A ray–surface intersection.
///
/// - `t`: the ray parameter (in units of the ray's direction).
/// - `prim`: the primitive number. A shape numbers its own primitives from 0 (a
///   mesh's triangles in index order; an analytic shape is primitive 0); a scene
///   offsets them so that ids follow the objects in file order (design.md).
/// - `u`, `v`: for triangles the barycentrics of the hit point,
///   p = (1−u−v)·v0 + u·v1 + v·v2; for other shapes the surface parameters each
///   shape documents.
/// - `normal`: the unit geometric normal in the space of the query (world space for
///   scenes and instances). Triangles use the winding's right-hand normal
///   (v1−v0)×(v2−v0); implicit surfaces the outward gradient. It is *not* flipped
///   toward the ray: a renderer flips it where it needs a facing normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Primitive id.
    pub prim: u32,
    /// First surface parameter (barycentric of v1 for triangles).
    pub u: f32,
    /// Second surface parameter (barycentric of v2 for triangles).
    pub v: f32,
    /// Unit geometric normal.
    pub normal: Vec3,
}

impl Hit {
    /// The primitive id of a miss in the hit file format.
    pub const MISS_PRIM: u32 = u32::MAX;

    /// The closer of two optional hits (the first on ties).
    #[inline]
    pub fn closer(a: Option<Hit>, b: Option<Hit>) -> Option<Hit> {
        match (a, b) {
            (Some(x), Some(y)) => Some(if y.t < x.t { y } else { x }),
            (x, None) => x,
            (None, y) => y,
        }
    }
}
