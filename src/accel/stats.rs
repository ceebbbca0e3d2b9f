//! What an accelerator reports about itself.

/// Size and shape of a built accelerator.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AccelStats {
    /// Short name (`"bvh"`, `"kdtree"`, ...).
    pub name: &'static str,
    /// All nodes (or cells), interior and leaves.
    pub nodes: usize,
    /// Leaves (non-empty cells for the grid).
    pub leaves: usize,
    /// Depth of the deepest leaf (root = 0).
    pub depth: usize,
    /// Primitive references stored in leaves (≥ primitives when split or
    /// straddling primitives are duplicated).
    pub references: usize,
    /// Primitives the structure was built over.
    pub primitives: usize,
    /// Largest leaf.
    pub max_leaf: usize,
    /// Heap bytes of the structure (nodes, reference lists), not the primitives.
    pub bytes: usize,
    /// Build time in seconds (measured with `std`; 0 without).
    pub build_seconds: f64,
}

impl AccelStats {
    /// References per primitive (1 for a BVH; more for structures that duplicate).
    pub fn refs_per_prim(&self) -> f64 {
        if self.primitives == 0 { 0.0 } else { self.references as f64 / self.primitives as f64 }
    }

    /// Mean references per non-empty leaf.
    pub fn mean_leaf(&self) -> f64 {
        if self.leaves == 0 { 0.0 } else { self.references as f64 / self.leaves as f64 }
    }
}

/// Times `f` when `std` is available (0 s otherwise).
pub(crate) fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    #[cfg(feature = "std")]
    {
        let start = std::time::Instant::now();
        let out = f();
        (out, start.elapsed().as_secs_f64())
    }
    #[cfg(not(feature = "std"))]
    {
        (f(), 0.0)
    }
}
