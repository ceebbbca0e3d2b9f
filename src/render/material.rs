//! Materials of the Whitted tracer: a Lambert + Phong (or Blinn–Phong) local model,
//! an ideal mirror, and a smooth dielectric with its index of refraction, the mirror
//! and transmitted weights optionally given by Fresnel.

use crate::float::powf;
use crate::optics::{fresnel_dielectric, fresnel_schlick};
use core::f32::consts::PI;
use glam::Vec3;

/// The highlight lobe of the local model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Highlight {
    /// Phong: (R·V)ⁿ with R the mirror direction of the light, normalised by
    /// (n + 2)/2π so that the lobe reflects at most `specular` of the light
    /// (Lewis 1994, "Making shaders more physically plausible").
    #[default]
    Phong,
    /// Blinn–Phong: (N·H)ⁿ with H the half vector, normalised by (n + 8)/8π
    /// (Akenine-Möller et al., Real-Time Rendering, 4th ed., §9.8).
    BlinnPhong,
}

/// How the mirror and transmitted weights vary with the angle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FresnelMode {
    /// Constant weights: `mirror` reflects, `transparency` transmits (the lecture's
    /// k_r and k_t). Total internal reflection still sends the transmitted weight to
    /// the reflection.
    #[default]
    Off,
    /// Schlick's approximation.
    Schlick,
    /// The exact unpolarised dielectric Fresnel reflectance.
    Exact,
}

/// A surface's response to light. Colours are linear RGB.
///
/// The radiance leaving a hit toward the viewer is
///
/// L = emission + diffuse·ambient + Σ_lights f(ωᵢ, ωₒ)·Eᵢ + k_r·L(reflected) + k_t·L(refracted)
///
/// where f = diffuse/π + specular·(normalised highlight lobe) is the local BRDF, Eᵢ
/// the irradiance a light delivers (cosine included, zero in shadow), and the
/// weights are, with F the reflectance at the hit's angle:
///
/// | material | k_r | k_t |
/// |---|---|---|
/// | opaque, Fresnel off | `mirror` | 0 |
/// | opaque, Fresnel on | Schlick with R₀ = `mirror` (a conductor's tint) | 0 |
/// | transparent, Fresnel off | `mirror` | `transparency` |
/// | transparent, Fresnel on | `mirror` + F·`transparency` | (1 − F)·`transparency` |
///
/// F is the dielectric reflectance between the media on both sides (`ior` inside,
/// the enclosing medium outside); under total internal reflection F = 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Lambert albedo ρ (the BRDF is ρ/π).
    pub diffuse: Vec3,
    /// Highlight weight k_s.
    pub specular: Vec3,
    /// Highlight exponent n (≥ 0).
    pub shininess: f32,
    /// Phong or Blinn–Phong.
    pub highlight: Highlight,
    /// Ideal mirror reflectivity k_r (or R₀ with Fresnel on an opaque surface).
    pub mirror: Vec3,
    /// Fraction transmitted through the smooth interface, k_t.
    pub transparency: Vec3,
    /// Index of refraction of the object's interior.
    pub ior: f32,
    /// Angle dependence of k_r and k_t.
    pub fresnel: FresnelMode,
    /// Radiance the surface emits by itself (seen by rays, not a light source).
    pub emission: Vec3,
    /// A thin sheet (a window pane): transmitted rays go straight through and no
    /// medium is entered, so open surfaces can be transparent.
    pub thin: bool,
}

impl Default for Material {
    /// A grey Lambert surface (albedo 0.7), the material of objects that name none.
    fn default() -> Self {
        Material::lambert(Vec3::splat(0.7))
    }
}

impl Material {
    /// A pure Lambert surface of albedo `diffuse`.
    pub const fn lambert(diffuse: Vec3) -> Material {
        Material {
            diffuse,
            specular: Vec3::ZERO,
            shininess: 0.0,
            highlight: Highlight::Phong,
            mirror: Vec3::ZERO,
            transparency: Vec3::ZERO,
            ior: 1.0,
            fresnel: FresnelMode::Off,
            emission: Vec3::ZERO,
            thin: false,
        }
    }

    /// An ideal mirror of reflectivity `k`.
    pub const fn mirror(k: Vec3) -> Material {
        Material { mirror: k, ..Material::lambert(Vec3::ZERO) }
    }

    /// Clear glass: everything transmitted, Fresnel-weighted (exact), index `ior`.
    pub const fn glass(ior: f32) -> Material {
        Material { transparency: Vec3::ONE, ior, fresnel: FresnelMode::Exact, ..Material::lambert(Vec3::ZERO) }
    }

    /// Why the material is refused, if it is: colours and weights must be finite
    /// and non-negative, albedo, mirror and transparency at most 1 per channel (so
    /// that a ray's weight never grows and the weight cut-off terminates), the
    /// shininess finite and ≥ 0, the index of refraction finite and > 0.
    pub fn validate(&self) -> Result<(), &'static str> {
        let unit = |v: Vec3| v.is_finite() && v.cmpge(Vec3::ZERO).all() && v.cmple(Vec3::ONE).all();
        if !unit(self.diffuse) {
            return Err("diffuse must be in [0, 1] per channel");
        }
        if !unit(self.mirror) {
            return Err("mirror must be in [0, 1] per channel");
        }
        if !unit(self.transparency) {
            return Err("transparency must be in [0, 1] per channel");
        }
        if !unit(self.mirror + self.transparency) {
            return Err("mirror + transparency must be at most 1 per channel");
        }
        if !(self.specular.is_finite() && self.specular.cmpge(Vec3::ZERO).all()) {
            return Err("specular must be finite and non-negative");
        }
        if !(self.emission.is_finite() && self.emission.cmpge(Vec3::ZERO).all()) {
            return Err("emission must be finite and non-negative");
        }
        if !(self.shininess.is_finite() && self.shininess >= 0.0) {
            return Err("shininess must be finite and non-negative");
        }
        if !(self.ior.is_finite() && self.ior > 0.0) {
            return Err("ior must be finite and positive");
        }
        Ok(())
    }

    /// Whether the local model (lights) contributes at all: if not, no shadow ray is
    /// cast from this surface.
    #[inline]
    pub fn has_local(&self) -> bool {
        self.diffuse != Vec3::ZERO || self.specular != Vec3::ZERO
    }

    /// Whether any light is transmitted (otherwise no refraction ray is cast).
    #[inline]
    pub fn is_transparent(&self) -> bool {
        self.transparency != Vec3::ZERO
    }

    /// The local BRDF f(ωᵢ, ωₒ) for unit `n` (on the viewer's side), `wo` toward the
    /// viewer and `wi` toward the light, both on the side of `n`.
    #[inline]
    pub fn brdf(&self, n: Vec3, wo: Vec3, wi: Vec3) -> Vec3 {
        let mut f = self.diffuse * (1.0 / PI);
        if self.specular != Vec3::ZERO {
            let s = self.shininess;
            let lobe = match self.highlight {
                Highlight::Phong => {
                    let r = n * (2.0 * n.dot(wi)) - wi;
                    let c = r.dot(wo);
                    if c > 0.0 { (s + 2.0) * (0.5 / PI) * powf(c.min(1.0), s) } else { 0.0 }
                }
                Highlight::BlinnPhong => match (wi + wo).try_normalize() {
                    Some(h) => {
                        let c = n.dot(h);
                        if c > 0.0 { (s + 8.0) * (0.125 / PI) * powf(c.min(1.0), s) } else { 0.0 }
                    }
                    None => 0.0,
                },
            };
            f += self.specular * lobe;
        }
        f
    }

    /// The weights (k_r, k_t) at a hit seen at `cos_i` = |cos θ| between the ray and
    /// the normal, going from a medium of index `n1` into one of `n2` (see the
    /// table of [`Material`]). `tir` says whether refraction is impossible there
    /// (total internal reflection): k_t then joins k_r.
    #[inline]
    pub fn specular_weights(&self, cos_i: f32, n1: f32, n2: f32, tir: bool) -> (Vec3, Vec3) {
        let (kr, kt) = if !self.is_transparent() {
            match self.fresnel {
                FresnelMode::Off => (self.mirror, Vec3::ZERO),
                // A conductor's tinted Schlick curve: R₀ at normal incidence, 1 at grazing.
                _ => {
                    let m = powf(1.0 - cos_i.clamp(0.0, 1.0), 5.0);
                    (self.mirror + (Vec3::ONE - self.mirror) * m, Vec3::ZERO)
                }
            }
        } else {
            let f = match self.fresnel {
                FresnelMode::Off => 0.0,
                FresnelMode::Schlick => fresnel_schlick(cos_i, n1, n2),
                FresnelMode::Exact => fresnel_dielectric(cos_i, n1, n2),
            };
            (self.mirror + self.transparency * f, self.transparency * (1.0 - f))
        };
        if tir { (kr + kt, Vec3::ZERO) } else { (kr, kt) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambert_brdf_is_albedo_over_pi() {
        let m = Material::lambert(Vec3::new(0.5, 0.25, 1.0));
        let f = m.brdf(Vec3::Y, Vec3::Y, Vec3::new(0.6, 0.8, 0.0));
        assert!((f - Vec3::new(0.5, 0.25, 1.0) / PI).abs().max_element() < 1e-7);
    }

    /// The normalised lobes reflect about k_s of the light: the integral of
    /// lobe·cos θᵢ over the hemisphere, for normal viewing, is 1 for Phong (its
    /// normalisation is exact there) and 1 + O(8/n) for Blinn–Phong, whose (n+8)/8π
    /// factor is the usual approximation (measured: ≤ 1.08 up to n = 100).
    #[test]
    fn highlight_lobes_are_normalised() {
        for (highlight, lo, hi) in [(Highlight::Phong, 0.995, 1.001), (Highlight::BlinnPhong, 0.8, 1.09)] {
            for s in [1.0f32, 10.0, 100.0] {
                let m = Material { specular: Vec3::ONE, shininess: s, highlight, ..Material::lambert(Vec3::ZERO) };
                // Midpoint rule over (θ, φ) in f64 sums.
                let (nt, np) = (2000, 64);
                let mut sum = 0.0f64;
                for a in 0..nt {
                    let th = (a as f64 + 0.5) / nt as f64 * core::f64::consts::FRAC_PI_2;
                    for b in 0..np {
                        let ph = (b as f64 + 0.5) / np as f64 * core::f64::consts::TAU;
                        let wi = Vec3::new((th.sin() * ph.cos()) as f32, th.cos() as f32, (th.sin() * ph.sin()) as f32);
                        let f = m.brdf(Vec3::Y, Vec3::Y, wi).x as f64;
                        sum += f * th.cos() * th.sin();
                    }
                }
                let integral = sum * (core::f64::consts::FRAC_PI_2 / nt as f64) * (core::f64::consts::TAU / np as f64);
                assert!(integral <= hi && integral > lo, "{highlight:?} n = {s}: {integral}");
            }
        }
    }

    #[test]
    fn weights_follow_the_table() {
        let glass = Material::glass(1.5);
        let (kr, kt) = glass.specular_weights(1.0, 1.0, 1.5, false);
        assert!((kr.x - 0.04).abs() < 1e-6 && (kt.x - 0.96).abs() < 1e-6);
        let (kr, kt) = glass.specular_weights(0.1, 1.5, 1.0, true);
        assert_eq!((kr, kt), (Vec3::ONE, Vec3::ZERO));
        let mirror = Material::mirror(Vec3::splat(0.8));
        assert_eq!(mirror.specular_weights(0.3, 1.0, 1.0, false), (Vec3::splat(0.8), Vec3::ZERO));
        let plain = Material { transparency: Vec3::splat(0.5), ..Material::lambert(Vec3::splat(0.5)) };
        assert_eq!(plain.specular_weights(0.3, 1.0, 1.5, false), (Vec3::ZERO, Vec3::splat(0.5)));
        let metal = Material { fresnel: FresnelMode::Schlick, ..Material::mirror(Vec3::splat(0.5)) };
        assert_eq!(metal.specular_weights(1.0, 1.0, 1.0, false).0, Vec3::splat(0.5));
        assert!((metal.specular_weights(0.0, 1.0, 1.0, false).0 - Vec3::ONE).abs().max_element() < 1e-6);
    }

    #[test]
    fn validation_refuses_energy_gain_and_non_finite_values() {
        assert!(Material::default().validate().is_ok());
        assert!(Material::glass(1.5).validate().is_ok());
        assert!(Material::lambert(Vec3::splat(1.1)).validate().is_err());
        assert!(
            Material { mirror: Vec3::splat(0.6), transparency: Vec3::splat(0.6), ..Material::default() }
                .validate()
                .is_err()
        );
        assert!(Material { ior: 0.0, ..Material::default() }.validate().is_err());
        assert!(Material { shininess: f32::NAN, ..Material::default() }.validate().is_err());
    }
}
