"""The phase diagram of a sweep: reliability (the fraction of ended cycles that divided) as a heat
map over two axes, from the `reliability.parquet` that `protocell stats SWEEP_DIR` writes.

    python analysis/phase_diagram.py runs/sweep_td_k3 [--x doubling_time_s] [--y k3] [--facet AXIS]
"""

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import polars as pl  # noqa: E402


def grid(table: pl.DataFrame, x: str, y: str, value: str) -> tuple[list, list, np.ndarray]:
    """Values of `value` on the (y, x) grid, averaged over any other axis; NaN where no cycle ended."""
    merged = table.group_by([x, y]).agg(
        (pl.col("divided").sum() / pl.col("ended").sum()).alias("reliability"),
        pl.col("cycle_mean_s").mean(),
    )
    xs, ys = sorted(merged[x].unique().to_list()), sorted(merged[y].unique().to_list())
    z = np.full((len(ys), len(xs)), np.nan)
    for row in merged.iter_rows(named=True):
        if row[value] is not None:
            z[ys.index(row[y]), xs.index(row[x])] = row[value]
    return xs, ys, z


def panel(ax, table: pl.DataFrame, x: str, y: str):
    """One heat map of reliability on `ax`, each cell labelled with its reliability and mean cycle."""
    xs, ys, z = grid(table, x, y, "reliability")
    _, _, cycles = grid(table, x, y, "cycle_mean_s")
    im = ax.imshow(z, origin="lower", cmap="viridis", vmin=0.0, vmax=1.0, aspect="auto")
    ax.set_xticks(range(len(xs)), [f"{v:g}" for v in xs])
    ax.set_yticks(range(len(ys)), [f"{v:g}" for v in ys])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    for i in range(len(ys)):
        for j in range(len(xs)):
            text = "–" if np.isnan(z[i, j]) else f"{z[i, j]:.2f}"
            if not np.isnan(cycles[i, j]):
                text += f"\n{cycles[i, j]:.0f} s"
            ax.text(j, i, text, ha="center", va="center", color="white" if z[i, j] < 0.6 else "black", fontsize=8)
    return im


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir", type=Path)
    parser.add_argument("--x")
    parser.add_argument("--y")
    parser.add_argument("--facet", help="a third axis: one panel per value")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    axes = [a["column"] for a in json.loads((args.sweep_dir / "sweep.json").read_text())["sweep"]["axes"]]
    if len(axes) < 2 and not (args.x and args.y):
        raise SystemExit("a phase diagram needs two axes")
    x = args.x or axes[-1]
    y = args.y or next(a for a in axes if a != x)
    table = pl.read_parquet(args.sweep_dir / "reliability.parquet")
    facets = [(None, table)]
    if args.facet:
        facets = [(v, table.filter(pl.col(args.facet) == v)) for v in sorted(table[args.facet].unique().to_list())]
    fig, axs = plt.subplots(1, len(facets), figsize=(5.5 * len(facets), 4.4), squeeze=False)
    for k, (ax, (value, part)) in enumerate(zip(axs[0], facets)):
        im = panel(ax, part, x, y)
        if k:
            ax.set_ylabel("")
        ax.set_title(f"{args.facet} = {value}" if args.facet else "Reliability over the sweep")
    fig.suptitle("cell: reliability (divided / ended cycles), mean cycle; –: no cycle ended")
    fig.colorbar(im, ax=list(axs[0]), label="reliability (divided / ended cycles)")
    out = args.out or args.sweep_dir / "phase_diagram.png"
    fig.savefig(out, dpi=120, bbox_inches="tight")
    print(f"written {out}")


if __name__ == "__main__":
    main()
