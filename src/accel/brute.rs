//! Brute force: every primitive against every ray. The reference every other
//! structure is tested against, and the fastest choice for a handful of primitives.

use super::{Accel, AccelStats, Primitives, counters};
use crate::{Hit, Ray};
use alloc::vec::Vec;

/// No structure at all, only the list of primitives that can be hit.
#[derive(Clone, Debug, Default)]
pub struct BruteForce {
    live: Vec<u32>,
    stats: AccelStats,
}

impl<P: Primitives + ?Sized> Accel<P> for BruteForce {
    type Config = ();

    fn build(prims: &P, _: &()) -> Self {
        let (live, secs) = super::stats::timed(|| {
            (0..prims.len()).filter(|&i| !prims.prim_bounds(i).is_empty()).map(|i| i as u32).collect::<Vec<u32>>()
        });
        let stats = AccelStats {
            name: "brute",
            nodes: 1,
            leaves: 1,
            depth: 0,
            references: live.len(),
            primitives: prims.len(),
            max_leaf: live.len(),
            bytes: live.capacity() * 4,
            build_seconds: secs,
        };
        BruteForce { live, stats }
    }

    fn intersect(&self, prims: &P, ray: &Ray) -> Option<Hit> {
        let prepared = prims.prepare(ray)?;
        let mut t_max = ray.t_max;
        let mut best = None;
        for &i in &self.live {
            counters::prim_test();
            if let Some(h) = prims.prim_intersect(i as usize, &prepared, t_max) {
                t_max = h.t;
                best = Some(h);
            }
        }
        best.map(|h| prims.finish(ray, h))
    }

    fn occluded(&self, prims: &P, ray: &Ray) -> bool {
        let Some(prepared) = prims.prepare(ray) else { return false };
        self.live.iter().any(|&i| {
            counters::prim_test();
            prims.prim_occluded(i as usize, &prepared, ray.t_max)
        })
    }

    fn stats(&self) -> AccelStats {
        self.stats
    }
}
