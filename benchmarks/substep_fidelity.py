"""Physics substeps versus the study's metrics: how few substeps keep the results?

ARGoS runs Chipmunk with 10 substeps per 0.1 s tick; fewer substeps are much
cheaper. For each strategy, swarm size and substep count this script runs the
same seeds and prints, per metric (convergence time, collision-avoidance time
per robot, conflicts per robot), the median and the inter-quartile range over
seeds, the ticks per second, and whether the median lies inside the 10-substep
runs' seed-to-seed spread (their inter-quartile range widened to the
min-max range when fewer than 4 seeds are run). Non-converged runs count at
the episode limit for convergence time and are listed.

Usage: ``python benchmarks/substep_fidelity.py [--seeds 5] [--sizes 20 150]
[--substeps 1 2 10] [--max-cycles 12000] [--workers 2] [--save rows.json]
[--load earlier.json ...]`` (``--load`` adds rows of earlier runs, e.g. the
10-substep reference, so that new substep counts need not rerun it).
"""

from __future__ import annotations

import argparse
import itertools
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from swarm_decision_env.baselines import run_episode
from swarm_decision_env.core.constants import STRATEGIES

METRICS = ("convergence_time_s", "collision_time_per_robot_s", "conflicts_per_robot")


def _job(args: tuple[str, int, int, int, int]) -> dict[str, float | int | str | bool]:
    strategy, n, substeps, seed, max_cycles = args
    if strategy == "division_of_labor":
        n = max(3, 3 * round(n / 3))
    r = run_episode(
        strategy, seed=seed, n_robots=n, comm_range=0.8, physics_substeps=substeps,
        max_cycles=max_cycles,
    )  # fmt: skip
    time = r.convergence_time_s if r.converged else max_cycles / 10.0
    return {
        "strategy": strategy, "n": n, "substeps": substeps, "seed": seed,
        "converged": r.converged, "convergence_time_s": time,
        "collision_time_per_robot_s": r.collision_time_per_robot_s,
        "conflicts_per_robot": r.conflicts_per_robot, "ticks_per_s": r.ticks / r.wall_time_s,
    }  # fmt: skip


def main() -> None:
    """Run the comparison and print one table per strategy and size."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--sizes", type=int, nargs="+", default=[20, 150])
    parser.add_argument("--substeps", type=int, nargs="+", default=[1, 2, 10])
    parser.add_argument("--max-cycles", type=int, default=12_000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--save", help="write every episode's row to this JSON file")
    parser.add_argument(
        "--load", nargs="*", default=[], help="rows of earlier runs to add (JSON from --save)"
    )
    args = parser.parse_args()
    jobs = [
        (s, n, k, seed, args.max_cycles)
        for s, n, k, seed in itertools.product(
            STRATEGIES, args.sizes, args.substeps, range(args.seeds)
        )
    ]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(_job, jobs))
    if args.save:
        Path(args.save).write_text(json.dumps(rows))
    for path in args.load:
        rows += json.loads(Path(path).read_text())
    substeps = sorted({int(r["substeps"]) for r in rows})
    reference = max(substeps)
    for strategy, n in itertools.product(STRATEGIES, sorted({r["n"] for r in rows})):
        group = [r for r in rows if r["strategy"] == strategy and r["n"] == n]
        if not group:
            continue
        print(
            f"\n{strategy}, N = {n}, R = 0.8 m, {args.seeds} seeds, limit {args.max_cycles} ticks"
        )
        print(f"{'substeps':>8} {'metric':>28} {'median':>9} {'IQR':>19} "
              f"{'in 10-substep spread':>21}"
              f" {'ticks/s':>8} {'not converged':>13}")  # fmt: skip
        ref = [r for r in group if r["substeps"] == reference]
        for k in substeps:
            sel = [r for r in group if r["substeps"] == k]
            rate = float(np.median([r["ticks_per_s"] for r in sel]))
            failed = sum(not r["converged"] for r in sel)
            for m in METRICS:
                values = np.array([r[m] for r in sel], float)
                ref_values = np.array([r[m] for r in ref], float)
                lo, hi = np.percentile(ref_values, [25, 75]) if len(ref) >= 4 else (
                    ref_values.min(), ref_values.max())  # fmt: skip
                med = float(np.median(values))
                q1, q3 = np.percentile(values, [25, 75])
                inside = "yes" if lo <= med <= hi else "no"
                print(f"{k:>8} {m:>28} {med:>9.2f} {f'[{q1:.2f}, {q3:.2f}]':>19} {inside:>21}"
                      f" {rate:>8.0f} {failed:>13}")  # fmt: skip


if __name__ == "__main__":
    main()
