//! Front-to-back traversal: at an interior node the existing, non-empty children
//! that pass the conservative slab test are sorted by entry t and pushed far first,
//! so the nearest is taken next; a popped node whose entry lies beyond the best hit
//! so far is skipped.

use super::{MAX_DEPTH, Octree, child_box, child_exists, split};
use crate::accel::mailbox::Mailbox;
use crate::accel::{Primitives, counters};
use crate::{Aabb, Hit, Ray, SlabRay};

/// Each level pops one node and pushes at most 8.
const STACK: usize = 7 * MAX_DEPTH + 8;

pub(super) fn intersect<P: Primitives + ?Sized>(tree: &Octree, prims: &P, ray: &Ray) -> Option<Hit> {
    let prepared = prims.prepare(ray)?;
    let mut t_max = ray.t_max;
    let mut best: Option<Hit> = None;
    for &i in &tree.unbounded {
        counters::prim_test();
        if let Some(h) = prims.prim_intersect(i as usize, &prepared, t_max) {
            t_max = h.t;
            best = Some(h);
        }
    }
    let mut mailbox = Mailbox::new();
    walk(tree, ray, t_max, |_, _, _, refs| {
        for &r in refs {
            if mailbox.seen(r) {
                continue;
            }
            counters::prim_test();
            if let Some(h) = prims.prim_intersect(r as usize, &prepared, t_max) {
                t_max = h.t;
                best = Some(h);
            }
        }
        Some(t_max)
    });
    best.map(|h| prims.finish(ray, h))
}

pub(super) fn occluded<P: Primitives + ?Sized>(tree: &Octree, prims: &P, ray: &Ray) -> bool {
    let Some(prepared) = prims.prepare(ray) else { return false };
    let t_max = ray.t_max;
    if tree.unbounded.iter().any(|&i| {
        counters::prim_test();
        prims.prim_occluded(i as usize, &prepared, t_max)
    }) {
        return true;
    }
    let mut hit = false;
    let mut mailbox = Mailbox::new();
    walk(tree, ray, t_max, |_, _, _, refs| {
        for &r in refs {
            if mailbox.seen(r) {
                continue;
            }
            counters::prim_test();
            if prims.prim_occluded(r as usize, &prepared, t_max) {
                hit = true;
                return None;
            }
        }
        Some(t_max)
    });
    hit
}

/// Visits the non-empty leaves of a valid `ray` front to back, calling
/// `visit(box, t_enter, t_exit, refs)`, which returns the current t_max (it may
/// shrink) or `None` to stop.
pub(super) fn walk(
    tree: &Octree,
    ray: &Ray,
    mut t_max: f32,
    mut visit: impl FnMut(Aabb, f32, f32, &[u32]) -> Option<f32>,
) {
    let nodes = &tree.nodes;
    if nodes.is_empty() {
        return;
    }
    let slab = SlabRay::new(ray);
    let Some((t0, t1)) = slab.intersect(&tree.bounds, ray.t_min, t_max) else { return };
    // (node, entry t, exit t, box)
    let mut stack = [(0u32, 0.0f32, 0.0f32, Aabb::EMPTY); STACK];
    stack[0] = (0, t0, t1, tree.bounds);
    let mut sp = 1;
    while sp > 0 {
        sp -= 1;
        let (i, t_enter, t_exit, b) = stack[sp];
        if t_enter > t_max {
            continue;
        }
        counters::node_visit();
        let n = nodes[i as usize];
        if !n.is_interior() {
            let Some(t) = visit(b, t_enter, t_exit.min(t_max), tree.leaf_refs(n)) else { return };
            t_max = t;
            continue;
        }
        let (mid, can) = split(&b);
        // Up to 8 children, kept sorted by decreasing entry (insertion sort).
        let mut kids = [(0u32, 0.0f32, 0.0f32, Aabb::EMPTY); 8];
        let mut nk = 0;
        for k in 0..8 {
            let c = n.first + k as u32;
            let cn = nodes[c as usize];
            if !child_exists(can, k) || (!cn.is_interior() && cn.count == 0) {
                continue;
            }
            let cb = child_box(&b, mid, can, k);
            if let Some((e, x)) = slab.intersect(&cb, ray.t_min, t_max) {
                let mut j = nk;
                while j > 0 && kids[j - 1].1 < e {
                    kids[j] = kids[j - 1];
                    j -= 1;
                }
                kids[j] = (c, e, x, cb);
                nk += 1;
            }
        }
        stack[sp..sp + nk].copy_from_slice(&kids[..nk]);
        sp += nk;
    }
}
