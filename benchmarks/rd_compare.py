"""Our fused reaction-diffusion kernel against a numpy implementation of the same step.

The numpy kernel reads a case written by `protocell bench --reference FILE` (masks, coefficients,
initial fields), performs the same explicit Euler steps (eqs. 8-14: face-weighted diffusion,
membrane inflow, Table I reactions on interior sites) and is checked against the Rust result, so that
the timing compares the same work. Then both are timed on the 64×64 lattice of `protocell bench`.

When py-pde is installed (optional, not in the analysis package: `pip install py-pde==0.59.0`, which
brings numba), the same five equations are also run with py-pde's numba-compiled explicit Euler
stepper on the same grid and dt. Its membrane flux is a Robin condition on the square's edge rather
than our face weights, so it agrees to the discretization (≈ 2e-3 after 50 steps), not to round-off.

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
    except ImportError:
        print("py-pde: not installed (pip install py-pde to compare)")
        return
    final = pypde_run(small, small["steps"])
    diff = float(np.max(np.abs(final - small["final"][:, 1:-1, 1:-1])) / np.max(np.abs(small["final"])))
    print(f"py-pde agreement, 16×16, 50 steps: max relative difference {diff:.2e} (its Robin boundary differs)")
    rate = pypde_throughput(big)
    print(f"{'py-pde ' + pde.__version__ + ' (numba)':<28}{rate:>24.3e}{rust / rate:>10.1f}")


SPECIES = ("r1", "r2", "g1", "g2", "g0")


def pypde_equation(case: dict):
    """The same five equations for py-pde on a unit grid: D/dx² laplace + Table I rates, and at the
    square's edge the membrane flux D ∂c/∂n = h (bath − c) as a mixed (Robin) condition."""
    import pde

    k = case["kinetics"]
    rates = {
        "r1": f"{k['s1']} - {k['k1']} * r1 * g1",
        "r2": f"{k['s2']} - {k['k2']} * r2 * g2",
        "g1": f"{k['k1']} * r1 * g1 - {k['k3']} * g1 * g2 - {k['rho1']} * g1",
        "g2": f"{k['k2']} * r2 * g2 - {k['k3']} * g1 * g2 - {k['rho2']} * g2",
        "g0": f"2 * {k['k3']} * g1 * g2 - {k['rho3']} * g0",
    }
    rhs, bc_ops = {}, {}
    for z, name in enumerate(SPECIES):
        d, h, bath = (float(case[key][z]) for key in ("diffusion", "permeation", "bath"))
        rhs[name] = f"{d} * laplace({name}) + {rates[name]}"
        robin = {"type": "mixed", "value": h / d, "const": h / d * bath}
        bc_ops[f"{name}:laplace"] = robin if h > 0 else {"derivative": 0}
    return pde.PDE(rhs, bc_ops=bc_ops)


def pypde_stepper(case: dict):
    """py-pde's explicit Euler stepper for the case (compiled by numba once) and its initial state."""
    import pde

    shape = [case["nx"] - 2, case["ny"] - 2]
    grid = pde.CartesianGrid([[0, shape[0]], [0, shape[1]]], shape)
    fields = [pde.ScalarField(grid, case["initial"][z, 1:-1, 1:-1].T, label=SPECIES[z]) for z in range(5)]
    state = pde.FieldCollection(fields)
    solver = pde.EulerSolver(pypde_equation(case), adaptive=False)
    return solver.make_stepper(state, dt=case["dt"]), state


def pypde_run(case: dict, steps: int) -> np.ndarray:
    """The interior fields after `steps` explicit Euler steps of the case's dt."""
    stepper, state = pypde_stepper(case)
    # Half a step's margin so that the stepper does exactly `steps` steps.
    stepper(state, 0.0, (steps - 0.5) * case["dt"])
    return np.stack([f.data.T for f in state])


def pypde_throughput(case: dict, seconds: float = 2.0) -> float:
    """Site updates per second, compilation excluded."""
    stepper, state = pypde_stepper(case)
    dt, sites = case["dt"], (case["nx"] - 2) * (case["ny"] - 2)
    stepper(state, 0.0, 10.5 * dt)
    steps, t, start = 0, 0.0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        t_next = t + 200 * dt
        stepper(state, t, t_next - 0.5 * dt)
        t, steps = t_next, steps + 200
    return sites * steps / (time.perf_counter() - start)


if __name__ == "__main__":
    main()
