//! The lecture's BSP traversal, kept **with its bug** so that tests (and the
//! testkit that must show a wrong accelerator is caught) can demonstrate it.
//!
//! ```text
//! intersect(node, ray):
//!     if node is a leaf: return the closest hit among its objects
//!     near, far = the child on the ray origin's side, the other
//!     hit = intersect(near, ray)
//!     if hit: return hit                                  <- the bug
//!     if the ray crosses the plane (t_min < t_plane < t_max): return intersect(far, ray)
//!     return no hit
//! ```
//!
//! A straddler is referenced in the near child, so the near child can report a
//! hit **beyond** the splitting plane — on the far side — while a primitive of
//! the far child lies between the plane and that hit. The naive search returns
//! the farther hit. The fix (`traverse.rs`) clips the interval per node: the far
//! child is searched unless the best hit lies before it.

use super::{Bsp, BspConfig};
use crate::accel::{Accel, AccelStats, Primitives, counters};
use crate::{Hit, Ray};
use glam::Vec3;

/// A [`Bsp`] queried by the lecture's naive traversal: **wrong** — it may return
/// a farther hit than the closest (see the module source). For tests only; not
/// an [`AccelKind`](crate::accel::AccelKind). `occluded` is the naive search's
/// `is_some()`.
#[derive(Clone, Debug)]
pub struct BspNaive(pub Bsp);

impl<P: Primitives + ?Sized> Accel<P> for BspNaive {
    type Config = BspConfig;

    fn build(prims: &P, config: &BspConfig) -> BspNaive {
        BspNaive(<Bsp as Accel<P>>::build(prims, config))
    }

    fn intersect(&self, prims: &P, ray: &Ray) -> Option<Hit> {
        intersect(&self.0, prims, ray)
    }

    fn occluded(&self, prims: &P, ray: &Ray) -> bool {
        intersect(&self.0, prims, ray).is_some()
    }

    fn stats(&self) -> AccelStats {
        AccelStats { name: "bsp-naive", ..<Bsp as Accel<P>>::stats(&self.0) }
    }
}

pub(super) fn intersect<P: Primitives + ?Sized>(bsp: &Bsp, prims: &P, ray: &Ray) -> Option<Hit> {
    let prepared = prims.prepare(ray)?;
    let mut best: Option<Hit> = None;
    let mut t_max = ray.t_max;
    for &i in &bsp.unbounded {
        if let Some(h) = prims.prim_intersect(i as usize, &prepared, t_max) {
            t_max = h.t;
            best = Some(h);
        }
    }
    if !bsp.nodes.is_empty()
        && let Some(h) = node(bsp, prims, &prepared, ray, 0)
        && h.t < t_max
    {
        best = Some(h);
    }
    best.map(|h| prims.finish(ray, h))
}

fn node<P: Primitives + ?Sized>(bsp: &Bsp, prims: &P, prepared: &P::Prepared, ray: &Ray, i: usize) -> Option<Hit> {
    counters::node_visit();
    let n = &bsp.nodes[i];
    if n.is_leaf() {
        let mut best: Option<Hit> = None;
        let mut t_max = ray.t_max;
        for &r in &bsp.refs[n.offset as usize..(n.offset + n.count) as usize] {
            counters::prim_test();
            if let Some(h) = prims.prim_intersect(r as usize, prepared, t_max) {
                t_max = h.t;
                best = Some(h);
            }
        }
        return best;
    }
    let normal = Vec3::from(n.n);
    let s_o = normal.dot(ray.origin) - n.d;
    let den = normal.dot(ray.dir);
    let (neg, pos) = (i + 1, n.offset as usize);
    let (near, far) = if s_o > 0.0 || (s_o == 0.0 && den > 0.0) { (pos, neg) } else { (neg, pos) };
    if let Some(h) = node(bsp, prims, prepared, ray, near) {
        return Some(h); // the lecture's bug: h may lie beyond the plane
    }
    let t_plane = -s_o / den;
    if den != 0.0 && t_plane > ray.t_min && t_plane < ray.t_max {
        return node(bsp, prims, prepared, ray, far);
    }
    None
}
