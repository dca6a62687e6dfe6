"""The ``swarm-decision`` command: one subcommand per job.

Each subcommand lives in its own module that exposes ``register(subparsers)``;
add a module to ``COMMAND_MODULES`` to add a subcommand.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

COMMAND_MODULES = [
    "swarm_decision_env.baselines.commands",
    "swarm_decision_env.training.commands",
    "swarm_decision_env.study.commands",
]


def build_parser() -> argparse.ArgumentParser:
    """Build the parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="swarm-decision",
        description="Collective decision making under congestion: run, sweep, plot, report, train.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
