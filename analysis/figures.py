"""Figures of a protocell run (PNG, matplotlib): cycle-time histogram, reliability by generation, the
lineage tree on a time axis coloured by dominant morphogen, membrane length against the growth law
(like Fig. 7d/e), and the pressure along the founder's contour at its last snapshot before dividing
(like Fig. 6, from run.mcap).

Usage: python analysis/figures.py RUN_DIR [OUT_DIR]   (OUT_DIR defaults to RUN_DIR/figures)
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402
import polars as pl  # noqa: E402

import lineage_stats  # noqa: E402

COLOURS = {"g1": "#d7301f", "g2": "#2b5cd7", "none": "#888888"}


def cycle_histogram(cells: pl.DataFrame, ax) -> None:
    cycles = cells.filter(pl.col("fate") == "divided")["cycle_time_s"]
    ax.hist(cycles.to_list(), bins=20, color="#555555")
    ax.set_xlabel("cycle time (s)")
    ax.set_ylabel("divisions")
    ax.set_title(f"Cycle time ({len(cycles)} divisions, mean {cycles.mean():.0f} s)")


def reliability(table: pl.DataFrame, ax) -> None:
    ax.plot(table["generation"], table["divided_fraction"], "o-", label="fraction that divided")
    ax.plot(table["generation"], table["lineage_survival"], "s--", label="lineage survival")
    if "size_balance" in table.columns:
        ax.plot(table["generation"], table["size_balance"], "^:", label="daughter size balance")
    ax.set_ylim(0, 1.05)
    ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    ax.set_xlabel("generation")
    ax.set_title("Reliability by generation")
    ax.legend(loc="lower left")


def lineage_tree(cells: pl.DataFrame, ax) -> None:
    """Each cell a horizontal bar from birth to end at its leaf-order height; links at divisions."""
    rows = {r["cell_id"]: r for r in cells.iter_rows(named=True)}
    children: dict[int, list[int]] = {}
    for r in rows.values():
        if r["parent_id"] is not None:
            children.setdefault(r["parent_id"], []).append(r["cell_id"])
    y: dict[int, float] = {}
    leaf = [0]

    def place(cid: int) -> float:
        kids = sorted(children.get(cid, []))
        if not kids:
            y[cid] = leaf[0]
            leaf[0] += 1
        else:
            y[cid] = sum(place(k) for k in kids) / len(kids)
        return y[cid]

    for root in sorted(c for c, r in rows.items() if r["parent_id"] is None):
        place(root)
    for cid, r in rows.items():
        colour = COLOURS.get(r["dominant_at_birth"], "#888888")
        ax.plot([r["birth_time_s"], r["end_time_s"]], [y[cid], y[cid]], color=colour, lw=2)
        for k in children.get(cid, []):
            ax.plot([r["end_time_s"], r["end_time_s"]], [y[cid], y[k]], color="#999999", lw=0.8)
    ax.set_xlabel("time (s)")
    ax.set_yticks([])
    ax.set_title("Lineage tree (red: g1-dominated at birth, blue: g2)")


def length_vs_law(ts: pl.DataFrame, ax, max_cells: int = 6) -> None:
    """Membrane length and the eq. 15 target of the first cells of the first lineage."""
    ids = ts["cell_id"].unique().sort().head(max_cells).to_list()
    for k, cid in enumerate(ids):
        c = ts.filter(pl.col("cell_id") == cid).sort("time_s")
        ax.plot(c["time_s"], c["length_um"], color=f"C{k}", lw=1.5, label=f"cell {cid}")
        ax.plot(c["time_s"], c["length_target_um"], color=f"C{k}", lw=1, ls="--")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("contour length (µm)")
    ax.set_title("Length (solid) against the growth law (dashed)")
    ax.legend(fontsize=7)


def pressure_profile(run: Path, ax, cell: int = 0) -> None:
    """Total pressure against arclength at the cell's last snapshot, from run.mcap."""
    from mcap.reader import make_reader

    last = None
    with open(run / "run.mcap", "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(topics=[f"/cell/{cell}/pressure"]):
            last = (message.log_time, json.loads(message.data))
    if last is None:
        ax.set_title(f"no pressure snapshots of cell {cell}")
        return
    t, m = last
    x, y, p = np.array(m["x_um"]), np.array(m["y_um"]), np.array(m["pressure_pa"])
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    ax.plot(s, (p - p.mean()) / 1e6, color="#333333")
    ax.axhline(0.0, color="#aaaaaa", lw=0.8)
    ax.set_xlabel("arclength along the contour (µm)")
    ax.set_ylabel("pressure − mean (MPa)")
    ax.set_title(f"Pressure along cell {cell} at t = {t / 1e9:.0f} s (Fig. 6)")


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__)
        return 2
    run = Path(argv[0])
    out = Path(argv[1]) if len(argv) > 1 else run / "figures"
    out.mkdir(parents=True, exist_ok=True)
    cells_lf, divisions_lf = lineage_stats.scan(run, "cells.parquet"), lineage_stats.scan(run, "divisions.parquet")
    cells = cells_lf.collect()
    table = lineage_stats.per_generation(cells_lf, divisions_lf)
    ts = pl.read_parquet(run / "timeseries.parquet")
    for name, draw, data in [
        ("cycle_times.png", cycle_histogram, cells),
        ("reliability.png", reliability, table),
        ("lineage_tree.png", lineage_tree, cells),
        ("length_vs_law.png", length_vs_law, ts),
    ]:
        fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
        draw(data, ax)
        fig.tight_layout()
        fig.savefig(out / name)
        plt.close(fig)
        print(out / name)
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    pressure_profile(run, ax)
    fig.tight_layout()
    fig.savefig(out / "pressure_profile.png")
    plt.close(fig)
    print(out / "pressure_profile.png")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
