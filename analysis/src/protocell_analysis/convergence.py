"""Convergence of the membrane numerics (docs/convergence.md).

Each setting is the default cell with one numerical key changed, run as a tree of founders (every
daughter followed) with `protocell run`. Per setting: ended cycles, reliability (divided / ended)
with its Wilson 95% interval, cycle time and birth area (mean ± sd, and a 95% interval of the mean
from a bootstrap over whole founder trees), the fraction of divisions whose daughters are dominated
by different morphogens, and the wall time. Per axis, the goal is checked: the two finest settings
agree within their 95% intervals on reliability and within 3% on mean cycle time and birth area,
and the default, on an axis that holds it, sits within the interval of the finest. A setting whose
scenario has already run into OUT on the same number of threads is not run again (delete
OUT/<setting> to rerun it).

    protocell-analysis convergence [--out runs/convergence] [--axes membrane_step,dx,...]
"""

import argparse
import json
import math
import resource
import subprocess
import textwrap
import time

import numpy as np
import polars as pl
from matplotlib.figure import Figure

from .common import add_out, add_population

DEFAULT = "default"


def substep(n, pressure="fresh"):
    """The [membrane] keys of a membrane step of `n` chemistry steps with the motion split at 1/32
    spacing, the osmotic pressure `fresh` or `carried` over the sub-steps."""
    carried = {} if pressure == "fresh" else {"substep_pressure": '"carried"'}
    return {"steps_per_membrane_step": n, "max_step_displacement": 0.03125} | carried


def carried_step(n):
    return substep(n, "carried")


def substepped(pressure):
    """The membrane step's settings with the motion split at 1/32 spacing (the osmotic pressure
    `fresh` or `carried` over the sub-steps), then a membrane step at every chemistry step."""
    suffix = "" if pressure == "fresh" else ", carried"
    rows = []
    for h, n in [(0.4, 48), (0.2, 24), (0.1, 12)]:
        rows.append((f"{h} s ({n} steps), 1/32{suffix}", h, {"membrane": substep(n, pressure)}))
    return rows + [("0.0083 s (every step)", 0.0083, {"membrane": {"steps_per_membrane_step": 1}})]


def band_dx(carried):
    """dx with c_in read by the band (the membrane's sites weighed by the pressure smoothing's
    Gaussian along the contour), at the `dx` axis's membrane step of 0.1 s, or at 0.2 s with the
    motion split at 1/32 spacing and the pressure carried."""
    rows = []
    for dx, dt, steps in [(0.5, None, 12), (0.25, 0.002, 50), (0.125, 0.0005, 200)]:
        membrane = carried_step(2 * steps) if carried else ({} if dt is None else {"steps_per_membrane_step": steps})
        label = ["band"] + ([] if dt is None else [f"dx {dx} µm, dt {dt} s"])
        label += [f"0.2 s ({2 * steps} steps), 1/32, carried"] if carried else []
        lattice = {} if dt is None else {"lattice": {"dx_um": dx, "dt_s": dt}}
        rows.append((", ".join(label), dx, {"membrane": {"osmotic_sampling": '"band"', **membrane}, **lattice}))
    return rows


# axis → [(label, numerical value for ordering (larger = coarser), scenario overrides)], finest last.
AXES = {
    "membrane_step": [
        ("0.2 s (24 steps)", 0.2, {"membrane": {"steps_per_membrane_step": 24}}),
        (DEFAULT, 0.1, {}),
        ("0.05 s (6 steps)", 0.05, {"membrane": {"steps_per_membrane_step": 6}}),
        ("0.025 s (3 steps)", 0.025, {"membrane": {"steps_per_membrane_step": 3}}),
        ("0.0083 s (every step)", 0.0083, {"membrane": {"steps_per_membrane_step": 1}}),
    ],
    "marker_spacing": [
        ("0.5 µm", 0.5, {"membrane": {"marker_spacing_um": 0.5}}),
        (DEFAULT, 0.25, {}),
        ("0.125 µm", 0.125, {"membrane": {"marker_spacing_um": 0.125}}),
    ],
    "step_displacement": [
        ("1 spacing", 1.0, {"membrane": {"max_step_displacement": 1.0}}),
        (DEFAULT, 0.25, {}),
        ("1/16 spacing", 0.0625, {"membrane": {"max_step_displacement": 0.0625}}),
        ("1/32 spacing", 0.03125, {"membrane": {"max_step_displacement": 0.03125}}),
        ("1/128 spacing", 0.0078125, {"membrane": {"max_step_displacement": 0.0078125}}),
    ],
    # The membrane step with the motion split into sub-steps that move no point farther than 1/32
    # of the marker spacing, the osmotic pressure read afresh at each sub-step or carried over them;
    # their finest setting is the membrane_step axis's.
    "motion_substep": substepped("fresh"),
    "motion_substep_carried": substepped("carried"),
    "dx": [
        (DEFAULT, 0.5, {}),
        (
            "dx 0.25 µm, dt 0.002 s",
            0.25,
            {"lattice": {"dx_um": 0.25, "dt_s": 0.002}, "membrane": {"steps_per_membrane_step": 50}},
        ),
        (
            "dx 0.125 µm, dt 0.0005 s",
            0.125,
            {"lattice": {"dx_um": 0.125, "dt_s": 0.0005}, "membrane": {"steps_per_membrane_step": 200}},
        ),
    ],
    # dx with the motion split at 1/32 spacing and the pressure carried, at a membrane step of 0.2 s.
    "dx_substep_carried": [
        ("0.2 s (24 steps), 1/32, carried", 0.5, {"membrane": carried_step(24)}),
        (
            "dx 0.25 µm, dt 0.002 s, 0.2 s (100 steps), 1/32, carried",
            0.25,
            {"lattice": {"dx_um": 0.25, "dt_s": 0.002}, "membrane": carried_step(100)},
        ),
        (
            "dx 0.125 µm, dt 0.0005 s, 0.2 s (400 steps), 1/32, carried",
            0.125,
            {"lattice": {"dx_um": 0.125, "dt_s": 0.0005}, "membrane": carried_step(400)},
        ),
    ],
    # The membrane step at dx = 0.25 µm, the motion split at 1/32 spacing and the pressure carried.
    "dx025_membrane_step": [
        (
            f"dx 0.25 µm, dt 0.002 s, {h} s ({n} steps), 1/32, carried",
            h,
            {"lattice": {"dx_um": 0.25, "dt_s": 0.002}, "membrane": carried_step(n)},
        )
        for h, n in [(0.4, 200), (0.2, 100), (0.1, 50)]
    ],
    # The interior sites averaged for a contour point's osmotic pressure, by radius in lattice spacings.
    "osmotic_sampling": [
        ("radius 2 (1 µm)", 2.0, {"membrane": {"osmotic_sampling_radius": 2.0}}),
        (DEFAULT, 1.5, {}),
        ("radius 1 (0.5 µm)", 1.0, {"membrane": {"osmotic_sampling_radius": 1.0}}),
    ],
    # Not a numerical parameter: the pressure smoothing's standard deviation, in µm, to compare its
    # effect with the sampling region's (docs/convergence.md).
    "pressure_smoothing": [
        ("σ 0.5 µm", 0.5, {"membrane": {"pressure_smoothing_um": 0.5}}),
        (DEFAULT, 0.4, {}),
        ("σ 0.3 µm", 0.3, {"membrane": {"pressure_smoothing_um": 0.3}}),
    ],
    # dx with the osmotic sampling held at the default's 0.75 µm.
    "dx_same_sampling": [
        (DEFAULT, 0.5, {}),
        (
            "dx 0.25 µm, dt 0.002 s, radius 3",
            0.25,
            {
                "lattice": {"dx_um": 0.25, "dt_s": 0.002},
                "membrane": {"steps_per_membrane_step": 50, "osmotic_sampling_radius": 3.0},
            },
        ),
        (
            "dx 0.125 µm, dt 0.0005 s, radius 6",
            0.125,
            {
                "lattice": {"dx_um": 0.125, "dt_s": 0.0005},
                "membrane": {"steps_per_membrane_step": 200, "osmotic_sampling_radius": 6.0},
            },
        ),
    ],
    # dx with c_in read as the value at the point of the least-squares plane through the interior
    # sites within 2 spacings of it (a region that shrinks with dx, as the default's does).
    "dx_linear_sampling": [
        (
            "linear, radius 2",
            0.5,
            {"membrane": {"osmotic_sampling": '"linear"', "osmotic_sampling_radius": 2.0}},
        ),
        (
            "dx 0.25 µm, dt 0.002 s, linear, radius 2",
            0.25,
            {
                "lattice": {"dx_um": 0.25, "dt_s": 0.002},
                "membrane": {
                    "steps_per_membrane_step": 50,
                    "osmotic_sampling": '"linear"',
                    "osmotic_sampling_radius": 2.0,
                },
            },
        ),
        (
            "dx 0.125 µm, dt 0.0005 s, linear, radius 2",
            0.125,
            {
                "lattice": {"dx_um": 0.125, "dt_s": 0.0005},
                "membrane": {
                    "steps_per_membrane_step": 200,
                    "osmotic_sampling": '"linear"',
                    "osmotic_sampling_radius": 2.0,
                },
            },
        ),
    ],
    # dx with c_in read by the band, whose spread along the contour is the pressure smoothing's
    # alone at every dx.
    "dx_band": band_dx(carried=False),
    "dx_band_carried": band_dx(carried=True),
    "dt": [
        (DEFAULT, 0.0083, {}),
        ("dt 0.004 s", 0.004, {"lattice": {"dt_s": 0.004}, "membrane": {"steps_per_membrane_step": 25}}),
    ],
}


UNITS = {
    "membrane_step": "membrane step, s",
    "marker_spacing": "marker spacing, µm",
    "step_displacement": "largest point move per membrane step, marker spacings",
    "motion_substep": "membrane step, s (point moves ≤ 1/32 spacing)",
    "motion_substep_carried": "membrane step, s (point moves ≤ 1/32 spacing, pressure carried)",
    "dx": "dx, µm (dt ∝ dx²)",
    "osmotic_sampling": "osmotic sampling radius, lattice spacings",
    "pressure_smoothing": "pressure smoothing σ, µm",
    "dx_same_sampling": "dx, µm (osmotic sampling 0.75 µm)",
    "dx_linear_sampling": "dx, µm (c_in: a plane read at the point)",
    "dx_substep_carried": "dx, µm (membrane step 0.2 s, 1/32, carried)",
    "dx025_membrane_step": "membrane step, s (dx 0.25 µm, 1/32, carried)",
    "dx_band": "dx, µm (c_in: the band)",
    "dx_band_carried": "dx, µm (c_in: the band; membrane step 0.2 s, 1/32, carried)",
    "dt": "dt, s (membrane step 0.1 s)",
}


def base(seed, founders, generations, t_end):
    return {
        "scenario": {"name": '"convergence"', "seed": seed, "t_end_s": t_end},
        "membrane": {"rigid": "false", "initial_radius_um": 1.75, "doubling_time_s": 300.0},
        "population": {"mode": '"tree"', "founders": founders, "max_generations": generations},
        "output": {"sample_interval_s": 10.0, "snapshot_interval_s": 1e9},
    }


def toml_text(tables):
    lines = []
    for table, keys in tables.items():
        lines.append(f"[{table}]")
        lines += [f"{k} = {v}" for k, v in keys.items()]
    return "\n".join(lines) + "\n"


def merged(a, b):
    out = {t: dict(k) for t, k in a.items()}
    for t, keys in b.items():
        out.setdefault(t, {}).update(keys)
    return out


def wilson(k, n, z=1.959964):
    """Wilson score interval of a proportion k / n."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def tree_bootstrap(values_by_tree, draws=2000, seed=0):
    """95% interval of the mean of all values, resampling whole founder trees."""
    trees = [np.asarray(v) for v in values_by_tree if len(v)]
    if not trees:
        return (math.nan, math.nan)
    rng = np.random.default_rng(seed)
    means = []
    for _ in range(draws):
        pick = rng.integers(0, len(trees), len(trees))
        allv = np.concatenate([trees[i] for i in pick])
        means.append(allv.mean())
    return tuple(np.percentile(means, [2.5, 97.5]))


def summarise(run_dir):
    """The convergence measures of one run directory."""
    cells = pl.read_parquet(run_dir / "cells.parquet")
    divisions = pl.read_parquet(run_dir / "divisions.parquet")
    simulated = cells.filter(~pl.col("fate").is_in(["unfollowed", "sampled_out"]))
    ended = simulated.filter(pl.col("fate") != "alive")
    divided = ended.filter(pl.col("fate") == "divided")
    born = simulated.filter(pl.col("generation") >= 1)
    fates = dict(ended.group_by("fate").len().iter_rows())
    # Trees in founder order, so that the seeded bootstrap draws the same trees on every run.
    by_tree = lambda df, c: [g[c].to_list() for _, g in df.sort("founder_id").group_by("founder_id", maintain_order=True)]
    segregated = divisions.filter(
        (pl.col("dominant_a") != pl.col("dominant_b"))
        & (pl.col("dominant_a") != "none")
        & (pl.col("dominant_b") != "none")
    )
    k, n = divided.height, ended.height
    return {
        "ended": n,
        "divided": k,
        "reliability": k / n if n else math.nan,
        "reliability_ci": wilson(k, n),
        "fates": fates,
        "cycle_mean": divided["cycle_time_s"].mean(),
        "cycle_sd": divided["cycle_time_s"].std(),
        "cycle_ci": tree_bootstrap(by_tree(divided, "cycle_time_s")),
        "birth_area_mean": born["area_birth_um2"].mean(),
        "birth_area_sd": born["area_birth_um2"].std(),
        "birth_area_ci": tree_bootstrap(by_tree(born, "area_birth_um2")),
        "segregated": segregated.height / divisions.height if divisions.height else math.nan,
        # The mother's shape at division, area / length² (1/(4π) for a circle).
        "shape_end": (divided["area_end_um2"] / divided["length_end_um"] ** 2).mean(),
    }


def run_setting(binary, out, slug, tables, threads, need_cpu=False):
    """Runs one setting into OUT/SLUG/run, or reuses its result when the same scenario has run on the
    same number of threads (and its CPU time was kept, if `need_cpu`). Its wall time and its CPU time
    (the child's user + system time) are kept in OUT/SLUG/result.json."""
    d = out / slug
    d.mkdir(parents=True, exist_ok=True)
    scenario, result = d / "scenario.toml", d / "result.json"
    text = toml_text(tables)
    if result.exists() and scenario.exists() and scenario.read_text() == text:
        kept = json.loads(result.read_text())
        # Runs kept before the thread count was recorded ran on the default two.
        if kept.get("threads", 2) == threads and ("cpu_s" in kept or not need_cpu):
            return {**summarise(d / "run"), "wall_s": kept["wall_s"], "cpu_s": kept.get("cpu_s")}
    scenario.write_text(text)
    wall, cpu = timed_run(binary, scenario, d / "run", threads)
    kept = {"wall_s": wall, "cpu_s": cpu, "threads": threads}
    result.write_text(json.dumps(kept))
    return {**summarise(d / "run"), "wall_s": kept["wall_s"], "cpu_s": kept["cpu_s"]}


def timed_run(binary, scenario, run, threads):
    """`protocell run SCENARIO --out RUN` on `threads` threads: its wall time and its CPU time (the
    child's user + system time), s."""
    start, cpu = time.monotonic(), _children_cpu()
    subprocess.run(
        [binary, "run", str(scenario), "--out", str(run), "--force", "--threads", str(threads), "--quiet"],
        check=True,
    )
    return time.monotonic() - start, _children_cpu() - cpu


def _children_cpu():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_axes(args, axes, need_cpu=False):
    """Every setting of `axes` (names of AXES), each scenario run once: {axis: rows, coarse → fine},
    each row with its scenario file (`scenario`)."""
    cache, results = {}, {}
    for axis in axes:
        rows = []
        for label, value, over in AXES[axis]:
            finer = over.get("lattice", {}).get("dx_um", AXES["dx"][0][1]) < AXES["dx"][0][1]
            founders = args.dx_founders if finer else args.founders
            tables = merged(base(args.scenario_seed, founders, args.generations, args.t_end), over)
            key = toml_text(tables)
            if key not in cache:
                slug = "default" if label == DEFAULT else f"{axis}-{value}"
                print(f"{axis}: {label} ...", flush=True)
                r = run_setting(args.binary, args.out, slug, tables, args.threads, need_cpu)
                cache[key] = {**r, "scenario": args.out / slug / "scenario.toml"}
            rows.append({**cache[key], "label": label, "value": value})
        results[axis] = rows
    return results


def overlap(a, b):
    return a[0] <= b[1] and b[0] <= a[1]


def goal(rows):
    """Checks the convergence goal on one axis (rows ordered coarse → fine)."""
    fine, second = rows[-1], rows[-2]
    rel = lambda a, b, key: abs(a[key] / b[key] - 1)
    checks = {
        "finest two: reliability intervals overlap": overlap(fine["reliability_ci"], second["reliability_ci"]),
        "finest two: cycle time within 3%": rel(second, fine, "cycle_mean") < 0.03,
        "finest two: birth area within 3%": rel(second, fine, "birth_area_mean") < 0.03,
    }
    # An axis of an alternative scheme need not hold the defaults.
    default = next((r for r in rows if r["label"] == DEFAULT), None)
    if default is not None:
        lo, hi = fine["reliability_ci"]
        checks["default inside the finest's reliability interval"] = lo - 1e-12 <= default["reliability"] <= hi + 1e-12
    return checks


def markdown(results):
    head = (
        "| axis | setting | ended | reliability (95% CI) | cycle time, s: mean ± sd [95% CI] "
        "| birth area, µm²: mean ± sd [95% CI] | segregated | failures | wall, s |\n"
        "|---|---|---|---|---|---|---|---|---|\n"
    )
    out = head
    for axis, rows in results.items():
        for r in rows:
            fails = ", ".join(f"{v} {k}" for k, v in sorted(r["fates"].items()) if k != "divided") or "–"
            lo, hi = r["reliability_ci"]
            out += (
                f"| {axis} | {r['label']} | {r['ended']} | {r['reliability']:.3f} ({lo:.2f}-{hi:.2f}) "
                f"| {r['cycle_mean']:.1f} ± {r['cycle_sd']:.1f} [{r['cycle_ci'][0]:.1f}, {r['cycle_ci'][1]:.1f}] "
                f"| {r['birth_area_mean']:.2f} ± {r['birth_area_sd']:.2f} "
                f"[{r['birth_area_ci'][0]:.2f}, {r['birth_area_ci'][1]:.2f}] "
                f"| {r['segregated']:.3f} | {fails} | {r['wall_s']:.0f} |\n"
            )
    out += "\n"
    for axis, rows in results.items():
        checks = goal(rows)
        met = all(checks.values())
        out += f"- **{axis}**: goal {'met' if met else 'NOT met'} ("
        out += "; ".join(f"{k}: {'yes' if v else 'no'}" for k, v in checks.items()) + ")\n"
    if "osmotic_sampling" in results:
        out += sampling_fit(results["osmotic_sampling"])
    if "pressure_smoothing" in results:
        out += smoothing_fit(results["pressure_smoothing"])
    return out


def region_size(radius):
    """The mean squared distance, in lattice spacings², of the sites within `radius` spacings of a
    site from it (the sites the mean reads): r²/2 for a disc of radius r."""
    reach = int(radius)
    d2 = [i * i + j * j for i in range(-reach, reach + 1) for j in range(-reach, reach + 1)
          if i * i + j * j <= radius * radius]
    return sum(d2) / len(d2)


def birth_area_line(x, rows):
    """The least-squares line a + b x through the rows' mean birth areas: (a, b, largest residual)."""
    x, y = np.array(x), np.array([row["birth_area_mean"] for row in rows])
    b, a = np.polyfit(x, y, 1)
    return a, b, float(np.max(np.abs(a + b * x - y)))


def sampling_fit(rows, dx=0.5):
    """The birth area against the size of the osmotic sampling region (the mean squared distance
    s of its sites from the point's site, µm², at dx = 0.5 µm), fitted as a + b s by least
    squares: a is the reading of a region shrunk to the point's site."""
    a, b, residual = birth_area_line([region_size(row["value"]) * dx * dx for row in rows], rows)
    return (
        f"- **osmotic_sampling**, birth area against the sampling region's size s at dx = {dx} µm "
        f"(its sites' mean squared distance from the point's site): {a:.3f} + {b:.3f} s µm² "
        f"(s in µm²; largest residual {residual:.3f} µm²), {a:.2f} µm² at s = 0\n"
    )


def smoothing_fit(rows):
    """The birth area against the pressure smoothing's variance σ² (µm²), fitted as a + b σ² by least
    squares: b compares with the sampling region's effect per unit of its spread."""
    a, b, residual = birth_area_line([row["value"] ** 2 for row in rows], rows)
    return (
        f"- **pressure_smoothing**, birth area against the smoothing's variance σ² at dx = 0.5 µm: "
        f"{a:.3f} + {b:.3f} σ² µm² (σ² in µm²; largest residual {residual:.3f} µm²)\n"
    )


def tick(x):
    """A setting as a tick label: 1/n for the reciprocals of powers of two below 0.1."""
    n = round(1 / x)
    return f"1/{n}" if x < 0.1 and abs(1 / x - n) < 1e-9 and n & (n - 1) == 0 else f"{x:g}"


def plot(results) -> Figure:
    """Reliability, cycle time and birth area against each axis's setting, with 95% intervals."""
    fig = Figure(figsize=(3.2 * len(results), 7.5))
    axes = fig.subplots(3, len(results), squeeze=False)
    for col, (axis, rows) in enumerate(results.items()):
        xs = [r["value"] for r in rows]
        series = [
            ("reliability", "reliability", "reliability_ci"),
            ("cycle time, s", "cycle_mean", "cycle_ci"),
            ("birth area, µm²", "birth_area_mean", "birth_area_ci"),
        ]
        for row, (name, key, ci) in enumerate(series):
            ax = axes[row][col]
            y = [r[key] for r in rows]
            err = [[max(0.0, r[key] - r[ci][0]) for r in rows], [max(0.0, r[ci][1] - r[key]) for r in rows]]
            ax.errorbar(xs, y, yerr=err, fmt="o-", capsize=3)
            ax.set_xscale("log")
            ax.minorticks_off()
            ax.set_xticks(xs, [tick(x) for x in xs], fontsize=8)
            ax.set_xlabel(textwrap.fill(UNITS[axis], 28))
            if col == 0:
                ax.set_ylabel(name)
    fig.tight_layout()
    return fig


def add_arguments(ap: argparse.ArgumentParser) -> None:
    add_out(ap, "runs/convergence")
    add_population(ap, founders=8, generations=3, t_end=1800.0)
    ap.add_argument("--axes", default=",".join(AXES), help=f"comma-separated axes [default: {','.join(AXES)}]")
    ap.add_argument("--dx-founders", type=int, default=4, help="founders at the finer dx settings [default: 4]")


def main(args: argparse.Namespace) -> int:
    results = run_axes(args, args.axes.split(","))
    text = markdown(results)
    print(text)
    (args.out / "convergence.md").write_text(text)
    plot(results).savefig(args.out / "convergence.png", dpi=110)
    return 0
