//! Deterministic cell ids, derived from the lineage alone (never from a shared counter).
//!
//! A cell id is `founder << 41 | h`, with h the heap index of the cell in its founder's binary tree:
//! the founder has h = 0 and the daughters of h are 2h + 1 and 2h + 2. Generations up to 40 fit.

/// Bits of the heap index.
const HEAP_BITS: u32 = 41;
const HEAP_MASK: u64 = (1 << HEAP_BITS) - 1;

/// The deepest generation whose ids fit.
pub const MAX_GENERATION: u32 = HEAP_BITS - 1;

/// Id of founder number `k` (0-based).
pub fn founder_id(k: u32) -> u64 {
    u64::from(k) << HEAP_BITS
}

/// Id of daughter `side` (0 or 1) of `parent`.
pub fn daughter_id(parent: u64, side: u64) -> u64 {
    (parent & !HEAP_MASK) | (2 * (parent & HEAP_MASK) + 1 + side)
}

/// Parent of a non-founder.
pub fn parent_id(id: u64) -> Option<u64> {
    let h = id & HEAP_MASK;
    (h > 0).then(|| (id & !HEAP_MASK) | ((h - 1) / 2))
}

/// The founder a cell descends from.
pub fn founder_of(id: u64) -> u64 {
    id & !HEAP_MASK
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip() {
        let f = founder_id(3);
        let a = daughter_id(f, 0);
        let b = daughter_id(a, 1);
        assert_eq!((parent_id(b), parent_id(a), parent_id(f)), (Some(a), Some(f), None));
        assert_eq!(founder_of(b), f);
        assert_ne!(daughter_id(f, 0), daughter_id(f, 1));
        assert_ne!(daughter_id(founder_id(0), 0), founder_id(1));
    }
}
