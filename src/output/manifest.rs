//! `manifest.json`: what ran, on what input, and how it ended.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::SystemTime;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::atomic::write_bytes;
use crate::error::Error;
use crate::output::layout::RunDir;
use crate::population::share::Share;

/// The run's identity; its key fields also go into every Parquet file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Manifest {
    pub program: &'static str,
    pub version: &'static str,
    /// The commit the binary was built from (`git describe --always --dirty`), when it was built in
    /// a git checkout.
    pub git_commit: Option<&'static str>,
    pub command: String,
    pub scenario_name: String,
    pub scenario_file: String,
    pub scenario_sha256: String,
    pub scenario_text: String,
    pub seed: u64,
    pub threads: usize,
    /// Whether PNG frames are written (kept for `--resume`).
    pub frames: bool,
    /// When resumed: how many cells the journal already held.
    pub resumed_from: Option<usize>,
    /// When this process ran one share of the founders (`run --task I --tasks N`).
    pub share: Option<Share>,
    /// When written by `merge`: how many shares it joined.
    pub merged_from: Option<usize>,
    pub started: String,
    pub finished: Option<String>,
    pub status: RunStatus,
    /// When complete: the content digest of every output file ([`super::digest`]), by path relative
    /// to the run directory, for `protocell reproduce --hashes-only`.
    pub outputs: BTreeMap<String, String>,
}

/// Where a run stands, as its manifest says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// Started and not ended, or killed (then `run --resume` finishes it).
    Running,
    Complete,
    /// Stopped by an interrupt; what had finished is written.
    Interrupted,
    /// Stopped by an error.
    Failed,
}

impl std::fmt::Display for RunStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = match self {
            RunStatus::Running => "running",
            RunStatus::Complete => "complete",
            RunStatus::Interrupted => "interrupted",
            RunStatus::Failed => "failed",
        };
        f.write_str(name)
    }
}

impl Manifest {
    pub fn new(
        command: String,
        name: &str,
        file: &str,
        text: &str,
        seed: u64,
        threads: usize,
    ) -> Manifest {
        Manifest {
            program: env!("CARGO_PKG_NAME"),
            version: env!("CARGO_PKG_VERSION"),
            git_commit: option_env!("PROTOCELL_GIT_COMMIT"),
            command,
            scenario_name: name.to_owned(),
            scenario_file: file.to_owned(),
            scenario_sha256: hex(&Sha256::digest(text.as_bytes())),
            scenario_text: text.to_owned(),
            seed,
            threads,
            frames: false,
            resumed_from: None,
            share: None,
            merged_from: None,
            started: now(),
            finished: None,
            status: RunStatus::Running,
            outputs: BTreeMap::new(),
        }
    }

    /// Marks the run ended with `status`.
    pub fn finish(&mut self, status: RunStatus) {
        self.finished = Some(now());
        self.status = status;
    }

    /// The provenance fields copied into Parquet key-value metadata and the MCAP `provenance`
    /// metadata record (`protocell.git_commit` only when known).
    pub fn key_fields(&self) -> Vec<(String, String)> {
        [
            ("protocell.version", Some(self.version.to_owned())),
            ("protocell.git_commit", self.git_commit.map(str::to_owned)),
            ("protocell.scenario_name", Some(self.scenario_name.clone())),
            ("protocell.scenario_sha256", Some(self.scenario_sha256.clone())),
            ("protocell.seed", Some(self.seed.to_string())),
        ]
        .into_iter()
        .filter_map(|(k, v)| Some((k.to_owned(), v?)))
        .collect()
    }

    pub fn write(&self, path: &Path) -> Result<(), Error> {
        let text = serde_json::to_string_pretty(self).expect("a manifest serializes");
        write_bytes(path, text.as_bytes())
    }
}

/// What later commands read back from a run directory's manifest.json.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PriorRun {
    pub scenario_file: String,
    pub scenario_text: String,
    pub seed: u64,
    #[serde(default)]
    pub frames: bool,
    pub status: RunStatus,
    #[serde(default)]
    pub share: Option<Share>,
    #[serde(default)]
    pub version: String,
    #[serde(default)]
    pub outputs: BTreeMap<String, String>,
}

impl PriorRun {
    /// Reads DIR/manifest.json; an error names the file.
    pub fn read(dir: &Path) -> Result<PriorRun, Error> {
        let path = RunDir::new(dir).manifest();
        let fail = |reason: String| Error::Path { path: path.clone(), reason };
        let text = std::fs::read_to_string(&path)
            .map_err(|e| fail(format!("not a run directory: {e}")))?;
        serde_json::from_str(&text).map_err(|e| fail(format!("unreadable manifest: {e}")))
    }
}

fn now() -> String {
    humantime::format_rfc3339_seconds(SystemTime::now()).to_string()
}

pub(crate) fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
