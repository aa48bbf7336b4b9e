//! Sweeps: the same sweep run as one task and as four gives the same merged results; complete tasks
//! are skipped on rerun; `stats --json` gives every point's statistics and `--parquet` makes its
//! directory; a bad axis names the file and key.

use std::path::Path;
use std::process::Command;

use polars::prelude::{DataFrame, ParquetReader, SerReader};

const BIN: &str = env!("CARGO_BIN_EXE_protocell");

const SWEEP: &str = "[sweep]\nname = \"tiny\"\nseed = 4\nreplicates = 2\n[sweep.set]\n\"scenario.t_end_s\" = 400.0\n\
    \"population.mode\" = \"lineage\"\n\"population.max_generations\" = 40\n[axes]\n\
    \"membrane.doubling_time_s\" = [250.0, 400.0]\n\"chemistry.k3\" = [0.4, 0.6]\n";

fn sweep(args: &[&str]) -> std::process::Output {
    Command::new(BIN).arg("sweep").args(args).args(["--threads", "1"]).output().unwrap()
}

fn parquet(path: &Path) -> DataFrame {
    ParquetReader::new(std::fs::File::open(path).unwrap()).finish().unwrap()
}

fn stats(dir: &Path) -> DataFrame {
    let out = Command::new(BIN).args(["stats", dir.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(!table.contains('…'), "the printed table elides nothing:\n{table}");
    parquet(&dir.join("reliability.parquet"))
}

#[test]
fn one_task_and_four_tasks_give_the_same_merged_results() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("tiny.toml");
    std::fs::write(&file, SWEEP).unwrap();
    let (one, four) = (tmp.path().join("one"), tmp.path().join("four"));
    let f = file.to_str().unwrap();
    assert!(sweep(&[f, "--out", one.to_str().unwrap()]).status.success());
    for i in 0..4 {
        let i = i.to_string();
        let out = sweep(&[f, "--out", four.to_str().unwrap(), "--task", &i, "--tasks", "4"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        assert!(String::from_utf8_lossy(&out.stdout).contains("this share 2: 2 run"));
    }
    let (a, b) = (stats(&one), stats(&four));
    assert_eq!(a.height(), 4, "{a}");
    assert!(a.equals_missing(&b), "{a}\n{b}");
    // `--parquet DIR` puts the tables in DIR, made if it does not exist.
    let elsewhere = tmp.path().join("tables/of/one");
    let out = Command::new(BIN)
        .args(["stats", one.to_str().unwrap(), "--parquet", elsewhere.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(parquet(&elsewhere.join("reliability.parquet")).equals_missing(&a));
    let survival = |d: &Path| parquet(&d.join("survival.parquet"));
    assert!(survival(&one).equals_missing(&survival(&four)), "survival differs");
    assert!(survival(&one).height() > 0);
    let task = "doubling_time_s=400/k3=0.6/replicate=1";
    let task = if one.join(task).exists() {
        task.to_owned()
    } else {
        "k3=0.6/doubling_time_s=400/replicate=1".to_owned()
    };
    for name in ["cells.parquet", "divisions.parquet", "timeseries.parquet"] {
        assert!(
            parquet(&one.join(&task).join(name))
                .equals_missing(&parquet(&four.join(&task).join(name))),
            "{name}"
        );
    }
    // `--json`: every point's statistics, their divisions summing to the reliability table's, and
    // each point's reliability (cycles of generation >= 1) with its interval the table's.
    let out = Command::new(BIN)
        .args(["stats", one.to_str().unwrap(), "--json", "--resamples", "20"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let points = json.as_array().unwrap();
    assert_eq!(points.len(), 4, "{json}");
    assert!(points
        .iter()
        .all(|p| p["point"]["k3"].is_number() && p["point"]["doubling_time_s"].is_number()));
    let divisions: u64 = points.iter().map(|p| p["divisions"].as_u64().unwrap()).sum();
    let column = |name: &str| -> Vec<Option<f64>> {
        let c = a.column(name).unwrap().cast(&polars::prelude::DataType::Float64).unwrap();
        c.f64().unwrap().iter().collect()
    };
    let in_table: f64 = column("divisions").iter().flatten().sum();
    assert_eq!(divisions as f64, in_table, "JSON and reliability.parquet count the same divisions");
    let (td, k3, ended, lo) =
        (column("doubling_time_s"), column("k3"), column("ended"), column("lo"));
    for p in points {
        let at = (p["point"]["doubling_time_s"].as_f64(), p["point"]["k3"].as_f64());
        let row = (0..td.len()).find(|&k| (td[k], k3[k]) == at).expect("the point's row");
        let r = &p["measures"]["fates"]["divided"];
        assert_eq!((r["n"].as_f64(), r["lo"].as_f64()), (ended[row], lo[row]), "{at:?}");
    }
    let again = sweep(&[f, "--out", one.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&again.stdout).contains("8 already complete"), "{:?}", again);
}

#[test]
fn replicates_have_their_own_seeds_and_a_bad_axis_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("tiny.toml");
    std::fs::write(&file, SWEEP).unwrap();
    let sw = protocell::study::sweep::Sweep::from_file(&file).unwrap();
    let tasks = sw.tasks().unwrap();
    assert_eq!(tasks.len(), 8);
    let mut seeds: Vec<u64> = tasks.iter().map(|t| t.seed).collect();
    seeds.sort();
    seeds.dedup();
    assert_eq!(seeds.len(), 8, "every task its own seed");
    for (rule, why) in [("", "applies only"), ("min_ended_cycles = 10\n", "[sweep.replicates = 2")]
    {
        let bad = tmp.path().join("rule.toml");
        let text = SWEEP.replace("[sweep.set]", &format!("{rule}max_replicates = 1\n[sweep.set]"));
        std::fs::write(&bad, text).unwrap();
        let err = protocell::study::sweep::Sweep::from_file(&bad).unwrap_err().to_string();
        assert!(err.contains("rule.toml") && err.contains("sweep.max_replicates"), "{err}");
        assert!(err.contains(why), "{err}");
    }
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, SWEEP.replace("[250.0, 400.0]", "[250.0, -1.0]")).unwrap();
    let out = sweep(&[bad.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("bad.toml") && err.contains("membrane.doubling_time_s") && err.contains("-1"),
        "{err}"
    );
}

/// A sweep with `min_ended_cycles` adds replicates to a point, in order, until its ended cycles
/// reach the rule or the point has `max_replicates`, and no more: founders followed for one cycle
/// give `founders` ended cycles per replicate, so 4 founders need 2 replicates for 6 cycles and 1
/// founder stops short at 5. Split into two shares on two threads it writes the same tasks, and a
/// rerun runs nothing.
#[test]
fn replicates_are_added_until_a_point_has_its_ended_cycles() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("adaptive.toml");
    let text = "[sweep]\nname = \"adaptive\"\nseed = 3\nreplicates = 1\nmin_ended_cycles = 6\n\
        max_replicates = 5\n[sweep.set]\n\"scenario.t_end_s\" = 400.0\n\"population.mode\" = \"tree\"\n\
        \"population.max_generations\" = 0\n[axes]\n\"population.founders\" = [1, 4]\n";
    std::fs::write(&file, text).unwrap();
    let f = file.to_str().unwrap();
    let (one, two) = (tmp.path().join("one"), tmp.path().join("two"));
    let out = sweep(&[f, "--out", one.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("7 run") && stdout.contains("3 not needed"), "{stdout}");
    assert!(stdout.contains("founders=1: 5 ended cycles in 5 replicates, short of 6"), "{stdout}");
    let ran = |dir: &Path, founders: u32| -> Vec<u32> {
        (0..5)
            .filter(|r| {
                dir.join(format!("founders={founders}/replicate={r}/cells.parquet")).is_file()
            })
            .collect()
    };
    assert_eq!((ran(&one, 1), ran(&one, 4)), (vec![0, 1, 2, 3, 4], vec![0, 1]));
    let ended = |dir: &Path, founders: u32| -> usize {
        ran(dir, founders)
            .iter()
            .map(|r| {
                let cells =
                    parquet(&dir.join(format!("founders={founders}/replicate={r}/cells.parquet")));
                let fate = cells.column("fate").unwrap().str().unwrap().clone();
                fate.iter()
                    .flatten()
                    .filter(|f| !["alive", "unfollowed", "sampled_out"].contains(f))
                    .count()
            })
            .sum()
    };
    assert_eq!((ended(&one, 1), ended(&one, 4)), (5, 8));
    for i in ["0", "1"] {
        let out = Command::new(BIN)
            .args([
                "sweep",
                f,
                "--out",
                two.to_str().unwrap(),
                "--task",
                i,
                "--tasks",
                "2",
                "--threads",
                "2",
            ])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    for (founders, r) in [(1, 4), (4, 1)] {
        let task = format!("founders={founders}/replicate={r}/cells.parquet");
        assert!(parquet(&one.join(&task)).equals_missing(&parquet(&two.join(&task))), "{task}");
    }
    assert_eq!((ran(&two, 1), ran(&two, 4)), (vec![0, 1, 2, 3, 4], vec![0, 1]));
    let again =
        String::from_utf8_lossy(&sweep(&[f, "--out", one.to_str().unwrap()]).stdout).into_owned();
    assert!(again.contains("0 run") && again.contains("7 already complete"), "{again}");
    // Another rule into the same directory would mix its replicates with these: refused.
    std::fs::write(&file, text.replace("min_ended_cycles = 6", "min_ended_cycles = 3")).unwrap();
    let out = sweep(&[f, "--out", one.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("holds a sweep with other"), "{err}");
}
