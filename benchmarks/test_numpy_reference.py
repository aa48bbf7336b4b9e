"""The numpy reference kernel reproduces the Rust kernel, so that the benchmark compares the same work;
py-pde (when installed) solves the same equations to within its different boundary discretization."""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from rd_compare import export, pypde_run, relative_difference

BINARY = os.environ.get("PROTOCELL", str(Path(__file__).resolve().parents[1] / "target/release/protocell"))


def test_numpy_kernel_matches_ours(tmp_path):
    case = export(BINARY, tmp_path / "case.json", 12, 40)
    assert relative_difference(case) < 1e-12


def test_a_changed_coefficient_is_detected(tmp_path):
    case = export(BINARY, tmp_path / "case.json", 12, 40)
    case["diffusion"] = case["diffusion"] * 1.01
    assert relative_difference(case) > 1e-8
    assert subprocess.run([BINARY, "--version"], capture_output=True).returncode == 0


def test_pypde_solves_the_same_equations(tmp_path):
    pytest.importorskip("pde")
    case = export(BINARY, tmp_path / "case.json", 12, 40)
    ours = case["final"][:, 1:-1, 1:-1]
    scale = np.max(np.abs(ours))
    change = np.max(np.abs(ours - case["initial"][:, 1:-1, 1:-1])) / scale
    theirs = np.max(np.abs(pypde_run(case, case["steps"]) - ours)) / scale
    # The fields change by ~20% over the 40 steps; py-pde's Robin edge differs from our membrane
    # faces by ~0.2%.
    assert theirs < 0.02 * change, (theirs, change)
