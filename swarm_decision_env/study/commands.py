"""The ``sweep``, ``plot`` and ``report`` subcommands of ``swarm-decision``.

Examples::

    swarm-decision sweep --preset paper --out results/
    swarm-decision sweep --spec my.toml --out results/ --maps --workers 8
    swarm-decision sweep --preset paper --out results/ --backend ray --address auto
    swarm-decision plot results/
    swarm-decision report results/

The same commands run as ``python -m swarm_decision_env.study ...``.
Registering them imports nothing of the ``study`` extra (pandas, pyarrow,
matplotlib): each command imports what it needs when it runs.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from swarm_decision_env.cli.app import add_command
from swarm_decision_env.cli.values import parse_sets
from swarm_decision_env.study.presets import PRESETS


def _warm_up(spec: Any) -> None:
    """Compile or load the kernels once in the driver, untimed, saying so on a first run.

    The workers then load them from the cache instead of each compiling them.
    A setting that cannot run is left to the sweep, which reports it.
    """
    from swarm_decision_env.baselines.warmup import warm_up

    settings = spec.settings()  # one per grid point: the seeds compile nothing new
    try:
        warm_up(settings)
    except Exception:  # noqa: BLE001 - the sweep validates and reports
        return


def _sweep(args: argparse.Namespace) -> int:
    from swarm_decision_env.study.presets import preset
    from swarm_decision_env.study.results import ResultsError
    from swarm_decision_env.study.runner import run_sweep
    from swarm_decision_env.study.spec import SpecError, load_spec

    try:
        spec = load_spec(args.spec) if args.spec else preset(args.preset)
        spec = spec.with_env(parse_sets(args.set))
        if args.maps:
            spec = spec.with_maps(True)
        spec.validate()  # before the warm-up lists its settings: a bad spec fails at once
        _warm_up(spec)
        summary = run_sweep(
            spec,
            args.out,
            backend=args.backend,
            workers=args.workers,
            address=args.address,
            retry_errors=args.retry_errors,
            progress=not args.no_progress,
        )
    except (SpecError, ResultsError, ValueError) as exc:
        print(f"swarm-decision sweep: error: {exc}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, BrokenProcessPool) as exc:
        why = "interrupted" if isinstance(exc, KeyboardInterrupt) else f"a worker died ({exc})"
        print(
            f"swarm-decision sweep: {why}; every finished episode is saved in {args.out}, "
            "run the same command again to resume",
            file=sys.stderr,
        )
        return 130 if isinstance(exc, KeyboardInterrupt) else 1
    rate = summary.ran / summary.wall_time_s * 3600 if summary.wall_time_s > 0 else 0.0
    print(
        f"sweep {spec.name}: {summary.total} episodes, {summary.skipped} already done, "
        f"{summary.ran} run ({summary.errors} raised) in {summary.wall_time_s:.1f} s "
        f"({rate:.0f} episodes/h) -> {args.out}"
    )
    return 1 if summary.errors else 0


def _plot(args: argparse.Namespace) -> int:
    from swarm_decision_env.study.figures import plot
    from swarm_decision_env.study.results import ResultsError

    try:
        paths = plot(args.results, formats=tuple(args.formats), workers=args.workers)
    except ResultsError as exc:
        print(f"swarm-decision plot: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {len(paths)} files to {args.results}/figures")
    return 0


def _report(args: argparse.Namespace) -> int:
    from swarm_decision_env.study.report import write_report
    from swarm_decision_env.study.results import ResultsError

    try:
        path = write_report(args.results)
    except ResultsError as exc:
        print(f"swarm-decision report: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {path}")
    return 0


def register(subparsers: Any) -> None:
    """Add ``sweep``, ``plot`` and ``report`` to the ``swarm-decision`` parser."""
    p = add_command(
        subparsers, "sweep", help="run a sweep of episodes into a Parquet results folder",
        description="Run policy x env keywords x seeds; resumes, skipping rows already there.",
    )
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--preset", choices=PRESETS, help="a built-in sweep")
    src.add_argument("--spec", help="a sweep file (TOML), see docs/study.md")
    p.add_argument("--out", required=True, help="results folder (created if missing)")
    p.add_argument("--backend", choices=("process", "ray"), default="process",
                   help="local process pool (default) or Ray")
    p.add_argument("--address", default=None,
                   help="Ray cluster address (e.g. auto, ray://host:10001); default: a local one")
    p.add_argument("--workers", type=int, default=None,
                   help="parallel episodes (default: the number of cores)")
    p.add_argument("--maps", action="store_true",
                   help="record the congestion maps (stagnation, movement change)")
    p.add_argument("--retry-errors", action="store_true",
                   help="re-run episodes whose rows recorded an error")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="set an env keyword for every policy (repeatable; TOML values, a "
                        "list is a grid axis), e.g. --set physics=fast")  # fmt: skip
    p.set_defaults(func=_sweep)

    p = add_command(subparsers, "plot", help="draw the study's figures from a results folder")
    p.add_argument("results", help="results folder written by `sweep`")
    p.add_argument("--workers", type=int, default=2, help="processes drawing the map figures")
    p.add_argument("--formats", nargs="+", default=["png", "pdf"], choices=("png", "pdf", "svg"),
                   help="file formats to write")  # fmt: skip
    p.set_defaults(func=_plot)

    p = add_command(
        subparsers, "report", help="write a Markdown report checking the findings"
    )
    p.add_argument("results", help="results folder written by `sweep`")
    p.set_defaults(func=_report)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``sweep``, ``plot`` or ``report`` on their own; return the exit status."""
    parser = argparse.ArgumentParser(prog="python -m swarm_decision_env.study")
    register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
