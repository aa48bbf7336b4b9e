"""`protocell_analysis.stats` against `protocell stats --json` on the same runs: a tree, a tree with
failures, and a sweep."""

import json
import subprocess
import sys

import polars as pl
import pytest

from protocell_analysis import lineage_stats, stats
from protocell_analysis.load import scan
from conftest import BIN

SCENARIO = """
[scenario]
name = "pytest"
t_end_s = 700.0
[membrane]
rigid = false
[population]
mode = "tree"
founders = 2
max_generations = 2
"""


FAILING_SCENARIO = """
[scenario]
name = "pytest_failing"
t_end_s = 900.0
[membrane]
rigid = false
doubling_time_s = 100.0
[population]
mode = "tree"
founders = 3
max_generations = 2
"""


def run(d, text):
    (d / "s.toml").write_text(text)
    subprocess.run([str(BIN), "run", str(d / "s.toml"), "--out", str(d / "out"), "--quiet"], check=True)
    return d / "out"


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return run(tmp_path_factory.mktemp("run"), SCENARIO)


@pytest.fixture(scope="module")
def failing_run(tmp_path_factory):
    """A tree growing three times faster than the default: a cycle of generation 2 stalls."""
    return run(tmp_path_factory.mktemp("failing"), FAILING_SCENARIO)


def rust_stats(directory, *args):
    cmd = [str(BIN), "stats", str(directory), "--json", *args]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def flatten(tree: dict, prefix: str = "") -> dict:
    """Nested measures back to dotted keys (an interval is a dict with `estimate`)."""
    out = {}
    for k, v in tree.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and "estimate" not in v:
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def assert_same(py, rust, where="report"):
    if isinstance(rust, dict):
        assert set(py) == set(rust), f"{where}: keys {sorted(set(py) ^ set(rust))}"
        for k in rust:
            assert_same(py[k], rust[k], f"{where}.{k}")
    elif isinstance(rust, list):
        assert len(py) == len(rust), where
        for k, (a, b) in enumerate(zip(py, rust)):
            assert_same(a, b, f"{where}[{k}]")
    elif isinstance(rust, float):
        assert py == pytest.approx(rust, rel=1e-9, abs=1e-12), where
    else:
        assert py == rust, where


@pytest.mark.parametrize("from_generation", [0, 1])
def test_python_stats_equal_rust_stats(run_dir, from_generation):
    args = ["--from-generation", str(from_generation), "--resamples", "200", "--seed", "3"]
    rust = rust_stats(run_dir, *args)
    py = stats(run_dir, from_generation, resamples=200, seed=3)
    assert py["founders"] == rust["founders"] == 2
    bootstrapped = [k for k, v in flatten(py["measures"]).items() if v["method"] == "tree_bootstrap" and v["lo"] is not None]
    assert len(bootstrapped) > 20, "the run gives bootstrap intervals to compare"
    assert_same(py, rust)


def test_python_stats_equal_rust_stats_with_failures(failing_run):
    rust = rust_stats(failing_run, "--resamples", "200")
    fates = flatten(rust["measures"])
    failed = sum(fates[f"fates.{f}"]["estimate"] * fates[f"fates.{f}"]["n"] for f in lineage_stats.FAILURES)
    assert failed >= 1, "the scenario gives failed cycles to compare"
    assert_same(stats(failing_run, resamples=200), rust)


def test_splitmix_matches_the_reference_sequence():
    g = lineage_stats.SplitMix64(1234567)
    assert [g.next(), g.next()] == [6457827717110365317, 3203168211198807973]


def test_a_sweep_is_read_from_its_complete_tasks(run_dir, tmp_path):
    """load() of a sweep reads the tasks sweep.json lists whose manifest says complete, with the
    axes and replicate as columns: a running task and a listed task that never ran are left out."""
    from protocell_analysis import load
    manifest = json.loads((run_dir / "manifest.json").read_text())
    tasks = []
    for r, status in enumerate(["complete", "running", None, "complete"]):
        d = f"k3=0.5/replicate={r}"
        tasks.append({"dir": d, "index": r, "point": {"k3": "0.5"}, "replicate": r, "seed": r})
        if status is None:
            continue
        (tmp_path / d).mkdir(parents=True)
        for name in ("cells.parquet", "divisions.parquet"):
            (tmp_path / d / name).write_bytes((run_dir / name).read_bytes())
        (tmp_path / d / "manifest.json").write_text(json.dumps({**manifest, "status": status}))
    axes = [{"column": "k3", "key": "chemistry.k3", "values": ["0.5"]}]
    header = {"axes": axes, "file": "s.toml", "name": "s", "replicates": 1, "seed": 1}
    (tmp_path / "sweep.json").write_text(json.dumps({"sweep": header, "tasks": tasks}))
    cells = load(tmp_path).cells.collect()
    one = pl.read_parquet(run_dir / "cells.parquet").height
    assert cells.height == 2 * one
    assert sorted(cells["replicate"].unique().to_list()) == [0, 3]
    assert cells.schema["k3"] == pl.Float64 and cells.schema["replicate"] == pl.UInt32
    assert cells["k3"].unique().to_list() == [0.5]


def test_a_directory_of_runs_is_read_as_one(run_dir, tmp_path):
    for k in (0, 1):
        part = tmp_path / f"replicate={k}"
        part.mkdir()
        for name in ("cells.parquet", "divisions.parquet"):
            (part / name).write_bytes((run_dir / name).read_bytes())
    cells = scan(tmp_path, "cells.parquet").collect()
    assert cells.height == 2 * scan(run_dir, "cells.parquet").collect().height
    assert sorted(cells["replicate"].unique().to_list()) == [0, 1]


def test_the_alife_phylogeny_csv_matches_the_cells_table(run_dir):
    import csv

    rows = list(csv.DictReader(open(run_dir / "lineage_alife.csv", newline="")))
    cells = pl.read_parquet(run_dir / "cells.parquet").sort(["founder_id", "generation", "cell_id"])
    assert [int(r["id"]) for r in rows] == cells["cell_id"].to_list()
    for r, c in zip(rows, cells.iter_rows(named=True)):
        assert r["ancestor_list"] == ("[none]" if c["parent_id"] is None else f"[{c['parent_id']}]")
        assert float(r["origin_time"]) == c["birth_time_s"] and float(r["destruction_time"]) == c["end_time_s"]
        assert r["fate"] == c["fate"]
        if c["cycle_time_s"] is None:
            assert r["cycle_time_s"] == ""
        else:
            assert float(r["cycle_time_s"]) == pytest.approx(c["cycle_time_s"], rel=1e-12)
    table = pl.read_csv(run_dir / "lineage_alife.csv")
    assert table.height == cells.height and table["origin_time"].dtype == pl.Float64


TINY_SWEEP = """
[sweep]
name = "tiny"
seed = 4
replicates = 2
[sweep.set]
"scenario.t_end_s" = 500.0
"population.mode" = "tree"
"population.max_generations" = 2
[axes]
"chemistry.k3" = [0.4, 0.6]
"""


def test_python_sweep_stats_equal_rust_sweep_stats(tmp_path):
    (tmp_path / "tiny.toml").write_text(TINY_SWEEP)
    out = tmp_path / "out"
    subprocess.run([str(BIN), "sweep", str(tmp_path / "tiny.toml"), "--out", str(out)], check=True, capture_output=True)
    args = ["--resamples", "100", "--seed", "5"]
    rust = rust_stats(out, *args)
    command = [sys.executable, "-m", "protocell_analysis", "stats", str(out), *args]
    py = json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout)
    key = lambda r: sorted(r["point"].items())
    rust, py = sorted(rust, key=key), sorted(py, key=key)
    assert [r["point"]["k3"] for r in rust] == [0.4, 0.6]
    assert_same(py, rust, "sweep")
