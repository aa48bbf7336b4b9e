"""The convergence study's statistics and its goal check, and one small setting run end to end."""

import math

from protocell_analysis import convergence
from conftest import BIN


def test_wilson_interval_matches_known_values():
    # Wilson (1927) score interval, z = 1.96: 0 of 4 → [0, 0.490]; 116 of 117 → [0.953, 0.998].
    lo, hi = convergence.wilson(0, 4)
    assert lo == 0.0 and abs(hi - 0.4899) < 1e-3
    lo, hi = convergence.wilson(116, 117)
    assert abs(lo - 0.9532) < 1e-3 and abs(hi - 0.9985) < 1e-3


def test_tree_bootstrap_resamples_whole_trees():
    # Two trees with constant values: every resample's mean lies between them, and a tree's size
    # weighs its values (the mean over cells, not over trees).
    lo, hi = convergence.tree_bootstrap([[1.0] * 10, [3.0] * 30], draws=500)
    assert 1.0 <= lo < hi <= 3.0
    assert math.isnan(convergence.tree_bootstrap([[], []])[0])


def row(label, k, n, cycle, area):
    return {
        "label": label,
        "reliability": k / n,
        "reliability_ci": convergence.wilson(k, n),
        "cycle_mean": cycle,
        "birth_area_mean": area,
    }


def test_goal_fails_when_the_finest_settings_disagree():
    good = [row("coarse", 90, 100, 310, 8.0), row("default", 99, 100, 300, 8.5), row("fine", 100, 100, 301, 8.5)]
    assert all(convergence.goal(good).values())
    bad = [row("coarse", 90, 100, 310, 8.0), row("default", 99, 100, 300, 8.5), row("fine", 20, 100, 340, 9.5)]
    checks = convergence.goal(bad)
    assert not any(checks.values()), checks


def test_one_setting_runs_and_is_summarised(tmp_path):
    tables = convergence.merged(convergence.base(7, 1, 2, 400.0), {"membrane": {"steps_per_membrane_step": 6}})
    r = convergence.run_setting(str(BIN), tmp_path, "one", tables, 2)
    assert r["ended"] >= 1 and r["divided"] >= 1 and r["segregated"] == 1.0
    assert r["reliability_ci"][0] <= r["reliability"] <= r["reliability_ci"][1]
    assert 100 < r["cycle_mean"] < 500 and 5 < r["birth_area_mean"] < 12
    assert 0 < r["cpu_s"] and r["cpu_s"] < 2 * r["wall_s"] + 1


def test_the_tree_bootstrap_of_a_run_is_the_same_on_every_call(tmp_path):
    tables = convergence.merged(convergence.base(7, 3, 2, 600.0), {})
    r = convergence.run_setting(str(BIN), tmp_path, "one", tables, 2)
    again = [convergence.summarise(tmp_path / "one" / "run") for _ in range(5)]
    assert all(a["cycle_ci"] == r["cycle_ci"] and a["birth_area_ci"] == r["birth_area_ci"] for a in again)


def test_an_axis_without_the_defaults_is_judged_on_its_finest_two():
    rows = [row("0.4 s", 99, 100, 305, 8.4), row("0.2 s", 100, 100, 301, 8.5)]
    checks = convergence.goal(rows + [row("fine", 100, 100, 301, 8.5)])
    assert len(checks) == 3 and all(checks.values()), checks


def test_the_sampling_fit_recovers_a_line_in_the_region_size():
    # The cross, the 3 × 3 block and the 13 sites within 2 spacings: 0.8, 4/3 and 28/13 spacings²
    # of mean squared distance; birth areas 8.4 + 0.2 s (s in µm² at dx = 0.5 µm) give a = 8.4.
    assert [convergence.region_size(r) for r in (1.0, 1.5, 2.0)] == [0.8, 12 / 9, 28 / 13]
    rows = [{"value": v, "birth_area_mean": 8.4 + 0.2 * 0.25 * convergence.region_size(v)} for v in (2.0, 1.5, 1.0)]
    line = convergence.sampling_fit(rows)
    assert "8.400 + 0.200 s" in line and "8.40 µm² at s = 0" in line, line
