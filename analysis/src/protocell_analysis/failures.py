"""The failed cycles of a run by mechanism: how many (Wilson 95% intervals over the failed
cycles), the signs that decide each (medians), and a picture of the first of each at the moment it
went wrong (the last frame `protocell render` draws from run.mcap, for the first cell of the
mechanism whose snapshots the file holds).

    protocell-analysis failures runs/book/worked_example --out DIR
    # writes DIR/failures.md, DIR/failure_<mechanism>.png and DIR/polar_window.md

Beside the table: how often cycles born of an asymmetric division (a birth share outside
[1/3, 2/3]) fail against the others, and how often mothers themselves born of one divide
asymmetrically against the others. And, from `protocell dispersion`, the polar window: the disc
radii between which the polar mode n = 1 is unstable and outgrows the n = 2 mode, for a few k3.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import subprocess
from pathlib import Path

import polars as pl

from .common import add_binary, add_out
from .family import MECHANISMS
from .lineage_stats import ENDED, wilson

SIGNS = ["birth_area_fraction", "area_birth_um2", "area_end_um2", "polarization_max", "waist_min_um",
         "rupture_arc_fraction"]


def table(cells: pl.DataFrame, from_generation: int) -> pl.DataFrame:
    """Per mechanism present: failed cycles, share of the failed cycles and median signs."""
    failed = cells.filter(pl.col("mechanism").is_not_null(), pl.col("generation") >= from_generation)
    out = (failed.group_by("mechanism")
           .agg(pl.len().alias("cycles"), (pl.col("end_time_s") - pl.col("birth_time_s")).median().alias("lifetime_s"),
                *[pl.col(s).median() for s in SIGNS])
           .with_columns(pl.col("mechanism").cast(pl.Enum(MECHANISMS)))
           .sort("mechanism"))
    w = [wilson(int(k), failed.height) for k in out["cycles"]]
    return out.with_columns(pl.Series("share", [i["estimate"] for i in w]),
                            pl.Series("lo", [i["lo"] for i in w]), pl.Series("hi", [i["hi"] for i in w]))


ASYMMETRIC_SHARE = 1 / 3


def asymmetric(share: pl.Expr) -> pl.Expr:
    """A birth share outside [1/3, 2/3] (`ASYMMETRIC_SHARE` of src/cell/mechanism.rs)."""
    return pl.min_horizontal(share, 1 - share) < ASYMMETRIC_SHARE


def by_birth(cells: pl.DataFrame, divisions: pl.DataFrame, from_generation: int) -> list[tuple[str, int, int]]:
    """(what, k, n): failure of cycles born of an asymmetric division and of the others; asymmetric
    division of mothers themselves born asymmetric and of the others."""
    ended = cells.filter(pl.col("fate").is_in(ENDED),
                         pl.col("generation") >= from_generation, pl.col("birth_area_fraction").is_not_null())
    ended = ended.with_columns(asymmetric(pl.col("birth_area_fraction")).alias("asym"), (pl.col("fate") != "divided").alias("failed"))
    mothers = divisions.join(cells.select(pl.col("cell_id").alias("parent_id"), "birth_area_fraction", "generation"), on="parent_id")
    mothers = mothers.filter(pl.col("birth_area_fraction").is_not_null(), pl.col("generation") >= from_generation).with_columns(
        asymmetric(pl.col("birth_area_fraction")).alias("asym"), asymmetric(pl.col("area_fraction_a")).alias("makes"))
    out = []
    for flag, name in [(True, "asymmetric"), (False, "symmetric")]:
        part = ended.filter(pl.col("asym") == flag)
        out.append((f"cycles born of an {name} division that failed" if flag else f"cycles born of a {name} division that failed",
                    int(part["failed"].sum()), part.height))
    for flag, name in [(True, "born of an asymmetric division"), (False, "born of a symmetric one")]:
        part = mothers.filter(pl.col("asym") == flag)
        out.append((f"divisions asymmetric, mother {name}", int(part["makes"].sum()), part.height))
    return out


def asymmetric_divisions(cells: pl.DataFrame, divisions: pl.DataFrame) -> str:
    """The asymmetric divisions in one sentence: how many, the median smaller share, and the
    mothers' median birth and division areas against those of the other divisions."""
    d = divisions.with_columns(pl.min_horizontal("area_fraction_a", 1 - pl.col("area_fraction_a")).alias("smaller"))
    d = d.join(cells.select(pl.col("cell_id").alias("parent_id"), "area_birth_um2", "area_end_um2"), on="parent_id")
    asym, sym = d.filter(asymmetric(pl.col("area_fraction_a"))), d.filter(~asymmetric(pl.col("area_fraction_a")))
    if not asym.height or not sym.height:
        return f"{asym.height} of {d.height} divisions asymmetric."
    med = lambda t, c: t[c].median()  # noqa: E731
    return (f"{asym.height} of {d.height} divisions asymmetric (smaller share below 1/3, median "
            f"{med(asym, 'smaller'):.3f}); their mothers' median birth area {med(asym, 'area_birth_um2'):.2f} µm² and "
            f"division area {med(asym, 'area_end_um2'):.2f} µm², against {med(sym, 'area_birth_um2'):.2f} and "
            f"{med(sym, 'area_end_um2'):.2f} µm² for the other divisions.")


J11 = 1.8411837813406593  # the first zero of J1', the n = 1, m = 1 disc mode's q R


def disc(binary: str, k3: float, radius: float, scratch: Path) -> dict:
    """`protocell dispersion --json` of the default chemistry with `k3` in a disc of `radius` µm."""
    path = scratch / "disc.toml"
    path.write_text(f"[chemistry]\nk3 = {k3!r}\n[membrane]\ninitial_radius_um = {radius!r}\n")
    done = subprocess.run([binary, "dispersion", str(path), "--json"], check=True, capture_output=True, text=True)
    return json.loads(done.stdout)


def rate(d: dict, n: int) -> float:
    return next(m["rate_per_s"] for m in d["disc_modes"] if m["n"] == n and m["m"] == 1)


def radius_where(test, lo: float, hi: float) -> float:
    """The radius in [lo, hi] where `test` turns true, by bisection to 1e-4 µm (false at lo, true at
    hi, else an error)."""
    if test(lo) or not test(hi):
        raise ValueError(f"no change of the mode order between r = {lo:g} and {hi:g} µm")
    while hi - lo > 1e-4:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if test(mid) else (mid, hi)
    return 0.5 * (lo + hi)


def faster(d: dict) -> bool:
    """Whether the n = 2 mode grows faster than the n = 1 mode."""
    return rate(d, 2) > rate(d, 1)


def polar_window(binary: str, k3s: list[float], scratch: Path) -> list[dict]:
    """Per k3: the unstable band, the n = 1 rate in the r = 1.75 µm disc, and the disc radii between
    which the polar mode n = 1 is unstable and grows fastest of the n = 1 and n = 2 modes (searched
    from r = 1 µm, the smallest disc a scenario at dx = 0.5 µm accepts)."""
    rows = []
    for k3 in k3s:
        d = disc(binary, k3, 1.75, scratch)
        row = {"k3": k3, "band_um": d["band_um"], "n1_rate_per_s": rate(d, 1)}
        if d["band_um"] is not None:
            at = lambda r: disc(binary, k3, r, scratch)  # noqa: E731
            fastest = J11 * d["fastest_wavelength_um"] / (2 * math.pi)  # n = 1 at the band's peak
            row["n1_unstable_um"] = radius_where(lambda r: rate(at(r), 1) > 0, 1.0, fastest)
            row["n2_faster_um"] = radius_where(lambda r: faster(at(r)), row["n1_unstable_um"], 20.0)
        rows.append(row)
    return rows


def window_markdown(rows: list[dict]) -> str:
    head = "| k3 (M⁻¹ s⁻¹) | unstable band (µm) | n = 1 rate at r = 1.75 µm (s⁻¹) | n = 1 unstable above r (µm) [area µm²] | n = 2 faster above r (µm) [area µm²] |"
    out = [head, "|---|---|---|---|---|"]
    for r in rows:
        if r["band_um"] is None:
            out.append(f"| {r['k3']:g} | none | {r['n1_rate_per_s']:.4f} | – | – |")
            continue
        a = lambda x: math.pi * x * x  # noqa: E731
        lo, hi = r["band_um"]
        out.append(f"| {r['k3']:g} | {lo:.2f} to {hi:.2f} | {r['n1_rate_per_s']:.4f} | "
                   f"{r['n1_unstable_um']:.2f} [{a(r['n1_unstable_um']):.1f}] | {r['n2_faster_um']:.2f} [{a(r['n2_faster_um']):.1f}] |")
    return "\n".join(out) + "\n"


def candidates(cells: pl.DataFrame, from_generation: int) -> dict[str, list[int]]:
    """The failed cells of each mechanism of generation ≥ `from_generation`, by end time then id."""
    failed = (cells.filter(pl.col("mechanism").is_not_null(), pl.col("generation") >= from_generation)
              .sort("end_time_s", "cell_id"))
    return {m: ids for m, ids in failed.group_by("mechanism", maintain_order=True).agg("cell_id").iter_rows()}


def picture(binary: str, run: Path, cell: int, scratch: Path) -> Path | None:
    """The last frame of `protocell render RUN --cell CELL` (the moment the life ended); None when
    run.mcap holds no snapshot of the cell (a large run keeps those of its first cells only)."""
    frames = scratch / f"cell{cell}"
    done = subprocess.run([binary, "render", str(run), "--cell", str(cell), "--out", str(frames)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        if "no snapshots" in done.stderr:
            return None
        raise RuntimeError(f"protocell render --cell {cell}: {done.stderr.strip()}")
    pngs = sorted(frames.glob("*.png"))
    if not pngs:
        raise RuntimeError(f"protocell render --cell {cell} wrote no frame into {frames}")
    return pngs[-1]


def divided_polarization(cells: pl.DataFrame, from_generation: int) -> str:
    """How polarized the divided cycles got: median and 5th percentile of polarization_max, and
    those below the mechanism threshold 0.5 with their median age at division."""
    d = cells.filter(pl.col("fate") == "divided", pl.col("generation") >= from_generation)
    p = d["polarization_max"].drop_nulls().drop_nans()
    if p.is_empty():
        return f"No divided cycle with a sample after birth ({d.height} divided)."
    low = d.filter(pl.col("polarization_max").is_null() | (pl.col("polarization_max") < 0.5))
    age = (low["end_time_s"] - low["birth_time_s"]).median() if low.height else None
    tail = f", median {age:.1f} s after birth, birth area {low['area_birth_um2'].median():.2f} µm² (median)" if low.height else ""
    return (f"Divided cycles' polarization_max: median {p.median():.2f}, 5th percentile {p.quantile(0.05):.2f}; "
            f"{low.height} of {d.height} below 0.5 or without a sample after birth{tail}.")


def markdown(t: pl.DataFrame, failed: int, pictures: dict[str, tuple[int, str]], births: list[tuple[str, int, int]],
             asym: str, polarized: str) -> str:
    def num(v):
        return "–" if v is None else f"{v:.3g}"

    head = ["mechanism", "failed cycles", "share [95%]", "median lifetime (s)", *SIGNS]
    lines = [f"{failed} failed cycles.", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in t.iter_rows(named=True):
        lines.append("| " + " | ".join([f"`{r['mechanism']}`", str(r["cycles"]),
                                        f"{r['share']:.3f} [{r['lo']:.3f}, {r['hi']:.3f}]", num(r["lifetime_s"]),
                                        *(num(r[s]) for s in SIGNS)]) + " |")
    lines += ["", "| share | k / n | estimate [95%] |", "|---|---|---|"]
    for what, k, n in births:
        w = wilson(k, n)
        est = "–" if not n else f"{w['estimate']:.4f} [{w['lo']:.4f}, {w['hi']:.4f}]"
        lines.append(f"| {what} | {k} / {n} | {est} |")
    lines += ["", asym, "", polarized]
    if pictures:
        lines += ["", "Examples (the first of each by time with snapshots in run.mcap): " + "; ".join(
            f"`{m}` cell {cell} ({name})" for m, (cell, name) in pictures.items()) + "."]
    return "\n".join(lines) + "\n"


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("dir", type=Path, metavar="DIR", help="a run directory")
    add_out(ap, "DIR")
    add_binary(ap)
    ap.add_argument("--from-generation", type=int, default=1, metavar="G",
                    help="leave cycles of lower generations out of the table [default: 1, as protocell stats]")
    ap.add_argument("--k3", type=float, nargs="+", default=[0.2, 0.3, 0.4, 0.5], metavar="K3",
                    help="annihilation rates of the polar-window table [default: 0.2 0.3 0.4 0.5]")


def main(args: argparse.Namespace) -> int:
    out = args.out or args.dir
    out.mkdir(parents=True, exist_ok=True)
    cells = pl.read_parquet(args.dir / "cells.parquet")
    t = table(cells, args.from_generation)
    scratch = out / "render"
    pictures = {}
    for mechanism, ids in candidates(cells, args.from_generation).items():
        for cell in ids:
            frame = picture(args.binary, args.dir, cell, scratch)
            if frame is not None:
                name = f"failure_{mechanism}.png"
                shutil.copy(frame, out / name)
                pictures[mechanism] = (cell, name)
                break
    failed = int(t["cycles"].sum()) if t.height else 0
    divisions = pl.read_parquet(args.dir / "divisions.parquet")
    births = by_birth(cells, divisions, args.from_generation)
    (out / "failures.md").write_text(markdown(t, failed, pictures, births, asymmetric_divisions(cells, divisions),
                                              divided_polarization(cells, args.from_generation)))
    scratch.mkdir(parents=True, exist_ok=True)
    (out / "polar_window.md").write_text(window_markdown(polar_window(args.binary, args.k3, scratch)))
    shutil.rmtree(scratch, ignore_errors=True)
    print(out / "failures.md")
    return 0
