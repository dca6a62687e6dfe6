"""The ``swarm-decision`` command: one subcommand per job.

Each subcommand lives in its own module that exposes ``register(subparsers)``;
add a module to ``COMMAND_MODULES`` to add a subcommand. Building the parser
imports only the core package: each command imports what its extra brings
(pandas, matplotlib, stable-baselines3, Ray, imageio) when it runs, and a
missing one is reported with the extra that installs it.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pickle
import sys
from collections.abc import Sequence
from typing import Any

COMMAND_MODULES = [
    "swarm_decision_env.baselines.commands",
    "swarm_decision_env.training.commands",
    "swarm_decision_env.study.commands",
]
# Top-level module -> the extra of swarm-decision-env that installs it.
MODULE_EXTRAS = {
    "pandas": "study",
    "pyarrow": "study",
    "matplotlib": "study",
    "stable_baselines3": "train",
    "torch": "train",
    "tensorboard": "train",
    "ray": "distributed",
    "imageio": "render",
    "imageio_ffmpeg": "render",
    "pygame": "render",
}


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows each flag's default, except where there is none to show (None, a switch, [])."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        default = action.default
        if default in (None, False, argparse.SUPPRESS) or default == [] or "%(default)" in text:
            return text
        if not action.option_strings and action.nargs is None:
            return text  # a positional without a default
        return text + " (default: %(default)s)"


def add_command(subparsers: Any, name: str, **kwargs: Any) -> argparse.ArgumentParser:
    """Add a subcommand whose help shows every flag's default."""
    kwargs.setdefault("formatter_class", HelpFormatter)
    if "help" in kwargs:
        kwargs.setdefault("description", kwargs["help"])
    parser: argparse.ArgumentParser = subparsers.add_parser(name, **kwargs)
    return parser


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


def missing_extra(err: ModuleNotFoundError) -> str | None:
    """Return the extra that installs the module ``err`` names, or None."""
    root = (err.name or "").split(".")[0]
    return MODULE_EXTRAS.get(root)


def _from_kernel_cache(err: BaseException) -> bool:
    """Whether ``err`` was raised while numba loaded a kernel from its on-disk cache."""
    tb = err.__traceback__
    while tb is not None:
        if tb.tb_frame.f_globals.get("__name__") == "numba.core.caching":
            return True
        tb = tb.tb_next
    return False


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (pickle.UnpicklingError, EOFError, ValueError, TypeError) as err:
        if not _from_kernel_cache(err):
            raise
        folder = os.environ.get("NUMBA_CACHE_DIR") or "numba's __pycache__ folders"
        print(
            f"swarm-decision {args.command}: error: the compiled-kernel cache looks damaged "
            f"({type(err).__name__}: {err}); remove {folder} and run again (the kernels "
            "compile anew, about 30 s)",
            file=sys.stderr,
        )
        return 2
    except ModuleNotFoundError as err:
        extra = missing_extra(err)
        if extra is None:
            raise
        print(
            f"swarm-decision {args.command}: needs {err.name}, which is not installed: "
            f"pip install 'swarm-decision-env[{extra}]'",
            file=sys.stderr,
        )
        return 2


if __name__ == "__main__":
    sys.exit(main())
