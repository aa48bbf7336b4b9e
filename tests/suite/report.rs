//! `protocell report`: the page of a run holds every section, needs no network, and the numbers it
//! carries are those of the statistics; a directory that is no run is an error naming it. (The
//! analysis tests open the page in Chromium.)

use std::process::Command;

use protocell::study::report::ReportRequest;
use protocell::study::run::{run, RunOptions};
use protocell::study::stats::{compute, Options};

use crate::common::scenario;

/// The `data-value` the page gives `key`, parsed.
fn shown(page: &str, key: &str) -> Option<f64> {
    let at = page.find(&format!("data-key=\"{key}\" data-value=\""))?;
    let rest = &page[at..];
    let value = rest.split("data-value=\"").nth(1)?.split('"').next()?;
    value.parse().ok()
}

#[test]
fn a_run_report_is_one_page_with_the_statistics() {
    let s = scenario(
        "[scenario]\nt_end_s = 600.0\n[population]\nmode = \"tree\"\nmax_generations = 2\n",
    );
    let tmp = tempfile::tempdir().unwrap();
    run(&s, &RunOptions { out_dir: Some(tmp.path().to_owned()), threads: 2, ..Default::default() })
        .unwrap();
    let options = Options { resamples: 50, ..Default::default() };
    let request = ReportRequest { dir: tmp.path().to_owned(), out: None, options };
    let page_path = request.execute().unwrap();
    assert_eq!(page_path, tmp.path().join("report.html"));
    let page = std::fs::read_to_string(&page_path).unwrap();
    for section in [
        "provenance",
        "measures",
        "generations",
        "distributions",
        "size",
        "tree",
        "movie",
        "failures",
    ] {
        assert!(page.contains(&format!("<h2 id=\"{section}\">")), "{section}");
    }
    // (An SVG's xmlns names a namespace, fetched by nobody.)
    for fetch in ["src=\"http", "href=\"http", "url(http", "@import"] {
        assert!(!page.contains(fetch), "no network needed: {fetch}");
    }
    assert!(page.contains("src=\"data:image/gif;base64,R0lGOD"), "the founder's movie inline");
    assert!(page.matches("<svg").count() >= 5, "the charts inline");
    let st = compute(tmp.path(), options).unwrap();
    let mut on_page = 0;
    for (key, m) in &st.measures {
        if page.contains(&format!("data-key=\"measures.{key}.n\"")) {
            on_page += 1;
            assert_eq!(shown(&page, &format!("measures.{key}.estimate")), m.estimate, "{key}");
            assert_eq!(shown(&page, &format!("measures.{key}.lo")), m.lo, "{key}");
            assert_eq!(shown(&page, &format!("measures.{key}.n")), Some(m.n as f64), "{key}");
        }
    }
    assert!(on_page >= 14, "the headline measures: {on_page}");
}

#[test]
fn a_report_of_a_directory_that_is_no_run_names_it() {
    let tmp = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_protocell"))
        .arg("report")
        .arg(tmp.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(&tmp.path().display().to_string()) && !err.contains("panicked"), "{err}");
    assert!(!tmp.path().join("report.html").exists());
}
