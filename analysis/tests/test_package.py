"""The package's functions on a small tree run and a sweep: load, tree, the polars expressions, the
figures and the command line."""

import json
import subprocess
import sys

import polars as pl
import pytest
from matplotlib.figure import Figure

import protocell_analysis as pa
from protocell_analysis import expressions as ex
from protocell_analysis import figures
from conftest import BIN
from test_stats import SCENARIO, TINY_SWEEP, run


# Long enough for divided daughters of divided mothers of generation 1.
LONGER = SCENARIO.replace("t_end_s = 700.0", "t_end_s = 1200.0").replace("max_generations = 2", "max_generations = 3")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return run(tmp_path_factory.mktemp("package"), LONGER)


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    """Two points, two replicates each, long enough for cycles of generation 2 to end."""
    d = tmp_path_factory.mktemp("sweep")
    longer = TINY_SWEEP.replace('"scenario.t_end_s" = 500.0', '"scenario.t_end_s" = 1000.0')
    (d / "tiny.toml").write_text(longer.replace('"population.max_generations" = 2', '"population.max_generations" = 3'))
    subprocess.run([str(BIN), "sweep", str(d / "tiny.toml"), "--out", str(d / "out")], check=True, capture_output=True)
    return d / "out"


def test_load_gives_typed_lazy_frames_and_the_manifest(run_dir):
    r = pa.load(run_dir)
    assert r.kind == "run" and r.axes == []
    assert isinstance(r.cells, pl.LazyFrame)
    schema = r.cells.collect_schema()
    assert schema["cell_id"] == pl.UInt64 and schema["generation"] == pl.UInt32 and schema["fate"] == pl.String
    assert r.divisions.collect_schema()["time_s"] == pl.Float64
    assert r.timeseries.collect().height > 0
    manifest = json.loads((run_dir / "manifest.json").read_text())
    assert r.provenance["scenario_sha256"] == manifest["scenario_sha256"]


def test_a_sweep_reads_as_one_frame_with_its_points_as_columns(sweep_dir):
    r = pa.load(sweep_dir)
    assert r.kind == "sweep" and r.axes == ["k3"]
    cells = r.cells.collect()
    assert cells.schema["k3"] == pl.Float64 and cells.schema["replicate"] == pl.UInt32
    assert sorted(cells["k3"].unique().to_list()) == [0.4, 0.6]
    parts = sorted(sweep_dir.rglob("cells.parquet"))
    assert cells.height == sum(pl.read_parquet(p).height for p in parts) and len(parts) == 4
    assert r.provenance["sweep"]["name"] == "tiny"


def test_tree_carries_the_nhx_attributes_of_every_cell(run_dir):
    cells = pl.read_parquet(run_dir / "cells.parquet")
    trees = pa.tree(run_dir)
    assert len(trees) == cells["founder_id"].n_unique()
    clades = [c for t in trees for c in t.find_clades()]
    assert len(clades) == cells.height
    by_id = {r["cell_id"]: r for r in cells.iter_rows(named=True)}
    for c in clades:
        row = by_id[int(c.name.lstrip("c"))]
        assert c.nhx["fate"] == row["fate"] and c.nhx["generation"] == row["generation"]
    dendro = pa.tree(run_dir, library="dendropy")
    assert len(dendro) == len(trees)
    with pytest.raises(ValueError, match="library"):
        pa.tree(run_dir, library="ete")


def test_reliability_by_generation_in_polars_equals_the_report(run_dir):
    mine = ex.reliability_by_generation(pa.load(run_dir).cells)
    report = {g["generation"]: g["reliability"] for g in pa.stats(run_dir, resamples=10)["generations"]}
    assert mine.height == sum(1 for r in report.values() if r["n"])
    for row in mine.iter_rows(named=True):
        r = report[row["generation"]]
        assert (row["ended"], row["reliability"]) == (r["n"], pytest.approx(r["estimate"]))
        assert (row["lo"], row["hi"]) == (pytest.approx(r["lo"]), pytest.approx(r["hi"]))


def test_mother_daughter_pairs_are_divided_cells_of_divided_mothers(run_dir):
    pairs = ex.mother_daughter(pa.load(run_dir).cells)
    cells = pl.read_parquet(run_dir / "cells.parquet")
    divided = cells.filter(pl.col("fate") == "divided")
    mothers = set(divided.filter(pl.col("generation") >= 1)["cell_id"].to_list())
    assert pairs.height == divided.filter(pl.col("parent_id").is_in(list(mothers))).height > 0
    kin = pa.stats(run_dir, resamples=10)["measures"]["kin"]["mother_daughter"]["cycle_time_s"]
    assert kin["n"] == pairs.height
    assert pairs.select(pl.corr("mother", "daughter")).item() == pytest.approx(kin["estimate"], rel=1e-9)


def test_every_figure_is_a_figure_with_units_on_its_axes(run_dir):
    data = figures.FigureData.of(run_dir, resamples=50)
    for name, make in figures.FIGURES.items():
        fig = make(data)
        assert isinstance(fig, Figure), name
        ax = fig.axes[0]
        assert ax.get_xlabel() and ax.get_ylabel(), f"{name}: an axis without a label"
        assert ax.has_data() or ax.images, f"{name}: nothing drawn"


def test_the_command_line_writes_every_figure(run_dir, tmp_path):
    out = tmp_path / "figs"
    cmd = [sys.executable, "-m", "protocell_analysis", "figures", str(run_dir), "--out", str(out), "--resamples", "20"]
    subprocess.run(cmd, check=True, capture_output=True)
    for name in figures.FIGURES:
        data = (out / f"{name}.png").read_bytes()
        assert data[:4] == b"\x89PNG" and len(data) > 5000, name


def test_a_directory_that_is_no_run_is_a_clear_error(tmp_path):
    cmd = [sys.executable, "-m", "protocell_analysis", "stats", str(tmp_path)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 2 and "manifest.json" in p.stderr and "Traceback" not in p.stderr


def test_the_binary_is_found_from_a_subdirectory_of_the_checkout(monkeypatch):
    from conftest import ROOT
    from protocell_analysis.common import default_binary

    monkeypatch.delenv("PROTOCELL_BIN", raising=False)
    monkeypatch.setenv("PATH", "/usr/bin:/bin")
    monkeypatch.chdir(ROOT / "docs")
    assert default_binary() == str(BIN)


def test_a_survival_curve_without_failure_holds_at_one_over_the_ages_observed():
    curve = {"failure": "any", "cells": 3, "failures": 0, "steps": []}
    ages, alive, lo, hi = figures.kaplan_meier_steps(curve, 310.0)
    assert (ages, alive, lo, hi) == ([0.0, 310.0], [1.0, 1.0], [1.0, 1.0], [1.0, 1.0])
    step = {"age_s": 100.0, "at_risk": 3, "failures": 1, "survival": 2 / 3, "lo": 0.1, "hi": 1.0}
    ages, alive, _, _ = figures.kaplan_meier_steps({**curve, "steps": [step]}, 310.0)
    assert ages == [0.0, 100.0, 310.0] and alive == [1.0, 2 / 3, 2 / 3]


def test_figures_count_cycles_from_the_generation_asked(run_dir):
    for frm in (0, 2):
        data = figures.FigureData.of(run_dir, from_generation=frm, resamples=10)
        title = figures.cycle_times(data).axes[0].get_title()
        cells = pl.read_parquet(run_dir / "cells.parquet")
        n = cells.filter((pl.col("fate") == "divided") & (pl.col("generation") >= frm)).height
        assert title.startswith(f"Cycle time ({n} cycles of generation ≥ {frm}"), title


def test_the_polars_measures_of_a_sweep_match_each_points_report(sweep_dir):
    run = pa.load(sweep_dir)
    mine = run.cells.group_by(run.axes).agg(ex.reliability()).collect()
    reports = pa.stats(sweep_dir, resamples=10)
    assert [r["point"]["k3"] for r in reports] == [0.4, 0.6], "in the sweep file's order"
    for r in reports:
        at = pl.col("k3") == r["point"]["k3"]
        row = mine.filter(at)
        reliability = r["measures"]["fates"]["divided"]
        assert row["ended"].item() == reliability["n"] > 0
        assert row["reliability"].item() == pytest.approx(reliability["estimate"])
        assert row["lo"].item() == pytest.approx(reliability["lo"])
        pairs = ex.mother_daughter(run.cells.filter(at), by=[*run.axes, "replicate"])
        kin = r["measures"]["kin"]["mother_daughter"]["cycle_time_s"]
        assert pairs.height == kin["n"] > 0, "pairs within a replicate only (cell ids repeat across runs)"
