"""Lineage statistics of protocell runs with polars: the same numbers as `protocell stats`.

Usage: python analysis/lineage_stats.py RUN_DIR_OR_SWEEP_DIR [--json]

A directory of runs (for example a hive-partitioned sweep, `axis=value/.../cells.parquet`) is read
with `pl.scan_parquet` over all its `cells.parquet` and `divisions.parquet` files.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import polars as pl

FATES = ["divided", "ruptured", "stalled", "extinct", "quarantined", "alive"]
RECORDED_ONLY = ["unfollowed", "sampled_out"]


def scan(root: Path, name: str) -> pl.LazyFrame:
    """All `name` files below `root` (one run or many), as one lazy frame."""
    root = Path(root)
    if (root / name).exists():
        return pl.scan_parquet(root / name)
    return pl.scan_parquet(str(root / "**" / name), hive_partitioning=True)


def per_generation(cells: pl.LazyFrame, divisions: pl.LazyFrame) -> pl.DataFrame:
    """One row per generation: cells, divided fraction, fates, cycle time, size balance, survival."""
    simulated = cells.filter(~pl.col("fate").is_in(RECORDED_ONLY))
    founders = cells.filter(pl.col("parent_id").is_null()).select(pl.len()).collect().item()
    counts = simulated.group_by("generation").agg(
        pl.len().alias("cells"),
        (pl.col("fate") == "divided").mean().alias("divided_fraction"),
        *[(pl.col("fate") == f).sum().alias(f) for f in FATES],
        pl.col("cycle_time_s").mean().alias("cycle_mean_s"),
        pl.col("cycle_time_s").std().alias("cycle_std_s"),
    )
    a = pl.col("area_fraction_a")
    balance = divisions.group_by(pl.col("parent_generation").alias("generation")).agg(
        pl.min_horizontal(a, 1 - a).truediv(pl.max_horizontal(a, 1 - a)).mean().alias("size_balance")
    )
    survival = (
        cells.filter(pl.col("fate") == "divided")
        .group_by("generation")
        .agg((pl.col("founder_id").n_unique() / founders).alias("lineage_survival"))
    )
    return (
        counts.join(balance, on="generation", how="left")
        .join(survival, on="generation", how="left")
        .with_columns(pl.col("lineage_survival").fill_null(0.0))
        .sort("generation")
        .collect()
    )


def summary(cells: pl.LazyFrame, divisions: pl.LazyFrame) -> dict:
    """Run-wide numbers: segregation, alternation, mother-daughter cycle-time correlation."""
    seg = divisions.select(
        ((pl.col("dominant_a") != pl.col("dominant_b")) & (pl.col("dominant_a") != "none") & (pl.col("dominant_b") != "none")).mean()
    ).collect().item()
    parents = cells.select(
        pl.col("cell_id").alias("parent_id"),
        pl.col("dominant_at_birth").alias("parent_dominant"),
        pl.col("cycle_time_s").alias("parent_cycle_s"),
    )
    pairs = cells.filter(pl.col("parent_id").is_not_null() & ~pl.col("fate").is_in(RECORDED_ONLY)).join(parents, on="parent_id")
    alternation = pairs.select((pl.col("dominant_at_birth") != pl.col("parent_dominant")).mean()).collect().item()
    both = pairs.filter(pl.col("cycle_time_s").is_not_null() & pl.col("parent_cycle_s").is_not_null()).collect()
    corr = both.select(pl.corr("parent_cycle_s", "cycle_time_s")).item() if both.height >= 3 else None
    return {
        "founders": cells.filter(pl.col("parent_id").is_null()).select(pl.len()).collect().item(),
        "divisions": divisions.select(pl.len()).collect().item(),
        "segregated_fraction": seg,
        "alternation_fraction": alternation,
        "mother_daughter_cycle_correlation": corr,
        "mother_daughter_pairs": both.height,
    }


def main(argv: list[str]) -> int:
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 2
    root = Path(argv[0])
    cells, divisions = scan(root, "cells.parquet"), scan(root, "divisions.parquet")
    table, totals = per_generation(cells, divisions), summary(cells, divisions)
    if "--json" in argv:
        print(json.dumps({**totals, "generations": table.to_dicts()}, indent=2))
    else:
        with pl.Config(tbl_rows=100, tbl_cols=20):
            print(table)
        for k, v in totals.items():
            print(f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
