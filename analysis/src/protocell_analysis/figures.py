"""Figures of a protocell run, each a function returning a matplotlib Figure with units on every
axis: the cycle-time histogram against the Euler-Lotka population doubling time, reliability by
generation with Wilson intervals, Kaplan-Meier time to failure with Greenwood bands, the
kin-correlation matrix, S_d against S_b with the fitted slope, the lineage tree on a time axis
coloured by dominant morphogen, membrane length against the growth law (like Fig. 7d/e), and the
pressure along the founder's contour at its last snapshot (like Fig. 6, from run.mcap).

    data = FigureData.of("runs/default")      # reads the tables, computes the statistics once
    cycle_times(data).savefig("cycle_times.png")
    save_all(data, "runs/default/figures")
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import matplotlib.ticker
import numpy as np
import polars as pl
from matplotlib.figure import Figure

from .lineage_stats import report as lineage_report
from .load import load

COLOURS = {"g1": "#d7301f", "g2": "#2b5cd7", "none": "#888888"}


def _cycle_histogram(data, ax) -> None:
    cells, m, frm = data
    cycles = cells.filter((pl.col("fate") == "divided") & (pl.col("generation") >= frm))["cycle_time_s"]
    ax.hist(cycles.to_list(), bins=20, color="#555555", label="cycle time τ")
    for key, style, label in [("growth.euler_lotka_per_s", "--", "ln 2 / Λ, Euler-Lotka"), ("growth.observed_per_s", ":", "ln 2 / Λ, observed N(t)")]:
        lam = m[key]["estimate"]
        if lam:
            ax.axvline(np.log(2) / lam, color="#d7301f", linestyle=style, label=label)
    ax.set_xlabel("cycle time (s)")
    ax.set_ylabel("divisions (count)")
    mean = f", mean {cycles.mean():.0f} s" if len(cycles) else ""
    ax.set_title(f"Cycle time ({len(cycles)} cycles of generation ≥ {frm}{mean})")
    ax.legend(loc="upper right", fontsize=8)


def _value(v) -> float:
    """A report's number, NaN for none (an exact 0 stays 0)."""
    return np.nan if v is None else v


def _errorbars(values: list[dict]):
    est = np.array([v["estimate"] if v["estimate"] is not None else np.nan for v in values])
    lo = np.array([v["lo"] if v["lo"] is not None else np.nan for v in values])
    hi = np.array([v["hi"] if v["hi"] is not None else np.nan for v in values])
    return est, np.vstack([est - lo, hi - est])


def _reliability(report: dict, ax) -> None:
    g = report["generations"]
    gen = [r["generation"] for r in g]
    est, err = _errorbars([r["reliability"] for r in g])
    ax.errorbar(gen, est, yerr=err, fmt="o-", capsize=3, label="reliability (divided / ended), Wilson 95%")
    ax.plot(gen, [r["lineage_survival"] for r in g], "s--", label="lineage survival")
    ax.plot(gen, [r["size_balance"] if r["size_balance"] is not None else np.nan for r in g], "^:", label="daughter size balance")
    ax.set_ylim(0, 1.05)
    ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    ax.set_xlabel("generation")
    ax.set_ylabel("fraction (of ended cycles, founders, divisions)")
    ax.set_title("Reliability by generation")
    ax.legend(loc="lower left", fontsize=8)


def kaplan_meier_steps(curve: dict, longest_s: float):
    """A survival curve of the report as step arrays (age, survival, lo, hi) from age 0, held at its
    last value until `longest_s` (the longest life counted), so that a curve without failure
    shows as survival 1 over the ages observed."""
    steps = curve["steps"]
    ages = [0.0] + [s["age_s"] for s in steps]
    values = [[1.0] + [s[k] for s in steps] for k in ("survival", "lo", "hi")]
    if longest_s > ages[-1]:
        ages.append(longest_s)
        for v in values:
            v.append(v[-1])
    return ages, *values


def _survival(data, ax) -> None:
    cells, report = data
    frm = report["options"]["from_generation"]
    counted = cells.filter((pl.col("generation") >= frm) & ~pl.col("fate").is_in(["unfollowed", "sampled_out"]))
    longest = float((counted["end_time_s"] - counted["birth_time_s"]).max() or 0.0)
    for c in report["survival"]:
        ages, surv, lo, hi = kaplan_meier_steps(c, longest)
        line = ax.step(ages, surv, where="post", label=f"{c['failure']} ({c['failures']} of {c['cells']})")[0]
        ax.fill_between(ages, lo, hi, step="post", alpha=0.2, color=line.get_color())
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("age (s since birth)")
    ax.set_ylabel("survival (division censors)")
    ax.set_title("Time to failure (Kaplan-Meier, Greenwood 95%)")
    ax.legend(loc="lower left", fontsize=8)


def _kin_matrix(report: dict, ax) -> None:
    kin = report["measures"]
    rows, cols = ["mother_daughter", "sisters", "cousins"], ["cycle_time_s", "birth_area_um2"]
    grid = np.array([[_value(kin[f"kin.{r}.{c}"]["estimate"]) for c in cols] for r in rows], dtype=float)
    im = ax.imshow(grid, vmin=-1, vmax=1, cmap="RdBu_r")
    for i, r in enumerate(rows):
        for j, c in enumerate(cols):
            v = kin[f"kin.{r}.{c}"]
            lo, hi = v["lo"], v["hi"]
            band = f"\n[{lo:.2f}, {hi:.2f}]" if lo is not None else ""
            ax.text(j, i, f"{grid[i, j]:.2f}{band}\n{v['n']} pairs", ha="center", va="center", fontsize=8)
    ax.set_xticks(range(2), ["τ", "S_b"])
    ax.set_yticks(range(3), ["mother-daughter", "sisters", "cousins"])
    ax.set_xlabel("trait (τ: cycle time, s; S_b: birth area, µm²)")
    ax.set_ylabel("relatives")
    ax.set_title("Kin correlations (Pearson, bootstrap 95%)")
    ax.figure.colorbar(im, ax=ax)


def _size_control(data, ax) -> None:
    cells, report = data
    m = report["measures"]
    frm = report["options"]["from_generation"]
    cyc = cells.filter((pl.col("fate") == "divided") & (pl.col("generation") >= frm))
    sb, sd = cyc["area_birth_um2"].to_numpy(), cyc["area_end_um2"].to_numpy()
    ax.plot(sb, sd, ".", alpha=0.5, color="#555555")
    b = m["size_control.division_on_birth_slope"]
    if b["estimate"] is not None:
        x = np.linspace(sb.min(), sb.max(), 2)
        band = f" [{b['lo']:.2f}, {b['hi']:.2f}]" if b["lo"] is not None else ""
        ax.plot(x, sd.mean() + b["estimate"] * (x - sb.mean()), "-", color="#d7301f", label=f"slope {b['estimate']:.2f}{band}")
        for ref, style, name in [(0.0, ":", "sizer"), (1.0, "--", "adder"), (2.0, "-.", "timer")]:
            ax.plot(x, sd.mean() + ref * (x - sb.mean()), style, color="#888888", label=f"{name} (slope {ref:.0f})")
    ax.set_xlabel("birth area S_b (µm²)")
    ax.set_ylabel("division area S_d (µm²)")
    ax.set_title(f"Size control (α = {_value(m['size_control.alpha']['estimate']):.2f})")
    ax.legend(loc="upper left", fontsize=8)


def _lineage_tree(cells: pl.DataFrame, ax) -> None:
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
    ax.set_ylabel("cells (one row each, in leaf order)")
    ax.set_title("Lineage tree (red: g1-dominated at birth, blue: g2)")


def _length_vs_law(ts: pl.DataFrame, ax, max_cells: int = 6) -> None:
    """Membrane length and the eq. 15 target of the first cells of the first lineage."""
    born = ts.group_by("cell_id").agg(pl.col("time_s").min()).sort(["time_s", "cell_id"])
    ids = born["cell_id"].head(max_cells).to_list()
    for k, cid in enumerate(ids):
        c = ts.filter(pl.col("cell_id") == cid).sort("time_s")
        ax.plot(c["time_s"], c["length_um"], color=f"C{k}", lw=1.5, label=f"cell {cid}")
        ax.plot(c["time_s"], c["length_target_um"], color=f"C{k}", lw=1, ls="--")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("contour length (µm)")
    ax.set_title("Length (solid) against the growth law (dashed)")
    ax.legend(fontsize=7)


def _pressure_profile(data: tuple[Path, int], ax) -> None:
    """Total pressure against arclength at the cell's last snapshot, from run.mcap."""
    from mcap.reader import make_reader

    run, cell = data
    last = None
    with open(run / "run.mcap", "rb") as f:
        for _, _, message in make_reader(f).iter_messages(topics=["/pressure"]):
            m = json.loads(message.data)
            if m["cell_id"] == cell:
                last = (message.log_time, m)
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


@dataclass
class FigureData:
    """What the figures draw: a run's tables and its lineage statistics."""

    run: Path
    cells: pl.DataFrame
    timeseries: pl.DataFrame
    report: dict

    @classmethod
    def of(cls, directory: str | Path, from_generation: int = 1, resamples: int = 1000, seed: int = 1) -> FigureData:
        """Reads a run directory; the statistics are those of `protocell stats` with these options."""
        run = load(directory)
        if run.kind == "sweep":
            raise ValueError(f"{directory}: a sweep; the figures are of one run (phase-diagram draws a sweep)")
        cells = run.cells.collect()
        report = lineage_report(cells, run.divisions.collect(), from_generation, resamples, seed)
        return cls(run.path, cells, run.timeseries.collect(), report)


def _figure(draw, data) -> Figure:
    fig = Figure(figsize=(6.4, 4.0), dpi=100)
    draw(data, fig.subplots())
    fig.tight_layout()
    return fig


def cycle_times(d: FigureData) -> Figure:
    return _figure(_cycle_histogram, (d.cells, d.report["measures"], d.report["options"]["from_generation"]))


def reliability(d: FigureData) -> Figure:
    return _figure(_reliability, d.report)


def survival(d: FigureData) -> Figure:
    return _figure(_survival, (d.cells, d.report))


def kin_correlations(d: FigureData) -> Figure:
    return _figure(_kin_matrix, d.report)


def size_control(d: FigureData) -> Figure:
    return _figure(_size_control, (d.cells, d.report))


def lineage_tree(d: FigureData) -> Figure:
    return _figure(_lineage_tree, d.cells)


def length_vs_law(d: FigureData) -> Figure:
    return _figure(_length_vs_law, d.timeseries)


def pressure_profile(d: FigureData, cell: int = 0) -> Figure:
    return _figure(_pressure_profile, (d.run, cell))


FIGURES = {
    "cycle_times": cycle_times,
    "reliability": reliability,
    "survival": survival,
    "kin_correlations": kin_correlations,
    "size_control": size_control,
    "lineage_tree": lineage_tree,
    "length_vs_law": length_vs_law,
    "pressure_profile": pressure_profile,
}
"""Every figure by the name of its file (NAME.png)."""


def save_all(d: FigureData, out: str | Path) -> list[Path]:
    """Writes every figure as OUT/NAME.png and returns the paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, make in FIGURES.items():
        paths.append(out / f"{name}.png")
        make(d).savefig(paths[-1])
    return paths
