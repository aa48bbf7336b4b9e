"""Our fused reaction-diffusion kernel against a numpy implementation of the same step.

The numpy kernel reads a case written by `protocell bench --reference FILE` (masks, coefficients,
initial fields), performs the same explicit Euler steps (eqs. 8-14: face-weighted diffusion,
membrane inflow, Table I reactions on interior sites) and is checked against the Rust result, so that
the timing compares the same work. Then both are timed on the 64×64 lattice of `protocell bench`.

    python benchmarks/rd_compare.py [--binary target/release/protocell]
"""

import argparse
import json
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np


def load(path: Path) -> dict:
    case = json.loads(path.read_text())
    shape = (case["ny"], case["nx"])
    for key in ("inside", "east", "north", "membrane"):
        case[key] = np.asarray(case[key], dtype=np.float64).reshape(shape)
    for key in ("initial", "final"):
        case[key] = np.asarray(case[key], dtype=np.float64).reshape((5, *shape))
    for key in ("diffusion", "permeation", "bath"):
        case[key] = np.asarray(case[key], dtype=np.float64)
    return case


def rates(k: dict, c: np.ndarray) -> np.ndarray:
    r1, r2, g1, g2, g0 = c
    a1 = k["k1"] * r1 * g1
    a2 = k["k2"] * r2 * g2
    ann = k["k3"] * g1 * g2
    return np.stack(
        [k["s1"] - a1, k["s2"] - a2, a1 - ann - k["rho1"] * g1, a2 - ann - k["rho2"] * g2, 2.0 * ann - k["rho3"] * g0]
    )


def step(case: dict, c: np.ndarray) -> np.ndarray:
    """One Euler step on the inner sites (the outer ring is never written), as src/kernel.rs."""
    x = c[:, 1:-1, 1:-1]
    e, w = c[:, 1:-1, 2:], c[:, 1:-1, :-2]
    n, s = c[:, 2:, 1:-1], c[:, :-2, 1:-1]
    fe, fw = case["east"][1:-1, 1:-1], case["east"][1:-1, :-2]
    fn, fs = case["north"][1:-1, 1:-1], case["north"][:-2, 1:-1]
    lap = fe * (e - x) + fw * (w - x) + fn * (n - x) + fs * (s - x)
    d = case["diffusion"][:, None, None]
    h = case["permeation"][:, None, None]
    bath = case["bath"][:, None, None]
    mem = case["membrane"][1:-1, 1:-1]
    react = case["inside"][1:-1, 1:-1] * rates(case["kinetics"], x)
    out = c.copy()
    out[:, 1:-1, 1:-1] = x + case["dt"] * (d * lap + h * mem * (bath - x) + react)
    return out


def run(case: dict, steps: int) -> np.ndarray:
    c = case["initial"].copy()
    for _ in range(steps):
        c = step(case, c)
    return c


def relative_difference(case: dict) -> float:
    ours = run(case, case["steps"])
    return float(np.max(np.abs(ours - case["final"])) / np.max(np.abs(case["final"])))


def export(binary: str, path: Path, size: int, steps: int) -> dict:
    cmd = [binary, "bench", "--reference", str(path), "--reference-size", str(size), "--reference-steps", str(steps)]
    subprocess.run(cmd, check=True)
    return load(path)


def numpy_throughput(case: dict, seconds: float = 2.0) -> float:
    c = case["initial"].copy()
    sites = (case["nx"] - 2) * (case["ny"] - 2)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for _ in range(20):
            c = step(case, c)
        steps += 20
    return sites * steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--binary", default="target/release/protocell")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        small = export(args.binary, Path(tmp) / "small.json", 16, 50)
        print(f"agreement, 16×16, 50 steps: max relative difference {relative_difference(small):.2e}")
        big = export(args.binary, Path(tmp) / "big.json", 64, 1)
    ours = json.loads(subprocess.run([args.binary, "bench", "--json"], check=True, capture_output=True).stdout)
    theirs = numpy_throughput(big)
    rust = ours["rd_site_updates_per_s"]
    print(f"{'implementation':<28}{'site-updates/s (64×64)':>24}{'ratio':>10}")
    print(f"{'protocell (Rust, 1 core)':<28}{rust:>24.3e}{1.0:>10.1f}")
    print(f"{'numpy':<28}{theirs:>24.3e}{rust / theirs:>10.1f}")
    try:
        import pde  # noqa: F401

        print("py-pde is installed but its kernel is not wired in yet")
    except ImportError:
        print("py-pde: not installed (pip install py-pde to compare)")


if __name__ == "__main__":
    main()
