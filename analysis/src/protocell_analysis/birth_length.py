"""Fig. 7e through the whole cycle: how closely the contour length follows eq. 15 from birth on, for
neck thresholds down to 2 dx at dx = 0.25 µm (converged numerics), against the default (1 µm at
dx = 0.5 µm).

Each setting is a tree of FOUNDERS founders for GENERATIONS generations (seed 7), sampled every
second. Reported: reliability (Wilson 95%), mean cycle, the median of |L/L* − 1|, the fraction of
samples within 2% of L* over the whole cycle and in the first 30 s, and the median excess at the
first sample after birth.

    protocell-analysis birth-length [--out runs/birth_length]
"""

import argparse
import polars as pl

from .common import add_out, add_population
from .convergence import base, merged, run_setting

FINE = {"lattice": {"dx_um": 0.25, "dt_s": 0.002}, "membrane": {"steps_per_membrane_step": 50}}
SETTINGS = [
    ("dx 0.5 µm, neck 1.0 µm (default)", {}),
    ("dx 0.25 µm, neck 1.0 µm", merged(FINE, {"division": {"neck_threshold_um": 1.0}})),
    ("dx 0.25 µm, neck 0.75 µm", merged(FINE, {"division": {"neck_threshold_um": 0.75}})),
    ("dx 0.25 µm, neck 0.5 µm (2 dx)", merged(FINE, {"division": {"neck_threshold_um": 0.5}})),
]


def length_law(run_dir):
    """Deviation of the length from eq. 15, over the cycle and just after birth."""
    ts = pl.read_parquet(run_dir / "timeseries.parquet").with_columns(
        dev=(pl.col("length_um") / pl.col("length_target_um") - 1),
        age=pl.col("time_s") - pl.col("time_s").min().over("cell_id"),
    )
    born = ts.join(
        pl.read_parquet(run_dir / "cells.parquet").filter(pl.col("generation") > 0).select("cell_id"), on="cell_id"
    )
    first = born.filter(pl.col("age") == pl.col("age").min().over("cell_id"))
    young = ts.filter(pl.col("age") <= 30)
    return {
        "median |dev|": ts["dev"].abs().median(),
        "within 2%": (ts["dev"].abs() <= 0.02).mean(),
        "within 2%, first 30 s": (young["dev"].abs() <= 0.02).mean(),
        "excess at birth": first["dev"].median() if first.height else float("nan"),
    }


def add_arguments(ap: argparse.ArgumentParser) -> None:
    add_out(ap, "runs/birth_length")
    add_population(ap, founders=4, generations=2, t_end=1200.0)


def main(args: argparse.Namespace) -> int:
    tables = merged(
        base(args.scenario_seed, args.founders, args.generations, args.t_end), {"output": {"sample_interval_s": 1.0}}
    )
    lines = [
        "| setting | reliability (95% CI) | cycle, s | median abs(L/L* − 1) | within 2%: whole cycle "
        "| within 2%: first 30 s | excess at birth (median) |",
        "|---|---|---|---|---|---|---|",
    ]
    for k, (label, over) in enumerate(SETTINGS):
        r = run_setting(args.binary, args.out, f"setting{k}", merged(tables, over), args.threads)
        law = length_law(args.out / f"setting{k}" / "run")
        lo, hi = r["reliability_ci"]
        cycle = f"{r['cycle_mean']:.0f}" if r["divided"] else "–"
        lines.append(
            f"| {label} | {r['divided']}/{r['ended']} ({lo:.2f}-{hi:.2f}) | {cycle} | {law['median |dev|']:.2%} "
            f"| {law['within 2%']:.0%} | {law['within 2%, first 30 s']:.0%} | {law['excess at birth']:+.1%} |"
        )
        print(lines[-1], flush=True)
    text = "\n".join(lines) + "\n"
    (args.out / "table.md").write_text(text)
    print(text)
    return 0
