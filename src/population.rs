//! The population scheduler. It knows nothing of chemistry: an [`Agent`] lives until its life ends
//! and may leave daughters, which become new tasks. Tasks run on a rayon pool with work stealing;
//! which daughters are followed depends only on their ids and generations (and the parent's choice in
//! lineage mode), never on timing, and results are sorted by id, so the outcome is the same for any
//! number of threads.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use crate::error::Error;

/// Daughters left by an agent, and the one a lineage follows.
pub struct Offspring<A> {
    pub daughters: Vec<A>,
    pub preferred: usize,
}

/// Why a daughter is not simulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Retired {
    /// Beyond `max_generations`, or the sister of a followed lineage.
    Unfollowed,
    /// Left out by the capped mode's reproducible thinning.
    SampledOut,
}

/// Something the scheduler can run.
pub trait Agent: Send + Sized {
    type Life: Send;
    fn id(&self) -> u64;
    fn generation(&self) -> u32;
    /// Runs the agent to the end of its life, reporting the model time it reaches.
    fn live(self, progress: &Progress) -> Result<(Self::Life, Option<Offspring<Self>>), Error>;
    /// The record of a daughter that is not simulated.
    fn retire(self, why: Retired) -> Self::Life;
}

/// Which daughters are followed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Policy {
    /// Every daughter up to `max_generation`.
    Tree { max_generation: u32 },
    /// The preferred daughter only.
    Lineage { max_generation: u32 },
    /// Every daughter up to `max_generation`, thinned so that each generation holds about `max_cells`
    /// cells: a daughter of generation g is kept when a hash of (seed, id) falls below
    /// max_cells / (founders · 2^g).
    Capped { max_generation: u32, max_cells: u64, founders: u64, seed: u64 },
}

impl Policy {
    fn follow(&self, id: u64, generation: u32, side: usize, preferred: usize) -> Result<(), Retired> {
        let within = |max: u32| if generation <= max { Ok(()) } else { Err(Retired::Unfollowed) };
        match *self {
            Policy::Tree { max_generation } => within(max_generation),
            Policy::Lineage { max_generation } => {
                within(max_generation).and(if side == preferred { Ok(()) } else { Err(Retired::Unfollowed) })
            }
            Policy::Capped { max_generation, max_cells, founders, seed } => {
                within(max_generation)?;
                let expected = founders as f64 * 2f64.powi(generation as i32);
                let p = (max_cells as f64 / expected).min(1.0);
                if unit_hash(seed, id) < p {
                    Ok(())
                } else {
                    Err(Retired::SampledOut)
                }
            }
        }
    }
}

/// A uniform number in [0, 1) from (seed, id), by SplitMix64 finalisation.
fn unit_hash(seed: u64, id: u64) -> f64 {
    let mut z = seed ^ id.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// Live counts, for progress display.
#[derive(Debug, Default)]
pub struct Progress {
    pub started: AtomicU64,
    pub finished: AtomicU64,
    pub divisions: AtomicU64,
    /// The latest model time any agent has reached, ms.
    pub frontier_ms: AtomicU64,
}

impl Progress {
    /// Records that an agent has reached model time `t_s`.
    pub fn reached(&self, t_s: f64) {
        self.frontier_ms.fetch_max((t_s * 1e3) as u64, Ordering::Relaxed);
    }
}

/// Runs `founders` and every followed descendant on `threads` threads. Returns the lives sorted by
/// id; the first error (by id) if any agent failed.
pub fn schedule<A: Agent>(
    founders: Vec<A>,
    policy: Policy,
    threads: usize,
    progress: &Progress,
) -> Result<Vec<(u64, A::Life)>, Error> {
    let lives = Mutex::new(Vec::new());
    let errors = Mutex::new(Vec::new());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| Error::Numerical(format!("cannot start the thread pool: {e}")))?;
    pool.scope(|s| {
        for f in founders {
            spawn(s, f, &policy, &lives, &errors, progress);
        }
    });
    let mut errors = errors.into_inner().expect("no worker panicked");
    errors.sort_by_key(|(id, _)| *id);
    if let Some((_, e)) = errors.into_iter().next() {
        return Err(e);
    }
    let mut lives = lives.into_inner().expect("no worker panicked");
    lives.sort_by_key(|(id, _)| *id);
    Ok(lives)
}

fn spawn<'s, A: Agent + 's>(
    s: &rayon::Scope<'s>,
    agent: A,
    policy: &'s Policy,
    lives: &'s Mutex<Vec<(u64, A::Life)>>,
    errors: &'s Mutex<Vec<(u64, Error)>>,
    progress: &'s Progress,
) {
    progress.started.fetch_add(1, Ordering::Relaxed);
    s.spawn(move |s| {
        let id = agent.id();
        match agent.live(progress) {
            Ok((life, offspring)) => {
                lives.lock().expect("lock").push((id, life));
                if let Some(off) = offspring {
                    progress.divisions.fetch_add(1, Ordering::Relaxed);
                    for (side, d) in off.daughters.into_iter().enumerate() {
                        match policy.follow(d.id(), d.generation(), side, off.preferred) {
                            Ok(()) => spawn(s, d, policy, lives, errors, progress),
                            Err(why) => {
                                let did = d.id();
                                lives.lock().expect("lock").push((did, d.retire(why)));
                            }
                        }
                    }
                }
            }
            Err(e) => errors.lock().expect("lock").push((id, e)),
        }
        progress.finished.fetch_add(1, Ordering::Relaxed);
    });
}
