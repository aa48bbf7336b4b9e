"""The phase diagram of a tiny sweep: the grid it draws is the reliability that `protocell stats` merged."""

import subprocess
import sys

import polars as pl

import phase_diagram
from conftest import BIN, ROOT
SWEEP = """
[sweep]
name = "tiny"
replicates = 1
[sweep.set]
"scenario.t_end_s" = 300.0
"population.mode" = "lineage"
[axes]
"membrane.doubling_time_s" = [250.0, 400.0]
"chemistry.k3" = [0.4, 0.6]
"""


def test_the_heat_map_shows_the_merged_reliability(tmp_path):
    (tmp_path / "tiny.toml").write_text(SWEEP)
    out = tmp_path / "out"
    subprocess.run([str(BIN), "sweep", str(tmp_path / "tiny.toml"), "--out", str(out)], check=True, capture_output=True)
    subprocess.run([str(BIN), "stats", str(out)], check=True, capture_output=True)
    table = pl.read_parquet(out / "reliability.parquet")
    xs, ys, z = phase_diagram.grid(table, "doubling_time_s", "k3", "reliability")
    assert xs == [250.0, 400.0] and ys == [0.4, 0.6]
    for row in table.iter_rows(named=True):
        expected = row["divided"] / row["ended"] if row["ended"] else None
        got = z[ys.index(row["k3"]), xs.index(row["doubling_time_s"])]
        assert (expected is None and got != got) or abs(got - expected) < 1e-12
    subprocess.run([sys.executable, str(ROOT / "analysis" / "phase_diagram.py"), str(out)], check=True)
    assert (out / "phase_diagram.png").stat().st_size > 1000
