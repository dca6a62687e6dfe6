"""The ``run`` and ``compare`` subcommands of ``swarm-decision``.

- ``swarm-decision run --strategy honey_bee -n 20 -r 0.8 --seed 0
  [--max-cycles T] [--video out.gif|out.mp4]`` runs one episode and prints
  its metrics; with ``--video`` it also records the episode from the env's
  ``rgb_array`` render with a title, a clock, the opinion counts and a
  legend (:mod:`swarm_decision_env.env.video`; GIF needs imageio and pygame, the
  ``render`` extra; MP4 also imageio-ffmpeg).
- ``swarm-decision compare [--seeds 3] [-n 20] [-r 0.8] [--workers 2]``
  evaluates the three strategies on one setting (Division of Labor on the
  study's matching swarm size, 24 for N = 20) over a few seeds on a process
  pool and prints a comparison table.

Both take any env keyword as ``--set KEY=VALUE`` (a TOML value, as in every
command). The kernels are compiled or loaded before the timed episodes, so
``wall_time_s`` and the table's ``wall s`` hold no compile time; a first
run says on stderr that it compiles.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from swarm_decision_env.baselines.parallel import EpisodeSpec, run_many
from swarm_decision_env.cli.app import add_command
from swarm_decision_env.cli.values import parse_sets
from swarm_decision_env.core.constants import STRATEGIES, STUDY_SIZES

# The study's swarm sizes: Division of Labor uses multiples of 3 of about the same density.
HB_SIZES = STUDY_SIZES["honey_bee"]
DOL_SIZES = STUDY_SIZES["division_of_labor"]
VIDEO_SUFFIXES = (".gif", ".mp4")
NEEDS_PARAMS = ("learned",)  # registered policies that cannot be built without keywords

_METRICS = (
    "converged",
    "consensus",
    "correct",
    "convergence_time_s",
    "collision_time_per_robot_s",
    "conflicts_per_robot",
    "bytes_per_robot",
    "ticks",
    "wall_time_s",
)


def division_of_labor_size(n: int) -> int:
    """Swarm size of Division of Labor matching a Honey Bee / Stigmergy size ``n``.

    The study's own pairing where ``n`` is one of its sizes (20 -> 24), else
    the next multiple of 3 (one third per role).
    """
    if n in HB_SIZES:
        return DOL_SIZES[HB_SIZES.index(n)]
    return 3 * math.ceil(n / 3)


def _env_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--rho-a", type=float, default=0.9, help="fill ratio of zone A")
    parser.add_argument("--rho-b", type=float, default=0.1, help="fill ratio of zone B")
    parser.add_argument(
        "--max-cycles", type=int, default=60_000, help="episode limit in ticks (10 per second)"
    )
    parser.add_argument(
        "--physics-substeps", type=int, default=None,
        help="physics substeps per tick (default: the env's, 10 as ARGoS)",
    )  # fmt: skip
    parser.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE",
        help="any env keyword, TOML value, repeatable, applied after the flags above: "
        "--set floor=tiles --set packet_loss=0.1",
    )  # fmt: skip


def _env_kwargs(args: argparse.Namespace, n: int) -> dict[str, Any]:
    kwargs: dict[str, Any] = {
        "n_robots": n,
        "comm_range": args.comm_range,
        "rho_a": args.rho_a,
        "rho_b": args.rho_b,
        "max_cycles": args.max_cycles,
    }
    if args.physics_substeps is not None:
        kwargs["physics_substeps"] = args.physics_substeps
    kwargs.update(parse_sets(args.set))
    return kwargs


def _policy_choices() -> list[str]:
    """Registered policies that build without arguments (not ``learned``: it needs a model path).

    A learned model is evaluated with ``swarm-decision train-compare``.
    """
    from swarm_decision_env.baselines.registry import names

    return [name for name in names() if name not in NEEDS_PARAMS]


def register(subparsers: Any) -> None:
    """Add the ``run`` and ``compare`` subcommands."""
    choices = _policy_choices()
    run = add_command(subparsers, "run", help="run one episode of a strategy and print its metrics")
    run.add_argument("--strategy", "-s", default="honey_bee", choices=choices,
                     help="the registered policy to run")  # fmt: skip
    run.add_argument("-n", "--n-robots", type=int, default=20, help="swarm size N")
    run.add_argument("-r", "--comm-range", type=float, default=0.8, help="radio range R in m")
    run.add_argument("--seed", type=int, default=0, help="seed of the env and the policy")
    _env_args(run)
    run.add_argument("--video", default=None, help="record the episode to this .gif or .mp4 file")
    run.add_argument(
        "--frame-every", type=int, default=10,
        help="ticks per video frame (10 = one frame per simulated second)",
    )  # fmt: skip
    run.add_argument("--fps", type=float, default=10.0, help="video frames per second")
    run.add_argument(
        "--video-size", type=int, default=640,
        help="video frame width in pixels, rounded up to a multiple of 16 (the height follows)",
    )  # fmt: skip
    run.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    run.set_defaults(func=run_command)

    compare = add_command(
        subparsers, "compare", help="evaluate the three strategies on one setting and print a table"
    )
    compare.add_argument("--seeds", type=int, default=3, help="run seeds 0 .. SEEDS-1")
    compare.add_argument("-n", "--n-robots", type=int, default=20, help="swarm size N")
    compare.add_argument(
        "--dol-n", type=int, default=None,
        help="Division of Labor swarm size (default: the study's match of N, 24 for N = 20)",
    )  # fmt: skip
    compare.add_argument("-r", "--comm-range", type=float, default=0.8, help="radio range R in m")
    compare.add_argument("--workers", type=int, default=2, help="worker processes")
    compare.add_argument("--strategies", nargs="+", default=list(STRATEGIES), choices=choices,
                         help="the registered policies to compare")  # fmt: skip
    compare.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    _env_args(compare)
    compare.set_defaults(func=compare_command)


def _check_video_path(path: str) -> str | None:
    """Return an error message if ``path`` cannot be written, else None."""
    suffix = Path(path).suffix.lower()
    if suffix not in VIDEO_SUFFIXES:
        return f"--video {path!r}: the file must end in one of {list(VIDEO_SUFFIXES)}"
    for module in ("imageio", "pygame"):
        if importlib.util.find_spec(module) is None:
            return f"--video needs {module}: pip install 'swarm-decision-env[render]'"
    if suffix == ".mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        return (
            f"--video {path!r}: writing .mp4 needs the imageio-ffmpeg package, which is not "
            "installed (pip install imageio-ffmpeg); a .gif path works without it"
        )
    return None


def run_command(args: argparse.Namespace) -> int:
    """Run one episode; print its metrics (and record a video if asked)."""
    from swarm_decision_env.baselines.evaluate import run_episode
    from swarm_decision_env.env.parallel_env import SwarmDecisionEnv

    error = None
    if args.seed < 0:
        error = f"--seed={args.seed} is out of range: allowed >= 0"
    elif args.video is not None:
        error = _check_video_path(args.video)
        if error is None and args.frame_every < 1:
            error = f"--frame-every={args.frame_every} is out of range: allowed >= 1"
        if error is None and not args.fps > 0:
            error = f"--fps={args.fps} is out of range: allowed > 0"
        if error is None and not 200 <= args.video_size <= 4000:
            error = f"--video-size={args.video_size} is out of range: allowed 200 to 4000"
    if error is not None:
        print(f"error: {error}", file=sys.stderr)
        return 2
    try:
        kwargs = _env_kwargs(args, args.n_robots)
        env = SwarmDecisionEnv(
            **kwargs, render_mode="rgb_array" if args.video is not None else None
        )
    except (TypeError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    from swarm_decision_env.baselines.warmup import warm_up

    warm_up([(args.strategy, {}, kwargs)])  # compile or load the kernels, untimed
    recorder = None
    if args.video is not None:
        from swarm_decision_env.core.names import display_name
        from swarm_decision_env.env.video import VideoRecorder

        cfg = env.config
        recorder = VideoRecorder(
            env, args.frame_every, width=args.video_size,
            title=f"{display_name(args.strategy)}, N = {cfg.n_robots}, R = {cfg.comm_range} m, "
            f"seed {args.seed}",
        )  # fmt: skip
    result = run_episode(
        args.strategy, seed=args.seed, env=env,
        on_step=recorder.on_step if recorder is not None else None,
    )  # fmt: skip
    metrics = {key: getattr(result, key) for key in _METRICS}
    if args.json:
        print(json.dumps({"strategy": args.strategy, "seed": args.seed, **metrics}))
    else:
        print(
            f"strategy {args.strategy}, N = {args.n_robots}, "
            f"R = {args.comm_range} m, seed {args.seed}"
        )
        for key, value in metrics.items():
            shown = f"{value:.3f}" if isinstance(value, float) else str(value)
            print(f"  {key:28s} {shown}")
    if recorder is not None:
        recorder.save(args.video, args.fps)
        print(f"video: {args.video} ({len(recorder.frames)} frames)")
    return 0


def _median(values: list[float]) -> float:
    return float(np.median(values)) if values else math.nan


def compare_command(args: argparse.Namespace) -> int:
    """Evaluate the strategies over the seeds in parallel and print a table."""
    if args.seeds < 1:
        print(f"error: --seeds={args.seeds} is out of range: allowed >= 1", file=sys.stderr)
        return 2
    dol_n = args.dol_n if args.dol_n is not None else division_of_labor_size(args.n_robots)
    try:
        from swarm_decision_env.config.env_config import EnvConfig

        specs = [
            EpisodeSpec(
                s, seed, _env_kwargs(args, dol_n if s == "division_of_labor" else args.n_robots)
            )
            for s in args.strategies
            for seed in range(args.seeds)
        ]
        for spec in specs:
            EnvConfig.from_kwargs(**spec.env_kwargs)
        results = list(run_many(specs, args.workers, not args.no_progress, "episodes"))
    except (TypeError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    first = EnvConfig.from_kwargs(**specs[0].env_kwargs)
    print(
        f"R = {first.comm_range} m, rho_A = {first.rho_a}, rho_B = {first.rho_b}, "
        f"seeds 0-{args.seeds - 1}, limit {first.max_cycles / first.ticks_per_second:.0f} s"
    )
    header = (
        f"{'strategy':18s} {'N':>4s} {'converged':>9s} {'correct':>7s} "
        f"{'median conv. s':>14s} {'collision s/robot':>17s} {'conflicts/robot':>15s} "
        f"{'wall s':>7s}"
    )
    print(header)
    print("-" * len(header))
    for s in args.strategies:
        res = [r for spec, r in results if spec.policy == s]
        n = dol_n if s == "division_of_labor" else args.n_robots
        times = [r.convergence_time_s for r in res if r.convergence_time_s is not None]
        conv = sum(r.converged for r in res)
        correct = sum(r.correct is True for r in res)
        med = f"{_median(times):14.1f}" if times else f"{'none':>14s}"
        print(
            f"{s:18s} {n:4d} {f'{conv}/{len(res)}':>9s} {f'{correct}/{len(res)}':>7s} {med} "
            f"{_median([r.collision_time_per_robot_s for r in res]):17.2f} "
            f"{_median([r.conflicts_per_robot for r in res]):15.2f} "
            f"{sum(r.wall_time_s for r in res):7.1f}"
        )
    return 0
