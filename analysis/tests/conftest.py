"""Shared by the analysis tests: the analysis scripts are importable, and the built binary's path."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BIN = ROOT / "target" / "release" / "protocell"
sys.path.insert(0, str(ROOT / "analysis"))
