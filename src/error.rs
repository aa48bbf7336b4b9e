//! Typed errors of the library. The CLI maps [`Error::Input`] to exit code 2 and the rest to 1.
//! An error with a cause returns it from `source()` and leaves it out of its own message, so that
//! the CLI, which prints the whole chain, names it once.

use std::path::PathBuf;

/// A scenario that cannot be used, with the file, key and value at fault.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{file}: cannot read the scenario")]
    Read {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}: {message}")]
    Syntax { file: String, line: usize, message: String },
    #[error("{file}: key `{key}` = {value}: {reason}")]
    Invalid { file: String, key: String, value: String, reason: String },
}

/// A rejected value, before the file name is known (see [`Invalid::in_file`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Invalid {
    pub key: String,
    pub value: String,
    pub reason: String,
}

impl Invalid {
    pub fn new(key: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> Self {
        Self { key: key.into(), value: value.to_string(), reason: reason.into() }
    }

    pub fn in_file(self, file: &str) -> ScenarioError {
        ScenarioError::Invalid {
            file: file.to_owned(),
            key: self.key,
            value: self.value,
            reason: self.reason,
        }
    }
}

/// Any failure of a library operation.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: scenario, flags or paths. Exit code 2.
    #[error(transparent)]
    Input(#[from] ScenarioError),
    /// A path given by the user that cannot be used. Exit code 2.
    #[error("{path}: {reason}")]
    Path { path: PathBuf, reason: String },
    /// A command-line flag with a value that cannot be used. Exit code 2.
    #[error("{flag}: {reason}")]
    Usage { flag: String, reason: String },
    /// Writing an output file failed.
    #[error("{path}: cannot write")]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The Parquet encoder failed.
    #[error("{path}: cannot encode Parquet: {message}")]
    Parquet { path: PathBuf, message: String },
    /// The scenario's chemistry has no positive homogeneous steady state (`dispersion`). Exit code
    /// 2.
    #[error("{file}: the chemistry has no homogeneous steady state with both morphogens positive")]
    NoSteadyState { file: String },
    /// Not enough free disk space for the next write. Exit code 1; the journal is intact.
    #[error("{path}: not enough disk space: {needed_mb} MB needed, {available_mb} MB free; free some, then `protocell run --resume`")]
    DiskSpace { path: PathBuf, needed_mb: u64, available_mb: u64 },
    /// The run was asked to stop (an interrupt); what had finished is written.
    #[error("interrupted")]
    Interrupted,
    /// The numerics failed in a way that is not a property of the input.
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// A failure that is neither the input's nor the numerics': the thread pool, an encoder, a
    /// table library, two cells with one id. Exit code 1.
    #[error("{what}")]
    Internal {
        what: String,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

impl Error {
    /// Whether the error is the user's input (exit code 2) rather than an internal failure (1).
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            Error::Input(_)
                | Error::Path { .. }
                | Error::Usage { .. }
                | Error::NoSteadyState { .. }
        )
    }
}
