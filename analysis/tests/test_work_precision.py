"""The work-precision study's order estimate, reference and errors, on rows whose answer is known."""

import math

from protocell_analysis import convergence, work_precision


def rows(values, f, ci=0.01):
    """Rows of a fake axis (coarse → fine) with measure f(h), an interval ±ci and 90 ended cycles in
    1/h CPU minutes."""
    out = []
    for h in values:
        v = f(h)
        out.append({
            "label": convergence.DEFAULT if h == values[1] else f"h {h}", "value": h, "ended": 90,
            "cpu_s": 60.0 / h, "birth_area_mean": v, "birth_area_ci": (v - ci, v + ci),
            "cycle_mean": 2 * v, "cycle_ci": (2 * v - ci, 2 * v + ci),
            "reliability": 1.0, "reliability_ci": convergence.wilson(90, 90), "shape_end": 0.05,
        })
    return out


def test_a_clean_order_gives_its_richardson_limit():
    for p, f in [(1.0, lambda h: 10 + 2 * h), (2.0, lambda h: 5 - 3 * h * h)]:
        order, limit = work_precision.observed_order(rows([0.4, 0.2, 0.1, 0.05], f), "birth_area_mean")
        assert abs(order - p) < 1e-6 and abs(limit - f(0.0)) < 1e-9, (p, order, limit)


def test_no_clean_order_falls_back_to_the_finest_setting():
    wobble = {0.4: 8.0, 0.2: 8.2, 0.1: 8.1, 0.05: 8.15}
    r = rows([0.4, 0.2, 0.1, 0.05], wobble.get)
    assert work_precision.observed_order(r, "birth_area_mean") == (None, None)
    errs, refs = work_precision.errors(r)
    assert refs["birth_area_mean"] == {"order": None, "reference": 8.15, "richardson": False}
    assert errs[-1]["birth_area_mean"] == 0.0 and math.isclose(errs[0]["birth_area_mean"], 8.0 / 8.15 - 1)


def test_errors_and_cost_against_the_limit():
    errs, refs = work_precision.errors(rows([0.4, 0.2, 0.1], lambda h: 10 + 2 * h))
    assert refs["birth_area_mean"]["richardson"] and math.isclose(refs["birth_area_mean"]["reference"], 10.0)
    assert math.isclose(errs[0]["birth_area_mean"], 0.08) and math.isclose(errs[2]["birth_area_mean"], 0.02)
    lo, hi = errs[2]["birth_area_ci"]
    assert math.isclose(lo, 10.19 / 10 - 1) and math.isclose(hi, 10.21 / 10 - 1)
    assert all(math.isclose(e["cost"], 90 * h) for e, h in zip(errs, [0.4, 0.2, 0.1]))
    assert "Richardson limit, observed order 1.00" in work_precision.markdown({"h": (errs, refs)})


def test_retiming_runs_the_settings_in_turn_and_keeps_the_least_cpu_time(tmp_path):
    """A stand-in for the binary logs each run and burns CPU, more in its first round: the cost is
    the later, least time, and each round runs every setting once, in the same order."""
    import argparse
    import sys

    log = tmp_path / "log"
    fake = tmp_path / "protocell"
    fake.write_text(
        f"#!{sys.executable}\n"
        "import sys, time\n"
        f"log = open({str(log)!r}, 'a+')\n"
        "log.seek(0); first = sys.argv[2] not in log.read()\n"
        "log.write(sys.argv[2] + '\\n'); log.close()\n"
        "end = time.process_time() + (0.3 if first else 0.05)\n"
        "while time.process_time() < end: pass\n"
    )
    fake.chmod(0o755)
    scenarios = []
    for slug in ["a", "b"]:
        (tmp_path / slug).mkdir()
        scenarios.append(tmp_path / slug / "scenario.toml")
        scenarios[-1].write_text("")
    axes = {"x": [{"scenario": scenarios[0]}, {"scenario": scenarios[1]}], "y": [{"scenario": scenarios[1]}]}
    args = argparse.Namespace(binary=str(fake), out=tmp_path, timing_rounds=2)
    times, spread = work_precision.retime(args, axes)
    assert log.read_text().split() == [str(s) for s in scenarios] * 2
    assert all(0.04 < r["cpu_s"] < 0.2 for rows in axes.values() for r in rows)
    assert all(t[0] > 0.25 for t in times.values()) and spread > 1.5


def test_every_setting_is_judged_against_the_overall_reference_once():
    """Two axes sharing a scenario: the overall table has it once, with its errors against the
    overall axis's limit, and a setting is within when its error is at most 0.5% or its interval
    holds the limit."""
    ref_axis = rows([0.4, 0.2, 0.1], lambda h: 10 + 2 * h, ci=0.001)
    other = rows([0.8, 0.4], lambda h: 10 + 2 * h, ci=0.001)
    for r in ref_axis + other:
        r["scenario"] = f"s{r['value']}"
    other[0]["cycle_ci"] = (20.0, 23.2)  # 20 + 4*0.8 = 23.2: 16% off, but its interval holds 20
    axes = {work_precision.OVERALL: ref_axis, "other": other}
    refs = work_precision.errors(ref_axis)[1]
    table = work_precision.overall(axes, refs)
    assert [e["label"] for e in table] == [r["label"] for r in ref_axis] + ["h 0.8"]
    by = {e["label"]: e for e in table}
    assert math.isclose(by["h 0.8"]["birth_area_mean"], 0.16) and not by["h 0.8"]["within"]
    assert math.isclose(by["h 0.1"]["birth_area_mean"], 0.02) and not by["h 0.1"]["within"]
    near = rows([0.02, 0.01], lambda h: 10 + 2 * h, ci=0.001)[0] | {"scenario": "near", "label": "near"}
    table = work_precision.overall({work_precision.OVERALL: ref_axis, "near": [near]}, refs)
    assert next(e for e in table if e["label"] == "near")["within"]  # 0.4% on both measures
    assert "| near |" in work_precision.overall_markdown(table, refs)
