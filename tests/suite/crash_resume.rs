//! Crash safety: a run killed with SIGKILL, or stopped with SIGINT, leaves files that polars and
//! the mcap reader open; `run --resume` finishes it with the same result as an uninterrupted run.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use polars::prelude::{DataFrame, ParquetReader, SerReader};

use crate::common::{messages, same_outputs};

const BIN: &str = env!("CARGO_BIN_EXE_protocell");

/// A tree of two founders, three generations: about 30 cells, a few seconds on one thread.
const SCENARIO: &str = "[scenario]\nname = \"crash\"\nseed = 11\nt_end_s = 1000.0\n[membrane]\nrigid = false\n\
    [population]\nmode = \"tree\"\nfounders = 2\nmax_generations = 3\n[output]\nsample_interval_s = 5.0\n\
    snapshot_interval_s = 100.0\n";

/// A capped population past its cap from generation 3, where about one cycle in ten stalls and
/// its sampled-out sister stands in for it: killed, it leaves followed daughters whose stand-ins
/// exist only in the journal.
const STAND_INS: &str = "[scenario]\nname = \"stand-ins\"\nseed = 3\nt_end_s = 2500.0\n[membrane]\nrigid = false\n\
    [division]\nstall_doubling_times = 1.03\n[population]\nmode = \"capped\"\nfounders = 1\nmax_generations = 7\n\
    max_cells = 6\n[output]\nsample_interval_s = 50.0\n";

pub(crate) fn scenario_file(dir: &Path) -> PathBuf {
    written(dir, SCENARIO)
}

fn written(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("crash.toml");
    std::fs::write(&p, text).unwrap();
    p
}

pub(crate) fn start(scenario: &Path, out: &Path) -> Child {
    Command::new(BIN)
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--threads",
            "1",
        ])
        .args(["--checkpoint", "0"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

pub(crate) fn units(out: &Path) -> usize {
    std::fs::read_dir(out.join("journal")).map_or(0, |d| {
        d.filter(|e| e.as_ref().is_ok_and(|e| e.path().extension().is_some_and(|x| x == "unit")))
            .count()
    })
}

/// Waits until the journal of `out` holds `n` units (or the child ends).
pub(crate) fn wait_for_units(child: &mut Child, out: &Path, n: usize) {
    let deadline = Instant::now() + Duration::from_secs(120);
    while units(out) < n && child.try_wait().unwrap().is_none() {
        assert!(Instant::now() < deadline, "no progress");
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn table(dir: &Path, name: &str) -> DataFrame {
    ParquetReader::new(std::fs::File::open(dir.join(name)).unwrap()).finish().unwrap()
}

pub(crate) fn status(dir: &Path) -> String {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    v["status"].as_str().unwrap().to_owned()
}

/// The files of a stopped run open, and every cell they hold is a whole cell of the complete run.
pub(crate) fn readable(dir: &Path, whole: &Path) {
    table(dir, "divisions.parquet");
    table(dir, "timeseries.parquet");
    let _ = messages(dir);
    let (part, all) = (table(dir, "cells.parquet"), table(whole, "cells.parquet"));
    let ids = |df: &DataFrame| -> Vec<u64> {
        df.column("cell_id").unwrap().u64().unwrap().into_no_null_iter().collect()
    };
    let all_ids = ids(&all);
    for (i, id) in ids(&part).into_iter().enumerate() {
        let j = all_ids.iter().position(|&x| x == id).expect("a cell of the run");
        assert_eq!(part.get_row(i).unwrap(), all.get_row(j).unwrap(), "cell {id} differs");
    }
}

pub(crate) fn resume(dir: &Path) {
    let out = Command::new(BIN)
        .args(["run", "--resume", dir.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert!(out.status.success(), "resume: {}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(status(dir), "complete");
}

pub(crate) fn same_results(a: &Path, b: &Path) {
    same_outputs(a, b, "resumed against whole");
}

pub(crate) fn reference(tmp: &Path, scenario: &Path) -> PathBuf {
    let whole = tmp.join("whole");
    let status = start(scenario, &whole).wait().unwrap();
    assert!(status.success());
    whole
}

/// Kills runs of `scenario` after `depths(total units)` units each, checks their files and resumes
/// them.
fn killed_and_resumed(tmp: &Path, scenario: &Path, depths: impl Fn(usize) -> Vec<usize>) {
    let whole = reference(tmp, scenario);
    let total = units(&whole);
    for (k, at) in depths(total).into_iter().enumerate() {
        let out = tmp.join(format!("killed{k}"));
        let mut child = start(scenario, &out);
        wait_for_units(&mut child, &out, at.max(1).min(total));
        if at == 0 {
            // As early as the first files exist.
            while !out.join("run.mcap").exists() && child.try_wait().unwrap().is_none() {
                std::thread::sleep(Duration::from_millis(1));
            }
        }
        child.kill().unwrap();
        child.wait().unwrap();
        readable(&out, &whole);
        resume(&out);
        same_results(&whole, &out);
    }
}

#[test]
fn a_killed_run_leaves_readable_files_and_resumes_to_the_same_result() {
    let tmp = tempfile::tempdir().unwrap();
    // Kill at several depths: before any cell finished, early, and late in the run.
    killed_and_resumed(tmp.path(), &scenario_file(tmp.path()), |total| vec![0, 3, total * 2 / 3]);
}

#[test]
fn a_capped_run_killed_with_stand_ins_in_reserve_resumes_to_the_same_result() {
    let tmp = tempfile::tempdir().unwrap();
    killed_and_resumed(tmp.path(), &written(tmp.path(), STAND_INS), |total| {
        vec![total / 3, total / 2, total * 4 / 5]
    });
}

#[test]
fn sigint_stops_cleanly_and_the_run_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = scenario_file(tmp.path());
    let whole = reference(tmp.path(), &scenario);
    let out = tmp.path().join("interrupted");
    let mut child = start(&scenario, &out);
    wait_for_units(&mut child, &out, 4);
    // SAFETY: signalling a child process we own.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) }, 0);
    let end = child.wait_with_output().unwrap();
    assert_eq!(end.status.code(), Some(130), "{}", String::from_utf8_lossy(&end.stderr));
    let hint = format!("`protocell run --resume {}`", out.display());
    assert!(
        String::from_utf8_lossy(&end.stderr).contains(&hint),
        "the message names the directory"
    );
    assert_eq!(status(&out), "interrupted");
    readable(&out, &whole);
    let cells = table(&out, "cells.parquet");
    assert!(cells.height() >= 4, "the finished cells are written: {}", cells.height());
    resume(&out);
    same_results(&whole, &out);
}

#[test]
fn an_earlier_run_is_kept_unless_forced_and_an_unusable_directory_exits_2() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = tmp.path().join("tiny.toml");
    std::fs::write(&scenario, "[scenario]\nt_end_s = 5.0\n[membrane]\nrigid = true\n").unwrap();
    let out = tmp.path().join("out");
    let go = |extra: &[&str]| {
        Command::new(BIN)
            .args(["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
            .args(extra)
            .output()
            .unwrap()
    };
    assert!(go(&[]).status.success());
    let again = go(&[]);
    let err = String::from_utf8_lossy(&again.stderr);
    assert_eq!(again.status.code(), Some(2), "{err}");
    assert!(
        err.contains(out.to_str().unwrap()) && err.contains("--force") && err.lines().count() == 1,
        "{err}"
    );
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    assert!(go(&["--force"]).status.success());
    assert!(out.join("notes.txt").exists(), "--force removes only the run's own files");
    assert_eq!(status(&out), "complete");
    let file = tmp.path().join("a_file");
    std::fs::write(&file, "").unwrap();
    let under_file = file.join("out");
    let bad = Command::new(BIN)
        .args(["run", scenario.to_str().unwrap(), "--out", under_file.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{err}");
    assert!(err.contains("a_file") && !err.contains("panicked"), "{err}");
    let nothing = Command::new(BIN)
        .args(["run", "--resume", tmp.path().join("none").to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(nothing.status.code(), Some(2));
}

/// One writer per directory: while a run writes, a second `run` (even with --force) and a
/// `--resume` into the same directory exit 2 naming it and the first run's pid; once the first is
/// killed, the OS has released its lock and a new run may replace it.
#[test]
fn a_second_writer_is_refused_and_a_killed_writer_leaves_no_stale_lock() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = scenario_file(dir.path());
    let out = dir.path().join("out");
    let mut first = start(&scenario, &out);
    wait_for_units(&mut first, &out, 1);
    assert!(
        first.try_wait().unwrap().is_none(),
        "the first run ended before the test could race it"
    );
    let holder = format!("pid {}", first.id());
    let (s, o) = (scenario.to_str().unwrap(), out.to_str().unwrap());
    for args in
        [vec!["run", s, "--out", o, "--force", "--quiet"], vec!["run", "--resume", o, "--quiet"]]
    {
        let second = Command::new(BIN).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&second.stderr);
        assert_eq!(second.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(o) && err.contains(&holder), "{args:?}: {err}");
    }
    first.kill().unwrap();
    first.wait().unwrap();
    let again =
        Command::new(BIN).args(["run", s, "--out", o, "--force", "--quiet"]).output().unwrap();
    assert!(again.status.success(), "{}", String::from_utf8_lossy(&again.stderr));
}
