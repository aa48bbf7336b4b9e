//! `protocell run`: a scenario from t = 0 to its end, written to an output directory.
//!
//! Founders and every followed daughter run as independent tasks ([`crate::population`]); the
//! `[population]` mode decides which daughters are followed: all (tree), one chosen by a coin from
//! the parent's stream (lineage, as the paper does), or a reproducible thinning (capped).

use std::path::{Path, PathBuf};
use std::time::Instant;

use polars::prelude::{DataFrame, PolarsResult};

use crate::error::Error;
use crate::identity::founder_id;
use crate::life::{CellTask, Life, Settings};
use crate::lineage::Lineage;
use crate::output::atomic::write_bytes;
use crate::output::mcap::{write_mcap, EventRecord, Level, McapContent};
use crate::output::table::write_parquet;
use crate::output::Manifest;
use crate::pipeline::{Physics, Protocell};
use crate::population::{schedule, Policy, Progress};
use crate::records::{cells, divisions, timeseries, CellRecord, DivisionRow};
use crate::scenario::{PopulationMode, Scenario};

/// How to run, besides the scenario.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output directory; default `runs/<scenario name>`.
    pub out_dir: Option<PathBuf>,
    /// Replaces the scenario's seed.
    pub seed: Option<u64>,
    /// Worker threads (0 or 1: one).
    pub threads: usize,
    /// The command line, recorded in the manifest.
    pub command: String,
    /// Write PNG frames of every simulated cell at the snapshot interval.
    pub frames: bool,
    /// Counters the run updates as it goes, for a progress display.
    pub progress: Option<std::sync::Arc<Progress>>,
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct RunSummary {
    pub out_dir: PathBuf,
    pub cells: Vec<CellRecord>,
    pub divisions: Vec<DivisionRow>,
    /// Simulated time at the end, s.
    pub t_end_s: f64,
    pub wall_s: f64,
}

fn policy(s: &Scenario, seed: u64) -> Policy {
    let p = &s.population;
    let max_generation = p.max_generations;
    match p.mode {
        PopulationMode::Tree => Policy::Tree { max_generation },
        PopulationMode::Lineage => Policy::Lineage { max_generation },
        PopulationMode::Capped => {
            Policy::Capped { max_generation, max_cells: u64::from(p.max_cells), founders: u64::from(p.founders), seed }
        }
    }
}

/// Runs a scenario and writes its output directory.
pub fn run(scenario: &Scenario, opts: &RunOptions) -> Result<RunSummary, Error> {
    let out_dir = opts.out_dir.clone().unwrap_or_else(|| Path::new("runs").join(&scenario.meta.name));
    let mkdir = |p: &Path| {
        std::fs::create_dir_all(p)
            .map_err(|e| Error::Path { path: p.to_owned(), reason: format!("cannot create the directory: {e}") })
    };
    mkdir(&out_dir)?;
    let frames_dir = opts.frames.then(|| out_dir.join("frames"));
    if let Some(d) = &frames_dir {
        mkdir(d)?;
    }
    let mut physics = Physics::from_scenario(scenario);
    physics.seed = opts.seed.unwrap_or(scenario.meta.seed);
    let seed = physics.seed;
    let threads = opts.threads.max(1);
    let src = &scenario.source;
    let mut manifest = Manifest::new(opts.command.clone(), &scenario.meta.name, &src.file, &src.text, seed, threads);
    manifest.write(&out_dir.join("manifest.json"))?;

    let start = Instant::now();
    let steps = |t: f64| ((t / physics.dt).round() as u64).max(1);
    let settings = Settings {
        end_step: steps(scenario.meta.t_end_s),
        sample_every: steps(scenario.output.sample_interval_s),
        snapshot_every: steps(scenario.output.snapshot_interval_s),
        frames_dir,
    };
    let founders: Vec<CellTask> = (0..scenario.population.founders)
        .map(|k| CellTask { cell: Protocell::founder(&physics, seed, founder_id(k)), settings: &settings })
        .collect();
    let progress = opts.progress.clone().unwrap_or_default();
    let lives = schedule(founders, policy(scenario, seed), threads, &progress).inspect_err(|_| {
        manifest.finish("failed");
        let _ = manifest.write(&out_dir.join("manifest.json"));
    })?;
    write_outputs(&out_dir, &lives, &manifest)?;
    manifest.finish("complete");
    manifest.write(&out_dir.join("manifest.json"))?;
    Ok(RunSummary {
        out_dir,
        cells: lives.iter().map(|(_, l)| l.record.clone()).collect(),
        divisions: lives.iter().filter_map(|(_, l)| l.division.clone()).collect(),
        t_end_s: settings.end_step as f64 * physics.dt,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

fn write_outputs(out_dir: &Path, lives: &[(u64, Life)], manifest: &Manifest) -> Result<(), Error> {
    let meta = manifest.key_fields();
    let table = |name: &str, df: PolarsResult<DataFrame>| {
        let path = out_dir.join(name);
        let mut df = df.map_err(|e| Error::Parquet { path: path.clone(), message: e.to_string() })?;
        write_parquet(&path, &mut df, &meta)
    };
    let records: Vec<CellRecord> = lives.iter().map(|(_, l)| l.record.clone()).collect();
    let samples: Vec<_> = lives.iter().flat_map(|(_, l)| l.samples.iter().cloned()).collect();
    let division_rows: Vec<DivisionRow> = lives.iter().filter_map(|(_, l)| l.division.clone()).collect();
    table("cells.parquet", cells(&records))?;
    table("divisions.parquet", divisions(&division_rows))?;
    table("timeseries.parquet", timeseries(&samples))?;
    let tree = Lineage::build(&records);
    write_bytes(&out_dir.join("lineage.nwk"), tree.newick().as_bytes())?;
    write_bytes(&out_dir.join("lineage.dot"), tree.dot().as_bytes())?;
    let finals: Vec<_> = lives.iter().filter_map(|(id, l)| l.final_picture.as_ref().map(|p| (*id, p))).collect();
    for (id, picture) in &finals {
        let name =
            if finals.len() == 1 { "final_fields.png".to_owned() } else { format!("final_fields_cell{id:06}.png") };
        picture.save_png(&out_dir.join(name))?;
    }
    // run.mcap is written last (before manifest.json): its copy of the manifest already reads complete.
    let mut finished = manifest.clone();
    finished.finish("complete");
    write_mcap(&out_dir.join("run.mcap"), &mcap_content(lives, &finished))?;
    Ok(())
}

fn ns(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

/// Snapshots, life events, log lines and the run's identity, for run.mcap.
fn mcap_content(lives: &[(u64, Life)], manifest: &Manifest) -> McapContent {
    let mut c = McapContent::default();
    for (id, life) in lives {
        let r = &life.record;
        for (g, m) in &life.snapshots {
            c.grids.push(g.clone());
            c.contours.push(m.clone());
        }
        if !life.samples.is_empty() {
            let detail = serde_json::json!({ "generation": r.generation, "parent_id": r.parent_id, "area_um2": r.birth.area_um2, "dominant": r.birth.dominant() });
            c.events.push(EventRecord { time_ns: ns(r.birth.time_s), kind: "birth", cell_id: *id, detail });
        }
        if let Some(d) = &life.division {
            let detail = serde_json::json!({
                "daughters": [d.daughter_a_id, d.daughter_b_id], "dominant": [d.dominant_a, d.dominant_b],
                "area_fraction_a": d.area_fraction_a, "neck_width_um": d.neck_width_um, "mass_balance_rel_error": d.mass_balance_rel_error });
            c.events.push(EventRecord { time_ns: ns(d.time_s), kind: "division", cell_id: *id, detail });
        }
        let kind = if r.fate == "quarantined" { "quarantine" } else { "fate" };
        let detail = serde_json::json!({
            "fate": r.fate, "why": r.fate_detail, "lifetime_s": r.end.time_s - r.birth.time_s,
            "lattice_refits": r.counters.lattice_refits, "stranded_sites": r.counters.stranded_sites });
        c.events.push(EventRecord { time_ns: ns(r.end.time_s), kind, cell_id: *id, detail });
        if !matches!(r.fate, "divided" | "alive" | "unfollowed" | "sampled_out") {
            c.logs.push((
                ns(r.end.time_s),
                Level::Warning,
                format!("cell {id} {} at t = {:.1} s: {}", r.fate, r.end.time_s, r.fate_detail),
            ));
        }
        if r.counters.stranded_sites > 0 {
            let text = format!("cell {id}: {} sites left the interior with no interior site to take their contents; their amounts were dropped", r.counters.stranded_sites);
            c.logs.push((ns(r.end.time_s), Level::Warning, text));
        }
    }
    let end = lives.iter().map(|(_, l)| ns(l.record.end.time_s)).max().unwrap_or(0);
    c.logs.push((
        0,
        Level::Info,
        format!(
            "{} {}: scenario {}, seed {}",
            manifest.program, manifest.version, manifest.scenario_name, manifest.seed
        ),
    ));
    c.logs.push((end, Level::Info, format!("{} cells recorded", lives.len())));
    let scenario = [
        ("name", &manifest.scenario_name),
        ("file", &manifest.scenario_file),
        ("sha256", &manifest.scenario_sha256),
        ("text", &manifest.scenario_text),
    ];
    c.metadata.push(("scenario".to_owned(), scenario.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect()));
    let json = serde_json::to_string(manifest).expect("a manifest serializes");
    c.metadata.push(("manifest".to_owned(), [("json".to_owned(), json)].into_iter().collect()));
    c
}
