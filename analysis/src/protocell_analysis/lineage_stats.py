"""Lineage statistics of protocell runs with polars and numpy: the report of `protocell stats --json`.

`stats(directory)` reads `cells.parquet` and `divisions.parquet` (a directory of runs is read as one
table, its `replicate` column separating runs) and returns the report; for a sweep directory (with
its `sweep.json`), a list of reports, one per point, each with its `point`.
Definitions, keys and the bootstrap (SplitMix64 draws of whole founder trees, percentile intervals)
are those of `src/stats/` in the Rust crate, so the two agree to rounding; the analysis tests check it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import polars as pl

from . import family
from .load import numeric, load

ENDED = ["divided", "ruptured", "stalled", "extinct", "quarantined"]
FATES = ENDED + ["alive"]
RECORDED_ONLY = ["unfollowed", "sampled_out"]
FAILURES = ["ruptured", "stalled", "extinct"]
Z95 = 1.959963984540054
INTERVALS = "95%: Wilson for proportions; otherwise percentile bootstrap resampling whole founder trees"
TRAITS = ["cycle_time_s", "birth_area_um2", "division_area_um2", "added_area_um2", "growth_rate_per_s", "division_asymmetry"]
MASK = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15
GROWTH_POINTS = 101


class SplitMix64:
    """The sequential SplitMix64 generator of `src/splitmix.rs`."""

    def __init__(self, seed: int):
        self.state = seed & MASK

    def next(self) -> int:
        self.state = (self.state + GOLDEN) & MASK
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        return z ^ (z >> 31)


def draws(trees: int, resamples: int, seed: int) -> list[list[int]]:
    rng = SplitMix64(seed)
    return [[rng.next() % trees for _ in range(trees)] for _ in range(resamples)]


def wilson(k: int, n: int) -> dict:
    if n == 0:
        return {"estimate": None, "lo": None, "hi": None, "n": 0, "method": "wilson"}
    p, z2 = k / n, Z95 * Z95
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = Z95 / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    lo = 0.0 if k == 0 else max(centre - half, 0.0)
    hi = 1.0 if k == n else min(centre + half, 1.0)
    return {"estimate": p, "lo": lo, "hi": hi, "n": n, "method": "wilson"}


def percentile(estimate, n: int, values: list, trees: int) -> dict:
    v = np.sort(np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float))
    usable = trees >= 2 and estimate is not None and v.size > 0
    lo, hi = (float(np.quantile(v, 0.025)), float(np.quantile(v, 0.975))) if usable else (None, None)
    return {"estimate": estimate, "lo": lo, "hi": hi, "n": n, "method": "tree_bootstrap"}


@dataclass
class Cell:
    generation: int
    parent: int | None
    status: str
    birth: float
    end: float
    area_birth: float
    area_end: float
    dominant: str | None
    daughters: list[int] = field(default_factory=list)
    smaller_fraction: float | None = None
    segregated: bool | None = None
    dominance_birth: float = math.nan
    mechanism: str | None = None

    @property
    def simulated(self) -> bool:
        return self.status not in RECORDED_ONLY

    @property
    def ended(self) -> bool:
        return self.simulated and self.status != "alive"

    @property
    def tau(self) -> float | None:
        return self.end - self.birth if self.status == "divided" else None


def build(cells: pl.DataFrame, divisions: pl.DataFrame) -> list[list[Cell]]:
    """Founder trees, in order of (replicate, founder id), cells in order of (generation, id)."""
    rep = "replicate" if "replicate" in cells.columns else None
    cells = cells.with_columns(pl.col(rep).cast(pl.Int64) if rep else pl.lit(0).alias("_rep"))
    rep = rep or "_rep"
    trees: list[list[Cell]] = []
    index: dict[tuple, tuple[int, int]] = {}
    key = None
    for r in cells.sort([rep, "founder_id", "generation", "cell_id"]).iter_rows(named=True):
        if key != (r[rep], r["founder_id"]):
            key = (r[rep], r["founder_id"])
            trees.append([])
        t = len(trees) - 1
        parent = None if r["parent_id"] is None else index[(r[rep], r["parent_id"])][1]
        dom = r["dominant_at_birth"] if r["dominant_at_birth"] in ("g1", "g2") else None
        cell = Cell(r["generation"], parent, r["fate"], r["birth_time_s"], r["end_time_s"], r["area_birth_um2"], r["area_end_um2"], dom)
        cell.dominance_birth = _dominance(r.get("g1_birth"), r.get("g2_birth"))
        cell.mechanism = r.get("mechanism")
        if parent is not None:
            trees[t][parent].daughters.append(len(trees[t]))
        index[(r[rep], r["cell_id"])] = (t, len(trees[t]))
        trees[t].append(cell)
    drep = "replicate" if "replicate" in divisions.columns else None
    for r in divisions.iter_rows(named=True):
        t, c = index[(r[drep] if drep else 0, r["parent_id"])]
        f = r["area_fraction_a"]
        trees[t][c].smaller_fraction = None if f is None else min(f, 1 - f)
        a, b = r["dominant_a"], r["dominant_b"]
        trees[t][c].segregated = a in ("g1", "g2") and b in ("g1", "g2") and a != b
    return trees


def _dominance(g1, g2) -> float:
    """max(g1, g2) / (g1 + g2), NaN without either (IEEE division, as in Rust)."""
    a, b = (math.nan if v is None else v for v in (g1, g2))
    total = a + b
    if total == 0:
        return math.nan
    return max(a, b) / total if not (math.isnan(a) or math.isnan(b)) else math.nan


def _cycle(c: Cell, frm: int) -> bool:
    return c.generation >= frm and c.status == "divided"


def _mean(x):
    return float(np.mean(x)) if len(x) else None


def _sd(x):
    return float(np.std(x, ddof=1)) if len(x) >= 2 else None


def _median(x):
    return float(np.quantile(np.asarray(x, dtype=float), 0.5)) if len(x) else None


def _centred(x, y):
    if len(x) < 3:
        return None
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    dx, dy = x - x.mean(), y - y.mean()
    return float(dx @ dx), float(dx @ dy), float(dy @ dy)


def _finite(v):
    return v if v is not None and math.isfinite(v) else None


def slope(x, y):
    s = _centred(x, y)
    return None if s is None or s[0] == 0 else _finite(s[1] / s[0])


def pearson(x, y):
    s = _centred(x, y)
    return None if s is None or s[0] * s[2] == 0 else _finite(s[1] / math.sqrt(s[0] * s[2]))


def _trait(c: Cell, name: str):
    if name == "cycle_time_s":
        return c.tau
    if name == "birth_area_um2":
        return c.area_birth
    if name == "division_area_um2":
        return c.area_end
    if name == "added_area_um2":
        return c.area_end - c.area_birth
    if name == "growth_rate_per_s":
        return math.log(c.area_end / c.area_birth) / c.tau
    return c.smaller_fraction


def offspring(trees, frm: int) -> list[int]:
    return [
        sum(t[d].status == "divided" for d in c.daughters)
        for t in trees
        for c in t
        if _cycle(c, frm) and len(c.daughters) == 2 and all(t[d].ended for d in c.daughters)
    ]


def extinction_probability(p) -> float:
    if p[2] > 0:
        return min(p[0] / p[2], 1.0)
    return 1.0 if p[0] > 0 else 0.0


def euler_lotka(cycles: list[float], ended: int):
    if not cycles or not min(cycles) > 0:
        return None
    tmin, r = min(cycles), len(cycles) / ended
    tau = np.asarray(cycles, dtype=float)

    def g(lam):
        return 2.0 * float(np.exp(-lam * tau).sum()) / ended - 1.0

    lo, hi = (0.0, math.log(2) / tmin) if g(0.0) >= 0 else (math.log(2 * r) / tmin, 0.0)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if g(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


def observed_growth(trees):
    allc = [c for t in trees for c in t]
    if any(c.status == "sampled_out" for c in allc):
        return None
    t_a = min((c.birth for c in allc if c.parent is not None), default=math.inf)
    run_end = max((c.end for c in allc if c.simulated), default=-math.inf)
    t_b = min(min((c.birth for c in allc if c.status == "unfollowed"), default=math.inf), run_end)
    taus = [c.tau for c in allc if c.tau is not None]
    if not taus or not (t_b - t_a >= _mean(taus)):
        return None
    times = t_a + (t_b - t_a) * (np.arange(GROWTH_POINTS) + 0.5) / GROWTH_POINTS
    births = np.sort([c.birth for c in allc])
    ends = np.sort([c.end for c in allc])
    n = np.searchsorted(births, times, side="right") - np.searchsorted(ends, times, side="right")
    if (n <= 0).any():
        return None
    return slope(times, np.log(n))


def kin_pairs(trees, frm: int):
    mother, sister, cousin = [], [], []
    for t in trees:
        def cycle_daughters(c):
            return [t[d] for d in c.daughters if _cycle(t[d], frm)]

        for c in t:
            ds = cycle_daughters(c)
            if _cycle(c, frm):
                mother += [(c, d) for d in ds]
            if len(ds) == 2:
                sister += [(ds[0], ds[1]), (ds[1], ds[0])]
            if len(c.daughters) == 2:
                for a in cycle_daughters(t[c.daughters[0]]):
                    for b in cycle_daughters(t[c.daughters[1]]):
                        cousin += [(a, b), (b, a)]
    return [("mother_daughter", mother), ("sisters", sister), ("cousins", cousin)]


def counts(trees, frm: int) -> dict:
    out = {}
    ended = [c for t in trees for c in t if c.generation >= frm and c.ended]
    for f in ENDED:
        out[f"fates.{f}"] = (sum(c.status == f for c in ended), len(ended))
    off = offspring(trees, frm)
    for k in range(3):
        out[f"branching.p{k}"] = (sum(o == k for o in off), len(off))
    seg = [c.segregated for t in trees for c in t if _cycle(c, frm) and c.segregated is not None]
    out["morphogen.segregated"] = (sum(seg), len(seg))
    alt = [
        c.dominant != t[c.parent].dominant
        for t in trees
        for c in t
        if c.generation >= max(frm, 1) and c.simulated and c.parent is not None and c.dominant and t[c.parent].dominant
    ]
    out["morphogen.alternated"] = (sum(alt), len(alt))
    out |= family.counts(trees, frm)
    for m in ("g1", "g2", "none"):
        of = [c for c in ended if c.dominant == (None if m == "none" else m)]
        out[f"morphogen.reliability.{m}"] = (sum(c.status == "divided" for c in of), len(of))
    return out


def values(trees, frm: int) -> dict:
    """Every figure that gets a bootstrap interval: key -> (value, n)."""
    out = {}
    cycles = [c for t in trees for c in t if _cycle(c, frm)]
    for name in TRAITS:
        x = [v for v in (_trait(c, name) for c in cycles) if v is not None]
        m, s = _mean(x), _sd(x)
        out[f"traits.{name}.mean"] = (m, len(x))
        out[f"traits.{name}.sd"] = (s, len(x))
        out[f"traits.{name}.cv"] = (None if m is None or s is None else s / m, len(x))
        out[f"traits.{name}.median"] = (_median(x), len(x))
    sb = [c.area_birth for c in cycles]
    sd = [c.area_end for c in cycles]
    added = [c.area_end - c.area_birth for c in cycles]
    tau = [c.tau for c in cycles]
    n = len(cycles)
    alpha = slope(np.log(sb), np.log(sd)) if n else None
    out["size_control.division_on_birth_slope"] = (slope(sb, sd), n)
    out["size_control.added_on_birth_slope"] = (slope(sb, added), n)
    out["size_control.birth_division_correlation"] = (pearson(sb, sd), n)
    out["size_control.alpha"] = (None if alpha is None else 1 - alpha, n)
    out["size_control.cycle_on_log_birth_slope_s"] = (slope(np.log(sb), tau) if n else None, n)
    for kin, pairs in kin_pairs(trees, frm):
        for name in ("cycle_time_s", "birth_area_um2"):
            xy = [(_trait(a, name), _trait(b, name)) for a, b in pairs]
            xy = [p for p in xy if p[0] is not None and p[1] is not None]
            distinct = len(xy) if kin == "mother_daughter" else len(xy) // 2
            out[f"kin.{kin}.{name}"] = (pearson([p[0] for p in xy], [p[1] for p in xy]), distinct)
    off = offspring(trees, frm)
    q = extinction_probability([off.count(k) / len(off) for k in range(3)]) if off else None
    out["branching.extinction_probability"] = (q, len(off))
    ended = sum(c.generation >= frm and c.ended for t in trees for c in t)
    out["growth.euler_lotka_per_s"] = (euler_lotka(tau, ended) if ended else None, ended)
    out["growth.observed_per_s"] = (observed_growth(trees), sum(len(t) for t in trees))
    for m in ("g1", "g2", "none"):
        t = [c.tau for c in cycles if c.dominant == (None if m == "none" else m)]
        out[f"morphogen.cycle_time_s.{m}"] = (_mean(t), len(t))
    t1 = [c.tau for c in cycles if c.dominant == "g1"]
    t2 = [c.tau for c in cycles if c.dominant == "g2"]
    out["morphogen.cycle_time_s.g1_minus_g2"] = (
        None if not t1 or not t2 else _mean(t1) - _mean(t2),
        len(t1) + len(t2),
    )
    rel = {}
    for m in ("g1", "g2"):
        of = [c.status == "divided" for t in trees for c in t if c.generation >= frm and c.dominant == m and c.ended]
        rel[m] = (_mean(of), len(of))
    d = None if rel["g1"][0] is None or rel["g2"][0] is None else rel["g1"][0] - rel["g2"][0]
    out["morphogen.reliability.g1_minus_g2"] = (d, rel["g1"][1] + rel["g2"][1])
    return out | family.values(trees, frm)


def kaplan_meier(failure: str, lives: list[tuple[float, bool]]) -> dict:
    lives = sorted(lives, key=lambda l: l[0])
    survival, greenwood, steps, i = 1.0, 0.0, [], 0
    while i < len(lives):
        age, at_risk = lives[i][0], len(lives) - i
        same = sum(1 for l in lives[i:] if l[0] == age)
        failures = sum(1 for l in lives[i : i + same] if l[1])
        if failures:
            survival *= 1 - failures / at_risk
            if failures < at_risk:
                greenwood += failures / (at_risk * (at_risk - failures))
            half = Z95 * survival * math.sqrt(greenwood)
            steps.append({"age_s": age, "at_risk": at_risk, "failures": failures, "survival": survival,
                          "lo": max(survival - half, 0.0), "hi": min(survival + half, 1.0)})
        i += same
    return {"failure": failure, "cells": len(lives), "failures": sum(l[1] for l in lives), "steps": steps}


def curves(trees, frm: int) -> list[dict]:
    lives = [(c.end - c.birth, c.status) for t in trees for c in t if c.generation >= frm and c.simulated]
    out = [kaplan_meier("any", [(a, s in FAILURES) for a, s in lives])]
    out += [kaplan_meier(k, [(a, s == k) for a, s in lives]) for k in FAILURES if any(s == k for _, s in lives)]
    return out


def extinction(trees, p) -> list[dict]:
    founders = [t[0] for t in trees if t]
    ended = [c for c in founders if c.ended]
    r0 = sum(c.status == "divided" for c in ended) / len(ended) if ended else None
    deepest = max((c.generation for t in trees for c in t), default=0)
    determined, it, rows = True, 0.0, []
    for g in range(deepest + 1):
        determined &= all(c.ended for t in trees for c in t if c.generation == g)
        predicted = None if r0 is None or p is None else 1 - r0 * (1 - it)
        if p is not None:
            it = p[0] + p[1] * it + p[2] * it * it
        extinct = sum(not any(c.generation == g and c.status == "divided" for c in t) for t in trees)
        rows.append({"generation": g, "predicted": predicted, "observed": wilson(extinct, len(trees)) if determined else None})
    return rows


def per_generation(trees) -> list[dict]:
    allc = [c for t in trees for c in t]
    rows = []
    for g in range(max((c.generation for c in allc), default=0) + 1):
        of = [c for c in allc if c.generation == g]
        sim = [c for c in of if c.simulated]
        if not sim:
            continue
        fates = {f: sum(c.status == f for c in sim) for f in FATES}
        tau = [c.tau for c in of if c.tau is not None]
        bal = [c.smaller_fraction / (1 - c.smaller_fraction) for c in of if c.smaller_fraction is not None]
        surviving = sum(any(c.generation == g and c.status == "divided" for c in t) for t in trees)
        rows.append({
            "generation": g, "cells": len(sim), "fates": fates,
            "reliability": wilson(fates["divided"], sum(fates[f] for f in ENDED)),
            "cycle_mean_s": _mean(tau), "cycle_std_s": _sd(tau), "size_balance": _mean(bal),
            "lineage_survival": surviving / max(len(trees), 1),
        })
    return rows


def kin_pattern(m: dict) -> str:
    md, si = m["kin.mother_daughter.cycle_time_s"], m["kin.sisters.cycle_time_s"]
    a, b = md["estimate"], si["estimate"]
    if a is None or b is None:
        return "too few pairs"
    if b > a:
        separate = si["lo"] is not None and md["hi"] is not None and si["lo"] > md["hi"]
        return (f"sister τ correlation {b:.2f} above mother-daughter {a:.2f} "
                f"({'intervals separate' if separate else 'intervals overlap'}): a variable inherited by both sisters sets τ")
    return f"sister τ correlation {b:.2f} not above mother-daughter {a:.2f}"


def nest(flat: dict) -> dict:
    root: dict = {}
    for key, v in sorted(flat.items()):
        *path, last = key.split(".")
        node = root
        for p in path:
            node = node.setdefault(p, {})
        node[last] = v
    return root


def report(cells: pl.DataFrame, divisions: pl.DataFrame, from_generation: int = 1, resamples: int = 1000, seed: int = 1) -> dict:
    """The `protocell stats --json` report, with `measures` flat by dotted key (see `nest`)."""
    trees = build(cells, divisions)
    measures = {k: wilson(*kn) for k, kn in counts(trees, from_generation).items()}
    boot = [values([trees[i] for i in d], from_generation) for d in draws(len(trees), resamples, seed)]
    for k, (v, n) in values(trees, from_generation).items():
        measures[k] = percentile(v, n, [b[k][0] for b in boot], len(trees))
    p = [measures[f"branching.p{k}"]["estimate"] for k in range(3)]
    return {
        "founders": len(trees),
        "divisions": divisions.height,
        "options": {"from_generation": from_generation, "resamples": resamples, "seed": seed},
        "intervals": INTERVALS,
        "censored": sum(c.generation >= from_generation and c.status == "alive" for t in trees for c in t),
        "measures": measures,
        "kin_pattern": kin_pattern(measures),
        "generations": per_generation(trees),
        "extinction": extinction(trees, None if None in p else p),
        "survival": curves(trees, from_generation),
    }


def _sweep_order(run) -> dict:
    """Each point of a sweep (its axis values, typed as load() types them) by its place in the
    sweep file's order, as `protocell stats` lists them."""
    order: dict = {}
    for task in run.provenance["tasks"]:
        key = tuple(float(v) if numeric(v) else v for v in (task["point"][a] for a in run.axes))
        order.setdefault(key, len(order))
    return order


def stats(directory: str | Path, from_generation: int = 1, resamples: int = 1000, seed: int = 1):
    """`protocell stats DIR --json` for a run (a dict) or a sweep (a list, one report per point)."""
    run = load(directory)
    cells, divisions = run.cells.collect(), run.divisions.collect()
    out = []
    groups = cells.group_by(run.axes, maintain_order=True) if run.axes else [((), cells)]
    for point, part in groups:
        own = divisions
        for k, v in zip(run.axes, point):
            own = own.filter(pl.col(k) == v)
        r = report(part, own, from_generation, resamples, seed)
        out.append({"point": dict(zip(run.axes, point)), **r, "measures": nest(r["measures"])})
    if run.axes:
        return sorted(out, key=lambda r: _sweep_order(run)[tuple(r["point"].values())])
    del out[0]["point"]
    return out[0]
