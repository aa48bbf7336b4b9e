"""Command-line options shared by the subcommands, with one meaning each."""

from __future__ import annotations

import argparse
import os
import shutil
from pathlib import Path


def default_binary() -> str:
    """$PROTOCELL_BIN, else `protocell` on PATH, else target/release/protocell of the checkout the
    current directory is in (after `cargo build --release` or `cargo run --release`), else of the
    checkout this package was installed from (`pip install -e`)."""
    found = os.environ.get("PROTOCELL_BIN") or shutil.which("protocell")
    if found:
        return found
    here = Path.cwd().resolve()
    for root in [here, *here.parents, *Path(__file__).resolve().parents]:
        candidate = root / "target" / "release" / "protocell"
        if candidate.is_file():
            return str(candidate)
    return "target/release/protocell"


def add_out(p: argparse.ArgumentParser, default: str) -> None:
    """`--out DIR`; `default` names the directory as the help shows it ("DIR/figures" is relative
    to the input directory, and is resolved by the command)."""
    p.add_argument("--out", type=Path, default=None if "DIR" in default else Path(default), metavar="DIR",
                   help=f"directory the command writes into [default: {default}]")


def add_bootstrap(p: argparse.ArgumentParser, resamples: int = 1000) -> None:
    """The options of `protocell stats`, with its defaults."""
    p.add_argument("--from-generation", type=int, default=1, metavar="G",
                   help="leave cells of lower generations out of the run-wide figures [default: 1]")
    p.add_argument("--resamples", type=int, default=resamples, metavar="B",
                   help=f"bootstrap resamples of the founder trees [default: {resamples}]")
    p.add_argument("--seed", type=int, default=1, help="seed of the bootstrap [default: 1]")


def add_binary(p: argparse.ArgumentParser) -> None:
    p.add_argument("--binary", default=default_binary(), metavar="FILE",
                   help="the protocell program [default: $PROTOCELL_BIN, protocell on PATH, or target/release/protocell]")


def add_population(p: argparse.ArgumentParser, founders: int, generations: int, t_end: float, threads: int = 2) -> None:
    """The options of a study that runs `protocell run` on scenarios it writes."""
    add_binary(p)
    p.add_argument("--scenario-seed", type=int, default=7, metavar="N", help="the runs' seed [default: 7]")
    p.add_argument("--founders", type=int, default=founders, help=f"founders per run [default: {founders}]")
    p.add_argument("--generations", type=int, default=generations,
                   help=f"generations followed [default: {generations}]")
    p.add_argument("--t-end", type=float, default=t_end, metavar="S", help=f"model time per run, s [default: {t_end:g}]")
    p.add_argument("--threads", type=int, default=threads, help=f"worker threads per run [default: {threads}]")
