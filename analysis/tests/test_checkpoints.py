"""Every intermediate checkpoint of every output opens in the tools docs/outputs.md names: the tables
in polars, run.mcap in the mcap reader (its messages valid against Foxglove's schemas), lineage.nwk in
Bio.Phylo and DendroPy, lineage_alife.csv in the ALife standard's reader. Copies of the run
directory are taken while the run rewrites its outputs after every finished cell."""

import shutil
import subprocess
import time
import warnings

import dendropy
import pandas as pd
import polars as pl
from Bio import Phylo

from protocell_analysis import foxglove_schemas
from conftest import BIN

with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # it warns that the optional ete3 and phylotrackpy are absent
    import alifedata_phyloinformatics_convert as alife

TREE = """
[scenario]
name = "checkpoints"
seed = 11
t_end_s = 1000.0
[population]
mode = "tree"
founders = 2
max_generations = 3
[output]
sample_interval_s = 5.0
snapshot_interval_s = 100.0
"""


def snapshots(out, into):
    """Copies of `out` taken whenever its manifest is rewritten, until the run ends."""
    cmd = [str(BIN), "run", str(into / "tree.toml"), "--out", str(out), "--quiet", "--threads", "1", "--checkpoint", "0"]
    child = subprocess.Popen(cmd)
    seen, copies = None, []
    while child.poll() is None:
        manifest = out / "manifest.json"
        stamp = manifest.stat().st_mtime_ns if manifest.exists() else None
        if stamp is not None and stamp != seen:
            seen = stamp
            copy = into / f"copy{len(copies)}"
            shutil.copytree(out, copy, ignore=shutil.ignore_patterns("journal", ".lock", ".*.partial-*"))
            copies.append(copy)
        time.sleep(0.01)
    assert child.returncode == 0
    return copies


def test_every_checkpoint_of_every_output_opens_in_its_reader(tmp_path):
    (tmp_path / "tree.toml").write_text(TREE)
    copies = snapshots(tmp_path / "run", tmp_path)
    assert len(copies) >= 3, f"only {len(copies)} checkpoints seen"
    published = foxglove_schemas.published()
    opened = 0
    for copy in copies:
        for name in ["cells.parquet", "divisions.parquet", "timeseries.parquet"]:
            if (copy / name).exists():
                pl.read_parquet(copy / name)
        if (copy / "run.mcap").exists():
            _, problems = foxglove_schemas.check(copy / "run.mcap", published)
            assert problems == [], copy
        if (copy / "lineage.nwk").exists():
            text = (copy / "lineage.nwk").read_text()
            assert text.strip().endswith(";")
            if text.strip() != ";":
                # One tree per founder recorded so far.
                trees = list(Phylo.parse(copy / "lineage.nwk", "newick"))
                assert len(trees) == text.count(";")
                assert len(dendropy.TreeList.get(path=str(copy / "lineage.nwk"), schema="newick")) == len(trees)
        if (copy / "lineage_alife.csv").exists():
            table = pd.read_csv(copy / "lineage_alife.csv")
            if len(table):
                # The files of a copy may come from consecutive checkpoints: each is read alone.
                forest = alife.alife_dataframe_to_dendropy_trees(table, setup_edge_lengths=True)
                assert sum(len(list(t.preorder_node_iter())) for t in forest) == len(table), copy
        opened += 1
    print(f"{opened} checkpoints opened in polars, mcap, Bio.Phylo, DendroPy and the ALife reader")
