//! `protocell sweep`: a base scenario, axes of values for any of its keys, and replicate seeds.
//! Each (point, replicate) is a task with its own seed, derived from the sweep seed and the task's
//! coordinates; `--task I --tasks N` runs every task whose index is I modulo N (a Slurm array task,
//! or one of N processes). Outputs are hive-partitioned:
//! `OUT/<axis>=<value>/.../replicate=<r>/cells.parquet`, each task's directory written as a run
//! (atomic files, journal); a task whose run is complete is skipped, an interrupted one resumed.
//!
//! With `min_ended_cycles`, a point's replicates beyond `replicates` run one at a time, in order,
//! only while the point's complete replicates hold fewer ended cycles (founders included) than
//! that, up to `max_replicates`. The decision depends only on the runs' results, so it is the same
//! for any thread count and on resume; a share (`--task I --tasks N`) is then whole points.

use std::path::{Path, PathBuf};

use crate::cell::fate::Fate;
use crate::error::{Error, Invalid, ScenarioError};
use crate::output::layout::{
    AxisListing, RunDir, SweepDir, SweepHeader, SweepListing, TaskListing,
};
use crate::output::manifest::{PriorRun, RunStatus};
use crate::population::share::Share;
use crate::population::splitmix::mix;
use crate::scenario::{Scenario, DEFAULT_FILE, DEFAULT_TOML};
use crate::study::run::{resume, run, RunOptions};
use crate::study::stats::{polars_error, read};

/// One axis: a scenario key (`table.key`) and its values, in the order given. Axes are taken in the
/// order of their keys (sorted).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub key: String,
    /// The partition column: the key's last part.
    pub column: String,
    pub values: Vec<String>,
    raw: Vec<toml::Value>,
}

/// A validated sweep file.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub name: String,
    pub file: String,
    pub seed: u64,
    pub replicates: u32,
    /// Replicates are added to a point until its ended cycles reach this (see the module's text).
    pub min_ended_cycles: Option<u64>,
    /// Replicates listed per point: `replicates`, or with `min_ended_cycles` the most a point may
    /// take.
    pub max_replicates: u32,
    pub axes: Vec<Axis>,
    base: toml::Table,
    base_file: String,
}

/// One (point, replicate) of a sweep.
#[derive(Debug, Clone)]
pub struct Task {
    pub index: usize,
    /// (column, value) per axis.
    pub point: Vec<(String, String)>,
    pub replicate: u32,
    pub seed: u64,
    /// Relative output directory.
    pub dir: PathBuf,
    /// The point's scenario, shared by its replicates.
    pub scenario: std::sync::Arc<Scenario>,
}

fn invalid(file: &str, key: &str, value: impl ToString, reason: &str) -> ScenarioError {
    Invalid::new(key, value, reason).in_file(file)
}

/// The text of a TOML value as a directory name: numbers as written, strings without quotes.
fn label(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(f) => format!("{f}"),
        other => other.to_string(),
    }
}

/// Sets `key` (dotted path) in `table`.
fn set(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().filter(|k| !k.is_empty()).ok_or("an empty key")?;
    let mut t = table;
    for p in parts {
        let entry = t.entry(p.to_owned()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry.as_table_mut().ok_or_else(|| format!("`{p}` is not a table"))?;
    }
    t.insert(last.to_owned(), value);
    Ok(())
}

impl Sweep {
    pub fn from_file(path: &Path) -> Result<Sweep, ScenarioError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|source| ScenarioError::Read { file: file.clone(), source })?;
        let mut doc: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let line = e.span().map_or(1, |s| text[..s.start].lines().count().max(1));
            ScenarioError::Syntax { file: file.clone(), line, message: e.message().to_owned() }
        })?;
        let sweep = match doc.remove("sweep") {
            Some(toml::Value::Table(t)) => t,
            _ => {
                return Err(invalid(
                    &file,
                    "sweep",
                    "missing",
                    "a sweep file needs a [sweep] table",
                ))
            }
        };
        let axes_table = match doc.remove("axes") {
            Some(toml::Value::Table(t)) => t,
            _ => {
                return Err(invalid(&file, "axes", "missing", "a sweep file needs an [axes] table"))
            }
        };
        if let Some(k) = doc.keys().next() {
            return Err(invalid(
                &file,
                k,
                "",
                "unknown table (expected sweep, axes, and scenario tables under [base])",
            ));
        }
        let get = |k: &str| sweep.get(k);
        for k in sweep.keys() {
            const KEYS: [&str; 7] =
                ["name", "seed", "replicates", "min_ended_cycles", "max_replicates", "base", "set"];
            if !KEYS.contains(&k.as_str()) {
                return Err(invalid(&file, &format!("sweep.{k}"), "", "unknown key"));
            }
        }
        let name = get("name").and_then(|v| v.as_str()).unwrap_or("sweep").to_owned();
        if name.is_empty()
            || !name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
            || name.starts_with('.')
        {
            return Err(invalid(
                &file,
                "sweep.name",
                &name,
                "must be a name of letters, digits, '-', '_' or '.'",
            ));
        }
        let seed =
            match get("seed") {
                None => 1,
                Some(v) => v.as_integer().filter(|&s| s >= 0).ok_or_else(|| {
                    invalid(&file, "sweep.seed", v, "must be a non-negative integer")
                })? as u64,
            };
        let replicates = match get("replicates") {
            None => 1,
            Some(v) => v.as_integer().filter(|&r| (1..=10_000).contains(&r)).ok_or_else(|| {
                invalid(&file, "sweep.replicates", v, "must be an integer in [1, 10000]")
            })? as u32,
        };
        let min_ended_cycles = match get("min_ended_cycles") {
            None => None,
            Some(v) => Some(
                v.as_integer().filter(|&n| (1..=1_000_000_000).contains(&n)).ok_or_else(|| {
                    invalid(&file, "sweep.min_ended_cycles", v, "must be an integer in [1, 1e9]")
                })? as u64,
            ),
        };
        let max_replicates = match (get("max_replicates"), min_ended_cycles) {
            (None, None) => replicates,
            (None, Some(_)) => DEFAULT_MAX_REPLICATES.max(replicates),
            (Some(v), None) => {
                return Err(invalid(
                    &file,
                    "sweep.max_replicates",
                    v,
                    "applies only with sweep.min_ended_cycles",
                ))
            }
            (Some(v), Some(_)) => v
                .as_integer()
                .filter(|&r| (i64::from(replicates)..=10_000).contains(&r))
                .ok_or_else(|| {
                    invalid(
                        &file,
                        "sweep.max_replicates",
                        v,
                        &format!("must be an integer in [sweep.replicates = {replicates}, 10000]"),
                    )
                })? as u32,
        };
        let (base_text, base_file) = match get("base") {
            None => (DEFAULT_TOML.to_owned(), DEFAULT_FILE.to_owned()),
            Some(v) => {
                let rel =
                    v.as_str().ok_or_else(|| invalid(&file, "sweep.base", v, "must be a path"))?;
                let p = path.parent().unwrap_or(Path::new(".")).join(rel);
                let t = std::fs::read_to_string(&p).map_err(|e| {
                    invalid(&file, "sweep.base", rel, &format!("cannot read {}: {e}", p.display()))
                })?;
                (t, p.display().to_string())
            }
        };
        let mut base: toml::Table = base_text
            .parse()
            .map_err(|e: toml::de::Error| invalid(&file, "sweep.base", &base_file, e.message()))?;
        if let Some(v) = get("set") {
            let t = v
                .as_table()
                .ok_or_else(|| invalid(&file, "sweep.set", v, "must be a table of key = value"))?;
            for (k, v) in t {
                set(&mut base, k, v.clone())
                    .map_err(|why| invalid(&file, &format!("sweep.set.{k}"), v, &why))?;
            }
        }
        let mut axes = Vec::new();
        for (key, v) in &axes_table {
            let raw = v.as_array().filter(|a| !a.is_empty()).ok_or_else(|| {
                invalid(&file, &format!("axes.{key}"), v, "must be a non-empty list of values")
            })?;
            let column = key.rsplit('.').next().unwrap_or(key).to_owned();
            axes.push(Axis {
                key: key.clone(),
                column,
                values: raw.iter().map(label).collect(),
                raw: raw.clone(),
            });
        }
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.column == a.column) || a.column == "replicate" {
                return Err(invalid(
                    &file,
                    &format!("axes.{}", a.key),
                    "",
                    "two axes end in the same key",
                ));
            }
        }
        let s = Sweep {
            name,
            file,
            seed,
            replicates,
            min_ended_cycles,
            max_replicates,
            axes,
            base,
            base_file,
        };
        s.tasks()?;
        Ok(s)
    }

    /// Number of points of the grid.
    pub fn points(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Every task, validated, in index order: point-major, `max_replicates` replicates inner; the
    /// last axis varies fastest.
    pub fn tasks(&self) -> Result<Vec<Task>, ScenarioError> {
        let mut out = Vec::new();
        for p in 0..self.points() {
            let mut rest = p;
            let mut choice = vec![0; self.axes.len()];
            for (k, a) in self.axes.iter().enumerate().rev() {
                choice[k] = rest % a.values.len();
                rest /= a.values.len();
            }
            let mut table = self.base.clone();
            let mut point = Vec::new();
            for (a, &c) in self.axes.iter().zip(&choice) {
                set(&mut table, &a.key, a.raw[c].clone()).map_err(|why| {
                    invalid(&self.file, &format!("axes.{}", a.key), &a.values[c], &why)
                })?;
                point.push((a.column.clone(), a.values[c].clone()));
            }
            let tag: Vec<String> = point.iter().map(|(k, v)| format!("{k}={v}")).collect();
            let where_ = format!("{} at {}", self.file, tag.join(", "));
            let text = toml::to_string(&table)
                .map_err(|e| invalid(&self.file, "axes", "", &e.to_string()))?;
            let scenario = std::sync::Arc::new(Scenario::from_toml(&text, &where_)?);
            for r in 0..self.max_replicates {
                let seed = mix(mix(self.seed ^ mix(p as u64)) ^ u64::from(r));
                let mut dir: PathBuf = tag.iter().collect();
                dir.push(format!("replicate={r}"));
                out.push(Task {
                    index: out.len(),
                    point: point.clone(),
                    replicate: r,
                    seed,
                    dir,
                    scenario: scenario.clone(),
                });
            }
        }
        Ok(out)
    }
}

/// Whether the TOML file at `path` is a sweep (has a `[sweep]` table).
pub fn is_sweep_file(path: &Path) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| t.parse::<toml::Table>().ok())
        .is_some_and(|t| t.contains_key("sweep"))
}

/// Replicates a point may take with `min_ended_cycles` and no `max_replicates`.
pub const DEFAULT_MAX_REPLICATES: u32 = 100;

/// What one `protocell sweep` invocation did.
#[derive(Debug, Clone, Default)]
pub struct SweepSummary {
    pub ran: usize,
    pub resumed: usize,
    pub skipped: usize,
    /// Listed tasks of this share that were not needed: their point already had
    /// `min_ended_cycles`.
    pub not_needed: usize,
    pub mine: usize,
    pub total: usize,
    /// With `min_ended_cycles`, the points of this share that reached `max_replicates` short of
    /// it, with their ended cycles.
    pub short: Vec<(Vec<(String, String)>, u64)>,
}

/// The ended cycles (divided, ruptured, stalled, extinct or quarantined; founders included) of
/// the complete run in `dir`.
fn ended_cycles(dir: &Path) -> Result<u64, Error> {
    let cells = read(dir, RunDir::CELLS)?;
    let fates = cells.column("fate").and_then(|c| c.str().cloned()).map_err(polars_error)?;
    Ok(fates.iter().flatten().filter_map(Fate::parse).filter(|f| f.is_ended()).count() as u64)
}

fn status(dir: &Path) -> Option<RunStatus> {
    PriorRun::read(dir).ok().map(|r| r.status)
}

/// Runs task `task` modulo `tasks` of `sweep` into `out`.
pub fn run_share(
    sweep: &Sweep,
    out: &Path,
    share: Share,
    threads: usize,
) -> Result<SweepSummary, Error> {
    let all = sweep.tasks()?;
    let listing = SweepListing {
        sweep: SweepHeader {
            axes: sweep
                .axes
                .iter()
                .map(|a| AxisListing {
                    column: a.column.clone(),
                    key: a.key.clone(),
                    values: a.values.clone(),
                })
                .collect(),
            file: sweep.file.clone(),
            name: sweep.name.clone(),
            replicates: sweep.replicates,
            min_ended_cycles: sweep.min_ended_cycles,
            max_replicates: sweep.min_ended_cycles.map(|_| sweep.max_replicates),
            seed: sweep.seed,
        },
        tasks: all
            .iter()
            .map(|t| TaskListing {
                dir: t.dir.clone(),
                index: t.index,
                point: t.point.iter().cloned().collect(),
                replicate: t.replicate,
                seed: t.seed,
            })
            .collect(),
    };
    let sweep_dir = SweepDir::create(out, &listing)?;
    let mut summary = SweepSummary { total: all.len(), ..Default::default() };
    let rule = sweep.min_ended_cycles;
    let tasks: Vec<(Task, &TaskListing)> = all.into_iter().zip(&listing.tasks).collect();
    for (p, point) in tasks.chunks(sweep.max_replicates as usize).enumerate() {
        let mut ended = 0;
        for (t, entry) in point {
            if !share.takes_index(if rule.is_some() { p } else { t.index }) {
                continue;
            }
            summary.mine += 1;
            if rule.is_some_and(|n| t.replicate >= sweep.replicates && ended >= n) {
                summary.not_needed += 1;
                continue;
            }
            let dir = sweep_dir.task(entry).root().to_owned();
            run_task(t, &dir, threads, &mut summary)?;
            if rule.is_some() {
                ended += ended_cycles(&dir)?;
            }
        }
        if rule.is_some_and(|n| ended < n) && share.takes_index(p) {
            summary.short.push((point[0].0.point.clone(), ended));
        }
    }
    Ok(summary)
}

/// Runs, resumes or skips one task into `dir`, as its state there asks.
fn run_task(t: &Task, dir: &Path, threads: usize, summary: &mut SweepSummary) -> Result<(), Error> {
    let opts = RunOptions {
        out_dir: Some(dir.to_owned()),
        seed: Some(t.seed),
        threads,
        ..Default::default()
    };
    match status(dir) {
        Some(RunStatus::Complete) => summary.skipped += 1,
        Some(_) if RunDir::new(dir).journal().is_dir() => {
            resume(dir, &opts)?;
            summary.resumed += 1;
        }
        _ => {
            run(&t.scenario, &RunOptions { force: true, ..opts })?;
            summary.ran += 1;
        }
    }
    Ok(())
}
