//! One population across processes: `run --task I --tasks N` runs a share of the founders into a
//! complete run directory, and `merge` joins the shares into the unsplit run's outputs.

use std::path::Path;
use std::process::Command;

use polars::prelude::*;

use crate::common::same_outputs;

const BIN: &str = env!("CARGO_BIN_EXE_protocell");

/// Three founders with one division each: a few seconds.
const SCENARIO: &str = "[scenario]\nname = \"split\"\nseed = 9\nt_end_s = 320.0\n[membrane]\nrigid = false\n\
    doubling_time_s = 200.0\n[population]\nmode = \"tree\"\nfounders = 3\nmax_generations = 1\n[output]\n\
    sample_interval_s = 10.0\nsnapshot_interval_s = 100.0\n";

fn protocell(args: &[&str]) -> (i32, String) {
    let out = Command::new(BIN).args(args).env_remove("SLURM_ARRAY_TASK_COUNT").output().unwrap();
    (out.status.code().unwrap(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn run(scenario: &Path, out: &Path, share: &[&str]) {
    let args = [
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--threads",
            "1",
        ][..],
        share,
    ];
    let (code, err) = protocell(&args.concat());
    assert_eq!(code, 0, "{share:?}: {err}");
}

fn founders(dir: &Path) -> Vec<u64> {
    let cells = ParquetReader::new(std::fs::File::open(dir.join("cells.parquet")).unwrap())
        .finish()
        .unwrap();
    let mut f: Vec<u64> =
        cells.column("founder_id").unwrap().u64().unwrap().into_no_null_iter().collect();
    f.dedup();
    f
}

#[test]
fn one_share_and_three_shares_merge_into_the_unsplit_run() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = tmp.path().join("split.toml");
    std::fs::write(&scenario, SCENARIO).unwrap();
    let (whole, one, three) =
        (tmp.path().join("whole"), tmp.path().join("one"), tmp.path().join("three"));
    run(&scenario, &whole, &[]);

    run(&scenario, &one, &["--task", "0", "--tasks", "1"]);
    assert_eq!(protocell(&["merge", one.to_str().unwrap()]).0, 0);
    same_outputs(&whole, &one, "one share merged");

    for task in ["0", "2"] {
        run(&scenario, &three, &["--task", task, "--tasks", "3"]);
    }
    let (code, err) = protocell(&["merge", three.to_str().unwrap()]);
    assert_eq!(code, 2, "a missing share is refused: {err}");
    assert!(err.contains("misses task-1-of-3"), "{err}");
    run(&scenario, &three, &["--task", "1", "--tasks", "3"]);
    assert_eq!(founders(&three.join("task-1-of-3")), [1], "task 1 of 3 runs founder 1 only");
    assert_eq!(protocell(&["merge", three.to_str().unwrap()]).0, 0);
    same_outputs(&whole, &three, "three shares merged");
    assert_eq!(founders(&three), [0, 1, 2]);

    let (code, err) =
        protocell(&["reproduce", three.to_str().unwrap(), "--hashes-only", "--threads", "2"]);
    assert_eq!(code, 0, "the merged run reproduces as one unsplit run: {err}");
    let (code, err) =
        protocell(&["run", scenario.to_str().unwrap(), "--task", "3", "--tasks", "3"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--task 3 must be below --tasks 3"), "{err}");
}
