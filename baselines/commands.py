"""The ``run`` and ``compare`` subcommands of ``swarm-decision``.

- ``swarm-decision run --strategy honey_bee -n 20 -r 0.8 --seed 0
  [--max-cycles T] [--video out.gif|out.mp4]`` runs one episode and prints
  its metrics; with ``--video`` it also records the episode from the env's
  ``rgb_array`` render (GIF needs only imageio; MP4 needs imageio-ffmpeg).
- ``swarm-decision compare [--seeds 3] [-n 20] [-r 0.8] [--workers 2]``
  evaluates the three strategies on one setting (Division of Labor on the
  study's matching swarm size, 24 for N = 20) over a few seeds on a process
  pool and prints a comparison table.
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

STRATEGIES = ("honey_bee", "stigmergy", "division_of_labor")
# The study's swarm sizes: Division of Labor uses multiples of 3 of about the same density.
HB_SIZES = (2, 4, 6, 10, 20, 40, 60, 80, 100, 120, 150)
DOL_SIZES = (3, 6, 9, 12, 24, 36, 60, 81, 99, 120, 150)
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
    parser.add_argument("--rho-a", type=float, default=0.9, help="fill ratio of zone A (0.9)")
    parser.add_argument("--rho-b", type=float, default=0.1, help="fill ratio of zone B (0.1)")
    parser.add_argument(
        "--max-cycles", type=int, default=60_000, help="episode limit in ticks (60000 = 6000 s)"
    )
    parser.add_argument(
        "--physics-substeps", type=int, default=None, help="physics substeps (env default)"
    )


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
    run = subparsers.add_parser("run", help="run one episode of a strategy and print its metrics")
    run.add_argument("--strategy", "-s", default="honey_bee", choices=choices)
    run.add_argument("-n", "--n-robots", type=int, default=20, help="swarm size (20)")
    run.add_argument("-r", "--comm-range", type=float, default=0.8, help="radio range, m (0.8)")
    run.add_argument("--seed", type=int, default=0)
    _env_args(run)
    run.add_argument("--video", default=None, help="record the episode to this .gif or .mp4")
    run.add_argument(
        "--frame-every", type=int, default=10, help="ticks per video frame (10 = 1 frame/s)"
    )
    run.add_argument("--fps", type=float, default=10.0, help="video frames per second (10)")
    run.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    run.set_defaults(func=run_command)

    compare = subparsers.add_parser(
        "compare", help="evaluate the three strategies on one setting and print a table"
    )
    compare.add_argument("--seeds", type=int, default=3, help="seeds 0..SEEDS-1 (3)")
    compare.add_argument("-n", "--n-robots", type=int, default=20, help="swarm size (20)")
    compare.add_argument(
        "--dol-n", type=int, default=None, help="Division of Labor swarm size (24 for N = 20)"
    )
    compare.add_argument("-r", "--comm-range", type=float, default=0.8, help="radio range (0.8)")
    compare.add_argument("--workers", type=int, default=2, help="worker processes (2)")
    compare.add_argument("--strategies", nargs="+", default=list(STRATEGIES), choices=choices)
    compare.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    _env_args(compare)
    compare.set_defaults(func=compare_command)


def _check_video_path(path: str) -> str | None:
    """Return an error message if ``path`` cannot be written, else None."""
    suffix = Path(path).suffix.lower()
    if suffix not in VIDEO_SUFFIXES:
        return f"--video {path!r}: the file must end in one of {list(VIDEO_SUFFIXES)}"
    if importlib.util.find_spec("imageio") is None:
        return "--video needs imageio: pip install 'swarm-decision-env[render]'"
    if suffix == ".mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        return (
            f"--video {path!r}: writing .mp4 needs the imageio-ffmpeg package, which is not "
            "installed (pip install imageio-ffmpeg); a .gif path works without it"
        )
    return None


def run_command(args: argparse.Namespace) -> int:
    """Run one episode; print its metrics (and record a video if asked)."""
    from swarm_decision_env.baselines.evaluate import run_episode
    from swarm_decision_env.env import SwarmDecisionEnv

    error = None
    if args.seed < 0:
        error = f"--seed={args.seed} is out of range: allowed >= 0"
    elif args.video is not None:
        error = _check_video_path(args.video)
        if error is None and args.frame_every < 1:
            error = f"--frame-every={args.frame_every} is out of range: allowed >= 1"
        if error is None and not args.fps > 0:
            error = f"--fps={args.fps} is out of range: allowed > 0"
    if error is not None:
        print(f"error: {error}", file=sys.stderr)
        return 2
    kwargs = _env_kwargs(args, args.n_robots)
    try:
        env = SwarmDecisionEnv(
            **kwargs, render_mode="rgb_array" if args.video is not None else None
        )
    except (TypeError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    frames: list[Any] = []  # rgb frames (H, W, 3) uint8
    ticks = [0]

    def record(step: Any) -> None:
        # Frame 0 is the start; then every frame_every ticks, and the last tick.
        if ticks[0] % args.frame_every == 0 or step.episode is not None:
            frame = env.render()
            if frame is not None:
                frames.append(frame)
        ticks[0] += 1

    result = run_episode(
        args.strategy, seed=args.seed, env=env, on_step=record if args.video else None
    )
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
    if args.video is not None:
        import imageio.v2 as imageio

        imageio.mimsave(args.video, frames, **_video_options(args.video, args.fps))
        print(f"video: {args.video} ({len(frames)} frames)")
    return 0


def _video_options(path: str, fps: float) -> dict[str, Any]:
    if Path(path).suffix.lower() == ".gif":
        return {"duration": 1000.0 / fps, "loop": 0}
    return {"fps": fps}


def _median(values: list[float]) -> float:
    return float(np.median(values)) if values else math.nan


def compare_command(args: argparse.Namespace) -> int:
    """Evaluate the strategies over the seeds in parallel and print a table."""
    if args.seeds < 1:
        print(f"error: --seeds={args.seeds} is out of range: allowed >= 1", file=sys.stderr)
        return 2
    dol_n = args.dol_n if args.dol_n is not None else division_of_labor_size(args.n_robots)
    specs = [
        EpisodeSpec(
            s, seed, _env_kwargs(args, dol_n if s == "division_of_labor" else args.n_robots)
        )
        for s in args.strategies
        for seed in range(args.seeds)
    ]
    try:
        from swarm_decision_env.config import EnvConfig

        for spec in specs:
            EnvConfig.from_kwargs(**spec.env_kwargs)
        results = list(run_many(specs, args.workers, not args.no_progress, "episodes"))
    except (TypeError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(
        f"R = {args.comm_range} m, rho_A = {args.rho_a}, rho_B = {args.rho_b}, "
        f"seeds 0-{args.seeds - 1}, limit {args.max_cycles / 10:.0f} s"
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
        correct = sum(r.correct for r in res)
        med = f"{_median(times):14.1f}" if times else f"{'none':>14s}"
        print(
            f"{s:18s} {n:4d} {f'{conv}/{len(res)}':>9s} {f'{correct}/{len(res)}':>7s} {med} "
            f"{_median([r.collision_time_per_robot_s for r in res]):17.2f} "
            f"{_median([r.conflicts_per_robot for r in res]):15.2f} "
            f"{sum(r.wall_time_s for r in res):7.1f}"
        )
    return 0
