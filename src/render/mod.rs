//! The lecture's ray tracer on the kernel: materials, lights, area-light
//! strategies, the Whitted integrator, its ray counters and the image buffer.
//!
//! `#![no_std]` + `alloc` like the rest of the kernel, and no allocation per ray:
//! the recursion is bounded by the maximum depth, nested dielectrics live in a
//! fixed-capacity [`MediumStack`], counters are plain per-thread sums
//! ([`RayStats`]), and random numbers come from a 16-byte [`Pcg32`] per pixel.
//! Parallelism is the caller's: [`Whitted`] is `Sync` and renders any block of
//! pixels ([`Whitted::render_block`]); `lancer render` splits the image into tiles
//! for rayon. The scene file's camera, lights and materials sections build a
//! [`World`] (`scene::load_world`).
//!
//! | file | concept |
//! |---|---|
//! | `material.rs` | Lambert + Phong / Blinn–Phong, mirror, dielectric, Fresnel weights |
//! | `light.rs` | point, directional, spot; parallelogram, disk and sphere area lights |
//! | `sampling.rs` | grid / stratified / Monte Carlo area sampling, pixel samples, disk and cone maps |
//! | `rng.rs` | PCG32 |
//! | `media.rs` | the stack of enclosing dielectrics |
//! | `whitted.rs` | the integrator |
//! | `stats.rs` | rays traced and saved, by kind |
//! | `image.rs` | linear RGB buffer, sRGB encoding, size guards |
//! | `world.rs` | geometry + materials + lights + camera + settings |
//! | `penumbra.rs` | f64 reference irradiance of a disk light behind a convex occluder |

mod image;
mod light;
mod material;
mod media;
pub mod penumbra;
mod rng;
mod sampling;
mod stats;
mod whitted;
mod world;

pub use image::{Image, MAX_IMAGE_PIXELS, MAX_IMAGE_SIDE, image_size_ok, srgb_decode, srgb_encode, srgb8};
pub use light::{AreaLight, AreaSample, AreaShape, DeltaSample, DirectionalLight, Light, PointLight, SpotLight};
pub use material::{FresnelMode, Highlight, Material};
pub use media::{MAX_NESTED_MEDIA, MediumStack};
pub use rng::Pcg32;
pub use sampling::{AreaSampling, MAX_AREA_SAMPLES, concentric_disk, pixel_sample, uniform_cone};
pub use stats::RayStats;
pub use whitted::{Outcome, RayEvent, RayKind, RayObserver, Whitted, render};
pub use world::{CameraSpec, MAX_DEPTH_LIMIT, MAX_SPP, MaterialBinding, RenderSettings, World};
