//! Content digests of output files, and where two files' contents first differ.
//!
//! A digest covers what a reader sees, not how the file encodes it: a Parquet table's column names,
//! types and values (every value in its exact round-trip text; the key-value metadata is left out);
//! an MCAP file's schemas, topics, times and message payloads in order (the metadata records, which
//! hold start and end times, are left out); any other file's bytes. Digests read `sha256:<hex>`.
//! They are computed as the file streams, so that digesting a large run's outputs takes bounded
//! memory.

use std::io::Read;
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
            let df = ParquetReader::new(std::io::Cursor::new(bytes))
                .finish()
                .map_err(|e| unreadable(path, e))?;
            Ok(Content::Table(df))
        }
        Some("mcap") => {
            let messages = mcap::MessageStream::new(&bytes)
                .map_err(|e| unreadable(path, e))?
                .map(|m| {
                    let m = m.map_err(|e| unreadable(path, e))?;
                    let schema =
                        m.channel.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default();
                    Ok((
                        m.channel.topic.clone(),
                        schema,
                        m.log_time,
                        m.publish_time,
                        m.data.into_owned(),
                    ))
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

/// Rows of a table column hashed at a time (one slice read and turned into text at once).
const ROWS_PER_SLICE: usize = 1 << 16;

/// SHA-256 over length-prefixed fields.
struct Fields(Sha256);

impl Fields {
    fn field(&mut self, b: &[u8]) {
        self.0.update((b.len() as u64).to_le_bytes());
        self.0.update(b);
    }
}

/// The content digest of `path`, read as it streams: a table one slice of one column at a time, an
/// MCAP file one message at a time, other files in blocks.
pub fn digest(path: &Path) -> Result<String, Error> {
    let mut h = Fields(Sha256::new());
    let open = || std::fs::File::open(path).map_err(|e| unreadable(path, e));
    match path.extension().and_then(|e| e.to_str()) {
        Some("parquet") => hash_table(path, &mut h)?,
        Some("mcap") => {
            for m in mcap::io::MessageReader::new(std::io::BufReader::new(open()?)) {
                let m = m.map_err(|e| unreadable(path, e))?;
                h.field(m.channel.topic.as_bytes());
                h.field(m.channel.schema.as_ref().map_or(&b""[..], |s| s.name.as_bytes()));
                h.field(&m.log_time.to_le_bytes());
                h.field(&m.publish_time.to_le_bytes());
                h.field(&m.data);
            }
        }
        _ => {
            let mut file = open()?;
            let len = file.metadata().map_err(|e| unreadable(path, e))?.len();
            h.0.update(len.to_le_bytes());
            let mut block = vec![0u8; 1 << 16];
            loop {
                match file.read(&mut block).map_err(|e| unreadable(path, e))? {
                    0 => break,
                    n => h.0.update(&block[..n]),
                }
            }
        }
    }
    Ok(format!("sha256:{}", super::manifest::hex(&h.0.finalize())))
}

/// A table's column names, types and values as text, column by column.
fn hash_table(path: &Path, h: &mut Fields) -> Result<(), Error> {
    let fail = |e: polars::error::PolarsError| unreadable(path, e);
    let reader =
        || std::fs::File::open(path).map(ParquetReader::new).map_err(|e| unreadable(path, e));
    let mut first = reader()?;
    let names: Vec<String> =
        first.schema().map_err(fail)?.iter_names().map(|n| n.to_string()).collect();
    let rows = first.num_rows().map_err(fail)?;
    for name in names {
        let mut offset = 0;
        loop {
            let slice = reader()?
                .with_columns(Some(vec![name.clone()]))
                .with_slice(Some((offset, ROWS_PER_SLICE)))
                .finish()
                .map_err(fail)?;
            let [(name, dtype, values)] =
                <[ColumnText; 1]>::try_from(table_text(&slice).map_err(fail)?).map_err(|_| {
                    unreadable(path, format!("column {name} did not read as one column"))
                })?;
            if offset == 0 {
                h.field(name.as_bytes());
                h.field(dtype.as_bytes());
            }
            for v in values {
                h.field(v.as_deref().map_or(b"\0null".as_slice(), str::as_bytes));
            }
            offset += ROWS_PER_SLICE;
            if offset >= rows {
                break;
            }
        }
    }
    Ok(())
}

/// Where the contents of `a` and `b` first differ; `None` when they are the same.
pub fn difference(a: &Path, b: &Path) -> Result<Option<String>, Error> {
    if digest(a)? == digest(b)? {
        return Ok(None);
    }
    let (ca, cb) = (read(a)?, read(b)?);
    Ok(Some(match (&ca, &cb) {
        (Content::Table(x), Content::Table(y)) => {
            table_difference(x, y).map_err(|e| unreadable(a, e))?
        }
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
fn first_difference<T: PartialEq>(
    x: &[T],
    y: &[T],
    unit: &str,
    describe: impl Fn(&T) -> String,
) -> String {
    match x.iter().zip(y).position(|(p, q)| p != q) {
        Some(k) => format!("{unit} {} differs: {}", k + 1, describe(&x[k])),
        None => format!("{} {unit}s against {}", x.len(), y.len()),
    }
}

fn table_difference(x: &DataFrame, y: &DataFrame) -> Result<String, polars::error::PolarsError> {
    let (tx, ty) = (table_text(x)?, table_text(y)?);
    let names = |t: &[(String, String, Vec<Option<String>>)]| {
        t.iter().map(|c| (c.0.clone(), c.1.clone())).collect::<Vec<_>>()
    };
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
                return Ok(format!(
                    "row {row}, column {}: {} against {}",
                    cx.0,
                    show(&cx.2[row]),
                    show(&cy.2[row])
                ));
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
        crate::output::table::write_parquet(
            &path,
            &mut df,
            &[("protocell.seed".into(), seed.into())],
        )
        .unwrap();
        digest(&path).unwrap()
    }

    /// The slices of a long table hash as the whole table's text does.
    #[test]
    fn a_table_longer_than_a_slice_digests_as_one_piece() {
        let n = 2 * ROWS_PER_SLICE + 17;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 0.1).collect();
        let k: Vec<Option<u64>> = (0..n).map(|i| (i % 3 != 0).then_some(i as u64)).collect();
        let mut df = df!("x" => x, "k" => k).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        crate::output::table::write_parquet(&path, &mut df, &[]).unwrap();
        let mut whole = Fields(Sha256::new());
        for (name, dtype, values) in table_text(&df).unwrap() {
            whole.field(name.as_bytes());
            whole.field(dtype.as_bytes());
            for v in values {
                whole.field(v.as_deref().map_or(b"\0null".as_slice(), str::as_bytes));
            }
        }
        assert_eq!(
            digest(&path).unwrap(),
            format!("sha256:{}", crate::output::manifest::hex(&whole.0.finalize()))
        );
    }

    #[test]
    fn a_table_digest_sees_one_ulp_and_not_the_metadata() {
        let x = 0.1 + 0.2;
        assert_ne!(
            table_digest(&[x, 1.0], "1"),
            table_digest(&[0.3, 1.0], "1"),
            "0.30000000000000004 is not 0.3"
        );
        assert_ne!(table_digest(&[1.0, 1.0], "1"), table_digest(&[1.0, 1.0 + f64::EPSILON], "1"));
        assert_eq!(table_digest(&[x, 1.0], "1"), table_digest(&[x, 1.0], "2"));
    }
}
