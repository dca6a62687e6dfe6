"""The one-call tick against the tick of separate calls, alternating in one process.

On the fast backend ``step_validated`` runs a world's whole tick in one
compiled call (:class:`swarm_decision_env.batched.group_tick.EnvTick`) where
``group_tick.supports`` the env; with ``env._fused = False`` after the reset the
same env steps through ``World.step`` and ``DecisionTask.end_tick`` (bit for
bit the same results, ``tests/test_group_tick.py``). Two envs, one per path,
each with a strategy in the loop through ``step_batch`` (opinions held
undecided, so no consensus ends the episode), step ``--chunk`` ticks in
turn for ``--rounds`` rounds after a warm-up. The figure is the median of the
rounds' ratios (separate calls' CPU time / one call's) with its IQR: both
paths see the same machine within a round, which is what makes the ratio
trustworthy on a shared machine.

    python benchmarks/one_call_tick.py [--sizes 20 150]
        [--strategies division_of_labor honey_bee] [--rounds 15] [--chunk 200]
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any

import numpy as np

from swarm_decision_env.baselines import make
from swarm_decision_env.env.parallel_env import BatchStep, SwarmDecisionEnv


class _Run:
    """One env and its strategy, stepping on from where it stopped."""

    def __init__(self, n: int, strategy: str, one_call: bool) -> None:
        self.env = SwarmDecisionEnv(n_robots=n, physics="fast", max_cycles=10**7)
        self.policy: Any = make(strategy)
        self.policy.reset(self.env.possible_agents, self.env.layout, seed=0)
        self.batch: BatchStep = self.env.reset_batch(seed=0)
        if not one_call:  # the episode's tick through separate calls (it never resets here)
            self.env._fused = False

    def ticks(self, count: int) -> float:
        """Step ``count`` ticks; return their CPU seconds."""
        start = time.process_time()
        for _ in range(count):
            action = self.policy.act(self.batch.observations)
            action.opinion[:] = 0  # undecided: no consensus ends the episode
            self.batch = self.env.step_batch(action)
        return time.process_time() - start


def measure(n: int, strategy: str, rounds: int, chunk: int) -> dict[str, float]:
    """Return the ratio's median and quartiles and each path's median us per tick."""
    one, separate = _Run(n, strategy, True), _Run(n, strategy, False)
    one.ticks(chunk)
    separate.ticks(chunk)
    ratios, one_us, separate_us = [], [], []
    for _ in range(rounds):
        a = one.ticks(chunk)
        b = separate.ticks(chunk)
        ratios.append(b / a)
        one_us.append(a / chunk * 1e6)
        separate_us.append(b / chunk * 1e6)
    assert one.env._fused is not False and separate.env._fused is False
    q1, median, q3 = np.percentile(ratios, [25, 50, 75])
    return {
        "ratio": float(median), "q1": float(q1), "q3": float(q3),
        "one_us": float(np.median(one_us)), "separate_us": float(np.median(separate_us)),
    }  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[20, 150])
    parser.add_argument(
        "--strategies", nargs="+", default=["division_of_labor", "honey_bee"]
    )
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--chunk", type=int, default=200)
    args = parser.parse_args()
    print(f"load average at start: {os.getloadavg()[0]:.2f}")
    print("| N | strategy | separate / one call [IQR] | one call us/tick | separate us/tick |")
    print("| ---: | --- | --- | ---: | ---: |")
    for n in args.sizes:
        for strategy in args.strategies:
            m = measure(n, strategy, args.rounds, args.chunk)
            print(
                f"| {n} | {strategy} | {m['ratio']:.2f} [{m['q1']:.2f}-{m['q3']:.2f}] "
                f"| {m['one_us']:.0f} | {m['separate_us']:.0f} |"
            )
    print(f"load average at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
