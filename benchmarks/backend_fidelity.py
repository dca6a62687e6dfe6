"""The two physics backends versus the study's metrics: does ``physics="fast"`` keep the results?

For each strategy (Honey Bee, Stigmergy, Division of Labor) at N = 20 and
N = 150, R = 0.8 m, the same seeds run on ``physics="pymunk"`` and
``physics="fast"``. Per metric (convergence time, avoidance time per robot,
conflicts per robot) the script prints the median and inter-quartile range
over seeds on each backend, and whether each backend's median lies inside the
other backend's inter-quartile range. A run that does not converge counts at
the episode limit for convergence time; the number of such runs is listed.

The two backends simulate the same model but solve a jam's contacts in another
order, so one seed's trajectories part after the first multi-contact jam (see
``swarm_decision_env/world/physics/fast.py``): the comparison is statistical, over
seeds, as for ``benchmarks/substep_fidelity.py``.

Usage: ``python benchmarks/backend_fidelity.py [--seeds 10] [--first-seed 0]
[--sizes 20 150] [--strategies ...] [--max-cycles 12000] [--workers 2]
[--save rows.json] [--load rows.json ...]`` (``--load`` prints the table of saved rows and adds
them to any new ones; ``--seeds 0`` runs nothing).
"""

from __future__ import annotations

import argparse
import itertools
import json
from pathlib import Path
from typing import Any

import numpy as np

from swarm_decision_env.baselines.parallel import EpisodeSpec, run_many
from swarm_decision_env.core.constants import STRATEGIES

BACKENDS = ("pymunk", "fast")
METRICS = {
    "convergence_time_s": "convergence time (s)",
    "collision_time_per_robot_s": "avoidance time / robot (s)",
    "conflicts_per_robot": "conflicts / robot",
}


def run_rows(
    strategies: list[str], sizes: list[int], seeds: range, max_cycles: int | None, workers: int
) -> list[dict[str, Any]]:
    """Run every (strategy, N, backend, seed) episode; return one row each."""
    specs = []
    for n, strategy, backend, seed in itertools.product(
        sorted(sizes, reverse=True), strategies, BACKENDS, seeds
    ):  # the long episodes first: better packing on the pool
        env: dict[str, Any] = {"n_robots": n, "comm_range": 0.8, "physics": backend}
        if max_cycles is not None:
            env["max_cycles"] = max_cycles
        specs.append(EpisodeSpec(strategy, seed, env))
    rows = []
    for spec, r in run_many(specs, workers=workers, desc="backend fidelity"):
        limit = r.env_kwargs["max_cycles"] / 10.0
        rows.append({
            "strategy": spec.policy, "n": spec.env_kwargs["n_robots"],
            "backend": spec.env_kwargs["physics"], "seed": spec.seed,
            "converged": r.converged, "max_cycles": r.env_kwargs["max_cycles"],
            "convergence_time_s": r.convergence_time_s if r.converged else limit,
            "collision_time_per_robot_s": r.collision_time_per_robot_s,
            "conflicts_per_robot": r.conflicts_per_robot,
            "ticks_per_s": r.ticks / r.wall_time_s,
        })  # fmt: skip
    return rows


def summary(values: np.ndarray) -> tuple[float, float, float]:
    """Median and inter-quartile range (q1, q3) of one metric over seeds."""
    q1, med, q3 = np.percentile(values, [25, 50, 75])
    return float(med), float(q1), float(q3)


def table(rows: list[dict[str, Any]]) -> str:
    """The Markdown fidelity table of these rows."""
    lines = [
        "| strategy | N | metric | pymunk median [IQR] | fast median [IQR] "
        "| fast median in pymunk IQR | pymunk median in fast IQR |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    verdicts = []
    for strategy, n in itertools.product(STRATEGIES, sorted({int(r["n"]) for r in rows})):
        group = {b: [r for r in rows if r["strategy"] == strategy and r["n"] == n
                     and r["backend"] == b] for b in BACKENDS}  # fmt: skip
        if not all(group.values()):
            continue
        for metric, label in METRICS.items():
            stats = {b: summary(np.array([r[metric] for r in group[b]], float)) for b in BACKENDS}
            (pm, p1, p3), (fm, f1, f3) = stats["pymunk"], stats["fast"]
            fast_in = p1 <= fm <= p3
            pymunk_in = f1 <= pm <= f3
            verdicts += [fast_in, pymunk_in]
            lines.append(
                f"| {strategy} | {n} | {label} | {pm:.2f} [{p1:.2f}, {p3:.2f}] "
                f"| {fm:.2f} [{f1:.2f}, {f3:.2f}] | {'yes' if fast_in else 'no'} "
                f"| {'yes' if pymunk_in else 'no'} |"
            )
    counts = []
    for strategy, n in itertools.product(STRATEGIES, sorted({int(r["n"]) for r in rows})):
        for b in BACKENDS:
            sel = [r for r in rows if r["strategy"] == strategy and r["n"] == n
                   and r["backend"] == b]  # fmt: skip
            if sel:
                failed = sum(not r["converged"] for r in sel)
                rate = float(np.median([r["ticks_per_s"] for r in sel]))
                counts.append(
                    f"{strategy} N={n} {b}: {len(sel)} seeds, {failed} not converged, "
                    f"median {rate:.0f} ticks/s"
                )
    inside = sum(verdicts)
    return "\n".join(
        [*lines, "", f"{inside} of {len(verdicts)} medians inside the other backend's IQR", "",
         *counts]
    )  # fmt: skip


def main() -> None:
    """Run (or load) the episodes and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0, help="the first seed (default 0)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[20, 150])
    parser.add_argument("--strategies", nargs="+", default=list(STRATEGIES), choices=STRATEGIES)
    parser.add_argument(
        "--max-cycles", type=int, default=None, help="episode limit in ticks (env default 60000)"
    )
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--save", help="write every episode's row to this JSON file")
    parser.add_argument("--load", nargs="*", default=[], help="rows of earlier runs (--save)")
    args = parser.parse_args()
    rows: list[dict[str, Any]] = []
    if args.seeds > 0:
        seeds = range(args.first_seed, args.first_seed + args.seeds)
        rows = run_rows(args.strategies, args.sizes, seeds, args.max_cycles, args.workers)
        if args.save:
            Path(args.save).write_text(json.dumps(rows))
    for path in args.load:
        rows += json.loads(Path(path).read_text())
    limits = sorted({int(r["max_cycles"]) for r in rows})
    print(f"R = 0.8 m, episode limit {limits} ticks (a run that does not converge counts there)")
    print(table(rows))


if __name__ == "__main__":
    main()
