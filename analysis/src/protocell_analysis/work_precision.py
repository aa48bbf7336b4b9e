"""Work and precision of the numerics (docs/performance.md): error against cost, one curve per axis.

The settings are the convergence study's (docs/convergence.md), each run on one thread so that its
CPU time is its cost: the least of a few rounds in which every setting runs again in turn, so that
the machine's drift in speed falls on all settings alike. Per setting: the error of mean birth area and mean cycle time relative to a
reference, with the 95% interval of the error (the setting's tree-bootstrap interval of the mean,
relative to the reference), the reliability's difference from the reference's with its Wilson
interval, the mother's shape at division (area / length²) against the finest setting's, and the cost
in ended cycles per CPU minute. The reference of an axis is its finest setting, or, where the three
finest settings show a clean order (the two differences of the same sign, an observed order between
0.5 and 3), the Richardson estimate of the limit from the two finest. The current defaults are one
point on every curve.

    protocell-analysis work-precision [--out runs/work_precision] [--axes AXIS,...] [--timing-rounds N]
"""

from __future__ import annotations

import argparse
import json
import math

from matplotlib.figure import Figure

from .common import add_out, add_population
from .convergence import DEFAULT, UNITS, run_axes, timed_run

MEASURES = [("birth_area_mean", "birth_area_ci", "birth area"), ("cycle_mean", "cycle_ci", "cycle time")]


def observed_order(rows, key):
    """The order p of the error and the Richardson limit from the three finest settings (h1 > h2 > h3),
    or (None, None) when the differences change sign or p is outside [0.5, 3]."""
    if len(rows) < 3:
        return None, None
    (h1, f1), (h2, f2), (h3, f3) = [(r["value"], r[key]) for r in rows[-3:]]
    d1, d2 = f2 - f1, f3 - f2
    if d1 == 0 or d2 == 0 or (d1 > 0) != (d2 > 0):
        return None, None
    # Errors C h^p: (f2 - f1) / (f3 - f2) = (h1^p - h2^p) / (h2^p - h3^p), solved for p by bisection.
    ratio = d1 / d2
    g = lambda p: (h1**p - h2**p) / (h2**p - h3**p) - ratio
    lo, hi = 0.5, 3.0
    if g(lo) * g(hi) > 0:
        return None, None
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if g(lo) * g(mid) > 0 else (lo, mid)
    p = 0.5 * (lo + hi)
    limit = f3 + (f3 - f2) * h3**p / (h2**p - h3**p)
    return p, limit


def row_errors(r, refs, finest):
    """A row's errors against the references `refs` (relative, with their intervals) and its
    reliability's difference from the `finest` row's."""
    e = {"label": r["label"], "value": r["value"], "ended": r["ended"],
         "cost": r["ended"] / (r["cpu_s"] / 60.0)}
    for key, ci, _ in MEASURES:
        ref = refs[key]["reference"]
        e[key] = r[key] / ref - 1.0
        e[ci] = (r[ci][0] / ref - 1.0, r[ci][1] / ref - 1.0)
    e["shape_end"] = r["shape_end"] / finest["shape_end"] - 1.0
    e["reliability"] = r["reliability"] - finest["reliability"]
    # The Wilson bounds, shifted, never on the wrong side of the point by round-off.
    lo, hi = r["reliability_ci"]
    e["reliability_ci"] = (min(lo - finest["reliability"], e["reliability"]),
                           max(hi - finest["reliability"], e["reliability"]))
    return e


def errors(rows):
    """Each row's errors against the axis's reference (rows ordered coarse → fine)."""
    finest = rows[-1]
    refs = {}
    for key, _, _ in MEASURES:
        p, limit = observed_order(rows, key)
        refs[key] = {"order": p, "reference": limit if limit is not None else finest[key],
                     "richardson": limit is not None}
    return [row_errors(r, refs, finest) for r in rows], refs


# The axis whose limit is the study's overall reference: dx refined with the membrane step's own
# error removed (the motion split at 1/32 spacing, the pressure carried).
OVERALL = "dx_substep_carried"


def within(e, ci, tolerance=0.005):
    """An error within the tolerance, or one whose interval holds the reference (zero error)."""
    return abs(e) <= tolerance or ci[0] <= 0.0 <= ci[1]


def overall(axes, refs):
    """Every setting's errors against the overall reference (`refs`, the OVERALL axis's), one row
    per scenario in the order first met: (label, cost, {measure: error}, {interval: ...},
    reliability difference and interval, all within 0.5%)."""
    finest = axes[OVERALL][-1]
    seen, out = set(), []
    for rows in axes.values():
        for r in rows:
            if r["scenario"] in seen:
                continue
            seen.add(r["scenario"])
            e = row_errors(r, refs, finest)
            e["within"] = all(within(e[key], e[ci]) for key, ci, _ in MEASURES) and within(
                e["reliability"], e["reliability_ci"])
            out.append(e)
    return out


def overall_markdown(rows, refs):
    pct = lambda x: f"{100 * x:+.2f}"
    ref = {key: refs[key]["reference"] for key, _, _ in MEASURES}
    out = (
        f"\nAgainst the overall reference, the limit of the `{OVERALL}` axis (birth area "
        f"{ref['birth_area_mean']:.4g} µm², cycle time {ref['cycle_mean']:.4g} s): every setting, fastest first; "
        "within: birth area, cycle time and reliability each within 0.5% of it or within their own interval.\n\n"
        "| setting | ended cycles per CPU-min | birth area error, % [95% CI] | cycle time error, % [95% CI] "
        "| reliability − finest's | within |\n|---|---|---|---|---|---|\n"
    )
    for e in sorted(rows, key=lambda e: -e["cost"]):
        a, c = e["birth_area_ci"], e["cycle_ci"]
        out += (
            f"| {e['label']} | {e['cost']:.0f} | {pct(e['birth_area_mean'])} [{pct(a[0])}, {pct(a[1])}] "
            f"| {pct(e['cycle_mean'])} [{pct(c[0])}, {pct(c[1])}] | {e['reliability']:+.3f} "
            f"| {'yes' if e['within'] else 'no'} |\n"
        )
    return out


def markdown(results, timing=(0, None)):
    """The table and the references; `timing` is (rounds, largest spread of a setting's rounds)."""
    out = (
        "| axis | setting | ended | ended cycles per CPU-min | birth area error, % [95% CI] "
        "| cycle time error, % [95% CI] | reliability − finest's [95% CI] | shape at division against the finest, % |\n"
        "|---|---|---|---|---|---|---|---|\n"
    )
    pct = lambda x: f"{100 * x:+.2f}"
    for axis, (rows, _) in results.items():
        for e in rows:
            a, c, r = e["birth_area_ci"], e["cycle_ci"], e["reliability_ci"]
            out += (
                f"| {axis} | {e['label']} | {e['ended']} | {e['cost']:.0f} "
                f"| {pct(e['birth_area_mean'])} [{pct(a[0])}, {pct(a[1])}] "
                f"| {pct(e['cycle_mean'])} [{pct(c[0])}, {pct(c[1])}] "
                f"| {e['reliability']:+.3f} [{r[0]:+.3f}, {r[1]:+.3f}] | {pct(e['shape_end'])} |\n"
            )
    out += "\n"
    for axis, (_, refs) in results.items():
        for key, _, name in MEASURES:
            ref = refs[key]
            how = (f"the Richardson limit, observed order {ref['order']:.2f}" if ref["richardson"]
                   else "the finest setting: no clean order")
            out += f"- **{axis}**, {name}: reference {ref['reference']:.4g} ({how})\n"
    rounds, spread = timing
    if rounds == 1:
        out += "- Cost: the CPU time of one round in which the settings ran in turn on one thread\n"
    elif rounds:
        out += (f"- Cost: each setting's least CPU time of {rounds} rounds in which the settings ran in turn on "
                f"one thread; a setting's slowest round took at most {100 * (spread - 1):.0f}% longer than its fastest\n")
    else:
        out += "- Cost: the CPU time of each setting's own run, the settings run one after another\n"
    return out


def plot(results) -> Figure:
    """|error| of birth area and cycle time against cost, the finest setting left out where it is
    the reference (its error is then zero by definition) and its interval's half-width dashed (the
    floor below which an error cannot be told from noise); the reliability's difference from the
    finest setting's."""
    fig = Figure(figsize=(13, 4.2))
    axes = fig.subplots(1, 3)
    for axis, (rows, refs) in results.items():
        for ax, (key, ci, name) in zip(axes, MEASURES):
            shown = rows if refs[key]["richardson"] else rows[:-1]
            cost = [e["cost"] for e in shown]
            y = [abs(e[key]) * 100 for e in shown]
            near = [min(abs(e[ci][0]), abs(e[ci][1])) * 100 if e[ci][0] * e[ci][1] > 0 else 0.0 for e in shown]
            far = [max(abs(e[ci][0]), abs(e[ci][1])) * 100 for e in shown]
            err = [[max(0.0, v - lo) for v, lo in zip(y, near)], [max(0.0, hi - v) for v, hi in zip(y, far)]]
            line = ax.errorbar(cost, y, yerr=err, fmt="o-", capsize=3, label=UNITS[axis])
            colour = line[0].get_color()
            ref = rows[-1][ci]
            ax.axhline(50 * (ref[1] - ref[0]), ls="--", lw=0.8, color=colour)
            for c, v, e in zip(cost, y, shown):
                if e["label"] == DEFAULT:
                    ax.plot(c, v, "s", ms=10, mfc="none", color=colour)
            ax.set(xscale="log", yscale="log", xlabel="ended cycles per CPU minute (one thread)",
                   ylabel=f"|{name} error|, %")
        ax = axes[2]
        y = [e["reliability"] for e in rows]
        err = [[max(0.0, e["reliability"] - e["reliability_ci"][0]) for e in rows],
               [max(0.0, e["reliability_ci"][1] - e["reliability"]) for e in rows]]
        ax.errorbar([e["cost"] for e in rows], y, yerr=err, fmt="o-", capsize=3, label=UNITS[axis])
        ax.set(xscale="log", xlabel="ended cycles per CPU minute (one thread)", ylabel="reliability − finest's")
    costs = [e["cost"] for rows, _ in results.values() for e in rows]
    for ax in axes:
        ax.set_xlim(0.7 * min(costs), 1.4 * max(costs))
    axes[2].legend(fontsize=7)
    fig.suptitle("Work and precision (squares: the defaults; bars: 95% intervals; dashed: the reference's half-width)")
    fig.tight_layout()
    return fig


def non_negative(text: str) -> int:
    """A number of timing rounds, 0 or more."""
    n = int(text)
    if n < 0:
        raise argparse.ArgumentTypeError(f"{n} rounds: must be 0 or more")
    return n


def add_arguments(ap: argparse.ArgumentParser) -> None:
    add_out(ap, "runs/work_precision")
    add_population(ap, founders=8, generations=3, t_end=1800.0, threads=1)
    axes = "membrane_step,motion_substep,motion_substep_carried,dx,dx_substep_carried,dx_band_carried,dx025_membrane_step,dt"
    ap.add_argument("--axes", default=axes, help=f"comma-separated axes of the convergence study [default: {axes}]")
    ap.add_argument("--dx-founders", type=int, default=4, help="founders at the finer dx settings [default: 4]")
    ap.add_argument("--timing-rounds", type=non_negative, default=2,
                    help="rounds in which every setting is run again in turn on one thread, its least CPU "
                         "time its cost; 0: each setting's own (possibly cached) run [default: 2]")


def retime(args, axes):
    """Every setting of `axes` run again `args.timing_rounds` times, the settings in turn in each
    round (so that a drift of the machine's speed falls on all of them alike), on one thread into
    OUT/timing: each row's cost becomes its least CPU time. Returns the rounds' CPU times per
    scenario and the largest spread (most over least) of a setting's rounds."""
    scenarios = list(dict.fromkeys(r["scenario"] for rows in axes.values() for r in rows))
    times = {s: [] for s in scenarios}
    for k in range(args.timing_rounds):
        for s in scenarios:
            print(f"timing round {k + 1}: {s.parent.name} ...", flush=True)
            times[s].append(timed_run(args.binary, s, args.out / "timing" / s.parent.name, 1)[1])
    for rows in axes.values():
        for r in rows:
            r["cpu_s"] = min(times[r["scenario"]])
    spread = max(max(t) / min(t) if min(t) > 0 else 1.0 for t in times.values())
    return times, spread


def main(args: argparse.Namespace) -> int:
    axes = run_axes(args, args.axes.split(","), need_cpu=True)
    spread = None
    if args.timing_rounds > 0:
        times, spread = retime(args, axes)
        (args.out / "timing.json").write_text(
            json.dumps({s.parent.name: t for s, t in times.items()}, indent=1))
    results = {axis: errors(rows) for axis, rows in axes.items()}
    text = markdown(results, (args.timing_rounds, spread))
    if OVERALL in results:
        refs = results[OVERALL][1]
        text += overall_markdown(overall(axes, refs), refs)
    print(text)
    (args.out / "work_precision.md").write_text(text)
    plot(results).savefig(args.out / "work_precision.png", dpi=110)
    return 0
