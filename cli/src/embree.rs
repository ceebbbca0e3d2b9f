//! Embree 3 as a comparison engine inside `lancer trace` and `lancer bench`
//! (cargo feature `embree`, off by default): a small FFI of our own over the
//! system's `libembree3` (Debian's `libembree-dev`), so both kernels trace the very
//! same rays in one process.
//!
//! The scene is built exactly as `../shared/tools/etrace.c` builds it: one device
//! with `threads=1` (`lancer bench --threads` may ask for more), one triangle
//! geometry, default (medium) build quality, and
//! `RTC_SCENE_FLAG_ROBUST` for the `embree` engine (watertight on edges, the fair
//! comparison with lancer's watertight test) or no flag for `embree-fast`
//! (Möller–Trumbore, not watertight). Queries are `rtcIntersect1` / `rtcOccluded1`,
//! one ray at a time, as etrace does.
//!
//! Layouts follow the 3.13 headers with `RTC_MAX_INSTANCE_LEVEL_COUNT = 1` and
//! `RTC_MIN_WIDTH = 0` (Debian's build; `rtcore_config.h`).

use crate::engine::EmbreeMode;
use lancer::glam::Vec3;
use lancer::{Aabb, Hit, Ray, Shape, TriangleMesh};
use std::ffi::{c_char, c_void};
use std::time::Instant;

#[allow(non_camel_case_types)]
type RTCDevice = *mut c_void;
#[allow(non_camel_case_types)]
type RTCScene = *mut c_void;
#[allow(non_camel_case_types)]
type RTCGeometry = *mut c_void;

const RTC_GEOMETRY_TYPE_TRIANGLE: u32 = 0;
const RTC_BUFFER_TYPE_INDEX: u32 = 0;
const RTC_BUFFER_TYPE_VERTEX: u32 = 1;
const RTC_FORMAT_UINT3: u32 = 0x5003;
const RTC_FORMAT_FLOAT3: u32 = 0x9003;
const RTC_SCENE_FLAG_ROBUST: u32 = 1 << 2;
const RTC_INVALID_GEOMETRY_ID: u32 = u32::MAX;
const RTC_ERROR_NONE: u32 = 0;

/// `struct RTCIntersectContext` (flags, filter, instID[1]).
#[repr(C)]
struct RTCIntersectContext {
    flags: u32,
    filter: *const c_void,
    inst_id: [u32; 1],
}

impl RTCIntersectContext {
    /// `rtcInitIntersectContext` is an inline function of the header: done here.
    fn new() -> RTCIntersectContext {
        RTCIntersectContext { flags: 0, filter: std::ptr::null(), inst_id: [RTC_INVALID_GEOMETRY_ID] }
    }
}

#[repr(C, align(16))]
#[derive(Clone, Copy)]
struct RTCRay {
    org: [f32; 3],
    tnear: f32,
    dir: [f32; 3],
    time: f32,
    tfar: f32,
    mask: u32,
    id: u32,
    flags: u32,
}

#[repr(C, align(16))]
#[derive(Clone, Copy)]
struct RTCHit {
    ng: [f32; 3],
    u: f32,
    v: f32,
    prim_id: u32,
    geom_id: u32,
    inst_id: [u32; 1],
}

#[repr(C)]
struct RTCRayHit {
    ray: RTCRay,
    hit: RTCHit,
}

#[link(name = "embree3")]
unsafe extern "C" {
    fn rtcNewDevice(config: *const c_char) -> RTCDevice;
    fn rtcReleaseDevice(device: RTCDevice);
    fn rtcGetDeviceError(device: RTCDevice) -> u32;
    fn rtcNewScene(device: RTCDevice) -> RTCScene;
    fn rtcSetSceneFlags(scene: RTCScene, flags: u32);
    fn rtcCommitScene(scene: RTCScene);
    fn rtcReleaseScene(scene: RTCScene);
    fn rtcNewGeometry(device: RTCDevice, kind: u32) -> RTCGeometry;
    fn rtcSetNewGeometryBuffer(
        geometry: RTCGeometry,
        kind: u32,
        slot: u32,
        format: u32,
        byte_stride: usize,
        item_count: usize,
    ) -> *mut c_void;
    fn rtcCommitGeometry(geometry: RTCGeometry);
    fn rtcAttachGeometry(scene: RTCScene, geometry: RTCGeometry) -> u32;
    fn rtcReleaseGeometry(geometry: RTCGeometry);
    fn rtcIntersect1(scene: RTCScene, context: *mut RTCIntersectContext, rayhit: *mut RTCRayHit);
    fn rtcOccluded1(scene: RTCScene, context: *mut RTCIntersectContext, ray: *mut RTCRay);
}

/// A triangle mesh in an Embree scene; answers lancer's `Shape` queries.
pub struct EmbreeMesh {
    device: RTCDevice,
    scene: RTCScene,
    mesh: TriangleMesh,
    bounds: Aabb,
    build_seconds: f64,
}

// SAFETY: Embree scenes are safe to query from several threads once committed;
// the handles are only released in Drop.
unsafe impl Send for EmbreeMesh {}
unsafe impl Sync for EmbreeMesh {}

impl EmbreeMesh {
    /// Builds the Embree scene of `mesh` on `threads` build threads (etrace's
    /// is 1), timing device creation excluded, scene creation to commit
    /// included (as etrace times it).
    pub fn build(mesh: TriangleMesh, mode: EmbreeMode, threads: usize) -> Result<EmbreeMesh, String> {
        let positions = mesh.positions();
        let indices = mesh.indices();
        // SAFETY: plain C calls on handles we created; buffers are written within
        // the sizes we asked Embree to allocate.
        unsafe {
            let config = std::ffi::CString::new(format!("threads={}", threads.max(1))).expect("no NUL in a number");
            let device = rtcNewDevice(config.as_ptr());
            if device.is_null() {
                return Err("embree: rtcNewDevice failed".into());
            }
            let start = Instant::now();
            let scene = rtcNewScene(device);
            if mode == EmbreeMode::Robust {
                rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
            }
            // Embree refuses zero-sized buffers: an empty mesh is a scene without geometry.
            if !indices.is_empty() {
                let geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
                let vb = rtcSetNewGeometryBuffer(
                    geometry,
                    RTC_BUFFER_TYPE_VERTEX,
                    0,
                    RTC_FORMAT_FLOAT3,
                    12,
                    positions.len(),
                ) as *mut f32;
                let ib =
                    rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, indices.len())
                        as *mut u32;
                if vb.is_null() || ib.is_null() {
                    rtcReleaseGeometry(geometry);
                    rtcReleaseScene(scene);
                    rtcReleaseDevice(device);
                    return Err("embree: could not allocate the geometry buffers".into());
                }
                for (i, p) in positions.iter().enumerate() {
                    vb.add(3 * i).write(p.x);
                    vb.add(3 * i + 1).write(p.y);
                    vb.add(3 * i + 2).write(p.z);
                }
                for (i, t) in indices.iter().enumerate() {
                    for (k, &v) in t.iter().enumerate() {
                        ib.add(3 * i + k).write(v);
                    }
                }
                rtcCommitGeometry(geometry);
                rtcAttachGeometry(scene, geometry);
                rtcReleaseGeometry(geometry);
            }
            rtcCommitScene(scene);
            let build_seconds = start.elapsed().as_secs_f64();
            let err = rtcGetDeviceError(device);
            if err != RTC_ERROR_NONE {
                rtcReleaseScene(scene);
                rtcReleaseDevice(device);
                return Err(format!("embree: scene build failed (RTCError {err})"));
            }
            let bounds = mesh.bounds();
            Ok(EmbreeMesh { device, scene, mesh, bounds, build_seconds })
        }
    }

    /// Seconds from scene creation to commit.
    pub fn build_seconds(&self) -> f64 {
        self.build_seconds
    }
}

fn rtc_ray(ray: &Ray) -> RTCRay {
    RTCRay {
        org: ray.origin.to_array(),
        tnear: ray.t_min,
        dir: ray.dir.to_array(),
        time: 0.0,
        tfar: ray.t_max,
        mask: u32::MAX,
        id: 0,
        flags: 0,
    }
}

impl Shape for EmbreeMesh {
    fn bounds(&self) -> Aabb {
        self.bounds
    }

    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let mut rh = RTCRayHit {
            ray: rtc_ray(ray),
            hit: RTCHit {
                ng: [0.0; 3],
                u: 0.0,
                v: 0.0,
                prim_id: RTC_INVALID_GEOMETRY_ID,
                geom_id: RTC_INVALID_GEOMETRY_ID,
                inst_id: [RTC_INVALID_GEOMETRY_ID],
            },
        };
        let mut ctx = RTCIntersectContext::new();
        // SAFETY: a committed scene; rh and ctx live for the call.
        unsafe { rtcIntersect1(self.scene, &mut ctx, &mut rh) };
        if rh.hit.geom_id == RTC_INVALID_GEOMETRY_ID {
            return None;
        }
        Some(self.mesh.hit(rh.hit.prim_id, (rh.ray.tfar, rh.hit.u, rh.hit.v), ray.dir))
    }

    fn occluded(&self, ray: &Ray) -> bool {
        let mut r = rtc_ray(ray);
        let mut ctx = RTCIntersectContext::new();
        // SAFETY: a committed scene; r and ctx live for the call.
        unsafe { rtcOccluded1(self.scene, &mut ctx, &mut r) };
        // Embree sets tfar to -inf when the ray is occluded.
        r.tfar == f32::NEG_INFINITY
    }

    fn shading_normal(&self, hit: &Hit) -> Vec3 {
        self.mesh.shading_normal(hit)
    }

    fn primitive_count(&self) -> u32 {
        self.mesh.triangle_count() as u32
    }
}

impl Drop for EmbreeMesh {
    fn drop(&mut self) {
        // SAFETY: handles created in build, released once.
        unsafe {
            rtcReleaseScene(self.scene);
            rtcReleaseDevice(self.device);
        }
    }
}
