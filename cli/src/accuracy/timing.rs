//! ns per call: the median over many short timed chunks, single thread, inputs
//! and results through `black_box` so that nothing is hoisted or elided.
//!
//! Why chunks: on a shared machine a timed loop is preempted now and then; a
//! pass over 20 000 cases (~1 ms) is often hit, a chunk of [`CHUNK`] calls
//! (a few µs) rarely, so the median over chunks is the undisturbed cost. Each
//! of the `passes` goes over every input once, in chunks; the clock's own cost
//! (~25 ns per reading) is < 2% of a chunk.

use std::hint::black_box;
use std::time::Instant;

/// Calls per timed chunk.
pub const CHUNK: usize = 256;

/// Median ns per call of `f` over `passes` timed passes of `inputs` in chunks
/// of [`CHUNK`] (after one untimed warm-up pass). Each call's input and result
/// go through `black_box`.
pub fn median_ns<T, R>(inputs: &[T], passes: usize, mut f: impl FnMut(&T) -> R) -> f64 {
    if inputs.is_empty() {
        return f64::NAN;
    }
    for x in inputs {
        black_box(f(black_box(x)));
    }
    let mut per_call = Vec::with_capacity(passes.max(1) * inputs.len().div_ceil(CHUNK));
    for _ in 0..passes.max(1) {
        for chunk in inputs.chunks(CHUNK) {
            let start = Instant::now();
            for x in chunk {
                black_box(f(black_box(x)));
            }
            per_call.push(start.elapsed().as_nanos() as f64 / chunk.len() as f64);
        }
    }
    per_call.sort_by(f64::total_cmp);
    per_call[per_call.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_something_and_nothing_for_no_input() {
        // No speed assertion (performance lives in benchmarks): only that a
        // measurement is a finite positive number of ns.
        let xs: Vec<f64> = (1..2000).map(f64::from).collect();
        let ns = median_ns(&xs, 3, |&x| (0..40).fold(x, |a, _| a.sqrt() + 1.0));
        assert!(ns.is_finite() && ns > 0.0, "{ns}");
        assert!(median_ns::<f64, f64>(&[], 3, |&x| x).is_nan());
    }
}
