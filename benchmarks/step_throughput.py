"""Env steps per second with random actions, next to the bare pymunk step.

For each swarm size N the script builds the env (for N > 150 the arena grows
so that the nest keeps the density of N = 150 in the study's 4 m arena), draws
20 sets of random actions from the action spaces before timing (opinions held
undecided, so that no random consensus ends the episode mid-timing), and times:

- ``dict``: ``env.step`` through the PettingZoo dict API (actions cycled);
- ``batch``: ``env.step_batch`` with the same actions as arrays (the fast path);
- ``pymunk``: the bare pymunk step of the same bodies and joints
  (``physics_substeps`` calls of ``space.step``), nothing else.

Figures are steps per second on one core, and the ratio of each env column to
the bare pymunk column measured in the same run (machines are noisy: compare
ratios, not absolute numbers across runs).

Usage: ``python benchmarks/step_throughput.py [--ticks 1000] [--sizes 10 50 150]``
"""

from __future__ import annotations

import argparse
import math
import time

from swarm_decision_env import SwarmAction, swarm_decision_v0


def arena_for(n: int) -> float:
    """Arena side that keeps the nest density of 150 robots in 4 m."""
    return 4.0 if n <= 150 else 4.0 * math.sqrt(n / 150.0)


def measure(n: int, ticks: int, substeps: int | None) -> dict[str, float]:
    """Return steps/s of the dict API, the batch path and bare pymunk at size ``n``."""
    kwargs = {"n_robots": n, "arena_size": arena_for(n), "max_cycles": 10 * ticks + 100}
    if substeps is not None:
        kwargs["physics_substeps"] = substeps
    env = swarm_decision_v0.parallel_env(**kwargs)
    env.reset(seed=0)
    space = env.action_space(env.possible_agents[0])
    space.seed(0)
    dicts = [{a: space.sample() for a in env.possible_agents} for _ in range(20)]
    for d in dicts:  # no consensus: the episode must not end inside the timing
        for action in d.values():
            action["opinion"] = 0
    batches = [SwarmAction.from_dicts(d, env.possible_agents) for d in dicts]
    for i in range(50):  # warm up (numba kernels are compiled or loaded from cache)
        env.step(dicts[i % 20])
    start = time.perf_counter()
    for i in range(ticks):
        env.step(dicts[i % 20])
    dict_rate = ticks / (time.perf_counter() - start)
    env.reset(seed=0)
    start = time.perf_counter()
    for i in range(ticks):
        env.step_batch(batches[i % 20])
    batch_rate = ticks / (time.perf_counter() - start)
    assert env.world is not None
    physics = env.world.physics
    start = time.perf_counter()
    for _ in range(ticks):
        for _ in range(physics.substeps):
            physics.space.step(physics.dt)
    pymunk_rate = ticks / (time.perf_counter() - start)
    return {"dict": dict_rate, "batch": batch_rate, "pymunk": pymunk_rate}


def main() -> None:
    """Print the throughput table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=1000, help="timed ticks per size")
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 50, 150, 500, 1000])
    parser.add_argument(
        "--substeps", type=int, default=None, help="physics substeps (default: env default)"
    )
    args = parser.parse_args()
    print(f"{'N':>6} {'arena m':>8} {'dict steps/s':>13} {'batch steps/s':>14} "
          f"{'pymunk steps/s':>15} {'dict/pymunk':>12} {'batch/pymunk':>13}")  # fmt: skip
    for n in args.sizes:
        r = measure(n, args.ticks, args.substeps)
        print(
            f"{n:>6} {arena_for(n):>8.2f} {r['dict']:>13.0f} {r['batch']:>14.0f} "
            f"{r['pymunk']:>15.0f} {r['dict'] / r['pymunk']:>12.2f} "
            f"{r['batch'] / r['pymunk']:>13.2f}"
        )


if __name__ == "__main__":
    main()
