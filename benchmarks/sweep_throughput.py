"""Sweep throughput: run the ``quick`` preset and estimate the ``paper`` preset's wall time.

Usage::

    nice -n 10 python benchmarks/sweep_throughput.py [--workers 2] [--out DIR] [--maps]
    python benchmarks/sweep_throughput.py --estimate-from RESULTS [--workers 2]

The second form runs nothing: it fits the cost model on an existing results
folder (e.g. a sweep over the paper's N lists with a shorter limit) and
prints the paper estimate.

Runs the quick preset on a local process pool (2 workers by default) into a
fresh folder (or ``--out``, resuming), then prints episodes per hour and
robot-ticks per second, measured over the episodes run now.

The paper estimate: each quick episode's wall time is fitted as
``a + ticks * (b + c * N)`` (least squares), and each of the paper preset's
2,970 episodes is predicted from the quick configuration of the same policy
with the nearest N and R: its median ticks if every quick seed converged,
the paper's full limit (60,000 ticks) if any did not. The sum, divided by the
number of workers, is the estimate. It is rough (the quick limit censors the
slow runs, N = 150 is extrapolated from N = 120) and says so.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from swarm_decision_env.study import ResultsDir, preset, run_sweep


def fit_cost(df: pd.DataFrame) -> np.ndarray:
    """Least-squares fit of wall time = a + ticks * (b + c * N) over episodes."""
    x = np.column_stack([np.ones(len(df)), df["ticks"], df["ticks"] * df["n_robots"]])
    coef, *_ = np.linalg.lstsq(x, df["wall_time_s"].to_numpy(), rcond=None)
    return np.asarray(coef)


def estimate_paper(quick: pd.DataFrame, workers: int) -> tuple[float, float]:
    """Return (estimated paper wall hours on ``workers``, predicted robot-ticks)."""
    coef = fit_cost(quick)
    paper = preset("paper")
    limit = int(paper.env["max_cycles"])
    total_s = 0.0
    robot_ticks = 0.0
    for task in paper.tasks():
        q = quick[quick["label"] == task.label]
        n, r = int(task.env["n_robots"]), float(task.env["comm_range"])
        qn = q.loc[(q["n_robots"] - n).abs().idxmin(), "n_robots"]
        qr = q.loc[(q["comm_range"] - r).abs().idxmin(), "comm_range"]
        cfg = q[(q["n_robots"] == qn) & (q["comm_range"] == qr)]
        ticks = float(cfg["ticks"].median()) if cfg["converged"].all() else float(limit)
        total_s += coef[0] + ticks * (coef[1] + coef[2] * n)
        robot_ticks += ticks * n
    return total_s / workers / 3600.0, robot_ticks


def main() -> None:
    """Run the benchmark and print its figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None, help="results folder (default: a temporary one)")
    ap.add_argument("--maps", action="store_true", help="record congestion maps too")
    ap.add_argument("--estimate-from", default=None,
                    help="fit the estimate on this results folder instead of running quick")
    args = ap.parse_args()
    if args.estimate_from:
        df = ResultsDir(args.estimate_from).read()
        df = df[df["error"].isna()]
        hours, rticks = estimate_paper(df, args.workers)
        print(f"paper preset estimate from {len(df)} episodes of {args.estimate_from}: "
              f"{hours:.1f} h on {args.workers} workers ({rticks:.3g} robot-ticks)")
        return
    spec = preset("quick").with_maps(args.maps)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out) if args.out else Path(tmp) / "quick"
        s = run_sweep(spec, out, workers=args.workers)
        df = ResultsDir(out).read()
        df = df[df["error"].isna()]
    print(f"quick preset: {s.total} episodes, {s.ran} run now, {s.errors} raised, "
          f"maps {'on' if args.maps else 'off'}, {args.workers} workers")
    if s.ran:
        print(f"  wall time          {s.wall_time_s:10.1f} s")
        print(f"  episodes per hour  {s.ran / s.wall_time_s * 3600:10.0f}")
        print(f"  robot-ticks per s  {s.robot_ticks / s.wall_time_s:10.0f} "
              f"(all {args.workers} workers together)")
    print(f"  episode wall time  median {df['wall_time_s'].median():.2f} s, "
          f"max {df['wall_time_s'].max():.2f} s (one worker each)")
    hours, rticks = estimate_paper(df, args.workers)
    print(f"paper preset estimate: {hours:.1f} h on {args.workers} workers "
          f"({rticks:.3g} robot-ticks; quick runs that hit the limit are assumed to run the "
          "paper's full 60,000 ticks)")


if __name__ == "__main__":
    main()
