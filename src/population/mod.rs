//! The population scheduler. It knows nothing of chemistry: an [`Agent`] lives until its life ends
//! and may leave daughters, which become new tasks. Tasks run on a rayon pool with work stealing;
//! which daughters are followed depends only on their ids and generations (and the parent's choice
//! in lineage mode), and on how their sisters' lives ended (a capped population's stand-ins), never
//! on timing, and results are sorted by id, so the outcome is the same for any number of threads.

pub mod identity;
pub mod share;
pub mod splitmix;

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;

use crate::error::Error;
use crate::population::splitmix::unit_hash;

/// Daughters left by an agent, the one a lineage follows, and how long the agent lived (model
/// time, s; for progress only).
pub struct Offspring<A> {
    pub daughters: Vec<A>,
    pub preferred: usize,
    pub lived_s: f64,
}

/// How a life ended.
pub enum Outcome<A> {
    Divided(Offspring<A>),
    /// It ended without dividing before the end of the run (a rupture, a quarantine, extinction, a
    /// stall).
    Failed,
    /// It reached the end of the run.
    Survived,
}

/// An agent to run and, when it is the one followed daughter of a capped division, its sampled-out
/// sister, which is run in its place if its life fails and is retired otherwise. A line of a capped
/// population then ends only when both sisters fail, so the population holds its cap.
pub struct Followed<A> {
    pub agent: A,
    pub stand_in: Option<A>,
}

impl<A> Followed<A> {
    pub fn alone(agent: A) -> Followed<A> {
        Followed { agent, stand_in: None }
    }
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
    fn live(self, progress: &Progress) -> Result<(Self::Life, Outcome<Self>), Error>;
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
    /// Every daughter up to `max_generation`, thinned so that each generation holds about
    /// `max_cells` cells: a daughter of generation g is kept with p(g) / p(g − 1), p(g) = max_cells
    /// / (founders · 2^g) capped at 1, by a hash of (seed, id), the two sisters' draws coupled (see
    /// [`Policy::follow`]); a sampled-out daughter stands in for a kept sister whose life fails
    /// ([`Followed`]).
    Capped { max_generation: u32, max_cells: u64, founders: u64, seed: u64 },
}

impl Policy {
    /// The lives a run of `founders` is expected to simulate when each life divides with
    /// probability `p` and `generations` generations fit in its time (capped by `max_generation`):
    /// per generation g, founders · (2p)^g, founders · p^g along lineages; when capped, at most
    /// `max_cells` kept lives and the stand-ins of those that fail, max_cells · (2 − p).
    pub fn expected_lives(&self, founders: u64, p: f64, generations: u32) -> f64 {
        let (Policy::Tree { max_generation }
        | Policy::Lineage { max_generation }
        | Policy::Capped { max_generation, .. }) = *self;
        let per_generation = |g: u32| {
            let f = founders as f64;
            match *self {
                Policy::Tree { .. } => f * (2.0 * p).powi(g as i32),
                Policy::Lineage { .. } => f * p.powi(g as i32),
                Policy::Capped { max_cells, .. } => {
                    (f * (2.0 * p).powi(g as i32)).min(max_cells as f64 * (2.0 - p))
                }
            }
        };
        (0..=generations.min(max_generation)).map(per_generation).sum()
    }

    fn follow(
        &self,
        id: u64,
        generation: u32,
        side: usize,
        preferred: usize,
    ) -> Result<(), Retired> {
        let within = |max: u32| if generation <= max { Ok(()) } else { Err(Retired::Unfollowed) };
        match *self {
            Policy::Tree { max_generation } => within(max_generation),
            Policy::Lineage { max_generation } => within(max_generation)
                .and(if side == preferred { Ok(()) } else { Err(Retired::Unfollowed) }),
            Policy::Capped { max_generation, max_cells, founders, seed } => {
                within(max_generation)?;
                // p(g): the share of generation g's 2^g · founders cells that max_cells allows.
                // Only daughters of kept parents are asked, so each is kept with ρ = p(g) / p(g −
                // 1), in [1/2, 1] for g ≥ 1. The sisters' draws are coupled: the preferred one is
                // always kept, the other with 2ρ − 1. Past the cap (ρ = 1/2) every division then
                // passes on exactly one followed daughter, and the count holds instead of drifting
                // as a critical branching process would. (ρ is 1/2 exactly once p(g − 1) < 1,
                // written so that no generation, however deep, divides 0 by 0.)
                let share =
                    |g: u32| (max_cells as f64 / (founders as f64 * 2f64.powi(g as i32))).min(1.0);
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
    /// The summed model-time lives of the agents that divided, ms.
    pub lived_ms: AtomicU64,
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

/// The records of agents that are not run, by id.
pub type Retirements<A> = Vec<(u64, <A as Agent>::Life)>;

/// Where finished lives go, one unit at a time: the life of an agent that ended, the records of the
/// daughters (and stand-ins) that are not run, and the agents that are, before they start.
pub trait Sink<A: Agent>: Sync {
    fn finished(
        &self,
        id: u64,
        life: A::Life,
        retired: Retirements<A>,
        followed: &[Followed<A>],
    ) -> Result<(), Error>;
}

/// Runs `agents` and every followed descendant on `threads` threads, handing each finished life to
/// `sink`. Returns the first error (by agent id) if any agent or the sink failed.
pub fn schedule<A: Agent>(
    agents: Vec<Followed<A>>,
    policy: Policy,
    threads: usize,
    progress: &Progress,
    sink: &dyn Sink<A>,
) -> Result<(), Error> {
    let errors = Mutex::new(Vec::new());
    let pool =
        rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build().map_err(|e| {
            Error::Internal { what: "cannot start the thread pool".into(), source: e.into() }
        })?;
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

impl<A: Agent> Context<'_, A> {
    /// What follows a life: the agents to run next, and the records of those that are not run.
    fn next(
        &self,
        outcome: Outcome<A>,
        mut stand_in: Option<A>,
    ) -> (Retirements<A>, Vec<Followed<A>>) {
        let retire = |a: A, why| (a.id(), a.retire(why));
        let (mut retired, mut followed) = (Vec::new(), Vec::new());
        match outcome {
            Outcome::Divided(off) => {
                self.progress.divisions.fetch_add(1, Ordering::Relaxed);
                self.progress.lived_ms.fetch_add((off.lived_s * 1e3) as u64, Ordering::Relaxed);
                let (mut kept, mut sampled_out) = (Vec::new(), Vec::new());
                for (side, d) in off.daughters.into_iter().enumerate() {
                    match self.policy.follow(d.id(), d.generation(), side, off.preferred) {
                        Ok(()) => kept.push(d),
                        Err(Retired::SampledOut) => sampled_out.push(d),
                        Err(why) => retired.push(retire(d, why)),
                    }
                }
                if let ([_], [_]) = (&kept[..], &sampled_out[..]) {
                    followed.push(Followed { agent: kept.remove(0), stand_in: sampled_out.pop() });
                }
                followed.extend(kept.into_iter().map(Followed::alone));
                retired.extend(sampled_out.into_iter().map(|d| retire(d, Retired::SampledOut)));
            }
            Outcome::Failed => followed.extend(stand_in.take().map(Followed::alone)),
            Outcome::Survived => {}
        }
        retired.extend(stand_in.map(|s| retire(s, Retired::SampledOut)));
        (retired, followed)
    }
}

fn spawn<'s, A: Agent + 's>(s: &rayon::Scope<'s>, task: Followed<A>, ctx: Context<'s, A>) {
    if ctx.progress.stopping() {
        return;
    }
    ctx.progress.started.fetch_add(1, Ordering::Relaxed);
    s.spawn(move |s| {
        let Followed { agent, stand_in } = task;
        let id = agent.id();
        let result = agent.live(ctx.progress).and_then(|(life, outcome)| {
            let (retired, followed) = ctx.next(outcome, stand_in);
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

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;

    #[test]
    fn expected_lives_count_the_generations_that_fit() {
        let tree = Policy::Tree { max_generation: 5 };
        assert_eq!(tree.expected_lives(2, 1.0, 9), 2.0 * 63.0);
        assert_eq!(tree.expected_lives(2, 1.0, 2), 2.0 * 7.0);
        assert_eq!(tree.expected_lives(1, 0.5, 9), 6.0);
        let lineage = Policy::Lineage { max_generation: 3 };
        assert_eq!(lineage.expected_lives(4, 1.0, 9), 16.0);
        let capped = Policy::Capped { max_generation: 4, max_cells: 3, founders: 1, seed: 0 };
        assert_eq!(capped.expected_lives(1, 1.0, 9), 1.0 + 2.0 + 3.0 * 3.0);
        // Half the kept lives fail: each has a stand-in, 3 × 1.5 lives per capped generation.
        assert_eq!(capped.expected_lives(1, 0.5, 9), 5.0 * 1.0);
        assert_eq!(capped.expected_lives(64, 0.5, 1), 3.0 * 1.5 + 3.0 * 1.5);
    }

    /// A cell that knows nothing but its id and generation: it fails with probability 0.15 (a hash
    /// of its id), divides otherwise, and reaches the end of the run at generation `LAST`.
    struct Mock {
        id: u64,
        generation: u32,
    }

    const LAST: u32 = 40;

    /// How a mock life ended, or why it was not run.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    enum End {
        Divided,
        Failed,
        Survived,
        NotRun,
    }

    impl Agent for Mock {
        type Life = (u32, u64, End);
        fn id(&self) -> u64 {
            self.id
        }
        fn generation(&self) -> u32 {
            self.generation
        }
        fn live(self, _: &Progress) -> Result<(Self::Life, Outcome<Self>), Error> {
            let parent = (self.id - 1) / 2;
            if self.generation == LAST {
                return Ok(((self.generation, parent, End::Survived), Outcome::Survived));
            }
            if unit_hash(99, self.id) < 0.15 {
                return Ok(((self.generation, parent, End::Failed), Outcome::Failed));
            }
            let g = self.generation + 1;
            let daughters = vec![
                Mock { id: 2 * self.id + 1, generation: g },
                Mock { id: 2 * self.id + 2, generation: g },
            ];
            let preferred = (unit_hash(7, self.id) < 0.5) as usize;
            Ok((
                (self.generation, parent, End::Divided),
                Outcome::Divided(Offspring { daughters, preferred, lived_s: 1.0 }),
            ))
        }
        fn retire(self, _: Retired) -> Self::Life {
            (self.generation, (self.id - 1) / 2, End::NotRun)
        }
    }

    #[derive(Default)]
    struct Lives(Mutex<HashMap<u64, (u32, u64, End)>>);

    impl Sink<Mock> for Lives {
        fn finished(
            &self,
            id: u64,
            life: (u32, u64, End),
            retired: Vec<(u64, (u32, u64, End))>,
            _: &[Followed<Mock>],
        ) -> Result<(), Error> {
            let mut lives = self.0.lock().unwrap();
            for (id, life) in std::iter::once((id, life)).chain(retired) {
                assert!(lives.insert(id, life).is_none(), "cell {id} recorded twice");
            }
            Ok(())
        }
    }

    fn run(threads: usize) -> HashMap<u64, (u32, u64, End)> {
        let lives = Lives::default();
        let policy = Policy::Capped { max_generation: LAST, max_cells: 16, founders: 1, seed: 5 };
        let founder = Followed::alone(Mock { id: 0, generation: 0 });
        schedule(vec![founder], policy, threads, &Progress::default(), &lives).unwrap();
        lives.0.into_inner().unwrap()
    }

    /// Past the cap (16 cells from generation 4), a failed cell's sampled-out sister runs in its
    /// place, so a line ends only when both sisters fail: the cells of each generation that go on
    /// (divide or survive) number those of the generation before less the pairs of sisters that
    /// both failed. At 15% failures per cycle, lines without stand-ins would end at 15% per
    /// generation (0.85^36 ≈ 0.3% of them reaching generation 40); with stand-ins, at about 2%.
    #[test]
    fn stand_ins_keep_a_capped_population_at_its_cap_whatever_the_thread_count() {
        let lives = run(1);
        assert_eq!(lives, run(3), "the same cells, with the same ends, on 1 and 3 threads");
        let mut sisters: HashMap<(u32, u64), Vec<End>> = HashMap::new();
        for &(g, parent, end) in lives.values().filter(|l| l.0 > 0) {
            sisters.entry((g, parent)).or_default().push(end);
        }
        let count = |g: u32, pick: &dyn Fn(&[End]) -> usize| {
            sisters.iter().filter(|((x, _), _)| *x == g).map(|(_, e)| pick(e)).sum::<usize>()
        };
        let goes_on =
            |e: &[End]| e.iter().filter(|&&x| x == End::Divided || x == End::Survived).count();
        let both_failed = |e: &[End]| usize::from(e == [End::Failed, End::Failed]);
        let stood_in = |e: &[End]| {
            usize::from(e.contains(&End::Failed) && e.iter().all(|&x| x != End::NotRun))
        };
        let (mut promoted, mut lost, capped) = (0, 0, count(4, &goes_on));
        for g in 5..=LAST {
            for ends in sisters.iter().filter(|((x, _), _)| *x == g).map(|(_, e)| e) {
                assert!(
                    !(ends.contains(&End::Failed) && ends.contains(&End::NotRun)),
                    "generation {g}: {ends:?}"
                );
            }
            assert_eq!(
                count(g, &goes_on),
                count(g - 1, &goes_on) - count(g, &both_failed),
                "generation {g}"
            );
            promoted += count(g, &stood_in);
            lost += count(g, &both_failed);
        }
        let last = count(LAST, &goes_on);
        println!("lines at generation 4: {capped}; stand-ins run {promoted}, lines lost {lost}, left {last}");
        assert!(promoted >= 20, "the stand-ins were used: {promoted}");
        assert!(
            lost > 0 && last == capped - lost && last > 0,
            "{capped} lines, {lost} lost, {last} left"
        );
    }
}
