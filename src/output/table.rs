//! Parquet tables through polars, with the run's key fields as key-value metadata.

use std::path::Path;

use polars::prelude::{DataFrame, KeyValueMetadata, ParquetWriter};

use super::atomic::write_atomic;
use crate::error::Error;

/// Writes `df` to `path` atomically, with `metadata` as Parquet key-value metadata.
pub fn write_parquet(path: &Path, df: &mut DataFrame, metadata: &[(String, String)]) -> Result<(), Error> {
    write_atomic(path, |w| {
        ParquetWriter::new(w)
            .with_key_value_metadata(Some(KeyValueMetadata::from_static(metadata.to_vec())))
            .finish(df)
            .map(|_| ())
            .map_err(|e| Error::Parquet { path: path.to_owned(), message: e.to_string() })
    })
}
