"""The reliability map's boundary on cycles drawn from a known law, and the failure table on
constructed cells."""

import math

import numpy as np
import polars as pl

from protocell_analysis import failures, reliability_map


def synthetic_line(a: float, b: float, founders: int, per_founder: int, seed: int = 3) -> pl.DataFrame:
    """Cycles at four doubling times, divided with probability 1 / (1 + e^-(a + b ln Td))."""
    rng = np.random.default_rng(seed)
    rows = []
    for td in (100.0, 150.0, 200.0, 300.0):
        p = 1.0 / (1.0 + math.exp(-(a + b * math.log(td))))
        for f in range(founders):
            for _ in range(per_founder):
                rows.append({"doubling_time_s": td, "replicate": 0, "founder_id": f, "divided": bool(rng.random() < p)})
    return pl.DataFrame(rows)


def test_the_boundary_is_the_crossing_of_the_law_with_an_interval_around_it():
    a, b = -30.0, 6.0  # reliability 0.5 at Td = e^5 = 148 s, 0.9 at e^((ln 9 + 30) / 6) = 213 s
    line = synthetic_line(a, b, founders=20, per_founder=40)
    crossings = {c["level"]: c for c in reliability_map.boundary(line, "doubling_time_s", 200, seed=1)}
    for level in (0.5, 0.9):
        truth = math.exp((math.log(level / (1 - level)) - a) / b)
        c = crossings[level]
        assert c["lo"] < c["estimate"] < c["hi"], c
        assert c["lo"] < truth < c["hi"], (truth, c)
        assert abs(c["estimate"] / truth - 1) < 0.05, (truth, c)


def test_a_line_above_the_level_everywhere_crosses_below_the_range_and_one_below_it_above():
    always = synthetic_line(50.0, 0.0, founders=5, per_founder=10)
    assert all(c["estimate"] == -math.inf for c in reliability_map.boundary(always, "doubling_time_s", 50, seed=1))
    never = synthetic_line(-50.0, 0.0, founders=5, per_founder=10)
    for c in reliability_map.boundary(never, "doubling_time_s", 50, seed=1):
        assert c["estimate"] == math.inf and c["lo"] == math.inf, c


def test_the_failure_table_counts_each_mechanism_with_its_wilson_interval():
    cells = pl.DataFrame({
        "cell_id": [1, 2, 3, 4, 5],
        "generation": [1, 1, 2, 2, 0],
        "mechanism": ["rupture", "asymmetric_division", "asymmetric_division", None, "never_polarized"],
        "birth_time_s": [0.0] * 5,
        "end_time_s": [10.0, 20.0, 30.0, 40.0, 50.0],
        **{s: [1.0, 2.0, 3.0, 4.0, 5.0] for s in failures.SIGNS},
    })
    t = failures.table(cells, from_generation=1)
    assert t["mechanism"].cast(pl.String).to_list() == ["rupture", "asymmetric_division"]
    assert t["cycles"].to_list() == [1, 2]
    assert t["share"].to_list() == [1 / 3, 2 / 3]
    assert t.filter(pl.col("mechanism") == "asymmetric_division")["lifetime_s"].item() == 25.0


def test_the_divided_polarization_line_reads_a_run_without_divisions():
    cells = pl.DataFrame({"fate": ["stalled"], "generation": [0], "polarization_max": [1e-12],
                          "birth_time_s": [0.0], "end_time_s": [150.0], "area_birth_um2": [9.6]})
    assert failures.divided_polarization(cells, 0) == "No divided cycle with a sample after birth (0 divided)."
    cells = cells.with_columns(pl.lit("divided").alias("fate"), pl.lit(1.5).alias("polarization_max"))
    assert failures.divided_polarization(cells, 0).startswith("Divided cycles' polarization_max: median 1.50")


def test_the_selection_differential_is_the_divided_cycles_mean_minus_the_ended_ones():
    from protocell_analysis import heredity

    part = pl.DataFrame({
        "tree": [1, 1, 1, 2, 2, 2],
        "generation": [0, 1, 1, 0, 1, 1],
        "fate": ["divided", "divided", "stalled", "divided", "divided", "ruptured"],
        "log_td": [0.0, 0.2, -0.2, 0.0, 0.1, -0.3],
    })
    s = heredity.selection(part, 100, seed=1)
    # Generation >= 1: divided 0.2, 0.1 (mean 0.15); ended 0.2, -0.2, 0.1, -0.3 (mean -0.05).
    assert math.isclose(s["S"], 0.2) and s["ended"] == 4
    assert s["lo"] <= s["S"] <= s["hi"]
    rows = heredity.by_generation(part, 100, seed=1)
    assert [r["cells"] for r in rows] == [2, 4]
    assert math.isclose(rows[1]["log_td"], -0.05) and rows[1]["reliability"] == 0.5
