//! Parquet tables through polars, with the run's key fields as key-value metadata.

use std::path::Path;

use polars::prelude::{DataFrame, KeyValueMetadata, ParquetWriter, PolarsError};

use super::atomic::write_atomic;
use crate::error::Error;

/// Writes `df` to `path` atomically, with `metadata` as Parquet key-value metadata.
pub fn write_parquet(
    path: &Path,
    df: &mut DataFrame,
    metadata: &[(String, String)],
) -> Result<(), Error> {
    write_atomic(path, |w| {
        ParquetWriter::new(w)
            .with_key_value_metadata(Some(KeyValueMetadata::from_static(metadata.to_vec())))
            .finish(df)
            .map(|_| ())
            .map_err(|e| Error::Parquet { path: path.to_owned(), message: e.to_string() })
    })
}

/// Writes a table to `path` atomically one row group at a time: `fill` receives a function that
/// writes one group (a frame with the columns of `empty`). An empty table is written as `empty`.
pub fn write_parquet_groups(
    path: &Path,
    empty: DataFrame,
    metadata: &[(String, String)],
    fill: impl FnOnce(&mut dyn FnMut(DataFrame) -> Result<(), Error>) -> Result<(), Error>,
) -> Result<(), Error> {
    let fail = |e: PolarsError| Error::Parquet { path: path.to_owned(), message: e.to_string() };
    write_atomic(path, |w| {
        let mut groups = ParquetWriter::new(w)
            .with_key_value_metadata(Some(KeyValueMetadata::from_static(metadata.to_vec())))
            .batched(empty.schema())
            .map_err(fail)?;
        let mut written = 0;
        fill(&mut |group| {
            written += 1;
            groups.write_batch(&group).map_err(fail)
        })?;
        if written == 0 {
            groups.write_batch(&empty).map_err(fail)?;
        }
        groups.finish().map(|_| ()).map_err(fail)
    })
}
