"""The polars scripts against `protocell stats --json` on the same small run."""

import json
import subprocess

import pytest

import lineage_stats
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


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("run")
    (d / "s.toml").write_text(SCENARIO)
    subprocess.run([str(BIN), "run", str(d / "s.toml"), "--out", str(d / "out"), "--quiet"], check=True)
    return d / "out"


def test_python_stats_equal_rust_stats(run_dir):
    rust = json.loads(subprocess.run([str(BIN), "stats", str(run_dir), "--json"], check=True, capture_output=True, text=True).stdout)
    cells = lineage_stats.scan(run_dir, "cells.parquet")
    divisions = lineage_stats.scan(run_dir, "divisions.parquet")
    table = lineage_stats.per_generation(cells, divisions)
    totals = lineage_stats.summary(cells, divisions)
    assert totals["founders"] == rust["founders"] == 2
    assert totals["divisions"] == rust["divisions"]
    for key in ("segregated_fraction", "alternation_fraction", "mother_daughter_cycle_correlation"):
        if rust[key] is None:
            assert totals[key] is None
        else:
            assert totals[key] == pytest.approx(rust[key], rel=1e-9), key
    assert table.height == len(rust["generations"])
    for row, g in zip(table.to_dicts(), rust["generations"]):
        assert row["generation"] == g["generation"]
        assert row["cells"] == g["cells"]
        assert row["divided_fraction"] == pytest.approx(g["divided_fraction"])
        assert [row[f] for f in lineage_stats.FATES] == g["fates"]
        for key in ("cycle_mean_s", "cycle_std_s", "size_balance"):
            if g[key] is None:
                assert row[key] is None
            else:
                assert row[key] == pytest.approx(g[key], rel=1e-9), key
        assert row["lineage_survival"] == pytest.approx(g["lineage_survival"])


def test_a_directory_of_runs_is_read_as_one(run_dir, tmp_path):
    for k in (0, 1):
        part = tmp_path / f"replicate={k}"
        part.mkdir()
        for name in ("cells.parquet", "divisions.parquet"):
            (part / name).write_bytes((run_dir / name).read_bytes())
    cells = lineage_stats.scan(tmp_path, "cells.parquet").collect()
    assert cells.height == 2 * lineage_stats.scan(run_dir, "cells.parquet").collect().height
    assert sorted(cells["replicate"].unique().to_list()) == [0, 1]


def test_figures_are_written_and_not_empty(run_dir, tmp_path):
    import figures

    assert figures.main([str(run_dir), str(tmp_path)]) == 0
    for name in ("cycle_times.png", "reliability.png", "lineage_tree.png", "length_vs_law.png", "pressure_profile.png"):
        data = (tmp_path / name).read_bytes()
        assert data[:4] == b"\x89PNG" and len(data) > 5000, name
