"""The phase diagram of a tiny sweep: the grid it draws is the reliability that `protocell stats` merged."""

import subprocess
import sys

import polars as pl

from protocell_analysis import lineage_stats, phase_diagram
from conftest import BIN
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
    table = phase_diagram.points(pl.read_parquet(out / "measures.parquet"), ["k3", "doubling_time_s"])
    xs, ys, cells = phase_diagram.grid(table, "doubling_time_s", "k3")
    assert xs == [250.0, 400.0] and ys == [0.4, 0.6]
    merged = pl.scan_parquet(str(out / "**" / "cells.parquet"), hive_partitioning=True).collect()
    for (i, j), (divided, ended, _) in cells.items():
        own = merged.filter(
            (pl.col("k3") == ys[i]) & (pl.col("doubling_time_s") == xs[j]) & (pl.col("generation") >= 1)
            & pl.col("fate").is_in(lineage_stats.ENDED)
        )
        assert (divided, ended) == ((own["fate"] == "divided").sum(), own.height)
    subprocess.run([sys.executable, "-m", "protocell_analysis", "phase-diagram", str(out)], check=True)
    assert (out / "phase_diagram.png").stat().st_size > 1000
