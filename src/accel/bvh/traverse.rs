//! Single-ray traversal: children tested at their parent, the nearer entered first,
//! the farther pushed on a fixed stack; the interval shrinks with every hit so
//! boxes beyond the best hit are culled.

use super::{Bvh, MAX_DEPTH};
use crate::accel::{Primitives, counters};
use crate::{Hit, Ray, SlabRay};

pub(super) fn intersect<P: Primitives + ?Sized>(bvh: &Bvh, prims: &P, ray: &Ray) -> Option<Hit> {
    let prepared = prims.prepare(ray)?;
    let mut t_max = ray.t_max;
    let mut best: Option<Hit> = None;
    for &i in &bvh.unbounded {
        counters::prim_test();
        if let Some(h) = prims.prim_intersect(i as usize, &prepared, t_max) {
            t_max = h.t;
            best = Some(h);
        }
    }
    let nodes = &bvh.nodes;
    if nodes.is_empty() {
        return best.map(|h| prims.finish(ray, h));
    }
    let slab = SlabRay::new(ray);
    if slab.intersect(&nodes[0].aabb(), ray.t_min, t_max).is_none() {
        return best.map(|h| prims.finish(ray, h));
    }
    let mut stack = [0u32; MAX_DEPTH];
    let mut sp = 0;
    let mut node = 0usize;
    loop {
        counters::node_visit();
        let n = &nodes[node];
        if n.count > 0 {
            for &r in &bvh.refs[n.offset as usize..(n.offset + n.count) as usize] {
                counters::prim_test();
                if let Some(h) = prims.prim_intersect(r as usize, &prepared, t_max) {
                    t_max = h.t;
                    best = Some(h);
                }
            }
        } else {
            let (l, r) = (node + 1, n.offset as usize);
            let hl = slab.intersect(&nodes[l].aabb(), ray.t_min, t_max);
            let hr = slab.intersect(&nodes[r].aabb(), ray.t_min, t_max);
            match (hl, hr) {
                (Some((tl, _)), Some((tr, _))) => {
                    let (near, far) = if tl <= tr { (l, r) } else { (r, l) };
                    stack[sp] = far as u32;
                    sp += 1;
                    node = near;
                    continue;
                }
                (Some(_), None) => {
                    node = l;
                    continue;
                }
                (None, Some(_)) => {
                    node = r;
                    continue;
                }
                (None, None) => {}
            }
        }
        // Pop the next subtree still worth entering (its box may now lie beyond t_max).
        loop {
            if sp == 0 {
                return best.map(|h| prims.finish(ray, h));
            }
            sp -= 1;
            let cand = stack[sp] as usize;
            if slab.intersect(&nodes[cand].aabb(), ray.t_min, t_max).is_some() {
                node = cand;
                break;
            }
        }
    }
}

pub(super) fn occluded<P: Primitives + ?Sized>(bvh: &Bvh, prims: &P, ray: &Ray) -> bool {
    let Some(prepared) = prims.prepare(ray) else { return false };
    let t_max = ray.t_max;
    if bvh.unbounded.iter().any(|&i| prims.prim_occluded(i as usize, &prepared, t_max)) {
        return true;
    }
    let nodes = &bvh.nodes;
    let slab = SlabRay::new(ray);
    if nodes.is_empty() || slab.intersect(&nodes[0].aabb(), ray.t_min, t_max).is_none() {
        return false;
    }
    let mut stack = [0u32; MAX_DEPTH];
    let mut sp = 0;
    let mut node = 0usize;
    loop {
        counters::node_visit();
        let n = &nodes[node];
        if n.count > 0 {
            for &r in &bvh.refs[n.offset as usize..(n.offset + n.count) as usize] {
                counters::prim_test();
                if prims.prim_occluded(r as usize, &prepared, t_max) {
                    return true;
                }
            }
        } else {
            // Any order will do for any-hit: no sort, left first.
            let (l, r) = (node + 1, n.offset as usize);
            let hl = slab.intersect(&nodes[l].aabb(), ray.t_min, t_max).is_some();
            let hr = slab.intersect(&nodes[r].aabb(), ray.t_min, t_max).is_some();
            if hl {
                if hr {
                    stack[sp] = r as u32;
                    sp += 1;
                }
                node = l;
                continue;
            }
            if hr {
                node = r;
                continue;
            }
        }
        if sp == 0 {
            return false;
        }
        sp -= 1;
        node = stack[sp] as usize;
    }
}
