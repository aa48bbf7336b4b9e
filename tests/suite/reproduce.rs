//! `protocell reproduce DIR`: a fresh run reproduces (from its files and from its manifest's
//! digests) on another thread count; a changed row, a removed file or an unfinished run do not.

use std::path::Path;
use std::process::{Command, Output};

use polars::prelude::*;

const BIN: &str = env!("CARGO_BIN_EXE_protocell");

/// A tree of two founders with one division each: a few seconds.
const SCENARIO: &str = "[scenario]\nname = \"repro\"\nseed = 5\nt_end_s = 320.0\n[membrane]\nrigid = false\n\
    doubling_time_s = 200.0\n[population]\nmode = \"tree\"\nfounders = 2\nmax_generations = 1\n[output]\n\
    sample_interval_s = 10.0\nsnapshot_interval_s = 100.0\n";

fn protocell(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn reproduce(dir: &Path, extra: &[&str]) -> (i32, String) {
    let out = protocell(&[&["reproduce", dir.to_str().unwrap()][..], extra].concat());
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.code().unwrap(), text)
}

fn line<'a>(report: &'a str, file: &str) -> &'a str {
    report
        .lines()
        .find(|l| l.starts_with(&format!("{file}:")))
        .unwrap_or_else(|| panic!("no {file} in:\n{report}"))
}

#[test]
fn a_run_reproduces_and_a_tampered_one_does_not() {
    let tmp = tempfile::tempdir().unwrap();
    let (scenario, dir) = (tmp.path().join("repro.toml"), tmp.path().join("run"));
    std::fs::write(&scenario, SCENARIO).unwrap();
    let run = protocell(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--quiet",
        "--threads",
        "2",
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
    let digests = manifest["outputs"].as_object().unwrap();
    for file in
        ["cells.parquet", "divisions.parquet", "timeseries.parquet", "run.mcap", "lineage.nwk"]
    {
        assert!(digests[file].as_str().unwrap().starts_with("sha256:"), "{file} digest");
    }

    for mode in [&["--threads", "1"][..], &["--threads", "1", "--hashes-only"]] {
        let (code, report) = reproduce(&dir, mode);
        assert_eq!(code, 0, "{mode:?}:\n{report}");
        assert!(report.contains(&format!("{0} of {0} files identical", digests.len())), "{report}");
    }

    // One value of one row changed: both comparisons name the table, the full one the row and
    // column.
    let path = dir.join("cells.parquet");
    let mut cells = ParquetReader::new(std::fs::File::open(&path).unwrap()).finish().unwrap();
    let area = cells.column("area_end_um2").unwrap().f64().unwrap().clone();
    let changed: Float64Chunked = area
        .iter()
        .enumerate()
        .map(|(k, v)| v.map(|v| if k == 1 { v * 1.0001 } else { v }))
        .collect();
    cells.with_column(changed.into_series().with_name("area_end_um2".into()).into()).unwrap();
    ParquetWriter::new(std::fs::File::create(&path).unwrap()).finish(&mut cells).unwrap();
    let (code, report) = reproduce(&dir, &["--threads", "1"]);
    assert_eq!(code, 1, "{report}");
    assert!(line(&report, "cells.parquet").contains("row 1, column area_end_um2"), "{report}");
    assert!(line(&report, "timeseries.parquet").ends_with("identical"), "{report}");
    let (code, report) = reproduce(&dir, &["--threads", "1", "--hashes-only"]);
    assert_eq!(
        code, 0,
        "--hashes-only checks the re-run against the manifest, not the files:\n{report}"
    );

    std::fs::remove_file(dir.join("lineage.dot")).unwrap();
    let (code, report) = reproduce(&dir, &["--threads", "1"]);
    assert_eq!(code, 1, "{report}");
    assert!(line(&report, "lineage.dot").contains("MISSING from"), "{report}");
}

#[test]
fn a_digest_in_the_manifest_that_does_not_match_fails_hashes_only() {
    let tmp = tempfile::tempdir().unwrap();
    let (scenario, dir) = (tmp.path().join("repro.toml"), tmp.path().join("run"));
    std::fs::write(&scenario, SCENARIO.replace("founders = 2", "founders = 1")).unwrap();
    assert!(protocell(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--quiet"
    ])
    .status
    .success());
    let path = dir.join("manifest.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut manifest: serde_json::Value = serde_json::from_str(&text).unwrap();
    manifest["outputs"]["lineage.nwk"] = "sha256:00".into();
    std::fs::write(&path, manifest.to_string()).unwrap();
    let (code, report) = reproduce(&dir, &["--hashes-only"]);
    assert_eq!(code, 1, "{report}");
    assert!(line(&report, "lineage.nwk").contains("the manifest records sha256:00"), "{report}");

    manifest["status"] = "interrupted".into();
    std::fs::write(&path, manifest.to_string()).unwrap();
    let (code, report) = reproduce(&dir, &[]);
    assert_eq!(code, 2, "an unfinished run is refused:\n{report}");
    assert!(report.contains("not complete"), "{report}");
}
