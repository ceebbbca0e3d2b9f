//! Run-time choice of accelerator: the `--accel` of the CLI, and `auto`.

use super::{
    Accel, AccelStats, BruteForce, Bsp, BspConfig, Bvh, BvhConfig, Grid, GridConfig, KdTree, KdTreeConfig, Octree,
    OctreeConfig, Primitives, WideBvh,
};
use crate::{Hit, Ray};

/// Which accelerator to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum AccelKind {
    /// Every primitive for every ray.
    Brute,
    /// The BSP tree with arbitrary planes (the lecture's, traversal fixed).
    Bsp,
    /// The best BVH for the set: the 8-wide [`WideBvh`] for triangle meshes, the
    /// binary [`Bvh`] for everything else.
    Bvh,
    /// The 4-wide [`WideBvh`] for triangle meshes (the binary [`Bvh`] for
    /// everything else), for comparisons.
    Bvh4,
    /// The binary SAH BVH, whatever the primitives (for comparisons).
    Bvh2,
    /// The uniform grid.
    Grid,
    /// The SAH k-d tree (Wald & Havran 2006).
    KdTree,
    /// The octree.
    Octree,
    /// Brute force below [`AUTO_BRUTE_MAX`] primitives, else the best measured
    /// structure (the BVH: see `docs/accel.md` for the measurements).
    #[default]
    Auto,
}

/// Up to this many primitives, brute force beats building anything: measured ahead
/// of the BVH up to 2 primitives when nearly every ray hits, behind from 3 either way
/// (`docs/accel.md`, `examples/auto_crossover.rs`).
pub const AUTO_BRUTE_MAX: usize = 2;

impl AccelKind {
    /// Every concrete kind, in the order the CLI lists them.
    pub const ALL: [AccelKind; 8] = [
        AccelKind::Brute,
        AccelKind::Bvh,
        AccelKind::Bvh4,
        AccelKind::Bvh2,
        AccelKind::Grid,
        AccelKind::KdTree,
        AccelKind::Octree,
        AccelKind::Bsp,
    ];

    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            AccelKind::Brute => "brute",
            AccelKind::Bsp => "bsp",
            AccelKind::Bvh => "bvh",
            AccelKind::Bvh4 => "bvh4",
            AccelKind::Bvh2 => "bvh2",
            AccelKind::Grid => "grid",
            AccelKind::KdTree => "kdtree",
            AccelKind::Octree => "octree",
            AccelKind::Auto => "auto",
        }
    }

    /// Parses a CLI name.
    pub fn from_name(name: &str) -> Option<AccelKind> {
        [AccelKind::Auto].into_iter().chain(AccelKind::ALL).find(|k| k.name() == name)
    }

    /// The concrete kind `Auto` stands for with `n` primitives.
    pub fn resolve(self, n: usize) -> AccelKind {
        match self {
            AccelKind::Auto if n <= AUTO_BRUTE_MAX => AccelKind::Brute,
            AccelKind::Auto => AccelKind::Bvh,
            k => k,
        }
    }
}

/// One of the accelerators, chosen at run time.
#[derive(Clone, Debug)]
pub enum AnyAccel {
    /// Brute force.
    Brute(BruteForce),
    /// The BSP tree.
    Bsp(Bsp),
    /// The binary BVH.
    Bvh(Bvh),
    /// The wide (4 or 8) triangle BVH.
    WideBvh(WideBvh),
    /// Uniform grid.
    Grid(Grid),
    /// The k-d tree.
    KdTree(KdTree),
    /// Octree.
    Octree(Octree),
}

macro_rules! dispatch {
    ($self:ident, $a:ident => $e:expr) => {
        match $self {
            AnyAccel::Brute($a) => $e,
            AnyAccel::Bsp($a) => $e,
            AnyAccel::Bvh($a) => $e,
            AnyAccel::WideBvh($a) => $e,
            AnyAccel::Grid($a) => $e,
            AnyAccel::KdTree($a) => $e,
            AnyAccel::Octree($a) => $e,
        }
    };
}

/// The queries of the accelerators other than the wide BVH (the default for
/// meshes) as calls: inlined into the dispatch, their locals gave every query
/// a stack frame of 6 KiB with its probe and six saved registers (~20
/// instructions per ray, measured on bunny rays that miss at the root).
mod out_of_line {
    use super::{Accel, Hit, Primitives, Ray};

    #[inline(never)]
    pub(super) fn intersect<A: Accel<P>, P: Primitives + ?Sized>(a: &A, prims: &P, ray: &Ray) -> Option<Hit> {
        a.intersect(prims, ray)
    }

    #[inline(never)]
    pub(super) fn occluded<A: Accel<P>, P: Primitives + ?Sized>(a: &A, prims: &P, ray: &Ray) -> bool {
        a.occluded(prims, ray)
    }
}

impl<P: Primitives + ?Sized> Accel<P> for AnyAccel {
    type Config = AccelKind;

    fn build(prims: &P, kind: &AccelKind) -> AnyAccel {
        match kind.resolve(prims.len()) {
            AccelKind::Brute => AnyAccel::Brute(BruteForce::build(prims, &())),
            AccelKind::Grid => AnyAccel::Grid(Grid::build(prims, &GridConfig::default())),
            AccelKind::KdTree => AnyAccel::KdTree(KdTree::build(prims, &KdTreeConfig::default())),
            AccelKind::Octree => AnyAccel::Octree(Octree::build(prims, &OctreeConfig::default())),
            AccelKind::Bsp => AnyAccel::Bsp(Bsp::build(prims, &BspConfig::default())),
            AccelKind::Bvh if prims.triangles().is_some() => {
                AnyAccel::WideBvh(WideBvh::build(prims, &BvhConfig::default()))
            }
            AccelKind::Bvh4 if prims.triangles().is_some() => {
                AnyAccel::WideBvh(WideBvh::build(prims, &BvhConfig { width: 4, ..BvhConfig::default() }))
            }
            _ => AnyAccel::Bvh(Bvh::build(prims, &BvhConfig::default())),
        }
    }

    #[inline]
    fn intersect(&self, prims: &P, ray: &Ray) -> Option<Hit> {
        match self {
            AnyAccel::WideBvh(a) => a.intersect(prims, ray),
            _ => dispatch!(self, a => out_of_line::intersect(a, prims, ray)),
        }
    }

    #[inline]
    fn occluded(&self, prims: &P, ray: &Ray) -> bool {
        match self {
            AnyAccel::WideBvh(a) => a.occluded(prims, ray),
            _ => dispatch!(self, a => out_of_line::occluded(a, prims, ray)),
        }
    }

    fn stats(&self) -> AccelStats {
        dispatch!(self, a => <_ as Accel<P>>::stats(a))
    }
}
