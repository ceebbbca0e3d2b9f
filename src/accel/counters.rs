//! Per-thread traversal counters: node visits and primitive tests.
//!
//! Compiled in only with the `counters` feature; without it every function here is
//! an empty `#[inline(always)]` body and the traversal loops pay nothing.

/// Counts since the last [`reset`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Interior nodes, leaves or grid cells visited.
    pub node_visits: u64,
    /// Primitive intersection tests.
    pub prim_tests: u64,
}

#[cfg(feature = "counters")]
std::thread_local! {
    static COUNTS: core::cell::Cell<Counts> = const { core::cell::Cell::new(Counts { node_visits: 0, prim_tests: 0 }) };
}

/// Whether counting is compiled in.
pub const ENABLED: bool = cfg!(feature = "counters");

/// Counts one node (or cell) visit.
#[inline(always)]
pub fn node_visit() {
    #[cfg(feature = "counters")]
    COUNTS.with(|c| {
        let mut v = c.get();
        v.node_visits += 1;
        c.set(v)
    });
}

/// Counts one primitive test.
#[inline(always)]
pub fn prim_test() {
    #[cfg(feature = "counters")]
    COUNTS.with(|c| {
        let mut v = c.get();
        v.prim_tests += 1;
        c.set(v)
    });
}

/// Counts `n` primitive tests (a SIMD block's triangles).
#[inline(always)]
pub fn prim_tests(n: u32) {
    let _ = n;
    #[cfg(feature = "counters")]
    COUNTS.with(|c| {
        let mut v = c.get();
        v.prim_tests += u64::from(n);
        c.set(v)
    });
}

/// This thread's counts (zero without the feature).
pub fn get() -> Counts {
    #[cfg(feature = "counters")]
    {
        COUNTS.with(|c| c.get())
    }
    #[cfg(not(feature = "counters"))]
    {
        Counts::default()
    }
}

/// Zeroes this thread's counts.
pub fn reset() {
    #[cfg(feature = "counters")]
    COUNTS.with(|c| c.set(Counts::default()));
}
