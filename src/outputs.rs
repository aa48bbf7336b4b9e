//! The output directory's files, built from the lives recorded so far (MODEL-free: records,
//! samples and snapshots only). Written at every checkpoint and at the end; each file atomically.

use std::collections::BTreeMap;
use std::path::Path;

use polars::prelude::{DataFrame, PolarsResult};

use crate::error::Error;
use crate::fate::Fate;
use crate::life::Life;
use crate::lineage::Lineage;
use crate::output::atomic::write_bytes;
use crate::output::digest::digest;
use crate::output::mcap::{write_mcap, EventRecord, Level, McapContent};
use crate::output::table::write_parquet;
use crate::output::Manifest;
use crate::records::{cells, divisions, timeseries, CellRecord, DivisionRow};

/// Writes every output file for `lives` (sorted by id); run.mcap carries `manifest` as it will read
/// once this write is done.
pub fn write_outputs(out_dir: &Path, lives: &[&(u64, Life)], manifest: &Manifest) -> Result<(), Error> {
    if let Some(w) = lives.windows(2).find(|w| w[0].0 == w[1].0) {
        // Ids are hashes of the path from the founder (crate::identity): two cells share one with a
        // chance of about n² / 2^64.
        let what = format!("two recorded cells share the id {}", w[0].0);
        return Err(Error::Internal { what, source: "a collision of lineage hashes: run with another seed".into() });
    }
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
    write_bytes(&out_dir.join("lineage_alife.csv"), tree.alife_csv().as_bytes())?;
    let finals: Vec<_> = lives.iter().filter_map(|(id, l)| l.final_picture.as_ref().map(|p| (*id, p))).collect();
    let mut pictures = Vec::with_capacity(finals.len());
    for (id, picture) in &finals {
        let name =
            if finals.len() == 1 { "final_fields.png".to_owned() } else { format!("final_fields_cell{id:06}.png") };
        write_bytes(&out_dir.join(&name), picture)?;
        pictures.push(name);
    }
    // An earlier checkpoint's picture that this write does not replace (one cell then, several now).
    for stale in output_files(out_dir)?.into_iter().filter(|n| n.starts_with("final_fields") && !pictures.contains(n)) {
        let path = out_dir.join(&stale);
        std::fs::remove_file(&path).map_err(|e| Error::Path { path, reason: format!("cannot remove: {e}") })?;
    }
    // run.mcap is written last (before manifest.json), with the manifest the run is about to write.
    write_mcap(&out_dir.join("run.mcap"), &mcap_content(lives, manifest))?;
    Ok(())
}

/// The output files in `dir` (tables, MCAP, lineage files, final pictures and frames), by path
/// relative to it, sorted: what a complete run's manifest holds digests of. Not the manifest itself,
/// the journal or the lock.
pub fn output_files(dir: &Path) -> Result<Vec<String>, Error> {
    let list = |d: &Path| -> Result<Vec<String>, Error> {
        let entries = std::fs::read_dir(d).map_err(|e| Error::Path { path: d.to_owned(), reason: e.to_string() })?;
        Ok(entries.filter_map(|e| e.ok()).map(|e| e.file_name().to_string_lossy().into_owned()).collect())
    };
    let mut files: Vec<String> = list(dir)?.into_iter().filter(|n| is_output(n)).collect();
    if dir.join("frames").is_dir() {
        files.extend(
            list(&dir.join("frames"))?.into_iter().filter(|n| n.ends_with(".png")).map(|n| format!("frames/{n}")),
        );
    }
    files.sort();
    Ok(files)
}

/// The content digest ([`crate::output::digest`]) of every output file in `dir`, by relative path.
pub fn digests(dir: &Path) -> Result<BTreeMap<String, String>, Error> {
    output_files(dir)?.into_iter().map(|name| Ok((name.clone(), digest(&dir.join(&name))?))).collect()
}

/// Whether `name` is a file [`write_outputs`] writes (completed, not a temporary).
pub fn is_output(name: &str) -> bool {
    OUTPUT_FILES.contains(&name) || (name.starts_with("final_fields") && name.ends_with(".png"))
}

/// The files every write of the outputs produces.
pub const OUTPUT_FILES: [&str; 7] = [
    "cells.parquet",
    "divisions.parquet",
    "timeseries.parquet",
    "run.mcap",
    "lineage.nwk",
    "lineage.dot",
    "lineage_alife.csv",
];

fn ns(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

/// Snapshots, life events, log lines and the run's identity, for run.mcap.
fn mcap_content<'a>(lives: &[&'a (u64, Life)], manifest: &Manifest) -> McapContent<'a> {
    let mut c = McapContent::default();
    for (id, life) in lives {
        let r = &life.record;
        for (g, m) in &life.snapshots {
            c.grids.push(g);
            c.contours.push(m);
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
        let kind = if r.fate == Fate::Quarantined { "quarantine" } else { "fate" };
        let detail = serde_json::json!({
            "fate": r.fate, "why": r.fate_detail, "lifetime_s": r.end.time_s - r.birth.time_s,
            "lattice_refits": r.counters.lattice_refits, "stranded_sites": r.counters.stranded_sites });
        c.events.push(EventRecord { time_ns: ns(r.end.time_s), kind, cell_id: *id, detail });
        if r.fate.is_ended() && r.fate != Fate::Divided {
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
    c.metadata.push(("provenance".to_owned(), manifest.key_fields().into_iter().collect()));
    let json = serde_json::to_string(manifest).expect("a manifest serializes");
    c.metadata.push(("manifest".to_owned(), [("json".to_owned(), json)].into_iter().collect()));
    c
}
