//! Ray generation from a pinhole camera, exactly as the lecture defines it.

use crate::Ray;
use crate::float::tan;
use glam::{DVec3, Vec3};

/// The lecture's camera: centre C, unit view direction w, up v, right u = w × v; an
/// image plane at distance d with extents l < r (along u) and b < t (along v); and a
/// resolution Nx × Ny.
///
/// The lower-left corner of the image plane is O = C + d·w + l·u + b·v; pixel (i, j)
/// has its centre at P(i,j) = O + (i + ½)·Δu·u + (j + ½)·Δv·v with Δu = (r − l)/Nx and
/// Δv = (t − b)/Ny; its ray is R(t) = C + t·(P − C), t ≥ 0. Row j = 0 is the *bottom*
/// row (v grows upward); an image writer flips rows.
///
/// `up` need not be perpendicular to `w`: v is `up` made orthogonal to w
/// (u = normalize(w × up), v = u × w), and equals `up` when it already is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Centre of projection C.
    pub center: Vec3,
    /// Unit right vector u = w × v.
    pub u: Vec3,
    /// Unit up vector v.
    pub v: Vec3,
    /// Unit view direction w.
    pub w: Vec3,
    /// Distance d from C to the image plane.
    pub distance: f32,
    /// Left extent l (along u).
    pub left: f32,
    /// Right extent r.
    pub right: f32,
    /// Bottom extent b (along v).
    pub bottom: f32,
    /// Top extent t.
    pub top: f32,
    /// Horizontal resolution Nx.
    pub nx: u32,
    /// Vertical resolution Ny.
    pub ny: u32,
}

/// Why camera parameters were refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraError {
    /// A parameter is NaN or infinite.
    NonFinite,
    /// The view direction is zero or parallel to `up`.
    DegenerateFrame,
    /// d ≤ 0, l ≥ r or b ≥ t.
    EmptyImagePlane,
    /// Nx or Ny is zero.
    ZeroResolution,
}

impl core::fmt::Display for CameraError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            CameraError::NonFinite => "a camera parameter is not finite",
            CameraError::DegenerateFrame => "the view direction is zero or parallel to up",
            CameraError::EmptyImagePlane => "the image plane needs d > 0, l < r and b < t",
            CameraError::ZeroResolution => "the resolution must be at least 1 x 1",
        })
    }
}

#[cfg(feature = "std")]
impl std::error::Error for CameraError {}

impl Camera {
    /// The lecture's parameterisation. `view` is the direction w (normalised here).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        center: Vec3,
        view: Vec3,
        up: Vec3,
        distance: f32,
        (left, right, bottom, top): (f32, f32, f32, f32),
        nx: u32,
        ny: u32,
    ) -> Result<Camera, CameraError> {
        let all = [distance, left, right, bottom, top];
        if !(center.is_finite() && view.is_finite() && up.is_finite() && all.iter().all(|x| x.is_finite())) {
            return Err(CameraError::NonFinite);
        }
        if nx == 0 || ny == 0 {
            return Err(CameraError::ZeroResolution);
        }
        if !(distance > 0.0 && left < right && bottom < top) {
            return Err(CameraError::EmptyImagePlane);
        }
        // The frame in f64, so that near-parallel up vectors do not lose the basis.
        let w = view.as_dvec3().try_normalize().ok_or(CameraError::DegenerateFrame)?;
        // view × up of the f32 inputs themselves: each product is exact in f64, so the
        // cross product is zero exactly when up ∥ view (w × up is not: normalising
        // rounds w off the line of a parallel up).
        let u = view.as_dvec3().cross(up.as_dvec3()).try_normalize().ok_or(CameraError::DegenerateFrame)?;
        let v: DVec3 = u.cross(w);
        Ok(Camera {
            center,
            u: u.as_vec3(),
            v: v.as_vec3(),
            w: w.as_vec3(),
            distance,
            left,
            right,
            bottom,
            top,
            nx,
            ny,
        })
    }

    /// The usual constructor: eye position, a point looked at, up, the vertical field
    /// of view in degrees, and the resolution (aspect = nx/ny). The image plane is at
    /// d = 1 with t = −b = tan(fov/2) and r = −l = t·nx/ny.
    ///
    /// ```
    /// use lancer::{Camera, glam::Vec3};
    /// let cam = Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 60.0, 64, 48).unwrap();
    /// let ray = cam.ray(32, 24); // the pixel just up-right of the centre
    /// assert!(ray.dir.z < 0.0 && ray.dir.x > 0.0 && ray.dir.y > 0.0);
    /// ```
    pub fn look_at(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        vfov_degrees: f32,
        nx: u32,
        ny: u32,
    ) -> Result<Camera, CameraError> {
        if !(vfov_degrees > 0.0 && vfov_degrees < 180.0) {
            return Err(CameraError::EmptyImagePlane);
        }
        if nx == 0 || ny == 0 {
            return Err(CameraError::ZeroResolution);
        }
        let top = tan(vfov_degrees.to_radians() * 0.5);
        let right = top * nx as f32 / ny as f32;
        Camera::new(eye, target - eye, up, 1.0, (-right, right, -top, top), nx, ny)
    }

    /// Δu = (r − l)/Nx, the pixel width on the image plane.
    pub fn pixel_width(&self) -> f32 {
        (self.right - self.left) / self.nx as f32
    }

    /// Δv = (t − b)/Ny, the pixel height on the image plane.
    pub fn pixel_height(&self) -> f32 {
        (self.top - self.bottom) / self.ny as f32
    }

    /// The point of the image plane at continuous image coordinates `(x, y)`
    /// (x in [0, Nx], y in [0, Ny], (0, 0) the lower-left corner):
    /// O + x·Δu·u + y·Δv·v.
    #[inline]
    pub fn image_point(&self, x: f32, y: f32) -> Vec3 {
        let su = self.left + x * self.pixel_width();
        let sv = self.bottom + y * self.pixel_height();
        self.center + self.w * self.distance + self.u * su + self.v * sv
    }

    /// The pixel centre P(i, j).
    #[inline]
    pub fn pixel_center(&self, i: u32, j: u32) -> Vec3 {
        self.image_point(i as f32 + 0.5, j as f32 + 0.5)
    }

    /// The ray R(t) = C + t·(P(i,j) − C), t in (0, ∞): at t = 1 it is at the pixel
    /// centre.
    #[inline]
    pub fn ray(&self, i: u32, j: u32) -> Ray {
        self.ray_through(i as f32 + 0.5, j as f32 + 0.5)
    }

    /// The ray through continuous image coordinates `(x, y)` (sub-pixel samples).
    /// The direction is formed in camera coordinates, d·w + s_u·u + s_v·v, without
    /// subtracting C, so it keeps full precision however far C is from the origin.
    #[inline]
    pub fn ray_through(&self, x: f32, y: f32) -> Ray {
        let su = self.left + x * self.pixel_width();
        let sv = self.bottom + y * self.pixel_height();
        Ray::new(self.center, self.w * self.distance + self.u * su + self.v * sv)
    }

    /// The continuous image coordinates `(x, y)` where the line from C through `p`
    /// meets the image plane, or `None` if `p` is not in front of the camera.
    pub fn project(&self, p: Vec3) -> Option<(f32, f32)> {
        let rel = (p - self.center).as_dvec3();
        let depth = rel.dot(self.w.as_dvec3());
        if !(depth > 0.0) {
            return None;
        }
        let s = self.distance as f64 / depth;
        let su = rel.dot(self.u.as_dvec3()) * s;
        let sv = rel.dot(self.v.as_dvec3()) * s;
        let x = (su - self.left as f64) / self.pixel_width() as f64;
        let y = (sv - self.bottom as f64) / self.pixel_height() as f64;
        Some((x as f32, y as f32))
    }
}
