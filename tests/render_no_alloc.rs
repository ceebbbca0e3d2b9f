//! "No allocation per ray": a counting global allocator (this test binary only)
//! sees zero allocations on the rendering thread while the Whitted integrator
//! renders pixels of a scene with every kind of material and light, nested
//! dielectrics and a mesh. Only that thread counts: the test harness's own threads
//! allocate when they please (counting them made the test flaky).

use lancer::accel::AccelKind;
use lancer::glam::Vec3;
use lancer::render::{AreaSampling, CameraSpec, Light, Material, RayStats, Whitted, World};
use lancer::scene::Geometry;
use lancer::{Camera, Plane, Sphere, procedural::icosphere};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // A const initialiser: reading it never allocates (safe inside the allocator).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTING.with(Cell::get) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn rendering_pixels_allocates_nothing() {
    let cam = Camera::look_at(Vec3::new(0.0, 1.0, 6.0), Vec3::ZERO, Vec3::Y, 45.0, 24, 16).unwrap();
    let mut w = World::new(CameraSpec::Lecture(cam));
    let floor = w.add_material(Material::lambert(Vec3::splat(0.6))).unwrap();
    let glass = w.add_material(Material::glass(1.5)).unwrap();
    let water = w.add_material(Material::glass(1.33)).unwrap();
    let mirror = w.add_material(Material::mirror(Vec3::splat(0.9))).unwrap();
    w.add_object(Geometry::Plane(Plane::new(Vec3::new(0.0, -1.0, 0.0), Vec3::Y).unwrap()), floor);
    w.add_object(Geometry::Sphere(Sphere::new(Vec3::ZERO, 1.0).unwrap()), glass);
    w.add_object(Geometry::Sphere(Sphere::new(Vec3::ZERO, 0.5).unwrap()), water);
    w.add_object(Geometry::mesh(icosphere(Vec3::new(2.0, 0.0, -1.0), 0.8, 2), AccelKind::Bvh), mirror);
    w.add_light(Light::point(Vec3::new(2.0, 4.0, 2.0), Vec3::splat(20.0)).unwrap());
    w.add_light(
        Light::spot(Vec3::new(-2.0, 4.0, 2.0), Vec3::new(1.0, -2.0, -1.0), Vec3::splat(20.0), 40.0, 30.0).unwrap(),
    );
    w.add_light(Light::directional(Vec3::new(-1.0, -1.0, -1.0), Vec3::splat(0.5)).unwrap());
    w.add_light(Light::sphere(Vec3::new(0.0, 4.0, 0.0), 0.5, Vec3::splat(5.0)).unwrap());
    w.add_light(Light::parallelogram(Vec3::new(-1.0, 3.0, -1.0), Vec3::Z, Vec3::X, Vec3::splat(2.0), false).unwrap());
    w.settings.spp = 4;
    w.settings.area = AreaSampling::Stratified { n: 3 };
    w.accelerate(AccelKind::Auto);
    let whitted = Whitted::new(&w);
    let mut stats = RayStats::default();
    let mut sum = Vec3::ZERO;
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTING.with(|c| c.set(true));
    for j in 0..cam.ny {
        for i in 0..cam.nx {
            sum += whitted.pixel(&cam, i, j, &mut stats);
        }
    }
    COUNTING.with(|c| c.set(false));
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert_eq!(after - before, 0, "allocations while rendering {} rays", stats.traced());
    assert!(sum.is_finite() && sum.max_element() > 0.0);
    assert!(stats.refraction > 0 && stats.reflection > 0 && stats.shadow_area > 0 && stats.shadow_point > 0);
}
