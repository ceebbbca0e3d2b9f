//! Work over `0..n` in chunks on rayon's threads (feature `parallel`), the
//! chunks' outputs joined in order: the output of one pass over `0..n`, so a
//! parallel build gives the one-thread build's result.

use alloc::vec::Vec;
use core::ops::Range;

/// Whether work of `n` items is worth rayon's threads: at least `min` of them,
/// and more than one thread. The size is asked first: asking rayon starts its
/// global pool.
#[cfg(feature = "parallel")]
pub(crate) fn worth_threads(n: usize, min: usize) -> bool {
    n >= min && rayon::current_num_threads() > 1
}

/// `fill(range, out)` appends the output of the items `range` to `out`; this is
/// the output of `fill(0..n, out)`, formed in chunks of `chunk` items on
/// rayon's threads where [`worth_threads`]`(n, 2 * chunk)` (else in one pass).
pub(crate) fn gather<T: Send>(
    n: usize,
    chunk: usize,
    fill: impl Fn(Range<usize>, &mut Vec<T>) + Sync,
    out: &mut Vec<T>,
) {
    #[cfg(feature = "parallel")]
    if worth_threads(n, 2 * chunk) {
        use rayon::prelude::*;
        let parts: Vec<Vec<T>> = (0..n.div_ceil(chunk))
            .into_par_iter()
            .map(|c| {
                let mut part = Vec::new();
                fill(c * chunk..((c + 1) * chunk).min(n), &mut part);
                part
            })
            .collect();
        out.reserve(parts.iter().map(Vec::len).sum());
        for mut part in parts {
            out.append(&mut part);
        }
        return;
    }
    #[cfg(not(feature = "parallel"))]
    let _ = chunk;
    fill(0..n, out);
}
