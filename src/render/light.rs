//! Lights: the lecture's point and directional lights, spot lights, and area lights
//! (parallelogram, disk, sphere) whose integral over their surface gives soft
//! shadows.
//!
//! Radiometry: a point or spot light has an intensity I (power per solid angle), so
//! at distance r it delivers irradiance I·cos θ / r²; a directional light delivers
//! E·cos θ; an area light has a uniform radiance L, and delivers
//! E = ∫_A L·V(p, x)·cos θ_p·cos θ_x / |x − p|² dA, which the
//! [`AreaSampling`](super::AreaSampling) strategies estimate. Lights are not scene
//! geometry: they cast no shadows themselves; area lights are seen (with radiance L)
//! by camera and mirror rays that reach them first.

use crate::float::{cos, sin, sqrt};
use crate::{Ray, Shape, Sphere, orthonormal_basis};
use core::f32::consts::TAU;
use glam::{Vec2, Vec3};

use super::sampling::{concentric_disk, uniform_cone};

/// A light of any kind.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Light from one point in every direction.
    Point(PointLight),
    /// Parallel light from infinitely far away (the sun).
    Directional(DirectionalLight),
    /// A point light restricted to a cone, with a smooth edge.
    Spot(SpotLight),
    /// A luminous surface: soft shadows.
    Area(AreaLight),
}

/// An isotropic point light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    /// Where it is.
    pub position: Vec3,
    /// Radiant intensity I per channel (irradiance I/r² at distance r, head on).
    pub intensity: Vec3,
}

/// A directional light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Unit direction in which the light travels.
    pub direction: Vec3,
    /// Irradiance on a surface facing the light.
    pub irradiance: Vec3,
}

/// A spot light: intensity I inside `cos_inner`, falling smoothly (a smoothstep in
/// cos θ, as pbrt-v4's) to zero at `cos_outer`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpotLight {
    /// Where it is.
    pub position: Vec3,
    /// Unit axis of the cone.
    pub axis: Vec3,
    /// Intensity on the axis.
    pub intensity: Vec3,
    /// Cosine of the cone's half-angle (no light beyond).
    pub cos_outer: f32,
    /// Cosine of the half-angle where the fall-off starts (≥ `cos_outer`).
    pub cos_inner: f32,
}

/// The surface of an area light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AreaShape {
    /// The parallelogram corner + s·edge_u + t·edge_v, s, t in [0, 1] (a rectangle
    /// when the edges are perpendicular); its front faces edge_u × edge_v.
    Parallelogram {
        /// One corner.
        corner: Vec3,
        /// First edge.
        edge_u: Vec3,
        /// Second edge.
        edge_v: Vec3,
        /// Unit normal edge_u × edge_v / |edge_u × edge_v|.
        normal: Vec3,
        /// Area |edge_u × edge_v|.
        area: f32,
    },
    /// A disk; its front faces `normal`.
    Disk {
        /// Centre.
        center: Vec3,
        /// Unit normal.
        normal: Vec3,
        /// Radius.
        radius: f32,
    },
    /// A sphere emitting outward.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f32,
    },
}

/// A uniformly emitting surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaLight {
    /// The surface.
    pub shape: AreaShape,
    /// Emitted radiance L per channel.
    pub radiance: Vec3,
    /// Whether a parallelogram or disk emits from both faces (else only its front).
    pub two_sided: bool,
}

/// What a point-like light (point, spot, directional) delivers at a shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeltaSample {
    /// Unit direction from the shading point toward the light.
    pub wi: Vec3,
    /// The light's position, or `None` for a directional light (the shadow ray is
    /// then unbounded).
    pub position: Option<Vec3>,
    /// Irradiance on a surface facing the light (multiply by cos θ).
    pub irradiance: Vec3,
}

/// One sample of an area light seen from a shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaSample {
    /// The point on the light (the shadow ray's end).
    pub point: Vec3,
    /// Unit direction from the shading point toward it.
    pub wi: Vec3,
    /// The estimator's weight for this sample: the irradiance it stands for is
    /// L·weight·cos θ_p. A·cos θ_x/r² for surfaces sampled by area, the solid angle
    /// Ω for spheres sampled in their cone; the mean over the samples estimates E.
    pub weight: f32,
}

fn color_ok(c: Vec3) -> bool {
    c.is_finite() && c.cmpge(Vec3::ZERO).all()
}

impl Light {
    /// A point light; `None` unless finite with non-negative intensity.
    pub fn point(position: Vec3, intensity: Vec3) -> Option<Light> {
        (position.is_finite() && color_ok(intensity)).then_some(Light::Point(PointLight { position, intensity }))
    }

    /// A directional light travelling along `direction` (normalised here).
    pub fn directional(direction: Vec3, irradiance: Vec3) -> Option<Light> {
        let direction = direction.try_normalize()?;
        color_ok(irradiance).then_some(Light::Directional(DirectionalLight { direction, irradiance }))
    }

    /// A spot light at `position` aimed along `axis`, with half-angle `outer_deg`
    /// and the fall-off starting at `inner_deg` (0 ≤ inner ≤ outer ≤ 180 degrees).
    pub fn spot(position: Vec3, axis: Vec3, intensity: Vec3, outer_deg: f32, inner_deg: f32) -> Option<Light> {
        let axis = axis.try_normalize()?;
        let ok = position.is_finite()
            && color_ok(intensity)
            && (0.0..=180.0).contains(&outer_deg)
            && (0.0..=outer_deg).contains(&inner_deg);
        ok.then(|| {
            let cos_outer = cos(outer_deg.to_radians());
            let cos_inner = cos(inner_deg.to_radians()).max(cos_outer);
            Light::Spot(SpotLight { position, axis, intensity, cos_outer, cos_inner })
        })
    }

    /// A parallelogram light corner + s·edge_u + t·edge_v; `None` if degenerate.
    pub fn parallelogram(corner: Vec3, edge_u: Vec3, edge_v: Vec3, radiance: Vec3, two_sided: bool) -> Option<Light> {
        // The normal in f64: the f32 cross product of tiny edges can underflow.
        let n = edge_u.as_dvec3().cross(edge_v.as_dvec3());
        let area = n.length();
        let normal = n.try_normalize()?.as_vec3();
        let ok = corner.is_finite() && edge_u.is_finite() && edge_v.is_finite() && (area as f32).is_normal();
        let shape = AreaShape::Parallelogram { corner, edge_u, edge_v, normal, area: area as f32 };
        (ok && color_ok(radiance)).then_some(Light::Area(AreaLight { shape, radiance, two_sided }))
    }

    /// A disk light; `None` unless the radius is positive and the normal non-zero.
    pub fn disk(center: Vec3, normal: Vec3, radius: f32, radiance: Vec3, two_sided: bool) -> Option<Light> {
        let normal = normal.try_normalize()?;
        let ok = center.is_finite() && radius.is_finite() && radius > 0.0 && (radius * radius).is_normal();
        let shape = AreaShape::Disk { center, normal, radius };
        (ok && color_ok(radiance)).then_some(Light::Area(AreaLight { shape, radiance, two_sided }))
    }

    /// A spherical light emitting outward.
    pub fn sphere(center: Vec3, radius: f32, radiance: Vec3) -> Option<Light> {
        Sphere::new(center, radius)?;
        let shape = AreaShape::Sphere { center, radius };
        color_ok(radiance).then_some(Light::Area(AreaLight { shape, radiance, two_sided: false }))
    }

    /// The area light, if this is one.
    pub fn as_area(&self) -> Option<&AreaLight> {
        match self {
            Light::Area(a) => Some(a),
            _ => None,
        }
    }

    /// For a point, spot or directional light: what it delivers at `p` (`None` for
    /// an area light, for a point at the light's position, or outside a spot's cone).
    #[inline]
    pub fn delta(&self, p: Vec3) -> Option<DeltaSample> {
        match *self {
            Light::Point(l) => {
                let v = l.position - p;
                let d2 = v.length_squared();
                let wi = v.try_normalize()?;
                Some(DeltaSample { wi, position: Some(l.position), irradiance: l.intensity / d2 })
            }
            Light::Spot(l) => {
                let v = l.position - p;
                let d2 = v.length_squared();
                let wi = v.try_normalize()?;
                let c = -wi.dot(l.axis);
                let k = smoothstep(l.cos_outer, l.cos_inner, c);
                (k > 0.0).then_some(DeltaSample { wi, position: Some(l.position), irradiance: l.intensity * (k / d2) })
            }
            Light::Directional(l) => Some(DeltaSample { wi: -l.direction, position: None, irradiance: l.irradiance }),
            Light::Area(_) => None,
        }
    }
}

/// 0 below `a`, 1 above `b`, the cubic 3x² − 2x³ between (a step if a = b).
#[inline]
fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    if x <= a {
        return 0.0;
    }
    if x >= b {
        return 1.0;
    }
    let t = (x - a) / (b - a);
    t * t * (3.0 - 2.0 * t)
}

impl AreaLight {
    /// Whether no point of the light can light `p` with normal `n` (on the viewer's
    /// side): the whole light is below p's tangent plane, or p is behind a one-sided
    /// emitter, or inside a sphere light. Then none of its shadow rays is cast.
    #[inline]
    pub fn culled(&self, p: Vec3, n: Vec3) -> bool {
        match self.shape {
            AreaShape::Parallelogram { corner, edge_u, edge_v, normal, .. } => {
                let d0 = (corner - p).dot(n);
                let (du, dv) = (edge_u.dot(n), edge_v.dot(n));
                let highest = d0 + du.max(0.0) + dv.max(0.0);
                highest <= 0.0 || (!self.two_sided && (p - corner).dot(normal) <= 0.0)
            }
            AreaShape::Disk { center, normal, radius } => {
                let c = n.dot(normal);
                let highest = (center - p).dot(n) + radius * sqrt((1.0 - c * c).max(0.0));
                highest <= 0.0 || (!self.two_sided && (p - center).dot(normal) <= 0.0)
            }
            AreaShape::Sphere { center, radius } => {
                let v = center - p;
                v.dot(n) + radius <= 0.0 || v.length_squared() <= radius * radius
            }
        }
    }

    /// The sample of the light at `u` in [0, 1)² seen from `p`, or `None` if that
    /// point of the light faces away from `p` (or `p` lies on the light).
    #[inline]
    pub fn sample(&self, p: Vec3, u: Vec2) -> Option<AreaSample> {
        match self.shape {
            AreaShape::Parallelogram { corner, edge_u, edge_v, normal, area } => {
                self.surface_sample(p, corner + edge_u * u.x + edge_v * u.y, normal, area)
            }
            AreaShape::Disk { center, normal, radius } => {
                let (t, b) = orthonormal_basis(normal);
                let d = concentric_disk(u) * radius;
                let area = core::f32::consts::PI * radius * radius;
                self.surface_sample(p, center + t * d.x + b * d.y, normal, area)
            }
            AreaShape::Sphere { center, radius } => {
                let v = center - p;
                let dc2 = v.length_squared();
                let r2 = radius * radius;
                if dc2 <= r2 {
                    return None;
                }
                let dc = sqrt(dc2);
                let w = v / dc;
                // 1 − cos θ_max as sin²/(1 + cos): no cancellation for small, far spheres.
                let sin2_max = r2 / dc2;
                let cos_max = sqrt((1.0 - sin2_max).max(0.0));
                let one_minus = sin2_max / (1.0 + cos_max);
                let (c, s, phi) = uniform_cone(u, 1.0 - one_minus);
                let (t, b) = orthonormal_basis(w);
                let wi = (t * (s * cos(phi)) + b * (s * sin(phi)) + w * c).normalize();
                // The nearer intersection of the sample direction with the sphere
                // (clamped to the tangent point when rounding misses it).
                let ds = dc * c - sqrt((r2 - dc2 * s * s).max(0.0));
                Some(AreaSample { point: p + wi * ds, wi, weight: TAU * one_minus })
            }
        }
    }

    #[inline]
    fn surface_sample(&self, p: Vec3, x: Vec3, normal: Vec3, area: f32) -> Option<AreaSample> {
        let v = x - p;
        let d2 = v.length_squared();
        if !(d2 > 0.0) {
            return None;
        }
        let wi = v / sqrt(d2);
        let mut cos_x = -wi.dot(normal);
        if self.two_sided {
            cos_x = cos_x.abs();
        }
        (cos_x > 0.0).then_some(AreaSample { point: x, wi, weight: area * cos_x / d2 })
    }

    /// Where `ray` meets the light's emitting side in its interval, and the
    /// radiance seen there (camera and mirror rays see area lights).
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<f32> {
        if !ray.is_valid() {
            return None;
        }
        match self.shape {
            AreaShape::Parallelogram { corner, edge_u, edge_v, normal, .. } => {
                let dn = ray.dir.dot(normal);
                if !(dn < 0.0 || (self.two_sided && dn > 0.0)) {
                    return None;
                }
                let t = (corner - ray.origin).dot(normal) / dn;
                if !ray.contains(t) {
                    return None;
                }
                // Coordinates in the dual basis of the edges.
                let q = ray.at(t) - corner;
                let n = edge_u.cross(edge_v);
                let inv = 1.0 / n.length_squared();
                let s = q.cross(edge_v).dot(n) * inv;
                let r = edge_u.cross(q).dot(n) * inv;
                ((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&r)).then_some(t)
            }
            AreaShape::Disk { center, normal, radius } => {
                let dn = ray.dir.dot(normal);
                if !(dn < 0.0 || (self.two_sided && dn > 0.0)) {
                    return None;
                }
                let t = (center - ray.origin).dot(normal) / dn;
                (ray.contains(t) && (ray.at(t) - center).length_squared() <= radius * radius).then_some(t)
            }
            AreaShape::Sphere { center, radius } => {
                let s = Sphere { center, radius };
                let h = s.intersect(ray)?;
                (h.normal.dot(ray.dir) < 0.0).then_some(h.t)
            }
        }
    }

    /// The irradiance the whole, unoccluded light would deliver at `p` with normal
    /// `n` as the strategies estimate it, for tests: `None` unless the analytic form
    /// is known (a sphere wholly above the tangent plane: E = L·π·sin²θ_max·cos θ,
    /// θ the angle between n and the centre).
    pub fn unoccluded_sphere_irradiance(&self, p: Vec3, n: Vec3) -> Option<Vec3> {
        let AreaShape::Sphere { center, radius } = self.shape else { return None };
        let v = center - p;
        let sin2 = radius * radius / v.length_squared();
        let cos_c = v.normalize().dot(n);
        // Wholly above the horizon when the angle to the centre plus θ_max < 90°.
        (cos_c > sqrt(sin2)).then(|| self.radiance * (core::f32::consts::PI * sin2 * cos_c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{AreaSampling, Pcg32};

    fn estimate(light: &Light, p: Vec3, n: Vec3, s: AreaSampling, seed: u64) -> f64 {
        let a = light.as_area().unwrap();
        let mut rng = Pcg32::new(seed, 1);
        let mut sum = 0.0f64;
        for k in 0..s.count() {
            if let Some(smp) = a.sample(p, s.sample(k, &mut rng)) {
                let c = smp.wi.dot(n).max(0.0);
                sum += (a.radiance.x * smp.weight * c) as f64;
            }
        }
        sum / s.count() as f64
    }

    /// A disk of radius R facing down at height H, centred above the point:
    /// E = L·π·R²/(H² + R²).
    #[test]
    fn disk_estimate_converges_to_the_analytic_irradiance() {
        let (h, r) = (2.0f32, 1.0f32);
        let light = Light::disk(Vec3::new(0.0, h, 0.0), -Vec3::Y, r, Vec3::ONE, false).unwrap();
        let exact = core::f64::consts::PI * (r * r) as f64 / (h * h + r * r) as f64;
        let e = estimate(&light, Vec3::ZERO, Vec3::Y, AreaSampling::Stratified { n: 64 }, 1);
        assert!((e - exact).abs() < 1e-3 * exact, "{e} vs {exact}");
        let e = estimate(&light, Vec3::ZERO, Vec3::Y, AreaSampling::Grid { n: 64 }, 1);
        assert!((e - exact).abs() < 1e-3 * exact, "{e} vs {exact}");
    }

    /// A square light seen from below its centre, against the view factor of a
    /// differential element to a parallel rectangle with its normal through a
    /// corner (Howell's catalog of configuration factors):
    /// F = (1/2π)·[A/√(1+A²)·atan(B/√(1+A²)) + B/√(1+B²)·atan(A/√(1+B²))], A = a/H,
    /// B = b/H. Four a × a quarters and E = π·L·F give E/L = 4·k·atan(k), k = A/√(1+A²).
    #[test]
    fn square_estimate_converges_to_the_view_factor() {
        let (h, a) = (1.0f64, 0.5f64);
        let light = Light::parallelogram(
            Vec3::new(-0.5, 1.0, -0.5),
            Vec3::new(1.0, 0.0, 0.0), // X × Z = −Y: facing down
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::ONE,
            false,
        )
        .unwrap();
        let big_a = a / h;
        let k = big_a / (1.0 + big_a * big_a).sqrt();
        let exact = 4.0 * k * k.atan();
        let e = estimate(&light, Vec3::ZERO, Vec3::Y, AreaSampling::Stratified { n: 64 }, 2);
        assert!((e - exact).abs() < 2e-3 * exact, "{e} vs {exact}");
    }

    #[test]
    fn sphere_cone_sampling_matches_the_analytic_irradiance() {
        let light = Light::sphere(Vec3::new(0.3, 3.0, 0.2), 0.5, Vec3::splat(2.0)).unwrap();
        let a = light.as_area().unwrap();
        let exact = a.unoccluded_sphere_irradiance(Vec3::ZERO, Vec3::Y).unwrap().x as f64;
        let e = estimate(&light, Vec3::ZERO, Vec3::Y, AreaSampling::Stratified { n: 64 }, 3);
        assert!((e - exact).abs() < 1e-3 * exact, "{e} vs {exact}");
        // The sampled points lie on the sphere.
        let mut rng = Pcg32::new(9, 9);
        for _ in 0..1000 {
            let s = a.sample(Vec3::ZERO, Vec2::new(rng.next_f32(), rng.next_f32())).unwrap();
            assert!(((s.point - Vec3::new(0.3, 3.0, 0.2)).length() - 0.5).abs() < 1e-5);
        }
    }

    #[test]
    fn culling_and_facing() {
        let down = Light::disk(Vec3::new(0.0, 2.0, 0.0), -Vec3::Y, 1.0, Vec3::ONE, false).unwrap();
        let a = down.as_area().unwrap();
        assert!(!a.culled(Vec3::ZERO, Vec3::Y));
        assert!(a.culled(Vec3::ZERO, -Vec3::Y), "light behind the surface");
        assert!(a.culled(Vec3::new(0.0, 3.0, 0.0), Vec3::Y), "above a downward emitter");
        assert!(a.sample(Vec3::new(0.0, 3.0, 0.0), Vec2::splat(0.5)).is_none());
        let two = Light::disk(Vec3::new(0.0, 2.0, 0.0), -Vec3::Y, 1.0, Vec3::ONE, true).unwrap();
        assert!(!two.as_area().unwrap().culled(Vec3::new(0.0, 3.0, 0.0), -Vec3::Y));
        // A tilted surface whose tangent plane cuts the disk is not culled.
        let n = Vec3::new(1.0, -0.2, 0.0).normalize();
        assert!(!a.culled(Vec3::ZERO, n));
        let s = Light::sphere(Vec3::new(0.0, 2.0, 0.0), 0.5, Vec3::ONE).unwrap();
        assert!(s.as_area().unwrap().culled(Vec3::new(0.0, 2.1, 0.0), Vec3::Y), "inside");
    }

    #[test]
    fn visible_emitters() {
        let rect =
            Light::parallelogram(Vec3::new(-1.0, 2.0, -1.0), Vec3::X * 2.0, Vec3::Z * 2.0, Vec3::ONE, false).unwrap();
        let a = rect.as_area().unwrap();
        assert_eq!(a.intersect(&Ray::new(Vec3::ZERO, Vec3::Y)), Some(2.0));
        assert_eq!(a.intersect(&Ray::new(Vec3::new(0.0, 4.0, 0.0), -Vec3::Y)), None, "back side");
        assert_eq!(a.intersect(&Ray::new(Vec3::new(1.5, 0.0, 0.0), Vec3::Y)), None, "outside");
        let s = Light::sphere(Vec3::new(0.0, 0.0, -5.0), 1.0, Vec3::ONE).unwrap();
        assert_eq!(s.as_area().unwrap().intersect(&Ray::new(Vec3::ZERO, -Vec3::Z)), Some(4.0));
    }

    #[test]
    fn spot_cone_and_point_falloff() {
        let spot = Light::spot(Vec3::new(0.0, 2.0, 0.0), -Vec3::Y, Vec3::ONE, 30.0, 20.0).unwrap();
        let on_axis = spot.delta(Vec3::ZERO).unwrap();
        assert!((on_axis.irradiance.x - 0.25).abs() < 1e-7);
        assert!(spot.delta(Vec3::new(2.0, 0.0, 0.0)).is_none(), "45° is outside a 30° cone");
        let edge = spot.delta(Vec3::new(2.0 * 25f32.to_radians().tan(), 0.0, 0.0)).unwrap();
        assert!(edge.irradiance.x > 0.0 && edge.irradiance.x < 0.25 * 0.9);
        let point = Light::point(Vec3::new(0.0, 3.0, 4.0), Vec3::splat(10.0)).unwrap();
        let d = point.delta(Vec3::ZERO).unwrap();
        assert!((d.irradiance.x - 0.4).abs() < 1e-6 && (d.wi - Vec3::new(0.0, 0.6, 0.8)).length() < 1e-6);
        assert!(Light::spot(Vec3::ZERO, Vec3::Y, Vec3::ONE, 10.0, 20.0).is_none());
        assert!(Light::disk(Vec3::ZERO, Vec3::Y, -1.0, Vec3::ONE, false).is_none());
        assert!(Light::parallelogram(Vec3::ZERO, Vec3::X, Vec3::X, Vec3::ONE, false).is_none());
    }
}
