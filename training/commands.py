"""Subcommands ``swarm-decision train`` and ``swarm-decision train-compare``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

BASELINES = ("honey_bee", "stigmergy", "division_of_labor", "random")


def register(subparsers: Any) -> None:
    """Add ``train`` and ``train-compare`` to the ``swarm-decision`` parser."""
    from swarm_decision_env.training import train

    p = subparsers.add_parser("train", help="train a shared PPO policy (see docs/training.md)")
    train.add_arguments(p)
    p.set_defaults(func=train.run)

    c = subparsers.add_parser(
        "train-compare", help="compare a learned model with the baselines on the same seeds"
    )
    c.add_argument("--model", action="append", default=[], help="model file (repeatable)")
    c.add_argument(
        "--policies", default=",".join(BASELINES), help="registry names, comma-separated"
    )
    c.add_argument("--seeds", type=int, default=10, help="evaluation seeds 0..S-1")
    c.add_argument("--n-robots", type=int, default=24)
    c.add_argument(
        "--max-cycles", type=int, default=None, help="episode limit in ticks (env default)"
    )
    c.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="env keyword (JSON value)"
    )
    c.add_argument("--workers", type=int, default=1)
    c.add_argument("--log", type=Path, default=None, help="JSON lines, one per episode")
    c.set_defaults(func=_compare)


def _compare(args: argparse.Namespace) -> int:
    from swarm_decision_env.training.compare import evaluate, table

    env: dict[str, Any] = {"n_robots": args.n_robots}
    if args.max_cycles is not None:
        env["max_cycles"] = args.max_cycles
    for item in args.set:
        key, _, raw = item.partition("=")
        try:
            env[key] = json.loads(raw)
        except json.JSONDecodeError:
            env[key] = raw
    policies: dict[str, dict[str, Any]] = {}
    for name in filter(None, args.policies.split(",")):
        policies[name] = {"name": name}
    for model in args.model:
        policies[f"learned ({model})"] = {"name": "learned", "params": {"path": model}}
    rows = evaluate(policies, range(args.seeds), env, workers=args.workers, log=args.log)
    print(table(rows))
    return 0
