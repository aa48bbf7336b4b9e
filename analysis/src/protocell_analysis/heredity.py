"""Selection on reproduction in a sweep over `heredity.doubling_time_mutation_sd` (and the
population mode): per generation, the mean log doubling time relative to the founders'
(ln Td/Td0) and the reliability, with 95% intervals from a bootstrap over founder trees
(replicates pooled); and the selection differential S = E[ln Td | divided] − E[ln Td | ended] over
the ended cycles of generation ≥ 1, the per-generation change in ln Td that selection alone would
make with full heritability (Robertson-Price). Cells alive at the end are counted: a run cut off
before its last generations ended favours fast lineages in the deep generations, so the table
shows them.

    protocell-analysis heredity runs/heredity     # writes DIR/heredity.md and DIR/heredity.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import polars as pl
from matplotlib.figure import Figure

from .common import add_out
from .lineage_stats import ENDED, RECORDED_ONLY, draws, wilson
from .load import load

SD = "doubling_time_mutation_sd"


def cells(directory: Path) -> tuple[pl.DataFrame, list[str]]:
    """Simulated cells with ln(Td/Td0), `tree` (replicate, founder) and `group` (the other axes)."""
    run = load(directory)
    if SD not in run.axes:
        raise ValueError(f"{directory}: a sweep over heredity.doubling_time_mutation_sd is needed")
    groups = [a for a in run.axes if a != SD]
    frame = run.cells.filter(~pl.col("fate").is_in(RECORDED_ONLY)).collect()
    td0 = frame.filter(pl.col("generation") == 0)["doubling_time_s"].unique()
    if td0.len() != 1:
        raise ValueError(f"{directory}: founders with different doubling times {td0.to_list()}")
    frame = frame.with_columns((pl.col("doubling_time_s") / td0.item()).log().alias("log_td"),
                               pl.struct("replicate", "founder_id").rank("dense").alias("tree"))
    return frame, [*groups, SD]


def _interval(values: list[float], trees: int) -> tuple[float | None, float | None]:
    """The percentile interval of the resampled values; none from fewer than two founder trees."""
    v = np.array([x for x in values if x is not None and np.isfinite(x)])
    return (float(np.quantile(v, 0.025)), float(np.quantile(v, 0.975))) if v.size and trees >= 2 else (None, None)


def by_generation(part: pl.DataFrame, resamples: int, seed: int) -> list[dict]:
    """Per generation: cells, mean ln(Td/Td0) with its bootstrap interval, and reliability (Wilson)."""
    trees = sorted(part["tree"].unique().to_list())
    sums = {}
    for (tree, g), sub in part.group_by("tree", "generation"):
        sums[(tree, g)] = (float(sub["log_td"].sum()), sub.height)
    resampled = draws(len(trees), resamples, seed)
    rows = []
    for g in sorted(part["generation"].unique().to_list()):
        of = part.filter(pl.col("generation") == g)
        ended = of.filter(pl.col("fate").is_in(ENDED))
        boot = []
        for d in resampled:
            s = [sums.get((trees[i], g), (0.0, 0)) for i in d]
            n = sum(x[1] for x in s)
            boot.append(sum(x[0] for x in s) / n if n else None)
        lo, hi = _interval(boot, len(trees))
        w = wilson(int((ended["fate"] == "divided").sum()), ended.height)
        rows.append({"generation": g, "cells": of.height, "log_td": float(of["log_td"].mean()), "lo": lo, "hi": hi,
                     "reliability": w["estimate"], "rel_lo": w["lo"], "rel_hi": w["hi"], "ended": ended.height})
    return rows


def selection(part: pl.DataFrame, resamples: int, seed: int) -> dict:
    """S = E[ln Td | divided] − E[ln Td | ended] over ended cycles of generation ≥ 1, bootstrap over trees."""
    ended = part.filter(pl.col("fate").is_in(ENDED), pl.col("generation") >= 1)

    def s(frame: pl.DataFrame):
        if frame.height == 0 or not (frame["fate"] == "divided").any():
            return None
        return float(frame.filter(pl.col("fate") == "divided")["log_td"].mean() - frame["log_td"].mean())

    trees = sorted(ended["tree"].unique().to_list())
    by_tree = {t: ended.filter(pl.col("tree") == t) for t in trees}
    boot = [s(pl.concat([by_tree[trees[i]] for i in d])) for d in draws(len(trees), resamples, seed)] if trees else []
    lo, hi = _interval(boot, len(trees))
    alive = part.filter(pl.col("fate") == "alive").height
    return {"S": s(ended), "lo": lo, "hi": hi, "ended": ended.height, "alive": alive}


def analyse(directory: Path, resamples: int, seed: int):
    frame, keys = cells(directory)
    out = []
    for key, part in frame.group_by(keys, maintain_order=True):
        point = dict(zip(keys, key))
        out.append({"point": point, "generations": by_generation(part, resamples, seed),
                    "selection": selection(part, resamples, seed), "trees": part["tree"].n_unique()})
    return sorted(out, key=lambda r: tuple(str(v) for v in r["point"].values())), keys


def markdown(results: list[dict], keys: list[str]) -> str:
    def num(v, f=".3f"):
        return "–" if v is None else format(v, f)

    lines = ["| " + " | ".join(keys) + " | founder trees | S: mean ln Td of divided − of ended cycles [95%] | ended cycles | alive at the end |",
             "|" + "---|" * (len(keys) + 4)]
    for r in results:
        s = r["selection"]
        lines.append("| " + " | ".join(str(r["point"][k]) for k in keys) +
                     f" | {r['trees']} | {num(s['S'], '+.4f')} [{num(s['lo'], '+.4f')}, {num(s['hi'], '+.4f')}] | {s['ended']} | {s['alive']} |")
    lines += ["", "| " + " | ".join(keys) + " | generation | cells | mean ln(Td/Td0) [95%] | reliability [95%] |",
              "|" + "---|" * (len(keys) + 4)]
    for r in results:
        for g in r["generations"]:
            lines.append("| " + " | ".join(str(r["point"][k]) for k in keys) +
                         f" | {g['generation']} | {g['cells']} | {g['log_td']:+.4f} [{num(g['lo'], '+.4f')}, {num(g['hi'], '+.4f')}]"
                         f" | {num(g['reliability'])} [{num(g['rel_lo'])}, {num(g['rel_hi'])}] |")
    return "\n".join(lines) + "\n"


def figure(results: list[dict], keys: list[str]) -> Figure:
    groups = sorted({tuple((k, r["point"][k]) for k in keys if k != SD) for r in results})
    fig = Figure(figsize=(10, 3.6 * len(groups)))
    axs = fig.subplots(len(groups), 2, squeeze=False)
    for (left, right), group in zip(axs, groups):
        for r in results:
            if tuple((k, r["point"][k]) for k in keys if k != SD) != group:
                continue
            g = r["generations"]
            x = np.array([row["generation"] for row in g]) + (0.08 if r["point"][SD] else 0.0)
            label = f"mutation sd {r['point'][SD]:g}"
            y = np.array([row["log_td"] for row in g])
            err = np.array([[row["log_td"] - (row["lo"] if row["lo"] is not None else row["log_td"]) for row in g],
                            [(row["hi"] if row["hi"] is not None else row["log_td"]) - row["log_td"] for row in g]])
            left.errorbar(x, y, yerr=err, marker="o", capsize=3, label=label)
            rel = np.array([np.nan if row["reliability"] is None else row["reliability"] for row in g])
            rerr = np.array([[0 if row["reliability"] is None else row["reliability"] - row["rel_lo"] for row in g],
                             [0 if row["reliability"] is None else row["rel_hi"] - row["reliability"] for row in g]])
            right.errorbar(x, rel, yerr=rerr, marker="o", capsize=3, label=label)
        title = ", ".join(f"{k} = {v}" for k, v in group)
        left.set_title(title)
        left.set_xlabel("generation")
        left.set_ylabel("mean ln(Td / Td0) [95%]")
        left.axhline(0, color="grey", lw=0.6)
        left.legend(fontsize=7)
        right.set_title(title)
        right.set_xlabel("generation")
        right.set_ylabel("reliability [Wilson 95%]")
        right.set_ylim(-0.03, 1.03)
        right.legend(fontsize=7)
    fig.tight_layout()
    return fig


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("dir", type=Path, metavar="SWEEP_DIR")
    add_out(ap, "SWEEP_DIR")
    ap.add_argument("--resamples", type=int, default=1000, metavar="B", help="bootstrap resamples [default: 1000]")
    ap.add_argument("--seed", type=int, default=1, help="seed of the bootstrap [default: 1]")


def main(args: argparse.Namespace) -> int:
    out = args.out or args.dir
    out.mkdir(parents=True, exist_ok=True)
    results, keys = analyse(args.dir, args.resamples, args.seed)
    (out / "heredity.md").write_text(markdown(results, keys))
    figure(results, keys).savefig(out / "heredity.png", dpi=120, bbox_inches="tight")
    print(out / "heredity.md")
    return 0
