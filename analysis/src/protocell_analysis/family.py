"""Do failures run in families: the port of `src/study/stats/family.rs` (the same keys and
definitions, so that `stats()` agrees with `protocell stats --json` to rounding)."""

from __future__ import annotations

import math

import numpy as np

MECHANISMS = ["never_polarized", "neck_never_closed", "rupture", "asymmetric_division",
              "extinction", "non_finite", "negative_value"]
PREDICTORS = ["birth_area_log_deviation", "mother_cycle_time", "dominance_at_birth"]
MIN_OUTCOMES = 10


def _ended(c, frm: int) -> bool:
    return c.generation >= frm and c.ended


def _failed(c) -> bool:
    return c.ended and c.status != "divided"


def _sister(t, i: int):
    p = t[i].parent
    if p is None:
        return None
    return next((d for d in t[p].daughters if d != i), None)


def _aunt(t, i: int):
    p = t[i].parent
    return None if p is None else _sister(t, p)


def counts(trees, frm: int) -> dict:
    failures = [c for t in trees for c in t if _ended(c, frm) and _failed(c) and c.mechanism is not None]
    return {f"mechanisms.{m}": (sum(c.mechanism == m for c in failures), len(failures)) for m in MECHANISMS}


def _pairs(trees, frm: int, of) -> list[tuple[bool, bool]]:
    out = []
    for t in trees:
        for i, c in enumerate(t):
            if not _ended(c, frm):
                continue
            r = of(t, i)
            if r is not None and t[r].ended:
                out.append((_failed(c), _failed(t[r])))
    return out


def _conditional(prefix: str, pairs) -> dict:
    ff, fd, df, dd = (sum(p == k for p in pairs) for k in [(True, True), (True, False), (False, True), (False, False)])
    n = len(pairs)
    return {
        f"family.failure_given_{prefix}_failed": (ff / (ff + df) if ff + df else None, n),
        f"family.failure_given_{prefix}_divided": (fd / (fd + dd) if fd + dd else None, n),
        f"family.{prefix}_odds_ratio": ((ff + 0.5) * (dd + 0.5) / ((fd + 0.5) * (df + 0.5)) if n else None, n),
    }


def _design(trees, frm: int):
    rows = []
    for t in trees:
        for c in t:
            if not _ended(c, frm) or c.parent is None or t[c.parent].tau is None:
                continue
            area = c.area_birth if c.area_birth is not None else math.nan
            x = [math.log(area) if area > 0 else math.nan, t[c.parent].tau, c.dominance_birth]
            if all(math.isfinite(v) for v in x):
                rows.append((x, _failed(c)))
    if rows:  # the birth area as |ln(S_b / median S_b)|, as in Rust
        m = float(np.quantile([r[0][0] for r in rows], 0.5))
        rows = [([abs(x[0] - m), x[1], x[2]], y) for x, y in rows]
    return rows


def logistic(rows):
    """Intercept and log odds ratio per sd of each predictor (Newton/IRLS), or None, as in Rust."""
    y = np.array([r[1] for r in rows], dtype=float)
    failures = int(y.sum())
    if failures < MIN_OUTCOMES or len(rows) - failures < MIN_OUTCOMES:
        return None
    x = np.array([r[0] for r in rows], dtype=float)
    sd = x.std(axis=0, ddof=1)
    if (sd <= 0).any():
        return None
    z = np.column_stack([np.ones(len(rows)), (x - x.mean(axis=0)) / sd])
    beta = np.zeros(4)
    for _ in range(50):
        p = 1.0 / (1.0 + np.exp(-(z @ beta)))
        hess = (z * (p * (1 - p))[:, None]).T @ z
        try:
            step = np.linalg.solve(hess, z.T @ (y - p))
        except np.linalg.LinAlgError:
            return None
        beta = beta + step
        if not np.isfinite(beta).all() or (np.abs(beta) > 20).any():
            return None
        if (np.abs(step) < 1e-10).all():
            return [float(b) for b in beta]
    return None


def values(trees, frm: int) -> dict:
    ended = [_failed(c) for t in trees for c in t if _ended(c, frm)]
    out = {"family.failure": (sum(ended) / len(ended) if ended else None, len(ended))}
    out |= _conditional("sister", _pairs(trees, frm, _sister))
    out |= _conditional("aunt", _pairs(trees, frm, _aunt))
    rows = _design(trees, frm)
    beta = logistic(rows)
    for k, name in enumerate(["intercept", *PREDICTORS]):
        out[f"family.logistic.{name}"] = (None if beta is None else beta[k], len(rows))
    return out
