//! The population scheduler. It knows nothing of chemistry: an [`Agent`] lives until its life ends
//! and may leave daughters, which become new tasks. Tasks run on a rayon pool with work stealing;
//! which daughters are followed depends only on their ids and generations (and the parent's choice in
//! lineage mode), never on timing, and results are sorted by id, so the outcome is the same for any
//! number of threads.

pub mod identity;
pub mod share;
pub mod splitmix;

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;

use crate::error::Error;
use crate::population::splitmix::unit_hash;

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
    /// cells: a daughter of generation g is kept with p(g) / p(g − 1), p(g) = max_cells /
    /// (founders · 2^g) capped at 1, by a hash of (seed, id), the two sisters' draws coupled (see
    /// [`Policy::follow`]).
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
                // p(g): the share of generation g's 2^g · founders cells that max_cells allows. Only
                // daughters of kept parents are asked, so each is kept with ρ = p(g) / p(g − 1), in
                // [1/2, 1] for g ≥ 1. The sisters' draws are coupled: the preferred one is always
                // kept, the other with 2ρ − 1. Past the cap (ρ = 1/2) every division then passes on
                // exactly one followed daughter, and the count holds instead of drifting as a
                // critical branching process would. (ρ is 1/2 exactly once p(g − 1) < 1, written so
                // that no generation, however deep, divides 0 by 0.)
                let share = |g: u32| (max_cells as f64 / (founders as f64 * 2f64.powi(g as i32))).min(1.0);
                let keep = match generation {
                    0 => share(0),
                    _ if side == preferred => 1.0,
                    g if share(g - 1) < 1.0 => 0.0,
                    g => 2.0 * share(g) - 1.0,
                };
                if unit_hash(seed, id) < keep {
                    Ok(())
                } else {
                    Err(Retired::SampledOut)
                }
            }
        }
    }
}

/// Live counts, for progress display, and the request to stop.
#[derive(Debug, Default)]
pub struct Progress {
    pub started: AtomicU64,
    pub finished: AtomicU64,
    pub divisions: AtomicU64,
    /// The latest model time any agent has reached, ms.
    pub frontier_ms: AtomicU64,
    /// Set to ask every agent to stop at its next chance (an interrupt); no new agent starts.
    pub stop: AtomicBool,
}

impl Progress {
    /// Records that an agent has reached model time `t_s`.
    pub fn reached(&self, t_s: f64) {
        self.frontier_ms.fetch_max((t_s * 1e3) as u64, Ordering::Relaxed);
    }

    pub fn stopping(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

/// Where finished lives go, one unit at a time: the life of an agent that ended, the records of its
/// daughters that are not followed, and the followed daughters, before they start.
pub trait Sink<A: Agent>: Sync {
    fn finished(&self, id: u64, life: A::Life, retired: Vec<(u64, A::Life)>, followed: &[A]) -> Result<(), Error>;
}

/// Runs `agents` and every followed descendant on `threads` threads, handing each finished life to
/// `sink`. Returns the first error (by agent id) if any agent or the sink failed.
pub fn schedule<A: Agent>(
    agents: Vec<A>,
    policy: Policy,
    threads: usize,
    progress: &Progress,
    sink: &dyn Sink<A>,
) -> Result<(), Error> {
    let errors = Mutex::new(Vec::new());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| Error::Internal { what: "cannot start the thread pool".into(), source: e.into() })?;
    let ctx = Context { policy: &policy, errors: &errors, progress, sink };
    pool.scope(|s| {
        for a in agents {
            spawn(s, a, ctx);
        }
    });
    let mut errors = errors.into_inner().expect("no worker panicked");
    errors.sort_by_key(|(id, _)| *id);
    errors.into_iter().next().map_or(Ok(()), |(_, e)| Err(e))
}

struct Context<'s, A: Agent> {
    policy: &'s Policy,
    errors: &'s Mutex<Vec<(u64, Error)>>,
    progress: &'s Progress,
    sink: &'s dyn Sink<A>,
}

impl<A: Agent> Clone for Context<'_, A> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<A: Agent> Copy for Context<'_, A> {}

fn spawn<'s, A: Agent + 's>(s: &rayon::Scope<'s>, agent: A, ctx: Context<'s, A>) {
    if ctx.progress.stopping() {
        return;
    }
    ctx.progress.started.fetch_add(1, Ordering::Relaxed);
    s.spawn(move |s| {
        let id = agent.id();
        let result = agent.live(ctx.progress).and_then(|(life, offspring)| {
            let (mut retired, mut followed) = (Vec::new(), Vec::new());
            if let Some(off) = offspring {
                ctx.progress.divisions.fetch_add(1, Ordering::Relaxed);
                for (side, d) in off.daughters.into_iter().enumerate() {
                    match ctx.policy.follow(d.id(), d.generation(), side, off.preferred) {
                        Ok(()) => followed.push(d),
                        Err(why) => retired.push((d.id(), d.retire(why))),
                    }
                }
            }
            ctx.sink.finished(id, life, retired, &followed)?;
            Ok(followed)
        });
        match result {
            Ok(followed) => followed.into_iter().for_each(|d| spawn(s, d, ctx)),
            Err(e) => ctx.errors.lock().expect("lock").push((id, e)),
        }
        ctx.progress.finished.fetch_add(1, Ordering::Relaxed);
    });
}
