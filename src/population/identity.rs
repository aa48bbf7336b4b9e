//! Deterministic cell ids, derived from the lineage alone (never from a shared counter), with no
//! limit on the generation.
//!
//! Founder number k has id k. A daughter's id is a 63-bit hash of (parent id, side), so that it
//! depends only on the path from the founder. No fixed-width id computed from the path alone can be
//! unique over every possible cell (generation g alone has 2^g of them), so the writer checks that
//! recorded ids are distinct ([`crate::record::write::write_outputs`]): the chance of a collision
//! among n recorded cells is about n² / 2^64, 5e-8 for a million. The parent, founder and
//! generation travel with the id in [`Identity`], and every output table carries them.

use serde::{Deserialize, Serialize};

use crate::population::splitmix::finalize;

/// Ids are kept below 2^63, so that they fit a signed 64-bit integer (pandas, R, Java, SQL).
const ID_MASK: u64 = (1 << 63) - 1;

/// A cell's place in its founder's tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Identity {
    pub id: u64,
    /// None for a founder.
    pub parent: Option<u64>,
    /// The founder's id (its number k).
    pub founder: u64,
    /// 0 for a founder.
    pub generation: u32,
}

impl Identity {
    /// Founder number `k` (0-based).
    pub fn founder(k: u32) -> Identity {
        let id = u64::from(k);
        Identity { id, parent: None, founder: id, generation: 0 }
    }

    /// Daughter `side` (0 or 1). The hash input 2·id + 1 + side is distinct for every (id, side)
    /// with id < 2^63, and the SplitMix64 finalizer is a bijection, so sisters never share an id.
    pub fn daughter(&self, side: u64) -> Identity {
        let id = finalize(self.id.wrapping_mul(2).wrapping_add(1 + side)) & ID_MASK;
        Identity {
            id,
            parent: Some(self.id),
            founder: self.founder,
            generation: self.generation + 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashSet;

    use super::*;

    #[test]
    fn daughters_know_their_parent_founder_and_generation() {
        let f = Identity::founder(3);
        let (a, b) = (f.daughter(0), f.daughter(1));
        let c = a.daughter(1);
        assert_eq!(
            (f.id, f.parent, c.parent, c.founder, c.generation),
            (3, None, Some(a.id), 3, 2)
        );
        assert_ne!(a.id, b.id);
        assert_eq!(a, f.daughter(0), "ids are a function of the path");
    }

    #[test]
    fn ids_stay_distinct_far_past_sixty_four_generations() {
        let mut seen = HashSet::new();
        for k in 0..4 {
            let mut cell = Identity::founder(k);
            for g in 0..5000 {
                let (a, b) = (cell.daughter(0), cell.daughter(1));
                assert!(
                    seen.insert(a.id) && seen.insert(b.id),
                    "founder {k}, generation {g}: id repeated"
                );
                assert!(a.id <= ID_MASK && b.id <= ID_MASK);
                cell = if g % 3 == 0 { b } else { a };
            }
            assert_eq!(cell.generation, 5000);
        }
    }
}
