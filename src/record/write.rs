//! The output directory's files, built from the lives recorded so far (free of physics: records,
//! samples and snapshots only). Written at every checkpoint and at the end; each file atomically,
//! and each in bounded memory: tables one row group at a time, run.mcap by a merge over the lives
//! that overlap in time ([`Archive`]).

use std::collections::{BTreeMap, HashMap};
use std::io::Write;
use std::path::Path;

use polars::prelude::{DataFrame, PolarsError, PolarsResult};

use crate::cell::fate::Fate;
use crate::cell::life::Life;
use crate::cell::rows::{DivisionRow, TimeseriesRow};
use crate::error::Error;
use crate::output::atomic::write_atomic;
use crate::output::digest::digest;
use crate::output::layout::RunDir;
use crate::output::mcap::{
    write_mcap, EventRecord, Level, McapContent, Metadata, StateFrame, Stream, FOXGLOVE_LAYOUT,
};
use crate::output::pictures::fields_picture;
use crate::output::table::write_parquet_groups;
use crate::output::Manifest;
use crate::population::identity::Identity;
use crate::record::archive::{Archive, Entry};
use crate::record::lineage::{Labels, Lineage};
use crate::record::tables::{cells, divisions, timeseries};

/// Rows per Parquet row group: each table is written one group at a time.
const ROWS_PER_GROUP: usize = 1 << 14;

/// Writes every output file for the lives in `archive` (sorted by id), reading them one at a time;
/// run.mcap carries `manifest` as it will read once this write is done, and the snapshots of the
/// first `snapshot_cells` cells (by founder, generation and id).
pub fn write_outputs(
    out_dir: &Path,
    archive: &Archive,
    manifest: &Manifest,
    snapshot_cells: usize,
) -> Result<(), Error> {
    let entries = archive.entries();
    if let Some(w) = entries.windows(2).find(|w| w[0].id == w[1].id) {
        // Ids are hashes of the path from the founder (crate::population::identity): two cells
        // share one with a chance of about n² / 2^64.
        let what = format!("two recorded cells share the id {}", w[0].id);
        return Err(Error::Internal {
            what,
            source: "a collision of lineage hashes: run with another seed".into(),
        });
    }
    let meta = manifest.key_fields();
    let table = |name: &str,
                 empty: PolarsResult<DataFrame>,
                 fill: &mut dyn FnMut(&mut Put) -> Result<(), Error>| {
        let path = out_dir.join(name);
        let polars_error =
            |e: PolarsError| Error::Parquet { path: path.clone(), message: e.to_string() };
        write_parquet_groups(&path, empty.map_err(polars_error)?, &meta, |put| {
            fill(&mut |group| put(group.map_err(polars_error)?))
        })
    };
    // The listing order, made where it is needed: no sort order is kept through the largest table.
    // Every sort here is in place (unstable): its keys are distinct.
    let listing = || {
        let mut by_order: Vec<u32> = (0..entries.len() as u32).collect();
        by_order.sort_unstable_by_key(|&k| entries[k as usize].order());
        by_order
    };
    let by_order = listing();
    table(RunDir::CELLS, cells(&[]), &mut |put| {
        by_order.chunks(ROWS_PER_GROUP).try_for_each(|c| {
            let records =
                c.iter().map(|&k| archive.record(k as usize)).collect::<Result<Vec<_>, _>>()?;
            put(cells(&records.iter().collect::<Vec<_>>()))
        })
    })?;
    // By time of division, then id: the times are read back once, and the rows a group at a time.
    let mut divided = Vec::with_capacity(entries.iter().filter(|e| e.divided()).count());
    for k in (0..entries.len()).filter(|&k| entries[k].divided()) {
        let at = archive.division(k)?.map_or(f64::NAN, |d| d.time_s);
        divided.push((at, k as u32));
    }
    divided.sort_unstable_by(|a, b| {
        a.0.total_cmp(&b.0).then(entries[a.1 as usize].id.cmp(&entries[b.1 as usize].id))
    });
    table(RunDir::DIVISIONS, divisions(&[]), &mut |put| {
        divided.chunks(ROWS_PER_GROUP).try_for_each(|c| {
            let rows: Vec<DivisionRow> = c
                .iter()
                .filter_map(|&(_, k)| archive.division(k as usize).transpose())
                .collect::<Result<_, _>>()?;
            put(divisions(&rows.iter().collect::<Vec<_>>()))
        })
    })?;
    drop((by_order, divided));
    let mut pictures = Vec::new();
    table(RunDir::TIMESERIES, timeseries(&[]), &mut |put| {
        pictures = timeseries_and_pictures(out_dir, archive, put)?;
        Ok(())
    })?;
    // An earlier checkpoint's picture that this write does not replace (one cell then, several
    // now).
    let stale = |n: &String| n.starts_with(RunDir::PICTURES) && !pictures.contains(n);
    for stale in RunDir::new(out_dir).output_files()?.into_iter().filter(stale) {
        let path = out_dir.join(&stale);
        std::fs::remove_file(&path)
            .map_err(|e| Error::Path { path, reason: format!("cannot remove: {e}") })?;
    }
    // The tree is dropped before run.mcap is written, so that the two do not take memory together.
    let listed = listing();
    let tree = Lineage::build(listed.iter().map(|&k| {
        let k = k as usize;
        archive.record(k).map(|r| (entries[k].id, r.parent_id, k))
    }))?;
    drop(listed);
    let text =
        |name: &str, write: &dyn Fn(&mut dyn std::io::Write, &Labels) -> std::io::Result<()>| {
            let path = out_dir.join(name);
            // A record that cannot be read back is reported as the spill file's error, not as a
            // write error.
            let failed = std::cell::RefCell::new(None);
            let label = |k: usize| {
                archive.record(k).map_err(|e| {
                    failed.replace(Some(e));
                    std::io::Error::other("a record could not be read")
                })
            };
            let written = write_atomic(&path, |w| {
                write(w, &label).map_err(|source| Error::Write { path: path.clone(), source })
            });
            failed.into_inner().map_or(written, Err)
        };
    text(RunDir::NEWICK, &|w, label| tree.newick(w, label))?;
    text(RunDir::DOT, &|w, label| tree.dot(w, label))?;
    text(RunDir::ALIFE, &|w, label| tree.alife_csv(w, label))?;
    drop(tree);
    let layout = out_dir.join(RunDir::FOXGLOVE_LAYOUT);
    write_atomic(&layout, |w| {
        w.write_all(FOXGLOVE_LAYOUT.as_bytes())
            .map_err(|source| Error::Write { path: layout.clone(), source })
    })?;
    // run.mcap is written last (before manifest.json), with the manifest the run is about to write.
    write_run_mcap(&out_dir.join(RunDir::MCAP), archive, manifest, snapshot_cells)
}

/// Writes one row group of a table.
type Put<'a> = dyn FnMut(PolarsResult<DataFrame>) -> Result<(), Error> + 'a;

/// The row groups of timeseries.parquet (through `put`) and the final pictures, in one pass over
/// the lives by id, one life in memory at a time; the names of the pictures written.
fn timeseries_and_pictures(
    out_dir: &Path,
    archive: &Archive,
    put: &mut Put,
) -> Result<Vec<String>, Error> {
    let finals = archive.entries().iter().filter(|e| e.picture).count();
    let mut pictures = Vec::with_capacity(finals);
    if finals > 0 {
        let dir = out_dir.join(RunDir::PICTURES);
        std::fs::create_dir_all(&dir).map_err(|e| Error::Path {
            path: dir.clone(),
            reason: format!("cannot create the directory: {e}"),
        })?;
    }
    let mut rows: Vec<TimeseriesRow> = Vec::new();
    for k in (0..archive.entries().len()).filter(|&k| archive.entries()[k].has_content()) {
        let life = archive.life(k)?;
        if let Some(picture) = &life.final_picture {
            let id = life.record.cell_id;
            let name = if finals == 1 {
                format!("{}/final_fields.png", RunDir::PICTURES)
            } else {
                format!("{}/final_fields_cell{id:06}.png", RunDir::PICTURES)
            };
            fields_picture(picture).save_png(&out_dir.join(&name))?;
            pictures.push(name);
        }
        for sample in life.samples {
            rows.push(sample);
            if rows.len() == ROWS_PER_GROUP {
                put(timeseries(&rows))?;
                rows.clear();
            }
        }
    }
    if !rows.is_empty() {
        put(timeseries(&rows))?;
    }
    Ok(pictures)
}

/// The content digest ([`crate::output::digest`]) of every output file in `dir`, by relative path.
pub fn digests(dir: &Path) -> Result<BTreeMap<String, String>, Error> {
    RunDir::new(dir)
        .output_files()?
        .into_iter()
        .map(|name| Ok((name.clone(), digest(&dir.join(&name))?)))
        .collect()
}

fn ns(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

/// The line of descent the `/lineage/...` topics of run.mcap show: from the first founder, at each
/// division the first daughter (side 0) if it was simulated, else the second, until a cell has no
/// simulated daughter; entry k is on it if the k-th value is true. Its cells keep their own
/// snapshots too, beyond `output.snapshot_cells`.
fn shown_lineage(entries: &[Entry]) -> Vec<bool> {
    let index: HashMap<u64, usize> = entries
        .iter()
        .enumerate()
        .filter(|(_, e)| e.has_content())
        .map(|(k, e)| (e.id, k))
        .collect();
    let mut on = vec![false; entries.len()];
    let first =
        entries.iter().filter(|e| e.has_content() && e.generation == 0).min_by_key(|e| e.order());
    let mut cell = first.map(|e| Identity::founder(e.order().0));
    while let Some(c) = cell {
        let Some(&k) = index.get(&c.id) else { break };
        on[k] = true;
        cell = [c.daughter(0), c.daughter(1)].into_iter().find(|d| index.contains_key(&d.id));
    }
    on
}

/// run.mcap: every life's stream (events and log lines, and the snapshots and states of the first
/// `room` cells in the listing order and of the shown lineage), read from the archive as the
/// merge by time reaches its birth, and the run's own log lines and metadata.
fn write_run_mcap(
    path: &Path,
    archive: &Archive,
    manifest: &Manifest,
    room: usize,
) -> Result<(), Error> {
    let entries = archive.entries();
    let mut listed: Vec<u32> =
        (0..entries.len() as u32).filter(|&k| entries[k as usize].has_content()).collect();
    listed.sort_unstable_by_key(|&k| entries[k as usize].order());
    let lineage = shown_lineage(entries);
    let mut framed = lineage.clone();
    for &k in listed.iter().take(room) {
        framed[k as usize] = true;
    }
    let omitted = listed.iter().filter(|&&k| !framed[k as usize]).count();
    drop(listed);
    // Stream k < entries.len() is entry k's life; the last is the run's.
    let start = |k: usize| {
        entries.get(k).map_or(Stream { start_ns: 0, rank: u64::MAX }, |e| Stream {
            start_ns: ns(e.birth_s),
            rank: e.id,
        })
    };
    let mut order: Vec<u32> = (0..=entries.len() as u32).collect();
    order.sort_unstable_by_key(|&k| {
        let s = start(k as usize);
        (s.start_ns, s.rank)
    });
    let end = ns(archive.last_end_s());
    let load = |k: usize| match order[k] as usize {
        i if i < entries.len() => Ok(life_content(archive.life(i)?, framed[i], lineage[i])),
        _ => Ok(run_content(manifest, entries.len(), end, (omitted, room))),
    };
    write_mcap(path, (order.len(), |k: usize| start(order[k] as usize)), load, &metadata(manifest))
}

/// A life's events and log lines, its snapshots and states if `frames`, and their copies on the
/// lineage's topics if on the `lineage`.
fn life_content(life: Life, frames: bool, lineage: bool) -> McapContent {
    let r = &life.record;
    let id = r.cell_id;
    let mut c = McapContent::default();
    if !life.samples.is_empty() {
        let detail = serde_json::json!({ "generation": r.generation, "parent_id": r.parent_id, "area_um2": r.birth.area_um2, "dominant": r.birth.dominant() });
        c.events.push(EventRecord {
            time_ns: ns(r.birth.time_s),
            kind: "birth",
            cell_id: id,
            detail,
        });
    }
    if let Some(d) = &life.division {
        let detail = serde_json::json!({
            "daughters": [d.daughter_a_id, d.daughter_b_id], "dominant": [d.dominant_a, d.dominant_b],
            "area_fraction_a": d.area_fraction_a, "neck_width_um": d.neck_width_um, "mass_balance_rel_error": d.mass_balance_rel_error });
        c.events.push(EventRecord { time_ns: ns(d.time_s), kind: "division", cell_id: id, detail });
    }
    let kind = if r.fate == Fate::Quarantined { "quarantine" } else { "fate" };
    let detail = serde_json::json!({
        "fate": r.fate, "why": r.fate_detail(), "mechanism": r.mechanism(), "lifetime_s": r.end.time_s - r.birth.time_s,
        "lattice_refits": r.counters.lattice_refits, "stranded_sites": r.counters.stranded_sites });
    c.events.push(EventRecord { time_ns: ns(r.end.time_s), kind, cell_id: id, detail });
    if r.fate.is_ended() && r.fate != Fate::Divided {
        c.logs.push((
            ns(r.end.time_s),
            Level::Warning,
            format!("cell {id} {} at t = {:.1} s: {}", r.fate, r.end.time_s, r.fate_detail()),
        ));
    }
    if r.counters.stranded_sites > 0 {
        let text = format!("cell {id}: {} sites left the interior with no interior site to take their contents; their amounts were dropped", r.counters.stranded_sites);
        c.logs.push((ns(r.end.time_s), Level::Warning, text));
    }
    if frames {
        (c.grids, c.contours) = life.snapshots.into_iter().unzip();
        c.states = life.samples.iter().map(|row| state(row, r.generation)).collect();
    }
    c.lineage = lineage;
    c
}

/// A timeseries row as a `/state` message.
fn state(row: &TimeseriesRow, generation: u32) -> StateFrame {
    let s = &row.sample;
    let (g1, g2) = (s.totals.g1, s.totals.g2);
    StateFrame {
        time_ns: ns(s.time_s),
        cell_id: row.cell_id,
        generation,
        area_um2: s.area_um2,
        length_um: s.length_um,
        length_target_um: s.length_target_um,
        g1_share: g1 / (g1 + g2),
        polarization: s.polarization,
    }
}

/// The run's own log lines: its identity at t = 0, the cells whose snapshots were left out
/// (`omitted` of them, beyond the first `room`), and the count of cells at the end.
fn run_content(
    manifest: &Manifest,
    cells: usize,
    end_ns: u64,
    (omitted, room): (usize, usize),
) -> McapContent {
    let m = manifest;
    let first =
        format!("{} {}: scenario {}, seed {}", m.program, m.version, m.scenario_name, m.seed);
    let mut logs = vec![(0, Level::Info, first)];
    if omitted > 0 {
        let text = format!("snapshots of {omitted} cells left out: only the first {room} simulated cells (by founder, generation and id) and the shown lineage have fields, membranes and states here (output.snapshot_cells); every cell has its events, and the tables hold them all");
        logs.push((0, Level::Warning, text));
    }
    logs.push((end_ns, Level::Info, format!("{cells} cells recorded")));
    McapContent { logs, ..McapContent::default() }
}

/// The scenario, the provenance key fields and the whole manifest, as MCAP metadata records.
fn metadata(manifest: &Manifest) -> Metadata {
    let scenario = [
        ("name", &manifest.scenario_name),
        ("file", &manifest.scenario_file),
        ("sha256", &manifest.scenario_sha256),
        ("text", &manifest.scenario_text),
    ];
    let json = serde_json::to_string(manifest).expect("a manifest serializes");
    vec![
        (
            "scenario".to_owned(),
            scenario.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
        ),
        ("provenance".to_owned(), manifest.key_fields().into_iter().collect()),
        ("manifest".to_owned(), [("json".to_owned(), json)].into_iter().collect()),
    ]
}
