//! The image buffer: linear RGB radiance per pixel, and its sRGB encoding.

use alloc::vec;
use alloc::vec::Vec;
use glam::Vec3;

/// Largest image side the renderer accepts (the CLI's and scene file's guard).
pub const MAX_IMAGE_SIDE: u32 = 16_384;
/// Largest pixel count (64 Mpixel: 768 MiB of linear RGB).
pub const MAX_IMAGE_PIXELS: u64 = 1 << 26;

/// Linear RGB pixels, row 0 at the *top* (image order; the camera's row j = 0 is
/// the bottom, so camera row j is image row height − 1 − j).
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    width: u32,
    height: u32,
    pixels: Vec<Vec3>,
}

impl Image {
    /// A black image; `None` if a side is 0 or beyond the guards
    /// ([`MAX_IMAGE_SIDE`], [`MAX_IMAGE_PIXELS`]).
    pub fn new(width: u32, height: u32) -> Option<Image> {
        image_size_ok(width, height).then(|| Image {
            width,
            height,
            pixels: vec![Vec3::ZERO; width as usize * height as usize],
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixels, row-major, top row first.
    pub fn pixels(&self) -> &[Vec3] {
        &self.pixels
    }

    /// The pixels, mutable.
    pub fn pixels_mut(&mut self) -> &mut [Vec3] {
        &mut self.pixels
    }

    /// The pixel at column `x`, row `y` (from the top).
    pub fn get(&self, x: u32, y: u32) -> Vec3 {
        self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// Sets the pixel at column `x`, row `y`.
    pub fn set(&mut self, x: u32, y: u32, c: Vec3) {
        self.pixels[y as usize * self.width as usize + x as usize] = c;
    }

    /// 8-bit sRGB, 3 bytes per pixel, top row first (what a PNG writer takes).
    pub fn to_srgb8(&self) -> Vec<u8> {
        self.pixels.iter().flat_map(|c| [srgb8(c.x), srgb8(c.y), srgb8(c.z)]).collect()
    }
}

/// Whether `width × height` passes the guards.
pub fn image_size_ok(width: u32, height: u32) -> bool {
    width >= 1
        && height >= 1
        && width <= MAX_IMAGE_SIDE
        && height <= MAX_IMAGE_SIDE
        && width as u64 * height as u64 <= MAX_IMAGE_PIXELS
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value clamped to [0, 1].
/// NaN encodes as 0.
#[inline]
pub fn srgb_encode(x: f32) -> f32 {
    let x = if x > 0.0 { x.min(1.0) } else { 0.0 };
    if x <= 0.003_130_8 { 12.92 * x } else { 1.055 * crate::float::powf(x, 1.0 / 2.4) - 0.055 }
}

/// A linear value as an 8-bit sRGB code (rounded to nearest).
#[inline]
pub fn srgb8(x: f32) -> u8 {
    (srgb_encode(x) * 255.0 + 0.5) as u8
}

/// The inverse of [`srgb_encode`].
#[inline]
pub fn srgb_decode(v: f32) -> f32 {
    if v <= 0.040_45 { v / 12.92 } else { crate::float::powf((v + 0.055) / 1.055, 2.4) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_codes_round_trip_and_are_monotone() {
        let mut last = 0;
        for code in 0..=255u8 {
            let lin = srgb_decode(code as f32 / 255.0);
            assert_eq!(srgb8(lin), code);
            assert!(code >= last);
            last = code;
        }
        assert_eq!(srgb8(-1.0), 0);
        assert_eq!(srgb8(f32::NAN), 0);
        assert_eq!(srgb8(7.0), 255);
        // The two pieces meet: continuous at the threshold.
        let t = 0.003_130_8f32;
        assert!((12.92 * t - (1.055 * t.powf(1.0 / 2.4) - 0.055)).abs() < 1e-6);
    }

    #[test]
    fn guards() {
        assert!(Image::new(0, 4).is_none());
        assert!(Image::new(MAX_IMAGE_SIDE + 1, 1).is_none());
        assert!(!image_size_ok(MAX_IMAGE_SIDE, MAX_IMAGE_SIDE));
        let mut im = Image::new(3, 2).unwrap();
        im.set(2, 1, Vec3::ONE);
        assert_eq!(im.get(2, 1), Vec3::ONE);
        assert_eq!(&im.to_srgb8()[15..18], &[255, 255, 255]);
    }
}
