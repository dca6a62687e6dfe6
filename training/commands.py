"""Subcommands ``swarm-decision train`` and ``swarm-decision train-compare``.

Both need the ``train`` extra only when they run; ``--set`` takes TOML values
(:mod:`swarm_decision_env.cli.values`), as everywhere.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from swarm_decision_env.cli.app import add_command
from swarm_decision_env.cli.values import parse_sets
from swarm_decision_env.core.constants import STRATEGIES

BASELINES = (*STRATEGIES, "random")


def register(subparsers: Any) -> None:
    """Add ``train`` and ``train-compare`` to the ``swarm-decision`` parser."""
    from swarm_decision_env.training import train

    p = add_command(
        subparsers, "train", help="train a shared PPO policy (the train extra; docs/training.md)"
    )
    train.add_arguments(p)
    p.set_defaults(func=train.run)

    c = add_command(
        subparsers, "train-compare",
        help="compare learned models with the baselines on the same seeds (the train extra)",
    )  # fmt: skip
    c.add_argument("--model", action="append", default=[],
                   help="a model file (model.zip), repeatable")  # fmt: skip
    c.add_argument(
        "--policies", default=",".join(BASELINES), help="registry names, comma-separated"
    )
    c.add_argument("--seeds", type=int, default=10, help="evaluation seeds 0 .. SEEDS-1")
    c.add_argument("--n-robots", type=int, default=24, help="swarm size N")
    c.add_argument(
        "--max-cycles", type=int, default=None,
        help="episode limit in ticks (default: the env's, 60000 = 6000 s)",
    )  # fmt: skip
    c.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE",
        help="any env keyword, TOML value, repeatable: --set physics_substeps=2",
    )  # fmt: skip
    c.add_argument("--workers", type=int, default=1, help="worker processes (1: this one)")
    c.add_argument("--log", type=Path, default=None,
                   help="append one JSON line per episode to this file")  # fmt: skip
    c.set_defaults(func=_compare)


def _compare(args: argparse.Namespace) -> int:
    import sys

    from swarm_decision_env.training.compare import evaluate, table

    env: dict[str, Any] = {"n_robots": args.n_robots}
    if args.max_cycles is not None:
        env["max_cycles"] = args.max_cycles
    try:
        env.update(parse_sets(args.set))
    except ValueError as err:
        print(f"swarm-decision train-compare: error: {err}", file=sys.stderr)
        return 2
    policies: dict[str, dict[str, Any]] = {}
    for name in filter(None, args.policies.split(",")):
        policies[name] = {"name": name}
    for model in args.model:
        policies[f"learned ({model})"] = {"name": "learned", "params": {"path": model}}
    rows = evaluate(policies, range(args.seeds), env, workers=args.workers, log=args.log)
    print(table(rows))
    return 0
