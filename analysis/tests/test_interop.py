"""Outputs read by tools we do not write: Foxglove's published schemas, Bio.Phylo, DendroPy and the
ALife phylogeny reader."""

import json
import re
import subprocess
import warnings

import dendropy
import jsonschema
import pandas as pd
import polars as pl
import pytest
from Bio import Phylo
from mcap.reader import make_reader

from protocell_analysis import foxglove_schemas
from conftest import BIN, ROOT

with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # it warns that the optional ete3 and phylotrackpy are absent
    import alifedata_phyloinformatics_convert as alife

TINY_SWEEP = """
[sweep]
name = "tiny"
replicates = 1
[sweep.set]
"scenario.t_end_s" = 400.0
"population.mode" = "lineage"
[axes]
"chemistry.k3" = [0.4, 0.6]
"""


def run(tmp_path_factory, scenario):
    out = tmp_path_factory.mktemp(scenario) / "out"
    subprocess.run([str(BIN), "run", str(ROOT / "scenarios" / f"{scenario}.toml"), "--out", str(out), "--quiet"], check=True)
    return out


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    return run(tmp_path_factory, "default")


@pytest.fixture(scope="module")
def noisy_run(tmp_path_factory):
    return run(tmp_path_factory, "noisy_tree")


@pytest.fixture(scope="module")
def sweep_task(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    (d / "tiny.toml").write_text(TINY_SWEEP)
    cmd = [str(BIN), "sweep", str(d / "tiny.toml"), "--out", str(d / "out"), "--task", "0", "--tasks", "2"]
    subprocess.run(cmd, check=True, capture_output=True)
    return d / "out"


@pytest.fixture(scope="module")
def published():
    return foxglove_schemas.published()


@pytest.mark.parametrize("fixture", ["default_run", "noisy_run", "sweep_task"])
def test_every_mcap_message_validates_against_foxglove_published_schemas(fixture, published, request):
    paths = sorted(request.getfixturevalue(fixture).rglob("run.mcap"))
    assert paths
    for path in paths:
        counts, problems = foxglove_schemas.check(path, published)
        assert problems == []
        assert {"foxglove.Grid", "foxglove.SceneUpdate", "protocell.Event"} <= set(counts)


def test_the_embedded_schemas_are_the_published_ones(published):
    for name in foxglove_schemas.EMBEDDED:
        vendored = json.loads((ROOT / "src" / "output" / "foxglove" / f"{name}.json").read_text())
        assert vendored == published[f"foxglove.{name}"]


def test_a_message_missing_a_required_field_fails_validation(default_run, published, tmp_path):
    """The check is not vacuous: the published SceneUpdate rejects an entity without its cubes."""
    with open(default_run / "run.mcap", "rb") as f:
        entity = next(json.loads(m.data) for s, _, m in make_reader(f).iter_messages() if s.name == "foxglove.SceneUpdate")
    jsonschema.validate(entity, published["foxglove.SceneUpdate"])
    del entity["entities"][0]["cubes"]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(entity, published["foxglove.SceneUpdate"])


def lifetimes(out):
    cells = pl.read_parquet(out / "cells.parquet")
    life = (pl.col("end_time_s") - pl.col("birth_time_s")).fill_null(0.0)
    return {f"c{r['cell_id']}": r for r in cells.with_columns(life=life).to_dicts()}


def nhx(comment):
    return dict(kv.split("=", 1) for kv in re.sub(r"^&&NHX:", "", comment).split(":"))


@pytest.mark.parametrize("fixture", ["default_run", "noisy_run"])
def test_bio_phylo_reads_lifetimes_and_nhx_attributes(fixture, request):
    out = request.getfixturevalue(fixture)
    cells = lifetimes(out)
    trees = list(Phylo.parse(out / "lineage.nwk", "newick"))
    assert len(trees) == len({c["founder_id"] for c in cells.values()})
    seen = set()
    for tree in trees:
        for clade in tree.find_clades():
            cell = cells[clade.name]
            assert clade.branch_length == pytest.approx(cell["life"], abs=1e-3)
            attrs = nhx(clade.comment)
            assert attrs["fate"] == cell["fate"] and int(attrs["generation"]) == cell["generation"]
            assert attrs["dominant_birth"] == cell["dominant_at_birth"]
            for child in clade.clades:
                assert cells[child.name]["parent_id"] == cell["cell_id"]
            seen.add(clade.name)
    assert seen == set(cells)


@pytest.mark.parametrize("fixture", ["default_run", "noisy_run"])
def test_dendropy_reads_lifetimes_and_nhx_annotations(fixture, request):
    out = request.getfixturevalue(fixture)
    cells = lifetimes(out)
    trees = dendropy.TreeList.get(path=str(out / "lineage.nwk"), schema="newick", extract_comment_metadata=True)
    labels = set()
    for tree in trees:
        for node in tree.preorder_node_iter():
            label = node.taxon.label if node.taxon else node.label  # leaves are taxa, inner nodes labels
            cell = cells[label]
            assert node.edge.length == pytest.approx(cell["life"], abs=1e-3)
            annotations = {a.name: a.value for a in node.annotations}
            assert annotations["fate"] == cell["fate"] and float(annotations["birth_s"]) == pytest.approx(cell["birth_time_s"], abs=1e-3)
            labels.add(label)
    assert labels == set(cells)


def test_the_alife_standard_reader_rebuilds_the_tree(default_run):
    table = pd.read_csv(default_run / "lineage_alife.csv")
    tree = alife.alife_dataframe_to_dendropy_tree(table, setup_edge_lengths=True)
    cells = lifetimes(default_run)
    by_id = {c["cell_id"]: c for c in cells.values()}
    nodes = list(tree.preorder_node_iter())
    assert len(nodes) == len(cells)
    for node in nodes:
        cell = by_id[node.id]
        parent = node.parent_node
        assert (None if parent is None else parent.id) == cell["parent_id"]
        assert node.origin_time == pytest.approx(cell["birth_time_s"], abs=1e-3)
        if parent is not None:  # the standard's edge: from the parent's origin to the child's
            assert node.edge.length == pytest.approx(by_id[cell["parent_id"]]["life"], abs=1e-3)


def schema(name):
    return json.loads((ROOT / "docs" / "schemas" / f"{name}.schema.json").read_text())


def stats_json(out):
    cmd = [str(BIN), "stats", str(out), "--json", "--resamples", "200"]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


@pytest.mark.parametrize("fixture", ["default_run", "noisy_run"])
def test_stats_json_follows_its_shipped_schema(fixture, request):
    report = stats_json(request.getfixturevalue(fixture))
    jsonschema.Draft202012Validator(schema("stats")).validate(report)


def test_the_stats_schema_rejects_positional_fates(default_run):
    report = stats_json(default_run)
    report["generations"][0]["fates"] = list(report["generations"][0]["fates"].values())
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(report, schema("stats"), cls=jsonschema.Draft202012Validator)


NO_TURING = """
[chemistry]
d_um2_s = { r1 = 6, r2 = 6, g1 = 6, g2 = 6, g0 = 6 }
"""


@pytest.mark.parametrize("scenario", ["default", "fig3_rigid_disc", "noisy_tree", "no_turing"])
def test_dispersion_json_follows_its_shipped_schema(scenario, tmp_path):
    path = ROOT / "scenarios" / f"{scenario}.toml"
    if scenario == "no_turing":  # equal diffusion: no band, `band_um` is null
        path = tmp_path / "no_turing.toml"
        path.write_text(NO_TURING)
    cmd = [str(BIN), "dispersion", str(path), "--json"]
    report = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    jsonschema.Draft202012Validator(schema("dispersion")).validate(report)
    assert (report["band_um"] is None) == (scenario == "no_turing")


def test_parquet_and_mcap_carry_the_same_provenance_as_the_manifest(default_run):
    manifest = json.loads((default_run / "manifest.json").read_text())
    expected = {
        "protocell.version": manifest["version"],
        "protocell.scenario_name": manifest["scenario_name"],
        "protocell.scenario_sha256": manifest["scenario_sha256"],
        "protocell.seed": str(manifest["seed"]),
    }
    if manifest["git_commit"] is not None:  # built in a git checkout, as CI is
        expected["protocell.git_commit"] = manifest["git_commit"]
    for table in ["cells", "divisions", "timeseries"]:
        metadata = pl.read_parquet_metadata(default_run / f"{table}.parquet")
        assert {k: v for k, v in metadata.items() if k.startswith("protocell.")} == expected, table
    with open(default_run / "run.mcap", "rb") as f:
        records = {m.name: dict(m.metadata) for m in make_reader(f).iter_metadata()}
    assert records["provenance"] == expected
    assert json.loads(records["manifest"]["json"])["scenario_sha256"] == manifest["scenario_sha256"]


LAYOUT = ROOT / "docs" / "foxglove" / "layout.json"


def layout_topics(layout: dict) -> set[str]:
    """Every topic a Foxglove layout's panels name: 3D topics, plot paths, table and log topics."""
    topics = set()
    for config in layout["configById"].values():
        topics |= set(config.get("topics", {}))
        topics |= {re.match(r"(/[^.{]+)", p["value"]).group(1) for p in config.get("paths", [])}
        topics |= {config[k] for k in ("topicPath", "topicToRender") if k in config}
    return topics


def panels(node) -> list[str]:
    """The panel ids of a layout tree (a panel id, or {first, second, direction})."""
    if isinstance(node, str):
        return [node]
    assert node["direction"] in ("row", "column")
    return panels(node["first"]) + panels(node["second"])


def test_the_foxglove_layout_has_foxgloves_format_and_names_topics_the_run_has(default_run):
    layout = json.loads(LAYOUT.read_text())
    assert {"configById", "layout", "globalVariables", "playbackConfig"} <= set(layout)
    assert sorted(panels(layout["layout"])) == sorted(layout["configById"]), "every panel placed once"
    for panel in layout["configById"]:
        kind, _, _ = panel.partition("!")
        assert kind in {"3D", "Plot", "Table", "RosOut"}, panel
    assert (default_run / "foxglove_layout.json").read_text() == LAYOUT.read_text()
    with open(default_run / "run.mcap", "rb") as f:
        counts = {}
        for _, channel, _ in make_reader(f).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    named = layout_topics(layout)
    assert {"/lineage/fields", "/lineage/membrane", "/lineage/state", "/events", "/log"} <= named
    missing = [t for t in named if not counts.get(t)]
    assert not missing, f"topics the layout names without messages in run.mcap: {missing}"
    three_d = layout["configById"]["3D!lineage"]
    assert three_d["followTf"] == "lineage"
    # The fields the panels name exist in the messages: the grid's colour field, the plots' paths.
    with open(default_run / "run.mcap", "rb") as f:
        first = {}
        for _, channel, m in make_reader(f).iter_messages(topics=["/lineage/fields", "/lineage/state"]):
            first.setdefault(channel.topic, json.loads(m.data))
    grid_fields = {f["name"] for f in first["/lineage/fields"]["fields"]}
    assert three_d["topics"]["/lineage/fields"]["colorField"] in grid_fields
    for config in layout["configById"].values():
        for p in config.get("paths", []):
            topic, _, field = p["value"].partition(".")
            assert field in first[topic], p["value"]
    with open(default_run / "run.mcap", "rb") as f:
        frames = {json.loads(m.data)["frame_id"] for _, _, m in make_reader(f).iter_messages(topics=["/lineage/fields"])}
    assert frames == {"lineage"}


def test_a_tree_of_63_cells_lists_at_most_the_ten_fixed_topics(default_run):
    with open(default_run / "run.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    topics = sorted(c.topic for c in summary.channels.values())
    cells = pl.read_parquet(default_run / "cells.parquet").height
    assert cells > 50 and len(topics) == 10, topics
    assert set(topics) == {"/fields", "/membrane", "/pressure", "/state", "/lineage/fields", "/lineage/membrane",
                           "/lineage/pressure", "/lineage/state", "/events", "/log"}
