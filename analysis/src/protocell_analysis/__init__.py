"""The polars home of the Turing protocell simulator: load runs and sweeps, compute the lineage
statistics of `protocell stats`, read the lineage tree, draw the figures.

    import protocell_analysis as pa
    run = pa.load("runs/default")             # typed LazyFrames and the manifest's provenance
    report = pa.stats("runs/default")         # == `protocell stats runs/default --json`
    trees = pa.tree("runs/default")           # Bio.Phylo trees with the NHX attributes
"""

from . import expressions, figures
from .lineage_stats import stats
from .load import Run, load
from .tree import tree

__all__ = ["Run", "expressions", "figures", "load", "stats", "tree"]
