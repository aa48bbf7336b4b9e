//! `protocell run`: a scenario from t = 0 to its end, written to an output directory.
//!
//! A rigid scenario runs one cell. A moving-membrane scenario follows one lineage, as the paper
//! does: after each division one daughter, chosen by a coin from the parent's stream, is kept.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::error::{Error, Invalid};
use crate::fate::{Fate, Outcome};
use crate::output::table::write_parquet;
use crate::output::Manifest;
use crate::pictures::fields_picture;
use crate::pipeline::{Physics, Protocell, Sample};
use crate::records::{divisions, timeseries, DivisionRow, TimeseriesRow};
use crate::scenario::{PopulationMode, Scenario};

/// How to run, besides the scenario.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output directory; default `runs/<scenario name>`.
    pub out_dir: Option<PathBuf>,
    /// Replaces the scenario's seed.
    pub seed: Option<u64>,
    pub threads: usize,
    /// The command line, recorded in the manifest.
    pub command: String,
    /// Write PNG frames of the followed cells at the snapshot interval.
    pub frames: bool,
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct RunSummary {
    pub out_dir: PathBuf,
    pub samples: usize,
    pub last: Sample,
    pub divisions: Vec<DivisionRow>,
    /// The fate of the last followed cell.
    pub fate: Fate,
    pub wall_s: f64,
}

/// The founder of a run has id 0.
pub const FOUNDER_ID: u64 = 0;

/// Runs a scenario: one cell if rigid, else one followed lineage.
pub fn run(scenario: &Scenario, opts: &RunOptions) -> Result<RunSummary, Error> {
    if !scenario.membrane.rigid && scenario.population.mode != PopulationMode::Lineage {
        let why = "this version follows one lineage; set population.mode = \"lineage\" (tree and capped populations are not implemented yet)";
        return Err(Invalid::new("population.mode", format!("{:?}", scenario.population.mode).to_lowercase(), why)
            .in_file(&scenario.source.file)
            .into());
    }
    let out_dir = opts.out_dir.clone().unwrap_or_else(|| Path::new("runs").join(&scenario.meta.name));
    std::fs::create_dir_all(&out_dir).map_err(|e| Error::Path {
        path: out_dir.clone(),
        reason: format!("cannot create the output directory: {e}"),
    })?;
    let frames_dir = out_dir.join("frames");
    if opts.frames {
        std::fs::create_dir_all(&frames_dir)
            .map_err(|e| Error::Path { path: frames_dir.clone(), reason: e.to_string() })?;
    }
    let mut physics = Physics::from_scenario(scenario);
    physics.seed = opts.seed.unwrap_or(scenario.meta.seed);
    let seed = physics.seed;
    let src = &scenario.source;
    let mut manifest =
        Manifest::new(opts.command.clone(), &scenario.meta.name, &src.file, &src.text, seed, opts.threads.max(1));
    manifest.write(&out_dir.join("manifest.json"))?;

    let start = Instant::now();
    let dt = physics.dt;
    let steps = |t: f64| ((t / dt).round() as u64).max(1);
    let (end, sample_every, snapshot_every) = (
        steps(scenario.meta.t_end_s),
        steps(scenario.output.sample_interval_s),
        steps(scenario.output.snapshot_interval_s),
    );
    let mut cell = Protocell::founder(&physics, seed, FOUNDER_ID);
    let mut rows = vec![TimeseriesRow { cell_id: cell.id(), sample: cell.sample() }];
    let mut division_rows = Vec::new();
    let fate = loop {
        let now = cell.state().steps;
        if now >= end {
            break Fate::Alive;
        }
        let next = (now / sample_every + 1) * sample_every;
        let next = next.min((now / snapshot_every + 1) * snapshot_every).min(end);
        match cell.advance(next - now) {
            None => {
                let now = cell.state().steps;
                if now % sample_every == 0 || now == end {
                    rows.push(TimeseriesRow { cell_id: cell.id(), sample: cell.sample() });
                }
                if opts.frames && now % snapshot_every == 0 {
                    let name = format!("cell{:06}_t{:08.1}.png", cell.id(), cell.state().time_s);
                    fields_picture(&cell).save_png(&frames_dir.join(name))?;
                }
            }
            Some(Outcome::Divided(d)) => {
                division_rows.push(DivisionRow::from_division(&d));
                let keep = cell.rng().coin();
                let [a, b] = d.daughters;
                cell = if keep == 0 { a } else { b };
                rows.push(TimeseriesRow { cell_id: cell.id(), sample: cell.sample() });
            }
            Some(Outcome::Ended(fate, _)) => break fate,
            Some(Outcome::Running) => unreachable!("advance reports only ends of life"),
        }
    };
    if fate == Fate::Quarantined {
        manifest.finish("failed");
        manifest.write(&out_dir.join("manifest.json"))?;
        return Err(Error::Numerical(format!("cell {} quarantined at t = {} s", cell.id(), cell.state().time_s)));
    }

    let meta = manifest.key_fields();
    let table = |name: &str, df: polars::prelude::PolarsResult<polars::prelude::DataFrame>| {
        let path = out_dir.join(name);
        let mut df = df.map_err(|e| Error::Parquet { path: path.clone(), message: e.to_string() })?;
        write_parquet(&path, &mut df, &meta)
    };
    table("timeseries.parquet", timeseries(&rows))?;
    if !scenario.membrane.rigid {
        table("divisions.parquet", divisions(&division_rows))?;
    }
    fields_picture(&cell).save_png(&out_dir.join("final_fields.png"))?;
    manifest.finish("complete");
    manifest.write(&out_dir.join("manifest.json"))?;
    Ok(RunSummary {
        out_dir,
        samples: rows.len(),
        last: rows.last().map(|r| r.sample.clone()).expect("at least one sample"),
        divisions: division_rows,
        fate,
        wall_s: start.elapsed().as_secs_f64(),
    })
}
