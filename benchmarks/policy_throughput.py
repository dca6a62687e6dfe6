"""Env + policy steps per second at N = 150 for each strategy, next to random actions.

For each scripted strategy, an episode at N = 150, R = 0.8 (the env's
defaults otherwise) runs through the array fast path
(``env.step_batch(policy.act(obs))``) for ``--ticks`` ticks after a warm-up;
the random column steps the same env with random actions drawn before the
timer starts, so it measures the env alone. The policy's own cost is timed
separately: ``act()`` replayed on the recorded observations, in microseconds
per call, wall clock and process CPU time (the latter is less sensitive to
other load on the machine). Figures are for one process on this machine:
quote them as ratios.

    python benchmarks/policy_throughput.py [--n 150] [--ticks 2000] [--warmup 200]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from swarm_decision_env.baselines import STRATEGIES, RandomPolicy, make
from swarm_decision_env.env.parallel_env import SwarmDecisionEnv
from swarm_decision_env.spaces.actions import SwarmAction


def mixed(action: SwarmAction) -> SwarmAction:
    """Keep the episode from ending: every declared opinion is undecided (any N, even 1)."""
    action.opinion = np.zeros(len(action.opinion), np.int64)
    return action


def time_random(n: int, ticks: int, warmup: int, seed: int) -> float:
    env = SwarmDecisionEnv(n_robots=n, comm_range=0.8, max_cycles=10 * (ticks + warmup))
    policy = RandomPolicy()
    step = env.reset_batch(seed=seed)
    policy.reset(env.possible_agents, env.layout, seed=seed)
    actions = [mixed(policy.act(step.observations)) for _ in range(ticks + warmup)]
    for a in actions[:warmup]:
        env.step_batch(a)
    start = time.perf_counter()
    for a in actions[warmup:]:
        env.step_batch(a)
    return ticks / (time.perf_counter() - start)


def time_strategy(
    name: str, n: int, ticks: int, warmup: int, seed: int
) -> tuple[float, float, float]:
    env = SwarmDecisionEnv(n_robots=n, comm_range=0.8, max_cycles=10 * (ticks + warmup))
    policy = make(name)
    step = env.reset_batch(seed=seed)
    policy.reset(env.possible_agents, env.layout, seed=seed)
    for _ in range(warmup):
        step = env.step_batch(mixed(policy.act(step.observations)))
    recorded = []
    start = time.perf_counter()
    for _ in range(ticks):
        recorded.append(step.observations)
        step = env.step_batch(mixed(policy.act(step.observations)))
    steps_per_s = ticks / (time.perf_counter() - start)
    replay = make(name)
    replay.reset(env.possible_agents, env.layout, seed=seed)
    start, cpu = time.perf_counter(), time.process_time()
    for obs in recorded:
        replay.act(obs)
    act_us = 1e6 * (time.perf_counter() - start) / ticks
    act_cpu_us = 1e6 * (time.process_time() - cpu) / ticks
    return steps_per_s, act_us, act_cpu_us


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=150)
    parser.add_argument("--ticks", type=int, default=2000)
    parser.add_argument("--warmup", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rand = time_random(args.n, args.ticks, args.warmup, args.seed)
    print(f"N = {args.n}, R = 0.8 m, {args.ticks} timed ticks after {args.warmup} warm-up ticks")
    print(
        f"{'policy':18s} {'steps/s':>9s} {'vs random':>9s} {'act() us':>9s} {'act() CPU us':>12s}"
    )
    print(f"{'random (env only)':18s} {rand:9.0f} {1.0:9.2f} {'-':>9s} {'-':>12s}")
    for name in STRATEGIES:
        sps, act_us, cpu_us = time_strategy(name, args.n, args.ticks, args.warmup, args.seed)
        print(f"{name:18s} {sps:9.0f} {sps / rand:9.2f} {act_us:9.1f} {cpu_us:12.1f}")


if __name__ == "__main__":
    main()
