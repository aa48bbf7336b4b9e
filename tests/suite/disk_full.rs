//! A full disk at any point of a run: the run stops with an error naming the file system's path,
//! leaves every output either absent or complete and readable, and `--resume` after the space is
//! freed gives the uninterrupted run's outputs. Real ENOSPC, on a small tmpfs (needs root to mount
//! one: CI runs as root; elsewhere the test says it was skipped, and fails under CI=true).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use polars::prelude::{ParquetReader, SerReader};

use crate::common::messages;
use crate::crash_resume::{
    reference, resume, same_results, scenario_file, start, units, wait_for_units,
};

/// A tmpfs of `mb` megabytes mounted at `dir`, unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(dir: &Path, mb: u32) -> Option<Tmpfs> {
        std::fs::create_dir_all(dir).unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={mb}M"), "tmpfs", dir.to_str().unwrap()])
            .output()
            .is_ok_and(|o| o.status.success());
        ok.then(|| Tmpfs(dir.to_owned()))
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// Writes zeros to `path` until the file system refuses: the disk is then full to the last block.
fn fill(path: &Path) {
    let mut f = std::fs::File::create(path).unwrap();
    let block = vec![0u8; 1 << 16];
    while f.write_all(&block).is_ok() {}
    let _ = f.flush();
}

/// Every output file that exists opens in its reader, and no temporary file is left.
pub(crate) fn present_outputs_read(dir: &Path) {
    outputs_read(dir);
    no_temporaries(dir);
}

/// Every output file that exists opens in its reader: the tables in polars, run.mcap in the mcap
/// reader, the Newick tree as a whole tree, the manifest and the Foxglove layout as JSON.
pub(crate) fn outputs_read(dir: &Path) {
    for name in ["cells.parquet", "divisions.parquet", "timeseries.parquet"] {
        if let Ok(f) = std::fs::File::open(dir.join(name)) {
            ParquetReader::new(f).finish().unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
    if dir.join("run.mcap").exists() {
        messages(dir);
    }
    if let Ok(tree) = std::fs::read_to_string(dir.join("lineage.nwk")) {
        assert!(tree.trim_end().ends_with(';'), "a whole Newick tree: {tree:?}");
    }
    for name in ["manifest.json", "foxglove_layout.json"] {
        if let Ok(text) = std::fs::read_to_string(dir.join(name)) {
            serde_json::from_str::<serde_json::Value>(&text)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
}

/// No temporary file of a write is left in `dir` or its folders.
pub(crate) fn no_temporaries(dir: &Path) {
    for d in ["", "journal", "pictures", "frames"].map(|d| dir.join(d)) {
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        let partial = entries
            .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().contains(".partial-"));
        assert_eq!(partial.count(), 0, "a temporary file is left in {}", d.display());
    }
}

#[test]
fn a_full_disk_at_any_point_stops_cleanly_and_resumes_to_the_same_result() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = scenario_file(tmp.path());
    let whole = reference(tmp.path(), &scenario);
    let total = units(&whole);
    let Some(probe) = Tmpfs::mount(&tmp.path().join("probe"), 1) else {
        assert!(std::env::var_os("CI").is_none(), "CI must be able to mount a tmpfs (run as root)");
        println!("skipped: cannot mount a tmpfs here (not root)");
        return;
    };
    drop(probe);
    // The disk fills before the first unit, after a few, through the middle and at the last (the
    // final write of the outputs).
    let points = [0, 1, 3, total / 4, total / 2, total * 3 / 4, total - 1, total];
    for (k, &at) in points.iter().enumerate() {
        let disk = Tmpfs::mount(&tmp.path().join(format!("disk{k}")), 16).expect("mounted once");
        let out = disk.0.join("run");
        let mut child = start(&scenario, &out);
        wait_for_units(&mut child, &out, at);
        while !out.join("manifest.json").exists() && child.try_wait().unwrap().is_none() {
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        fill(&disk.0.join("filler"));
        let end = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&end.stderr);
        if end.status.success() {
            // The run had written everything before the disk filled.
            assert!(at >= total - 1, "fill after {at} of {total} units: the run went on: {err}");
        } else {
            assert_eq!(end.status.code(), Some(1), "fill after {at} units: {err}");
            assert!(err.contains(disk.0.to_str().unwrap()), "the error names the path: {err}");
            assert!(!err.contains("panicked"), "{err}");
            present_outputs_read(&out);
        }
        std::fs::remove_file(disk.0.join("filler")).unwrap();
        if !end.status.success() {
            resume(&out);
        }
        same_results(&whole, &out);
        println!(
            "disk full after {at} of {total} units: {}",
            err.lines().next().unwrap_or("completed")
        );
    }
}
