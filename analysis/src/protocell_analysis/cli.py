"""`protocell-analysis`: one entry point for the analysis of protocell runs.

Every subcommand takes its input directory first and writes into `--out DIR`; flags shared by
several subcommands mean the same in each (`--seed` is always the bootstrap's seed, as in
`protocell stats`; `--scenario-seed` the seed of the runs a study makes)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from . import (
    birth_length,
    calibration,
    convergence,
    departures,
    foxglove_schemas,
    failures,
    heredity,
    phase_diagram,
    reliability_map,
    work_precision,
)
from .common import add_bootstrap, add_out
from .figures import FigureData, save_all
from .lineage_stats import stats


def _stats_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("dir", type=Path, metavar="DIR", help="a run or sweep directory")
    add_bootstrap(p)


def _stats(args: argparse.Namespace) -> int:
    report = stats(args.dir, args.from_generation, args.resamples, args.seed)
    print(json.dumps(report, indent=2, ensure_ascii=False, default=str))
    return 0


def _figures_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("dir", type=Path, metavar="DIR", help="a run directory")
    add_out(p, "DIR/figures")
    add_bootstrap(p)


def _figures(args: argparse.Namespace) -> int:
    data = FigureData.of(args.dir, args.from_generation, args.resamples, args.seed)
    for path in save_all(data, args.out or args.dir / "figures"):
        print(path)
    return 0


COMMANDS = {
    "stats": (_stats_arguments, _stats, "the report of `protocell stats --json`, computed in polars"),
    "figures": (_figures_arguments, _figures, "every figure of a run as PNG"),
    "phase-diagram": (phase_diagram.add_arguments, phase_diagram.main, "reliability map of a sweep as PNG"),
    "reliability-map": (reliability_map.add_arguments, reliability_map.main, "reliability, its boundary and the failure mechanisms over a sweep"),
    "heredity": (heredity.add_arguments, heredity.main, "selection on an inherited doubling time over a sweep"),
    "failures": (failures.add_arguments, failures.main, "the failed cycles of a run by mechanism, with a picture of one of each"),
    "convergence": (convergence.add_arguments, convergence.main, "the convergence study of the numerics"),
    "work-precision": (work_precision.add_arguments, work_precision.main, "error against cost of the numerics"),
    "departures": (departures.add_arguments, departures.main, "the departures table: each departure run both ways"),
    "calibration": (calibration.add_arguments, calibration.main, "the calibration scan of the growth coupling"),
    "birth-length": (birth_length.add_arguments, birth_length.main, "the length law from birth on at fine numerics"),
    "foxglove": (foxglove_schemas.add_arguments, foxglove_schemas.main, "validate run.mcap files against Foxglove's schemas"),
}


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="protocell-analysis", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (arguments, _, summary) in COMMANDS.items():
        arguments(sub.add_parser(name, help=summary, description=summary))
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return COMMANDS[args.command][1](args)
    except (FileNotFoundError, ValueError) as e:
        print(f"protocell-analysis {args.command}: {e}", file=sys.stderr)
        return 2
