"""Lineage measures as polars expressions, for notebooks: the definitions of `protocell stats`
(docs/statistics.md) written over the cells table, so that they compose with a user's own filters
and group-bys. The full report with its bootstrap intervals is `protocell_analysis.stats`."""

from __future__ import annotations

import polars as pl

from .lineage_stats import ENDED, RECORDED_ONLY, Z95

ended = pl.col("fate").is_in(ENDED)
"""A simulated cell whose cycle ended: divided or failed (not alive at the end, not unfollowed)."""

divided = pl.col("fate") == "divided"
simulated = ~pl.col("fate").is_in(RECORDED_ONLY)


def wilson(k: pl.Expr, n: pl.Expr, bound: str) -> pl.Expr:
    """The lower (`bound="lo"`) or upper (`"hi"`) end of the Wilson 95% interval of k / n; null
    when n is 0."""
    p, z2 = k / n, Z95 * Z95
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = Z95 / (1 + z2 / n) * (p * (1 - p) / n + z2 / (4 * n * n)).sqrt()
    if bound == "lo":
        value = pl.when(k == 0).then(0.0).otherwise((centre - half).clip(lower_bound=0.0))
    else:
        value = pl.when(k == n).then(1.0).otherwise((centre + half).clip(upper_bound=1.0))
    return pl.when(n > 0).then(value)


def reliability(from_generation: int = 1) -> list[pl.Expr]:
    """Aggregations (for `group_by(...).agg(...)` over cells): ended and divided cycles of
    generation >= `from_generation` (1, as `protocell stats`: founders start from the scenario's
    state, not from a division), reliability = divided / ended, and its Wilson 95% interval (null
    where no cycle ended)."""
    counted = pl.col("generation") >= from_generation
    k, n = (divided & counted).sum(), (ended & counted).sum()
    return [
        n.alias("ended"),
        k.alias("divided"),
        pl.when(n > 0).then(k / n).alias("reliability"),
        wilson(k, n, "lo").alias("lo"),
        wilson(k, n, "hi").alias("hi"),
    ]


def reliability_by_generation(cells: pl.LazyFrame | pl.DataFrame) -> pl.DataFrame:
    """One row per generation with ended cycles: reliability and its Wilson 95% interval (the
    `generations[].reliability` of `protocell stats`)."""
    return (
        cells.lazy()
        .group_by("generation")
        .agg(reliability(from_generation=0))
        .filter(pl.col("ended") > 0)
        .sort("generation")
        .collect()
    )


def mother_daughter(
    cells: pl.LazyFrame | pl.DataFrame, trait: str = "cycle_time_s", from_generation: int = 1, by: list[str] | None = None
) -> pl.DataFrame:
    """Pairs (mother's trait, daughter's trait) of divided cells, mothers of generation >=
    `from_generation`, as in `kin.mother_daughter`. Cell ids repeat across runs, so the pairs are
    matched within `by` as well: by default `replicate` when the table has it; for a sweep, pass
    `run.axes + ["replicate"]`."""
    c = cells.lazy()
    if by is None:
        by = [k for k in ("replicate",) if k in c.collect_schema()]
    c = c.filter(divided).select(*by, "cell_id", "parent_id", "generation", trait)
    mothers = c.filter(pl.col("generation") >= from_generation).select(
        *by, pl.col("cell_id").alias("parent_id"), pl.col(trait).alias("mother")
    )
    return c.join(mothers, on=[*by, "parent_id"]).select("mother", pl.col(trait).alias("daughter")).collect()


def size_control(cells: pl.LazyFrame | pl.DataFrame, from_generation: int = 1) -> pl.DataFrame:
    """Birth area S_b, division area S_d and added area Δ = S_d − S_b of every divided cycle:
    the slope of S_d on S_b is 0 for a sizer, 1 for an adder, 2 for a timer (Amir 2014)."""
    return (
        cells.lazy()
        .filter(divided & (pl.col("generation") >= from_generation))
        .select(
            pl.col("area_birth_um2").alias("birth_area_um2"),
            pl.col("area_end_um2").alias("division_area_um2"),
            (pl.col("area_end_um2") - pl.col("area_birth_um2")).alias("added_area_um2"),
            "cycle_time_s",
        )
        .collect()
    )
