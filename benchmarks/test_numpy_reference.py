"""The numpy reference kernel reproduces the Rust kernel, so that the benchmark compares the same work."""

import os
import subprocess
from pathlib import Path

from rd_compare import export, relative_difference

BINARY = os.environ.get("PROTOCELL", str(Path(__file__).resolve().parents[1] / "target/release/protocell"))


def test_numpy_kernel_matches_ours(tmp_path):
    case = export(BINARY, tmp_path / "case.json", 12, 40)
    assert relative_difference(case) < 1e-12


def test_a_changed_coefficient_is_detected(tmp_path):
    case = export(BINARY, tmp_path / "case.json", 12, 40)
    case["diffusion"] = case["diffusion"] * 1.01
    assert relative_difference(case) > 1e-8
    assert subprocess.run([BINARY, "--version"], capture_output=True).returncode == 0
