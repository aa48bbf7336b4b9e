"""Shared by the analysis tests: the built binary's path (the package is installed in the venv)."""

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BIN = ROOT / "target" / "release" / "protocell"
os.environ.setdefault("PROTOCELL_BIN", str(BIN))
