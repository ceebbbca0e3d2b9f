//! Mailboxing (Amanatides & Woo 1987; Kirk & Arvo 1991): a structure that lists a
//! primitive in several cells or leaves skips re-testing it along one ray.
//!
//! Exact for closest-hit and any-hit queries: a primitive already tested either
//! missed (it misses again: t_max only shrinks) or hit (it is the best so far, or was
//! beaten by a closer one). A direct-mapped table of a few slots keeps the cost at
//! one compare; a collision only costs a repeated test.

/// Slots (a power of two): the last primitive tested per slot.
const SLOTS: usize = 8;

/// A direct-mapped record of the primitives a ray has already tested.
pub(crate) struct Mailbox([u32; SLOTS]);

impl Mailbox {
    /// An empty mailbox (no primitive number is `u32::MAX`: ids are below it).
    #[inline(always)]
    pub fn new() -> Mailbox {
        Mailbox([u32::MAX; SLOTS])
    }

    /// Whether `p` was tested already; records it if not.
    #[inline(always)]
    pub fn seen(&mut self, p: u32) -> bool {
        let slot = &mut self.0[p as usize & (SLOTS - 1)];
        let seen = *slot == p;
        *slot = p;
        seen
    }
}
