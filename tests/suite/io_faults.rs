//! Injected I/O errors at every write site of a run, one site and one failing write at a time
//! (`PROTOCELL_INJECT_FAULT=SITE:N`, src/output/fault.rs), at many points of the run: the run stops
//! with exit 1 and an error naming the file, every output present reads in its reader, no temporary
//! file is left, and `--resume` without the fault gives the uninterrupted run's outputs.

use std::path::Path;
use std::process::Command;

use protocell::output::layout::RunDir;

use crate::crash_resume::{reference, same_results};
use crate::disk_full::present_outputs_read;
use crate::kills::finish;

const BIN: &str = env!("CARGO_BIN_EXE_protocell");

/// One founder over three generations, 700 s: 7 cells, four of them alive at the end (so the final
/// pictures are written), well under a second on one thread. Each fault costs a run and a resume,
/// so the run is small, yet it writes at every site.
const SCENARIO: &str = "[scenario]\nname = \"faults\"\nseed = 11\nt_end_s = 700.0\n[membrane]\nrigid = false\n\
    [population]\nmode = \"tree\"\nfounders = 1\nmax_generations = 3\n[output]\nsample_interval_s = 5.0\n\
    snapshot_interval_s = 100.0\n";

/// Every site a run writes at: each output file, the manifest, a journal unit, the spill file, the
/// lock and the final pictures (this run writes no frames).
fn sites() -> Vec<&'static str> {
    let others = [RunDir::MANIFEST, "unit", RunDir::SPILL, RunDir::LOCK, "pictures"];
    RunDir::OUTPUT_FILES.into_iter().chain(others).collect()
}

/// The failing writes tried at each site, until one is past the run's last write there.
const WRITES: [u64; 7] = [1, 2, 3, 5, 8, 13, 30];

/// What a run with the `n`-th write at `site` failing did: `None` if it completed (the site has
/// fewer writes), else its stderr.
fn faulty_run(scenario: &Path, out: &Path, site: &str, n: u64) -> Option<String> {
    let end = Command::new(BIN)
        .args(["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(["--quiet", "--threads", "1", "--checkpoint", "0"])
        .env("PROTOCELL_INJECT_FAULT", format!("{site}:{n}"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&end.stderr).into_owned();
    let fired = err.contains(&format!("injected fault at write {n} of {site}"));
    if end.status.success() {
        assert!(!fired, "{site}:{n}: the failed write went unnoticed: {err}");
        return None;
    }
    assert_eq!(end.status.code(), Some(1), "{site}:{n}: {err}");
    assert!(err.contains(&format!("injected fault at write {n} of {site}")), "{site}:{n}: {err}");
    assert!(!err.contains("panicked"), "{site}:{n}: {err}");
    Some(err)
}

#[test]
fn an_io_error_at_any_write_stops_cleanly_and_resumes_to_the_same_result() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = tmp.path().join("faults.toml");
    std::fs::write(&scenario, SCENARIO).unwrap();
    let whole = reference(tmp.path(), &scenario);
    let mut tried = Vec::new();
    for site in sites() {
        for n in WRITES {
            let out = tmp.path().join(format!("{}-{n}", site.trim_start_matches('.')));
            let Some(err) = faulty_run(&scenario, &out, site, n) else {
                same_results(&whole, &out);
                break;
            };
            let file = if site == "unit" { ".unit" } else { site };
            let named = err.lines().any(|l| {
                l.starts_with("error:")
                    && l.contains(&out.display().to_string())
                    && l.contains(file)
            });
            assert!(named, "{site}:{n}: the error names the file: {err}");
            present_outputs_read(&out);
            if !out.join("manifest.json").exists() {
                // The run stopped before its first manifest: the directory holds no output.
                let left: Vec<_> = std::fs::read_dir(&out).unwrap().flatten().collect();
                assert!(
                    left.iter().all(|e| e.file_name() == ".lock" || e.file_name() == "journal"),
                    "{site}:{n}: {left:?}"
                );
            }
            finish(&out, &scenario);
            same_results(&whole, &out);
            tried.push(format!("{site}:{n}"));
        }
    }
    println!("{} faults injected and survived: {}", tried.len(), tried.join(" "));
    for site in sites() {
        let at_site = |t: &&String| t.starts_with(&format!("{site}:"));
        assert!(tried.iter().any(|t| at_site(&t)), "no fault was injected at {site}: {tried:?}");
    }
}
