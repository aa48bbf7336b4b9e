//! Content digests of output files, and where two files' contents first differ.
//!
//! A digest covers what a reader sees, not how the file encodes it: a Parquet table's column names,
//! types and values (every value in its exact round-trip text; the key-value metadata is left out);
//! an MCAP file's schemas, topics, times and message payloads in order (the metadata records, which
//! hold start and end times, are left out); any other file's bytes. Digests read `sha256:<hex>`.

use std::path::Path;

use polars::prelude::{DataFrame, DataType, ParquetReader, SerReader};
use sha2::{Digest, Sha256};

use crate::error::Error;

/// What a file holds, in the form that is compared.
enum Content {
    Table(DataFrame),
    /// (topic, schema name, log time, publish time, payload) of every message, in file order.
    Messages(Vec<(String, String, u64, u64, Vec<u8>)>),
    Bytes(Vec<u8>),
}

fn unreadable(path: &Path, reason: impl std::fmt::Display) -> Error {
    Error::Path { path: path.to_owned(), reason: format!("unreadable: {reason}") }
}

fn read(path: &Path) -> Result<Content, Error> {
    let bytes = std::fs::read(path).map_err(|e| unreadable(path, e))?;
    match path.extension().and_then(|e| e.to_str()) {
        Some("parquet") => {
            let df = ParquetReader::new(std::io::Cursor::new(bytes)).finish().map_err(|e| unreadable(path, e))?;
            Ok(Content::Table(df))
        }
        Some("mcap") => {
            let messages = mcap::MessageStream::new(&bytes)
                .map_err(|e| unreadable(path, e))?
                .map(|m| {
                    let m = m.map_err(|e| unreadable(path, e))?;
                    let schema = m.channel.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default();
                    Ok((m.channel.topic.clone(), schema, m.log_time, m.publish_time, m.data.into_owned()))
                })
                .collect::<Result<_, Error>>()?;
            Ok(Content::Messages(messages))
        }
        _ => Ok(Content::Bytes(bytes)),
    }
}

/// A column's name, type and values as text (null as `None`).
type ColumnText = (String, String, Vec<Option<String>>);

/// Every value of `df` as text, column by column.
fn table_text(df: &DataFrame) -> Result<Vec<ColumnText>, polars::error::PolarsError> {
    df.columns()
        .iter()
        .map(|c| {
            let text = c.cast(&DataType::String)?;
            let values = text.str()?.iter().map(|v| v.map(str::to_owned)).collect();
            Ok((c.name().to_string(), c.dtype().to_string(), values))
        })
        .collect()
}

fn hash_content(path: &Path, content: &Content) -> Result<String, Error> {
    let mut h = Sha256::new();
    let mut field = |b: &[u8]| {
        h.update((b.len() as u64).to_le_bytes());
        h.update(b);
    };
    match content {
        Content::Table(df) => {
            for (name, dtype, values) in table_text(df).map_err(|e| unreadable(path, e))? {
                field(name.as_bytes());
                field(dtype.as_bytes());
                for v in values {
                    field(v.as_deref().map_or(b"\0null".as_slice(), str::as_bytes));
                }
            }
        }
        Content::Messages(messages) => {
            for (topic, schema, log, publish, data) in messages {
                field(topic.as_bytes());
                field(schema.as_bytes());
                field(&log.to_le_bytes());
                field(&publish.to_le_bytes());
                field(data);
            }
        }
        Content::Bytes(b) => field(b),
    }
    Ok(format!("sha256:{}", super::manifest::hex(&h.finalize())))
}

/// The content digest of `path`.
pub fn digest(path: &Path) -> Result<String, Error> {
    hash_content(path, &read(path)?)
}

/// Where the contents of `a` and `b` first differ; `None` when they are the same.
pub fn difference(a: &Path, b: &Path) -> Result<Option<String>, Error> {
    let (ca, cb) = (read(a)?, read(b)?);
    if hash_content(a, &ca)? == hash_content(b, &cb)? {
        return Ok(None);
    }
    Ok(Some(match (&ca, &cb) {
        (Content::Table(x), Content::Table(y)) => table_difference(x, y).map_err(|e| unreadable(a, e))?,
        (Content::Messages(x), Content::Messages(y)) => {
            first_difference(x, y, "message", |m| format!("{} at log time {} ns", m.0, m.2))
        }
        (Content::Bytes(x), Content::Bytes(y)) => {
            let (x, y) = (String::from_utf8_lossy(x), String::from_utf8_lossy(y));
            let (x, y): (Vec<&str>, Vec<&str>) = (x.lines().collect(), y.lines().collect());
            first_difference(&x, &y, "line", |l| l.chars().take(60).collect())
        }
        _ => "different kinds of content".to_owned(),
    }))
}

/// The first `unit` (counted from 1) at which `x` and `y` differ, with `describe` of it in `x`.
fn first_difference<T: PartialEq>(x: &[T], y: &[T], unit: &str, describe: impl Fn(&T) -> String) -> String {
    match x.iter().zip(y).position(|(p, q)| p != q) {
        Some(k) => format!("{unit} {} differs: {}", k + 1, describe(&x[k])),
        None => format!("{} {unit}s against {}", x.len(), y.len()),
    }
}

fn table_difference(x: &DataFrame, y: &DataFrame) -> Result<String, polars::error::PolarsError> {
    let (tx, ty) = (table_text(x)?, table_text(y)?);
    let names =
        |t: &[(String, String, Vec<Option<String>>)]| t.iter().map(|c| (c.0.clone(), c.1.clone())).collect::<Vec<_>>();
    if names(&tx) != names(&ty) {
        return Ok(format!("columns {:?} against {:?}", names(&tx), names(&ty)));
    }
    if x.height() != y.height() {
        return Ok(format!("{} rows against {}", x.height(), y.height()));
    }
    for row in 0..x.height() {
        for (cx, cy) in tx.iter().zip(&ty) {
            if cx.2[row] != cy.2[row] {
                let show = |v: &Option<String>| v.clone().unwrap_or_else(|| "null".to_owned());
                return Ok(format!("row {row}, column {}: {} against {}", cx.0, show(&cx.2[row]), show(&cy.2[row])));
            }
        }
    }
    Ok("the same values in another layout".to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use polars::prelude::df;

    fn table_digest(values: &[f64], seed: &str) -> String {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        let mut df = df!("x" => values, "k" => [1u64, 2]).unwrap();
        crate::output::table::write_parquet(&path, &mut df, &[("protocell.seed".into(), seed.into())]).unwrap();
        digest(&path).unwrap()
    }

    #[test]
    fn a_table_digest_sees_one_ulp_and_not_the_metadata() {
        let x = 0.1 + 0.2;
        assert_ne!(table_digest(&[x, 1.0], "1"), table_digest(&[0.3, 1.0], "1"), "0.30000000000000004 is not 0.3");
        assert_ne!(table_digest(&[1.0, 1.0], "1"), table_digest(&[1.0, 1.0 + f64::EPSILON], "1"));
        assert_eq!(table_digest(&[x, 1.0], "1"), table_digest(&[x, 1.0], "2"));
    }
}
