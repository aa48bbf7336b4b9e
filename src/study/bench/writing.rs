//! `protocell bench --outputs N`: the output files of a run that recorded N cells, built from its
//! journal, timed and their peak memory measured, without simulating N cells. The default
//! scenario's lives, run once, are copied into a journal under fresh ids, each copy of the tree
//! later than the one before (as generations follow each other), until N lives are recorded.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use crate::cell::life::Life;
use crate::error::Error;
use crate::output::journal::Journal;
use crate::output::layout::RunDir;
use crate::output::Manifest;
use crate::population::splitmix::mix;
use crate::record::archive::{Archive, UnitRef};
use crate::record::write::write_outputs;
use crate::scenario::Scenario;
use crate::study::run::{run, RunOptions};

/// What writing the outputs of N recorded cells took.
#[derive(Debug, Clone, Serialize)]
pub struct OutputBench {
    pub recorded: usize,
    /// Wall time of indexing the journal and writing every output file, s.
    pub write_s: f64,
    /// Bytes of the journal and of the output files.
    pub journal_bytes: u64,
    pub output_bytes: u64,
    /// Resident memory before the write and at its peak (Linux: VmRSS, then VmHWM after resetting
    /// it), bytes.
    pub rss_before_bytes: Option<u64>,
    pub rss_peak_bytes: Option<u64>,
}

/// Copy `copy` of a life: ids hashed with the copy number (parents and founders alike, so the copy
/// is a tree of its own), times shifted by `copy` × `span_s`; no final picture.
fn relabel(life: &Life, copy: u64, span_s: f64) -> Life {
    let id = |id: u64| mix(id ^ copy.wrapping_mul(0xA076_1D64_78BD_642F)) >> 1;
    let dt = copy as f64 * span_s;
    let ns = (dt * 1e9).round() as u64;
    let mut l = life.clone();
    let r = &mut l.record;
    (r.cell_id, r.parent_id, r.founder_id) = (id(r.cell_id), r.parent_id.map(id), id(r.founder_id));
    (r.birth.time_s, r.end.time_s) = (r.birth.time_s + dt, r.end.time_s + dt);
    for s in &mut l.samples {
        (s.cell_id, s.sample.time_s) = (id(s.cell_id), s.sample.time_s + dt);
    }
    if let Some(d) = &mut l.division {
        (d.parent_id, d.daughter_a_id, d.daughter_b_id) =
            (id(d.parent_id), id(d.daughter_a_id), id(d.daughter_b_id));
        d.time_s += dt;
    }
    for (g, c) in &mut l.snapshots {
        (g.cell_id, g.time_ns, c.cell_id, c.time_ns) =
            (id(g.cell_id), g.time_ns + ns, id(c.cell_id), c.time_ns + ns);
    }
    l.final_picture = None;
    l
}

/// Builds a journal of `recorded` lives in `dir` from copies of the default run's, then times the
/// writing of every output file from it.
pub fn output_throughput(recorded: usize, dir: &Path) -> Result<OutputBench, Error> {
    let scenario = Scenario::embedded_default();
    let opts = RunOptions { out_dir: Some(dir.join("source")), force: true, ..Default::default() };
    let source = run(&scenario, &opts)?;
    let lives = (0..source.archive.entries().len())
        .map(|k| source.archive.life(k))
        .collect::<Result<Vec<_>, _>>()?;
    let out = dir.join("copies");
    let journal = Journal::open(&RunDir::new(&out).journal())?;
    for (k, life) in lives.iter().cycle().take(recorded).enumerate() {
        let copy = relabel(life, (k / lives.len()) as u64, source.t_end_s);
        let id = copy.record.cell_id;
        journal.commit(id, &UnitRef { lives: vec![(id, &copy)], followed: Vec::new() })?;
    }
    drop(lives);
    let rss_before_bytes = memory::reset_peak();
    let start = Instant::now();
    let archive = Archive::read(&[RunDir::new(&out).journal()], &RunDir::new(&out).spill())?;
    let manifest = Manifest::new("bench --outputs".into(), "bench_outputs", "", "", 0, 1);
    write_outputs(&out, &archive, &manifest, scenario.output.snapshot_cells as usize)?;
    let write_s = start.elapsed().as_secs_f64();
    let rss_peak_bytes = memory::peak();
    let size = |d: &Path| -> u64 {
        let files = std::fs::read_dir(d).into_iter().flatten().filter_map(|e| e.ok());
        files.filter_map(|e| e.metadata().ok()).filter(|m| m.is_file()).map(|m| m.len()).sum()
    };
    Ok(OutputBench {
        recorded: archive.entries().len(),
        write_s,
        journal_bytes: size(&RunDir::new(&out).journal()),
        output_bytes: size(&out),
        rss_before_bytes,
        rss_peak_bytes,
    })
}

/// The process's resident memory, from /proc (Linux only).
mod memory {
    fn status(key: &str) -> Option<u64> {
        let text = std::fs::read_to_string("/proc/self/status").ok()?;
        let line = text.lines().find(|l| l.starts_with(key))?;
        let kb: u64 = line[key.len()..].trim().trim_end_matches("kB").trim().parse().ok()?;
        Some(kb * 1024)
    }

    /// Resets the peak to the current resident memory (`/proc/self/clear_refs`, value 5) and
    /// returns it.
    pub fn reset_peak() -> Option<u64> {
        std::fs::write("/proc/self/clear_refs", "5").ok()?;
        status("VmRSS:")
    }

    /// The peak resident memory since the last reset.
    pub fn peak() -> Option<u64> {
        status("VmHWM:")
    }
}
