"""The calibration scan (docs/departures.md): lineage runs of the default cell with one setting changed.

Each row writes a scenario (the default plus the row's keys), runs `protocell run` on it and reports
the divisions, the cycle times (generations ≥ 1), the birth areas of the followed cells, and how the
contour length follows eq. 15: the median of |L/L* − 1| and the fraction of samples within 2% once a
cell is 30 s old.

    protocell-analysis calibration [--out runs/calibration]
"""

import argparse
import subprocess
from pathlib import Path
import polars as pl

from .common import add_binary, add_out

ROWS = {
    "default": {},
    "daughter length = contour (model §5 as written)": {"division": {"daughter_length": '"contour"'}},
    "tension gain 10 µm²/s": {"membrane": {"tension_gain_um2_s": 10.0}},
    "tension gain 30 µm²/s": {"membrane": {"tension_gain_um2_s": 30.0}},
    "tension gain 1000 µm²/s": {"membrane": {"tension_gain_um2_s": 1000.0}},
    "bounded stretch 0.5 µm²/s (two-sided)": {"membrane": {"max_stretch_um2_s": 0.5}},
    "pressure smoothing 0.2 µm": {"membrane": {"pressure_smoothing_um": 0.2}},
    "pressure smoothing 0.8 µm": {"membrane": {"pressure_smoothing_um": 0.8}},
    "neck threshold 0.75 µm": {"division": {"neck_threshold_um": 0.75}},
    "β × 0.5": {"membrane": {"b_um_pa": 0.79e-9}},
    "β × 1.5": {"membrane": {"b_um_pa": 2.37e-9}},
    "Td = 200 s": {"membrane": {"doubling_time_s": 200.0}},
    "Td = 500 s": {"membrane": {"doubling_time_s": 500.0}, "scenario": {"t_end_s": 5000.0}},
    "Td = 1000 s": {"membrane": {"doubling_time_s": 1000.0}, "scenario": {"t_end_s": 10000.0}},
    "dx = 0.25 µm, dt = 0.002 s": {
        "lattice": {"dx_um": 0.25, "dt_s": 0.002},
        "membrane": {"steps_per_membrane_step": 50},
        "scenario": {"t_end_s": 1500.0},
    },
    "initial radius 2.5 µm": {"membrane": {"initial_radius_um": 2.5}},
    "water law, pure-water bath": {"membrane": {"area_law": '"water"'}},
    "water law, bath osmolyte 1.3 M": {"membrane": {"area_law": '"water"', "bath_osmolyte_m": 1.3}},
    "water law, bath osmolyte 1.9 M": {"membrane": {"area_law": '"water"', "bath_osmolyte_m": 1.9}},
}

BASE = {
    "scenario": {"seed": 1, "t_end_s": 3000.0},
    "membrane": {"rigid": "false"},
    "population": {"mode": '"lineage"', "max_generations": 40},
    "output": {"sample_interval_s": 1.0, "snapshot_interval_s": 1e9},
}


def scenario(name: str, changes: dict) -> str:
    tables = {t: dict(kv) for t, kv in BASE.items()}
    tables["scenario"]["name"] = f'"{name}"'
    for table, kv in changes.items():
        tables.setdefault(table, {}).update(kv)
    return "".join(f"[{t}]\n" + "".join(f"{k} = {v}\n" for k, v in kv.items()) for t, kv in tables.items())


def summary(out: Path) -> dict:
    cells = pl.read_parquet(out / "cells.parquet").filter(pl.col("fate") != "unfollowed")
    ts = pl.read_parquet(out / "timeseries.parquet").with_columns(
        rel=(pl.col("length_um") / pl.col("length_target_um") - 1).abs(),
        age=pl.col("time_s") - pl.col("time_s").min().over("cell_id"),
    )
    divided = cells.filter(pl.col("fate") == "divided")
    cycles = divided.filter(pl.col("generation") > 0)["cycle_time_s"]
    areas = cells.sort(["birth_time_s", "cell_id"])["area_birth_um2"]
    shown = areas if len(areas) <= 8 else pl.concat([areas.head(5), areas.tail(2)])
    birth = " ".join(f"{a:.1f}" for a in shown)
    if len(areas) > 8:
        birth = birth.rsplit(" ", 2)[0] + " … " + " ".join(f"{a:.1f}" for a in areas.tail(2))
    settled = ts.filter(pl.col("age") > 30)
    fates = ", ".join(f"{f} {n}" for f, n in cells.group_by("fate").len().sort("fate").iter_rows())
    return {
        "divisions": len(divided),
        "cycle (s)": f"{cycles.mean():.0f} ± {cycles.std():.0f}" if len(cycles) > 1 else "–",
        "birth areas (µm²)": birth,
        "L vs L*, median deviation": f"{ts['rel'].median() * 100:.1f}%",
        "within 2% after 30 s": f"{(settled['rel'] <= 0.02).mean() * 100:.0f}%" if len(settled) else "–",
        "fates": fates,
    }


def add_arguments(ap: argparse.ArgumentParser) -> None:
    add_out(ap, "runs/calibration")
    add_binary(ap)


def main(args: argparse.Namespace) -> int:
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for k, (label, changes) in enumerate(ROWS.items()):
        toml = args.out / f"row{k:02}.toml"
        toml.write_text(scenario(f"row{k:02}", changes))
        out = args.out / f"row{k:02}"
        subprocess.run(
            [args.binary, "run", str(toml), "--out", str(out), "--force", "--no-frames", "--quiet"], check=True
        )
        rows.append({"setting": label, **summary(out)})
        print(rows[-1], flush=True)
    header = list(rows[0])
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(r[h]) for h in header) + " |" for r in rows]
    (args.out / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0
