"""The lineage tree (lineage.nwk: Newick with NHX attributes, one tree per founder) in Bio.Phylo or
DendroPy."""

from __future__ import annotations

from pathlib import Path

import dendropy
from Bio import Phylo


def _value(text: str):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def nhx(comment: str | None) -> dict:
    """The attributes of an NHX comment `&&NHX:key=value:...` (numbers as numbers)."""
    if not comment or not comment.startswith("&&NHX"):
        return {}
    pairs = (p.split("=", 1) for p in comment.split(":")[1:] if "=" in p)
    return {k: _value(v) for k, v in pairs}


def tree(directory: str | Path, library: str = "phylo") -> list:
    """One tree per founder. With `library="phylo"`, Bio.Phylo trees whose clades carry their NHX
    attributes as `clade.nhx` (a dict: cell_id, generation, fate, dominant, ...); with
    `"dendropy"`, a DendroPy TreeList whose nodes carry them as annotations."""
    path = Path(directory) / "lineage.nwk"
    if library == "dendropy":
        return dendropy.TreeList.get(path=str(path), schema="newick", extract_comment_metadata=True)
    if library != "phylo":
        raise ValueError(f"library: {library!r} is neither 'phylo' nor 'dendropy'")
    trees = list(Phylo.parse(path, "newick"))
    for t in trees:
        for clade in t.find_clades():
            clade.nhx = nhx(clade.comment)
    return trees
