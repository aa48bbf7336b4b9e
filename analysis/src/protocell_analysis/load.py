"""A run or sweep directory as typed polars LazyFrames, with the provenance of its manifest."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import polars as pl

TABLES = ("cells", "divisions", "timeseries")


@dataclass(frozen=True)
class Run:
    """The tables of a run directory or of a whole sweep.

    For a sweep every table is one frame over all its points (hive partitions): the sweep's axes
    (`axes`, named as in sweep.json) and `replicate` are columns. `provenance` is manifest.json
    for a run and sweep.json for a sweep."""

    path: Path
    kind: str
    cells: pl.LazyFrame
    divisions: pl.LazyFrame
    timeseries: pl.LazyFrame
    provenance: dict
    axes: list[str] = field(default_factory=list)


def numeric(text) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _hive_schema(listing: dict) -> dict:
    """Partition columns typed from sweep.json: numeric axes as Float64, others as text."""
    schema = {}
    for axis in listing["sweep"]["axes"]:
        numbers = all(numeric(v) for v in axis["values"])
        schema[axis["column"]] = pl.Float64 if numbers else pl.String
    schema["replicate"] = pl.UInt32
    return schema


def scan(root: Path, name: str, hive_schema: dict | None = None) -> pl.LazyFrame:
    """`name` (a Parquet file name) of one run, or of every run below `root` as one frame."""
    root = Path(root)
    if (root / name).exists():
        return pl.scan_parquet(root / name)
    return pl.scan_parquet(str(root / "**" / name), hive_partitioning=True, hive_schema=hive_schema)


def complete(run: Path) -> bool:
    """Whether `run` holds a complete run (its manifest.json says so)."""
    try:
        return json.loads((run / "manifest.json").read_text()).get("status") == "complete"
    except (OSError, ValueError):
        return False


def sweep_table(root: Path, listing: dict, name: str) -> pl.LazyFrame:
    """Table `name` of the sweep's complete tasks, one frame, with the axes (typed as
    `_hive_schema` types them) and `replicate` as columns. Tasks that are running, interrupted or
    were not needed (a point that reached `min_ended_cycles`) are left out, as `protocell stats`
    leaves them out."""
    schema = _hive_schema(listing)
    frames = []
    for task in listing["tasks"]:
        run = root / task["dir"]
        if not ((run / name).exists() and complete(run)):
            continue
        values = {**task["point"], "replicate": task["replicate"]}
        frames.append(pl.scan_parquet(run / name).with_columns(
            pl.lit(float(v) if schema[k] == pl.Float64 else v, dtype=schema[k]).alias(k) for k, v in values.items()))
    return pl.concat(frames, how="diagonal_relaxed") if frames else pl.LazyFrame()


def load(directory: str | Path) -> Run:
    """Opens a run directory (with manifest.json) or a sweep directory (with sweep.json: its
    complete tasks)."""
    root = Path(directory)
    if (root / "sweep.json").exists():
        listing = json.loads((root / "sweep.json").read_text())
        frames = {t: sweep_table(root, listing, f"{t}.parquet") for t in TABLES}
        axes = [a["column"] for a in listing["sweep"]["axes"]]
        return Run(root, "sweep", **frames, provenance=listing, axes=axes)
    if not (root / "manifest.json").exists():
        raise FileNotFoundError(f"{root}: neither manifest.json (a run) nor sweep.json (a sweep)")
    manifest = json.loads((root / "manifest.json").read_text())
    # A run whose cells never sampled has no timeseries.parquet: an empty frame stands for it.
    frames = {t: scan(root, f"{t}.parquet") if (root / f"{t}.parquet").exists() else pl.LazyFrame() for t in TABLES}
    return Run(root, "run", **frames, provenance=manifest)
