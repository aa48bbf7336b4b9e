//! The layout of a run directory and of a sweep directory, defined here and nowhere else
//! (docs/outputs.md describes both). Every command opens a directory through [`RunDir`] or
//! [`SweepDir`]; no other module names a file or folder of either.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::output::atomic::write_bytes;

/// The directory a run or sweep named `name` writes when none is given: `runs/<name>`.
pub fn default_root(name: &str) -> PathBuf {
    Path::new("runs").join(name)
}

/// A run's output directory: its tables, MCAP and lineage files at the top, the final pictures and
/// the frames in folders of their own, the manifest, the journal, and (while a process writes it)
/// the lock.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunDir(PathBuf);

impl RunDir {
    /// The files every write of the outputs produces, at the top of the directory.
    pub const OUTPUT_FILES: [&'static str; 8] = [
        Self::CELLS,
        Self::DIVISIONS,
        Self::TIMESERIES,
        Self::MCAP,
        Self::FOXGLOVE_LAYOUT,
        Self::NEWICK,
        Self::DOT,
        Self::ALIFE,
    ];
    pub const CELLS: &'static str = "cells.parquet";
    pub const DIVISIONS: &'static str = "divisions.parquet";
    pub const TIMESERIES: &'static str = "timeseries.parquet";
    pub const MCAP: &'static str = "run.mcap";
    /// The Foxglove layout for run.mcap (docs/foxglove/layout.json).
    pub const FOXGLOVE_LAYOUT: &'static str = "foxglove_layout.json";
    pub const NEWICK: &'static str = "lineage.nwk";
    pub const DOT: &'static str = "lineage.dot";
    pub const ALIFE: &'static str = "lineage_alife.csv";
    pub const MANIFEST: &'static str = "manifest.json";
    /// The journal of finished lives (kept when the run is complete: `merge` and `reproduce`
    /// read it).
    pub const JOURNAL: &'static str = "journal";
    /// The spill file, inside the journal.
    pub const SPILL: &'static str = "records.spill";
    /// The lock file of the process writing the directory ([`crate::output::lock`]).
    pub const LOCK: &'static str = ".lock";
    /// The folder of the pictures of the cells alive at the end of the run.
    pub const PICTURES: &'static str = "pictures";
    /// The folder of the PNG frames written at every snapshot interval, when asked for.
    pub const FRAMES: &'static str = "frames";

    pub fn new(root: impl Into<PathBuf>) -> RunDir {
        RunDir(root.into())
    }

    /// An existing run directory, for a command that reads one: it must hold a manifest.
    pub fn open(root: &Path) -> Result<RunDir, Error> {
        let dir = RunDir::new(root);
        if !dir.manifest().is_file() {
            let reason = format!("not a run directory: it has no {}", Self::MANIFEST);
            return Err(Error::Path { path: root.to_owned(), reason });
        }
        Ok(dir)
    }

    pub fn root(&self) -> &Path {
        &self.0
    }

    /// A file or folder of the directory, by its name relative to the root.
    pub fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    pub fn manifest(&self) -> PathBuf {
        self.file(Self::MANIFEST)
    }

    pub fn journal(&self) -> PathBuf {
        self.file(Self::JOURNAL)
    }

    /// The spill file (inside the journal: removed with it, rebuilt on resume).
    pub fn spill(&self) -> PathBuf {
        self.journal().join(Self::SPILL)
    }

    pub fn lock(&self) -> PathBuf {
        self.file(Self::LOCK)
    }

    pub fn pictures(&self) -> PathBuf {
        self.file(Self::PICTURES)
    }

    pub fn frames(&self) -> PathBuf {
        self.file(Self::FRAMES)
    }

    /// Whether `name`, at the top of a run directory, is one of [`Self::OUTPUT_FILES`].
    pub fn is_output(name: &str) -> bool {
        Self::OUTPUT_FILES.contains(&name)
    }

    /// Whether `name`, at the top of a run directory, belongs to a run (and `--force` may remove
    /// it): an output, the manifest, a folder of the run or a temporary file of an interrupted
    /// write.
    pub fn is_run_entry(name: &str) -> bool {
        Self::is_output(name)
            || [Self::MANIFEST, Self::JOURNAL, Self::PICTURES, Self::FRAMES].contains(&name)
            || name.contains(".partial-")
    }

    /// Removes the temporary files a killed writer left (a write in progress is a hidden
    /// `.NAME.partial-PID` beside its file, [`crate::output::atomic`]); the caller holds the lock.
    /// Returns how many there were.
    pub fn remove_temporaries(&self) -> Result<usize, Error> {
        let mut removed = 0;
        for dir in [self.0.clone(), self.journal(), self.pictures(), self.frames()] {
            let Ok(entries) = std::fs::read_dir(&dir) else { continue };
            for path in entries.filter_map(|e| e.ok()).map(|e| e.path()) {
                if path.file_name().is_some_and(|n| n.to_string_lossy().contains(".partial-")) {
                    std::fs::remove_file(&path)
                        .map_err(|e| Error::Path { path: path.clone(), reason: e.to_string() })?;
                    removed += 1;
                }
            }
        }
        Ok(removed)
    }

    /// The output files in the directory (tables, MCAP, lineage files, final pictures and frames),
    /// by path relative to it, sorted: what a complete run's manifest holds digests of. Not the
    /// manifest itself, the journal or the lock.
    pub fn output_files(&self) -> Result<Vec<String>, Error> {
        let list = |d: &Path| -> Result<Vec<String>, Error> {
            let entries = std::fs::read_dir(d)
                .map_err(|e| Error::Path { path: d.to_owned(), reason: e.to_string() })?;
            Ok(entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect())
        };
        let mut files: Vec<String> =
            list(&self.0)?.into_iter().filter(|n| Self::is_output(n)).collect();
        for folder in [Self::PICTURES, Self::FRAMES] {
            if self.file(folder).is_dir() {
                let pngs = list(&self.file(folder))?.into_iter().filter(|n| n.ends_with(".png"));
                files.extend(pngs.map(|n| format!("{folder}/{n}")));
            }
        }
        files.sort();
        Ok(files)
    }
}

/// A sweep's output directory: `sweep.json` (a [`SweepListing`]) and one [`RunDir`] per task,
/// hive-partitioned (`<column>=<value>/.../replicate=<r>`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepDir(PathBuf);

impl SweepDir {
    pub const LISTING: &'static str = "sweep.json";

    /// Whether `root` holds a sweep.
    pub fn is_sweep(root: &Path) -> bool {
        root.join(Self::LISTING).is_file()
    }

    /// An existing sweep directory.
    pub fn open(root: &Path) -> Result<SweepDir, Error> {
        if !Self::is_sweep(root) {
            let reason = format!("not a sweep directory: it has no {}", Self::LISTING);
            return Err(Error::Path { path: root.to_owned(), reason });
        }
        Ok(SweepDir(root.to_owned()))
    }

    /// Creates (or keeps) the directory and writes its listing. A directory that already holds a
    /// sweep with other axes, seed, replicates or replicate rule is refused: its complete tasks
    /// would be mixed with the new sweep's.
    pub fn create(root: &Path, listing: &SweepListing) -> Result<SweepDir, Error> {
        if Self::is_sweep(root) {
            let old = SweepDir(root.to_owned()).listing()?.sweep;
            // Everything but the sweep file's name must agree.
            let same = SweepHeader { file: listing.sweep.file.clone(), ..old } == listing.sweep;
            if !same {
                let reason = "holds a sweep with other axes, seed, replicates or replicate rule: \
                              run into another --out, or remove the directory first";
                return Err(Error::Path { path: root.to_owned(), reason: reason.into() });
            }
        }
        std::fs::create_dir_all(root)
            .map_err(|e| Error::Path { path: root.to_owned(), reason: e.to_string() })?;
        let text = serde_json::to_string_pretty(listing).expect("a listing is plain data");
        write_bytes(&root.join(Self::LISTING), text.as_bytes())?;
        Ok(SweepDir(root.to_owned()))
    }

    pub fn root(&self) -> &Path {
        &self.0
    }

    /// The listing, as the sweep wrote it; an error names the file.
    pub fn listing(&self) -> Result<SweepListing, Error> {
        let path = self.0.join(Self::LISTING);
        let unreadable = |e: &dyn std::fmt::Display| Error::Path {
            path: path.clone(),
            reason: format!("cannot read: {e}"),
        };
        let text = std::fs::read_to_string(&path).map_err(|e| unreadable(&e))?;
        serde_json::from_str(&text).map_err(|e| unreadable(&e))
    }

    /// The run directory of one task.
    pub fn task(&self, task: &TaskListing) -> RunDir {
        RunDir::new(self.0.join(&task.dir))
    }
}

/// sweep.json: the sweep and every one of its tasks. Fields are in alphabetical order, the order in
/// which the file has always listed them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepListing {
    pub sweep: SweepHeader,
    pub tasks: Vec<TaskListing>,
}

/// The sweep file's name, seed, replicates (and the rule that adds more) and axes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepHeader {
    pub axes: Vec<AxisListing>,
    pub file: String,
    /// With `min_ended_cycles`, the replicates listed per point (the most a point may take).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_replicates: Option<u32>,
    /// Replicates beyond `replicates` run while their point has fewer ended cycles than this.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_ended_cycles: Option<u64>,
    pub name: String,
    pub replicates: u32,
    pub seed: u64,
}

/// One axis: the scenario key, its partition column and its values as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisListing {
    pub column: String,
    pub key: String,
    pub values: Vec<String>,
}

/// One (point, replicate) of the sweep and its directory, relative to the sweep's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskListing {
    pub dir: PathBuf,
    pub index: usize,
    /// Partition column → value.
    pub point: BTreeMap<String, String>,
    pub replicate: u32,
    pub seed: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_listing_reads_back_as_written() {
        let dir = tempfile::tempdir().unwrap();
        let listing = SweepListing {
            sweep: SweepHeader {
                axes: vec![AxisListing {
                    column: "k3".into(),
                    key: "chemistry.k3".into(),
                    values: vec!["1".into()],
                }],
                file: "s.toml".into(),
                name: "s".into(),
                replicates: 1,
                min_ended_cycles: Some(300),
                max_replicates: Some(40),
                seed: u64::MAX,
            },
            tasks: vec![TaskListing {
                dir: "k3=1/replicate=0".into(),
                index: 0,
                point: [("k3".to_owned(), "1".to_owned())].into(),
                replicate: 0,
                seed: 7,
            }],
        };
        let sweep = SweepDir::create(dir.path(), &listing).unwrap();
        assert_eq!(SweepDir::open(dir.path()).unwrap().listing().unwrap(), listing);
        assert_eq!(sweep.task(&listing.tasks[0]).root(), dir.path().join("k3=1/replicate=0"));
    }

    #[test]
    fn a_directory_without_its_file_is_not_opened() {
        let dir = tempfile::tempdir().unwrap();
        let e = RunDir::open(dir.path()).unwrap_err().to_string();
        assert!(e.contains("manifest.json"), "{e}");
        let e = SweepDir::open(dir.path()).unwrap_err().to_string();
        assert!(e.contains("sweep.json"), "{e}");
    }
}
