"""The reliability map of a sweep over the doubling time (and any other axes): reliability per
cycle with its Wilson interval at every point, the failed cycles' mechanisms, and the boundary,
the doubling time at which reliability crosses 0.9 and 0.5 on each line of the other axes.

Every ended cycle counts, founders included (`--from-generation 0`): at the edge of the working
region most lineages end with their founder. The boundary is where reliability first rises
through the level going up in Td, interpolated in ln Td and the logit of reliability between the
bracketing points; its 95% interval comes from a bootstrap that resamples whole founder trees
within each point.

    protocell-analysis reliability-map runs/reliability_map [--x doubling_time_s]
    # writes DIR/reliability_map.png, DIR/reliability_map.md, DIR/boundary.parquet
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import polars as pl
from matplotlib.figure import Figure

from .common import add_out
from .family import MECHANISMS
from .lineage_stats import ENDED, SplitMix64, wilson
from .load import load

LEVELS = (0.9, 0.5)
COLOURS = {"never_polarized": "#7f7f7f", "neck_never_closed": "#1f77b4", "rupture": "#d62728",
           "asymmetric_division": "#ff7f0e", "extinction": "#9467bd", "non_finite": "#000000",
           "negative_value": "#8c564b"}


def cycles(directory: Path, from_generation: int) -> tuple[pl.DataFrame, list[str]]:
    """Ended cycles of the sweep: its axes, replicate, founder, divided and mechanism."""
    run = load(directory)
    if not run.axes:
        raise ValueError(f"{directory}: not a sweep directory (no sweep.json)")
    table = (run.cells.filter(pl.col("fate").is_in(ENDED), pl.col("generation") >= from_generation)
             .select(*run.axes, "replicate", "founder_id", (pl.col("fate") == "divided").alias("divided"),
                     "mechanism").collect())
    return table, run.axes


def logit(k: int, n: int) -> float:
    """ln(p / (1 − p)) of k in n, with half a cycle added to each outcome so that 0 and 1 stay
    finite."""
    return math.log((k + 0.5) / (n - k + 0.5))


def crossing(xs: list[float], counts: list[tuple[int, int]], level: float):
    """Where reliability first rises through `level` going up in x: ln x interpolated linearly in
    the logit of reliability between the two bracketing points (exact for a logistic law in ln x).
    -inf when reliability is at or above the level at the smallest x, +inf when it never reaches
    it; (value, the bracketing pair)."""
    target = math.log(level / (1 - level))
    z = [logit(k, n) if n else None for k, n in counts]
    if z[0] is not None and z[0] >= target:
        return -math.inf, None
    for i in range(len(xs) - 1):
        a, b = z[i], z[i + 1]
        if a is None or b is None or not (a < target <= b):
            continue
        la, lb = math.log(xs[i]), math.log(xs[i + 1])
        return math.exp(la + (lb - la) * (target - a) / (b - a)), (xs[i], xs[i + 1])
    return math.inf, None


def boundary(line: pl.DataFrame, x: str, resamples: int, seed: int) -> list[dict]:
    """The crossings of one line (cycles at several values of `x`), with 95% intervals from
    resampling each point's founder trees. Resamples whose crossing falls outside the sampled
    range enter the quantiles as ∓∞, so an interval that reaches past the range is open there."""
    founders = line.group_by(x, "replicate", "founder_id", maintain_order=True).agg(
        pl.len().alias("n"), pl.col("divided").sum().alias("k")).sort(x)
    xs = sorted(founders[x].unique().to_list())
    trees = {v: [(int(r["k"]), int(r["n"])) for r in founders.filter(pl.col(x) == v).iter_rows(named=True)] for v in xs}
    pooled = [tuple(map(sum, zip(*trees[v]))) for v in xs]
    rng = SplitMix64(seed)
    draws = []
    for _ in range(resamples):
        counts = []
        for v in xs:
            picks = [trees[v][rng.next() % len(trees[v])] for _ in trees[v]]
            counts.append((sum(p[0] for p in picks), sum(p[1] for p in picks)))
        draws.append(counts)
    out = []
    for level in LEVELS:
        estimate, between = crossing(xs, pooled, level)
        boot = np.array([crossing(xs, c, level)[0] for c in draws])
        lo, hi = (float(np.quantile(boot, q, method="inverted_cdf")) for q in (0.025, 0.975))
        out.append({"level": level, "estimate": estimate, "lo": lo, "hi": hi,
                    "between": None if between is None else list(between),
                    "resamples_inside": int(np.isfinite(boot).sum())})
    return out


def points(table: pl.DataFrame, axes: list[str]) -> pl.DataFrame:
    """Per point: ended and divided cycles, Wilson interval, and each mechanism's failed cycles."""
    agg = table.group_by(axes).agg(
        pl.len().alias("ended"), pl.col("divided").sum().alias("divided"),
        pl.struct("replicate", "founder_id").n_unique().alias("founders"),
        *[(pl.col("mechanism") == m).sum().alias(m) for m in MECHANISMS]).sort(axes)
    w = [wilson(int(k), int(n)) for k, n in zip(agg["divided"], agg["ended"])]
    return agg.with_columns(pl.Series("reliability", [i["estimate"] for i in w]),
                            pl.Series("lo", [i["lo"] for i in w]), pl.Series("hi", [i["hi"] for i in w]))


def reliability_map(directory: Path, x: str | None, from_generation: int, resamples: int, seed: int):
    """(points, boundary, figure)."""
    table, axes = cycles(directory, from_generation)
    x = x or next((a for a in axes if "doubling" in a), axes[0])
    others = [a for a in axes if a != x]
    per_point = points(table, axes)
    rows = []
    for key, line in (table.group_by(others, maintain_order=True) if others else [((), table)]):
        for b in boundary(line, x, resamples, seed):
            rows.append({**dict(zip(others, key)), **b})
    bounds = pl.DataFrame(rows).sort([*others, "level"]) if rows else pl.DataFrame()
    return per_point, bounds, figure(per_point, bounds, x, others)


def figure(per_point: pl.DataFrame, bounds: pl.DataFrame, x: str, others: list[str]) -> Figure:
    """Per value of the last other axis (the noise, say): reliability against x for each value of
    the first other axis, with the boundary's crossings; and the failed cycles' mechanisms."""
    facet = others[-1] if len(others) >= 2 else None
    line_axis = others[0] if others else None
    facets = sorted(per_point[facet].unique().to_list()) if facet else [None]
    fig = Figure(figsize=(11, 3.8 * len(facets)))
    axs = fig.subplots(len(facets), 2, squeeze=False)
    for (left, right), value in zip(axs, facets):
        part = per_point.filter(pl.col(facet) == value) if facet else per_point
        lines = sorted(part[line_axis].unique().to_list()) if line_axis else [None]
        for k, v in enumerate(lines):
            p = (part.filter(pl.col(line_axis) == v) if line_axis else part).sort(x)
            xs = p[x].to_numpy() * (1 + 0.015 * (k - len(lines) / 2))
            r = p["reliability"].to_numpy()
            err = np.array([r - p["lo"].to_numpy(), p["hi"].to_numpy() - r])
            left.errorbar(xs, r, yerr=err, marker="o", capsize=3, label=f"{line_axis} = {v:g}" if line_axis else None)
        for level in LEVELS:
            left.axhline(level, color="grey", lw=0.6, ls=":")
        if bounds.height:
            inside = bounds.filter(pl.col("estimate").is_finite())
            if facet:
                inside = inside.filter(pl.col(facet) == value)
            for k, b in enumerate(inside.iter_rows(named=True)):
                lo, hi = (min(max(b[e], float(part[x].min())), float(part[x].max())) for e in ("lo", "hi"))
                left.errorbar([b["estimate"]], [b["level"]], xerr=[[b["estimate"] - lo], [hi - b["estimate"]]],
                              fmt="kx", capsize=2, lw=0.8, label="crossing [95%]" if k == 0 else None)
        left.set_xscale("log")
        left.set_xticks(sorted(part[x].unique().to_list()), [f"{t:g}" for t in sorted(part[x].unique().to_list())])
        left.set_ylim(-0.03, 1.03)
        left.set_xlabel(x)
        left.set_ylabel("reliability per cycle [Wilson 95%]")
        left.set_title(f"{facet} = {value:g}" if facet else "reliability")
        if line_axis:
            left.legend(fontsize=7)
        labels, bottom = [], np.zeros(part.height)
        failed = np.maximum((part["ended"] - part["divided"]).to_numpy(), 1)
        for m in MECHANISMS:
            share = part[m].to_numpy() / failed
            if share.any():
                right.bar(range(part.height), share, bottom=bottom, color=COLOURS[m], label=m)
                bottom += share
        for i, r in enumerate(part.iter_rows(named=True)):
            labels.append("\n".join(f"{r[a]:g}" for a in [x, *([line_axis] if line_axis else [])]))
            right.text(i, 1.01, f"{r['ended'] - r['divided']}", ha="center", fontsize=6)
        right.set_xticks(range(part.height), labels, fontsize=6)
        right.set_ylim(0, 1.08)
        right.set_ylabel("share of failed cycles")
        right.set_title(f"mechanisms (ticks: {x}" + (f" / {line_axis}" if line_axis else "") + "; top: failed cycles)")
        right.legend(fontsize=6, loc="lower right")
    fig.tight_layout()
    return fig


def describe(r: dict, x: str) -> str:
    """A crossing in words: its value and interval, or on which side of the sampled range it lies."""
    def num(v):
        if v == -math.inf:
            return "below the range"
        return "above the range" if v == math.inf else f"{v:.3g}"

    if r["estimate"] == -math.inf:
        return f"below the sampled {x} (reliability ≥ {r['level']:g} at the smallest); 95% upper bound {num(r['hi'])}"
    if r["estimate"] == math.inf:
        return f"above the sampled {x} (reliability < {r['level']:g} at every point); 95% lower bound {num(r['lo'])}"
    lo, hi = r["between"]
    return f"{num(r['estimate'])} [{num(r['lo'])}, {num(r['hi'])}], between {lo:g} and {hi:g}"


def markdown(per_point: pl.DataFrame, bounds: pl.DataFrame, axes: list[str], x: str) -> str:
    """The points and the boundary as Markdown tables."""

    head = [*axes, "founders", "ended", "reliability [95%]", *MECHANISMS]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in per_point.iter_rows(named=True):
        rel = "–" if r["reliability"] is None else f"{r['reliability']:.3f} [{r['lo']:.3f}, {r['hi']:.3f}]"
        out.append("| " + " | ".join([*(f"{r[a]:g}" for a in axes), str(r["founders"]), str(r["ended"]), rel,
                                      *(str(r[m]) for m in MECHANISMS)]) + " |")
    if bounds.height:
        others = [a for a in axes if a != x]
        out += ["", f"| {' | '.join(others)} | level | {x} at the crossing [95%] |", "|" + "---|" * (len(others) + 2)]
        for r in bounds.iter_rows(named=True):
            out.append("| " + " | ".join([*(f"{r[a]:g}" for a in others), f"{r['level']:g}", describe(r, x)]) + " |")
    return "\n".join(out) + "\n"


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("dir", type=Path, metavar="SWEEP_DIR")
    add_out(ap, "SWEEP_DIR")
    ap.add_argument("--x", help="the axis the boundary is located along [default: the doubling time]")
    ap.add_argument("--from-generation", type=int, default=0, metavar="G",
                    help="leave cycles of lower generations out [default: 0, founders count]")
    ap.add_argument("--resamples", type=int, default=1000, metavar="B", help="bootstrap resamples [default: 1000]")
    ap.add_argument("--seed", type=int, default=1, help="seed of the bootstrap [default: 1]")


def main(args: argparse.Namespace) -> int:
    out = args.out or args.dir
    out.mkdir(parents=True, exist_ok=True)
    per_point, bounds, fig = reliability_map(args.dir, args.x, args.from_generation, args.resamples, args.seed)
    axes = [c for c in per_point.columns if c not in ("ended", "divided", "founders", "reliability", "lo", "hi", *MECHANISMS)]
    x = args.x or next((a for a in axes if "doubling" in a), axes[0])
    fig.savefig(out / "reliability_map.png", dpi=120, bbox_inches="tight")
    (out / "reliability_map.md").write_text(markdown(per_point, bounds, axes, x))
    bounds.write_parquet(out / "boundary.parquet")
    per_point.write_parquet(out / "points.parquet")
    print(json.dumps({"points": per_point.height, "figure": str(out / "reliability_map.png")}))
    return 0
