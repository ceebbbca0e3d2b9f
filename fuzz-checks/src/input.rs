//! Decoding fuzzer bytes into floats, vectors and rays that hit the edge cases.
//!
//! A uniformly random bit pattern is almost never 0, 1, a subnormal or a value
//! near a shape, so every decoder first draws a *kind*: a special value (NaN,
//! ±∞, ±0, the smallest subnormal, the largest finite, ...), an arbitrary bit
//! pattern, a moderate number, or a power of ten from 10⁻⁴⁴ to 10³⁸. An exhausted
//! input decodes to zeros (arbitrary's convention), so every prefix is an input.

use arbitrary::{Result, Unstructured};
use lancer::Ray;
use lancer::glam::Vec3;

/// The special f32 values.
pub const SPECIAL: [f32; 16] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    f32::MIN_POSITIVE,
    -f32::MIN_POSITIVE,
    1.0e-45,
    -1.0e-45,
    f32::MAX,
    f32::MIN,
    f32::EPSILON,
    1.0 + f32::EPSILON,
];

/// Any f32: special values, raw bits, moderate numbers, powers of ten.
pub fn wild_f32(u: &mut Unstructured) -> Result<f32> {
    Ok(match u.int_in_range(0u8..=7)? {
        0 => SPECIAL[u.choose_index(SPECIAL.len())?],
        1 | 2 => f32::from_bits(u.arbitrary()?),
        3 => moderate(u)?,
        _ => {
            let m = moderate(u)?;
            let e: i8 = u.int_in_range(-44..=38)?;
            m * 10f32.powi(e as i32)
        }
    })
}

/// A finite f32 (NaN and ±∞ replaced by moderate values).
pub fn finite_f32(u: &mut Unstructured) -> Result<f32> {
    let x = wild_f32(u)?;
    Ok(if x.is_finite() { x } else { moderate(u)? })
}

/// A number in [-8, 8] with 16 bits of resolution (often exactly small integers
/// and halves: coplanar and axis-aligned set-ups).
pub fn moderate(u: &mut Unstructured) -> Result<f32> {
    let k: i16 = u.arbitrary()?;
    Ok(k as f32 / 4096.0)
}

/// A factor of magnitude 10^[−e, e] (sign kept positive), for scales.
pub fn magnitude(u: &mut Unstructured, e: i32) -> Result<f32> {
    let x: i8 = u.int_in_range(-(e as i8)..=(e as i8))?;
    let m = 1.0 + moderate(u)?.abs() / 8.0;
    Ok(m * 10f32.powi(x as i32))
}

/// A vector of [`wild_f32`] components.
pub fn wild_vec3(u: &mut Unstructured) -> Result<Vec3> {
    Ok(Vec3::new(wild_f32(u)?, wild_f32(u)?, wild_f32(u)?))
}

/// A vector of [`finite_f32`] components.
pub fn finite_vec3(u: &mut Unstructured) -> Result<Vec3> {
    Ok(Vec3::new(finite_f32(u)?, finite_f32(u)?, finite_f32(u)?))
}

/// A vector of [`moderate`] components.
pub fn moderate_vec3(u: &mut Unstructured) -> Result<Vec3> {
    Ok(Vec3::new(moderate(u)?, moderate(u)?, moderate(u)?))
}

/// A ray: aimed from somewhere at `target` (a point the caller knows is
/// interesting, e.g. on a shape) with a direction of any length, or with any
/// field replaced by a wild value, or entirely wild; with an interval that is
/// (0, ∞), around the target, empty, inverted, NaN or wild.
pub fn ray_at(u: &mut Unstructured, target: Vec3, scale: f32) -> Result<Ray> {
    let scale = if scale.is_finite() && scale > 0.0 { scale } else { 1.0 };
    let mut origin = match u.int_in_range(0u8..=3)? {
        0 => target + moderate_vec3(u)? * scale * magnitude(u, 4)?,
        1 => target + moderate_vec3(u)? * scale,
        2 => finite_vec3(u)?,
        _ => wild_vec3(u)?,
    };
    let mut dir = match u.int_in_range(0u8..=3)? {
        0 | 1 => (target - origin) * magnitude(u, 30)?,
        2 => (target + moderate_vec3(u)? * scale * 0.01 - origin) * magnitude(u, 3)?,
        _ => wild_vec3(u)?,
    };
    let (mut t_min, mut t_max) = match u.int_in_range(0u8..=4)? {
        0 | 1 => (0.0, f32::INFINITY),
        2 => {
            let a = wild_f32(u)?;
            (a, a + magnitude(u, 6)?)
        }
        3 => (f32::NEG_INFINITY, f32::INFINITY),
        _ => (wild_f32(u)?, wild_f32(u)?),
    };
    // Sometimes one field wild.
    if u.ratio(1u8, 4u8)? {
        let w = wild_f32(u)?;
        match u.int_in_range(0u8..=7)? {
            0 => origin.x = w,
            1 => origin.y = w,
            2 => origin.z = w,
            3 => t_min = w,
            4 => dir.x = w,
            5 => dir.y = w,
            6 => dir.z = w,
            _ => t_max = w,
        }
    }
    Ok(Ray::with_interval(origin, dir, t_min, t_max))
}
