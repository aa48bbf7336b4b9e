"""docs/tutorial.ipynb executed from a clean state (nbclient, a fresh kernel, an empty working
directory): any error in a cell fails the test."""

import nbformat
from nbclient import NotebookClient

from conftest import ROOT


def test_the_tutorial_runs_from_a_clean_state(tmp_path):
    nb = nbformat.read(ROOT / "docs" / "tutorial.ipynb", as_version=4)
    assert not any(c.get("outputs") for c in nb.cells if c.cell_type == "code"), "the notebook is kept without outputs"
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 4, "the reliability, size-control, survival and tree figures"
    assert (tmp_path / "tutorial_run" / "run" / "cells.parquet").exists()
