"""The phase diagram of a sweep: reliability (the fraction of ended cycles that divided, with its
Wilson 95% interval) as a heat map over two axes, from the `measures.parquet` that
`protocell stats SWEEP_DIR` writes (cycles of generation >= 1, as `protocell stats`).

    protocell-analysis phase-diagram runs/sweep_td_k3 [--x doubling_time_s] [--y k3] [--facet AXIS]   # writes DIR/phase_diagram.png
"""

import argparse
import json
from pathlib import Path

import numpy as np
import polars as pl
from matplotlib.figure import Figure

from .common import add_out
from .lineage_stats import wilson


def points(measures: pl.DataFrame, axes: list[str]) -> pl.DataFrame:
    """One row per point: ended cycles, divided cycles, divided cycles' summed cycle time."""
    def take(key, name):
        return measures.filter(pl.col("key") == key).select(*axes, pl.col("estimate").alias(name), pl.col("n").alias(f"{name}_n"))

    t = take("fates.divided", "reliability").join(take("traits.cycle_time_s.mean", "cycle"), on=axes, how="left")
    return t.with_columns(
        pl.col("reliability_n").alias("ended"),
        (pl.col("reliability").fill_null(0.0) * pl.col("reliability_n")).round().alias("divided"),
        (pl.col("cycle").fill_null(0.0) * pl.col("cycle_n")).alias("cycle_sum"),
    )


def grid(table: pl.DataFrame, x: str, y: str):
    """Per (y, x) cell, pooled over any other axis: (divided, ended, mean cycle)."""
    merged = table.group_by([x, y]).agg(pl.col("divided").sum(), pl.col("ended").sum(), pl.col("cycle_sum").sum(), pl.col("cycle_n").sum())
    xs, ys = sorted(merged[x].unique().to_list()), sorted(merged[y].unique().to_list())
    cells = {}
    for r in merged.iter_rows(named=True):
        cycle = r["cycle_sum"] / r["cycle_n"] if r["cycle_n"] else None
        cells[(ys.index(r[y]), xs.index(r[x]))] = (int(r["divided"]), int(r["ended"]), cycle)
    return xs, ys, cells


def panel(ax, table: pl.DataFrame, x: str, y: str):
    """One heat map of reliability on `ax`, each cell labelled with reliability [Wilson 95%], ended
    cycles and mean cycle time."""
    xs, ys, cells = grid(table, x, y)
    z = np.full((len(ys), len(xs)), np.nan)
    for (i, j), (k, n, _) in cells.items():
        if n:
            z[i, j] = k / n
    im = ax.imshow(z, origin="lower", cmap="viridis", vmin=0.0, vmax=1.0, aspect="auto")
    ax.set_xticks(range(len(xs)), [f"{v:g}" for v in xs])
    ax.set_yticks(range(len(ys)), [f"{v:g}" for v in ys])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    for (i, j), (k, n, cycle) in cells.items():
        w = wilson(k, n)
        text = "–" if not n else f"{w['estimate']:.3f}\n[{w['lo']:.3f}, {w['hi']:.3f}]\nn = {n}"
        if cycle is not None:
            text += f"\n{cycle:.0f} s"
        ax.text(j, i, text, ha="center", va="center", color="white" if not n or k / n < 0.6 else "black", fontsize=7)
    return im


def phase_diagram(sweep_dir: str | Path, x: str | None = None, y: str | None = None, facet: str | None = None) -> Figure:
    """Reliability over two of the sweep's axes (the last two by default), one panel per value of
    `facet`, from the sweep's measures.parquet (written by `protocell stats SWEEP_DIR`)."""
    sweep_dir = Path(sweep_dir)
    axes = [a["column"] for a in json.loads((sweep_dir / "sweep.json").read_text())["sweep"]["axes"]]
    if len(axes) < 2 and not (x and y):
        raise ValueError(f"{sweep_dir}: a phase diagram needs two axes, the sweep has {axes}")
    x = x or axes[-1]
    y = y or next(a for a in axes if a != x)
    table = points(pl.read_parquet(sweep_dir / "measures.parquet"), axes)
    facets = [(None, table)]
    if facet:
        facets = [(v, table.filter(pl.col(facet) == v)) for v in sorted(table[facet].unique().to_list())]
    fig = Figure(figsize=(5.5 * len(facets), 4.4))
    axs = fig.subplots(1, len(facets), squeeze=False)
    for k, (ax, (value, part)) in enumerate(zip(axs[0], facets)):
        im = panel(ax, part, x, y)
        if k:
            ax.set_ylabel("")
        ax.set_title(f"{facet} = {value}" if facet else "Reliability over the sweep")
    fig.suptitle("cell: reliability (divided / ended cycles) [Wilson 95%], ended cycles, mean cycle; –: no cycle ended")
    fig.colorbar(im, ax=list(axs[0]), label="reliability (divided / ended cycles)")
    return fig


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("dir", type=Path, metavar="SWEEP_DIR")
    add_out(ap, "SWEEP_DIR")
    ap.add_argument("--x", help="the axis across [default: the sweep's last]")
    ap.add_argument("--y", help="the axis up [default: the first other]")
    ap.add_argument("--facet", help="a third axis: one panel per value")


def main(args: argparse.Namespace) -> int:
    out = args.out or args.dir
    out.mkdir(parents=True, exist_ok=True)
    fig = phase_diagram(args.dir, args.x, args.y, args.facet)
    fig.savefig(out / "phase_diagram.png", dpi=120, bbox_inches="tight")
    print(out / "phase_diagram.png")
    return 0
