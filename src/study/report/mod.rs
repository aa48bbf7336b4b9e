//! `protocell report DIR`: one self-contained HTML page of a run or a sweep (no network needed to
//! view it). For a run: the scenario and provenance, reliability by generation with intervals, the
//! cycle-time and birth-area distributions, size control, kin correlations, the lineage tree
//! coloured by dominant morphogen, the first founder's movie, and every failure with its ending
//! and time. For a sweep: reliability at every point and its map over the axes. Every number comes
//! from the statistics of `protocell stats` ([`super::stats`]), and every shown number carries its
//! key (`data-key`) and exact value (`data-value`), so that a test can read them back.

mod context;
mod plots;

use std::io::Write;
use std::path::PathBuf;

use minijinja::{Environment, Value};

use crate::error::Error;
use crate::output::atomic::write_atomic;
use crate::output::layout::SweepDir;
use crate::study::stats;

const PAGE: &str = include_str!("page.html");

/// `protocell report`.
#[derive(Debug, Clone)]
pub struct ReportRequest {
    pub dir: PathBuf,
    /// The HTML file [default: DIR/report.html].
    pub out: Option<PathBuf>,
    pub options: stats::Options,
}

impl ReportRequest {
    /// Writes the page and returns where.
    pub fn execute(self) -> Result<PathBuf, Error> {
        let context = if SweepDir::is_sweep(&self.dir) {
            context::sweep(&self.dir, self.options)?
        } else {
            context::run(&self.dir, self.options)?
        };
        let page = render(&context)?;
        let out = self.out.unwrap_or_else(|| self.dir.join("report.html"));
        write_atomic(&out, |w| {
            w.write_all(page.as_bytes())
                .map_err(|source| Error::Write { path: out.clone(), source })
        })?;
        Ok(out)
    }
}

/// A number as the page shows it: four significant digits (whole numbers up to 1e5 in full), "–"
/// for none.
fn number(v: Value) -> String {
    match f64::try_from(v) {
        Ok(0.0) => "0".to_owned(),
        Ok(x) if x.is_finite() && (x.abs() >= 1e5 || x.abs() < 1e-3) => format!("{x:.3e}"),
        Ok(x) if x.is_finite() => {
            let digits = (3 - x.abs().log10().floor().max(-3.0) as i32).max(0) as usize;
            format!("{x:.digits$}")
        }
        _ => "–".to_owned(),
    }
}

/// A number as the page's `data-value` carries it: exact (the shortest text that reads back as the
/// same f64), `null` for none.
fn exact(v: Value) -> String {
    match f64::try_from(v.clone()) {
        Ok(x) if v.is_integer() => format!("{}", x as i64),
        Ok(x) => format!("{x}"),
        Err(_) => "null".to_owned(),
    }
}

fn render(context: &serde_json::Value) -> Result<String, Error> {
    let failed = |e: minijinja::Error| Error::Internal {
        what: "report: the page template".into(),
        source: e.to_string().into(),
    };
    let mut env = Environment::new();
    env.add_filter("num", number);
    env.add_filter("exact", exact);
    env.add_template("page.html", PAGE).map_err(failed)?;
    env.get_template("page.html").map_err(failed)?.render(context).map_err(failed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_show_four_significant_digits() {
        let shown: Vec<String> =
            [0.93671, 274.9, 1.0, 0.0, 12345.6, 2.5e-5].map(|x| number(Value::from(x))).to_vec();
        assert_eq!(shown, ["0.9367", "274.9", "1.000", "0", "12346", "2.500e-5"]);
        assert_eq!(number(Value::from(())), "–");
        let exact: Vec<String> =
            [Value::from(0.1 + 0.2), Value::from(30), Value::from(())].map(exact).to_vec();
        assert_eq!(exact, ["0.30000000000000004", "30", "null"]);
    }
}
