//! A protocell's life as a schedulable task: from birth to division, failure or the end of the run,
//! with its samples, its record and, when it divides, its daughters.

use serde::{Deserialize, Serialize};

use crate::cell::fate::{Ending, Fate};
use crate::cell::mechanism::Signs;
use crate::cell::pipeline::EndOfLife;
use crate::cell::pipeline::Protocell;
use crate::cell::rows::{CellRecord, DivisionRow, Moment, TimeseriesRow};
use crate::error::Error;
use crate::output::frames::FrameQueue;
use crate::output::mcap::{ContourFrame, GridFrame};
use crate::output::pictures::Portrait;
use crate::physics::species::Species;
use crate::population::{Agent, Offspring, Outcome, Progress, Retired};

/// Run-wide settings every task reads.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Step at which the run ends.
    pub end_step: u64,
    pub sample_every: u64,
    pub snapshot_every: u64,
    /// Where to send a PNG frame at each snapshot interval, if anywhere
    /// ([`crate::output::frames`]).
    pub frames: Option<FrameQueue>,
}

/// What one life leaves for the output files.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Life {
    pub record: CellRecord,
    pub samples: Vec<TimeseriesRow>,
    pub division: Option<DivisionRow>,
    /// What the picture of the cell at the end of the run shows, if it was still alive.
    pub final_picture: Option<Portrait>,
    /// Fields and contour at every snapshot interval, for run.mcap.
    pub snapshots: Vec<(GridFrame, ContourFrame)>,
}

/// The cell's fields and contour as MCAP frames, with the total pressure at each contour point.
pub fn snapshot(cell: &Protocell) -> (GridFrame, ContourFrame) {
    let time_ns = (cell.state().time_s * 1e9).round() as u64;
    let l = cell.lattice();
    let fields = Species::ALL
        .iter()
        .map(|&s| {
            (s.name().to_owned(), cell.fields().species(s).iter().map(|&v| v as f32).collect())
        })
        .collect();
    let grid = GridFrame {
        time_ns,
        cell_id: cell.id(),
        origin: (l.x0, l.y0),
        cell_size: l.dx,
        nx: l.nx,
        ny: l.ny,
        fields,
    };
    let points = cell.state().contour.points().collect();
    (grid, ContourFrame { time_ns, cell_id: cell.id(), points, pressure_pa: cell.pressure() })
}

/// What a picture of the cell shows, for the writers to draw ([`crate::output::pictures`]).
pub fn portrait(cell: &Protocell) -> Portrait {
    let l = cell.lattice();
    let f = |s: Species| cell.fields().species(s).to_vec();
    Portrait {
        nx: l.nx,
        ny: l.ny,
        origin: (l.x0, l.y0),
        dx: l.dx,
        inside: cell.masks().inside.iter().map(|&m| m > 0.0).collect(),
        g1: f(Species::G1),
        g2: f(Species::G2),
        g0: f(Species::G0),
        contour: cell.state().contour.points().collect(),
    }
}

/// A cell with the settings of its run.
pub struct CellTask<'a> {
    pub cell: Protocell,
    pub settings: &'a Settings,
}

/// The record of `cell`'s life, whose samples (birth first) are `samples`.
fn record(
    cell: &Protocell,
    (birth, end): (Moment, Moment),
    samples: &[TimeseriesRow],
    fate: Fate,
    ending: Option<Ending>,
) -> CellRecord {
    let identity = cell.state().identity;
    let signs = Signs::of(samples.iter().map(|r| &r.sample), cell.state().birth_area_fraction);
    CellRecord {
        cell_id: identity.id,
        parent_id: identity.parent,
        founder_id: identity.founder,
        generation: identity.generation,
        birth,
        end,
        fate,
        ending,
        doubling_time_s: cell.state().doubling_time_s,
        signs,
        counters: cell.counters(),
    }
}

impl<'a> Agent for CellTask<'a> {
    type Life = Life;

    fn id(&self) -> u64 {
        self.cell.id()
    }

    fn generation(&self) -> u32 {
        self.cell.state().identity.generation
    }

    fn live(self, progress: &Progress) -> Result<(Life, Outcome<Self>), Error> {
        let CellTask { mut cell, settings: st } = self;
        let first = cell.sample();
        let birth = Moment::of(&first);
        let mut samples = vec![TimeseriesRow { cell_id: cell.id(), sample: first }];
        let mut snapshots = vec![snapshot(&cell)];
        loop {
            let now = cell.state().steps;
            if now >= st.end_step {
                let end = Moment::of(&samples.last().expect("a sample").sample);
                let life = Life {
                    record: record(&cell, (birth, end), &samples, Fate::Alive, None),
                    samples,
                    division: None,
                    final_picture: Some(portrait(&cell)),
                    snapshots,
                };
                return Ok((life, Outcome::Survived));
            }
            let next = ((now / st.sample_every + 1) * st.sample_every)
                .min((now / st.snapshot_every + 1) * st.snapshot_every)
                .min(st.end_step);
            if progress.stopping() {
                return Err(Error::Interrupted);
            }
            match cell.advance(next - now) {
                None => {
                    progress.reached(cell.state().time_s);
                    let now = cell.state().steps;
                    if now % st.sample_every == 0 || now == st.end_step {
                        samples.push(TimeseriesRow { cell_id: cell.id(), sample: cell.sample() });
                    }
                    if now % st.snapshot_every == 0 {
                        snapshots.push(snapshot(&cell));
                        if let Some(frames) = &st.frames {
                            let name =
                                format!("cell{:06}_t{:08.1}.png", cell.id(), cell.state().time_s);
                            frames.send(name, portrait(&cell))?;
                        }
                    }
                }
                Some(EndOfLife::Divided(d)) => {
                    let row = DivisionRow::from_division(&d);
                    let end = Moment { time_s: d.time_s, ..Moment::of(&cell.sample()) };
                    let preferred = cell.rng().coin();
                    let life = Life {
                        record: record(&cell, (birth, end), &samples, Fate::Divided, None),
                        samples,
                        division: Some(row),
                        final_picture: None,
                        snapshots,
                    };
                    let daughters = d
                        .daughters
                        .into_iter()
                        .map(|c| CellTask { cell: c, settings: st })
                        .collect();
                    let lived_s = d.time_s - birth.time_s;
                    return Ok((
                        life,
                        Outcome::Divided(Offspring { daughters, preferred, lived_s }),
                    ));
                }
                Some(EndOfLife::Ended(ending)) => {
                    let last = cell.sample();
                    samples.push(TimeseriesRow { cell_id: cell.id(), sample: last.clone() });
                    snapshots.push(snapshot(&cell));
                    let life = Life {
                        record: record(
                            &cell,
                            (birth, Moment::of(&last)),
                            &samples,
                            ending.fate(),
                            Some(ending),
                        ),
                        samples,
                        division: None,
                        final_picture: None,
                        snapshots,
                    };
                    return Ok((life, Outcome::Failed));
                }
            }
        }
    }

    fn retire(self, why: Retired) -> Life {
        let birth = Moment::of(&self.cell.sample());
        let fate = match why {
            Retired::Unfollowed => Fate::Unfollowed,
            Retired::SampledOut => Fate::SampledOut,
        };
        Life {
            record: record(&self.cell, (birth, birth), &[], fate, None),
            samples: Vec::new(),
            division: None,
            final_picture: None,
            snapshots: Vec::new(),
        }
    }
}
