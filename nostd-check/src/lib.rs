//! The no_std proof: this crate is `#![no_std]` and defines its own
//! `#[panic_handler]`. If anything in lancer's dependency tree pulled in `std`,
//! the compiler would find a second `panic_impl` lang item and stop with
//! "found duplicate lang item `panic_impl`". `.ci/run` builds it.

#![no_std]

extern crate alloc;

use core::panic::PanicInfo;
use lancer::glam::Vec3;
use lancer::{Camera, Ray, Shape, Sphere, Transform, TriangleMesh, optics};

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    loop {}
}

/// Exercises the kernel through its public API: camera rays, a sphere, a mesh
/// (alloc), an instance, optics and the ray-file codec.
#[unsafe(no_mangle)]
pub extern "C" fn lancer_nostd_smoke() -> u32 {
    let mut count = 0;
    let Ok(cam) = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 45.0, 4, 4) else { return 0 };
    let Some(ball) = Sphere::new(Vec3::ZERO, 1.0) else { return 0 };
    let Ok(mesh) = TriangleMesh::new(alloc::vec![Vec3::ZERO, Vec3::X, Vec3::Y], alloc::vec![[0, 1, 2]]) else {
        return 0;
    };
    let Some(t) = Transform::scale(Vec3::splat(2.0)) else { return 0 };
    let inst = lancer::Instance::new(ball, t);
    for j in 0..4 {
        for i in 0..4 {
            let r: Ray = cam.ray(i, j);
            count += ball.intersect(&r).is_some() as u32;
            count += inst.occluded(&r) as u32;
            count += mesh.intersect(&r).is_some() as u32;
            if optics::refract(r.dir.normalize(), Vec3::Z, 1.0, 1.5).is_some() {
                count += 1;
            }
        }
    }
    let bytes = lancer::io::encode_rays(&[cam.ray(0, 0)]);
    count + lancer::io::decode_rays(&bytes).map_or(0, |v| v.len() as u32)
}
