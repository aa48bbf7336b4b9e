//! `protocell run`: a scenario from t = 0 to its end, written to an output directory.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::error::{Error, Invalid};
use crate::output::table::write_parquet;
use crate::output::Manifest;
use crate::pictures::fields_picture;
use crate::pipeline::{Physics, Protocell, Sample};
use crate::records::{timeseries, TimeseriesRow};
use crate::scenario::Scenario;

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
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct RunSummary {
    pub out_dir: PathBuf,
    pub samples: usize,
    pub last: Sample,
    pub wall_s: f64,
}

/// The founder of a single-cell run has id 0.
pub const FOUNDER_ID: u64 = 0;

/// Runs a rigid scenario: one cell, sampled every `output.sample_interval_s`.
pub fn run(scenario: &Scenario, opts: &RunOptions) -> Result<RunSummary, Error> {
    if !scenario.membrane.rigid {
        let why = "this version simulates rigid membranes only; the moving membrane is not implemented yet";
        return Err(Invalid::new("membrane.rigid", false, why)
            .in_file(&scenario.source.file)
            .into());
    }
    let out_dir = opts
        .out_dir
        .clone()
        .unwrap_or_else(|| Path::new("runs").join(&scenario.meta.name));
    std::fs::create_dir_all(&out_dir).map_err(|e| Error::Path {
        path: out_dir.clone(),
        reason: format!("cannot create the output directory: {e}"),
    })?;
    let seed = opts.seed.unwrap_or(scenario.meta.seed);
    let src = &scenario.source;
    let mut manifest = Manifest::new(
        opts.command.clone(),
        &scenario.meta.name,
        &src.file,
        &src.text,
        seed,
        opts.threads.max(1),
    );
    manifest.write(&out_dir.join("manifest.json"))?;

    let start = Instant::now();
    let physics = Physics::from_scenario(scenario);
    let mut cell = Protocell::founder(&physics, seed, FOUNDER_ID);
    let dt = physics.dt;
    let total = (scenario.meta.t_end_s / dt).round() as u64;
    let every = ((scenario.output.sample_interval_s / dt).round() as u64).max(1);
    let length = cell.state().contour.length();
    let mut rows = Vec::new();
    let mut record = |cell: &Protocell| {
        rows.push(TimeseriesRow {
            cell_id: FOUNDER_ID,
            length_target_um: length,
            sample: cell.sample(),
        })
    };
    record(&cell);
    let mut done = 0;
    while done < total {
        let n = every.min(total - done);
        cell.advance(n);
        done += n;
        if !cell.fields().is_physical() {
            manifest.finish("failed");
            manifest.write(&out_dir.join("manifest.json"))?;
            return Err(Error::Numerical(format!(
                "non-finite or negative concentration at t = {} s",
                cell.state().time_s
            )));
        }
        record(&cell);
    }

    let meta = manifest.key_fields();
    let mut df = timeseries(&rows).map_err(|e| Error::Parquet {
        path: out_dir.join("timeseries.parquet"),
        message: e.to_string(),
    })?;
    write_parquet(&out_dir.join("timeseries.parquet"), &mut df, &meta)?;
    fields_picture(&cell).save_png(&out_dir.join("final_fields.png"))?;
    manifest.finish("complete");
    manifest.write(&out_dir.join("manifest.json"))?;
    Ok(RunSummary {
        out_dir,
        samples: rows.len(),
        last: rows
            .last()
            .map(|r| r.sample.clone())
            .expect("at least one sample"),
        wall_s: start.elapsed().as_secs_f64(),
    })
}
