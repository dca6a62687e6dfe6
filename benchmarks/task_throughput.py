"""Env ticks per second with the study's task against the scenario tasks, in one process.

The whole env with Division of Labor in the loop through ``step_batch``
(fast physics; opinions held undecided, so that no consensus ends the
episode mid-timing), for each task setting:

- ``study``: the study's task (the one-call tick ends the tick in the call);
- ``crash``: 10 % of the swarm crashes at t = 10 s (the ``scenarios`` preset's
  crash setting; timing starts after it, so crashed robots are silent and deaf);
- ``stubborn``: 10 % stubborn robots (the preset's middle share);
- ``swap``: the sites swap qualities at t = 1 s (a site change mid-timing).

Each scenario setting is timed twice: through the one-call world tick (the
task begins and ends the tick in Python around it) and, for comparison,
through ``World.step`` and the task in parts (what a scenario episode took
before the one-call tick took any task). The runs alternate in chunks of
``--chunk`` ticks for ``--rounds`` rounds after a warm-up; each figure is the
median over rounds of ticks per CPU second, and each ratio (over ``study``)
the median of the rounds' ratios with its IQR, so that every ratio compares
runs that saw the same machine.

Usage: ``python benchmarks/task_throughput.py [--sizes 20 150] [--rounds 15] [--chunk 100]``
"""

from __future__ import annotations

import argparse
import time
from typing import Any
from unittest import mock

import numpy as np

import swarm_decision_env.env.parallel_env as env_module
from swarm_decision_env.baselines import make
from swarm_decision_env.env.parallel_env import BatchStep, SwarmDecisionEnv

SETTINGS: dict[str, dict[str, Any]] = {
    "study": {},
    "crash": {"failures": "crash:0.1@10"},
    "stubborn": {"stubborn_share": 0.1},
    "swap": {"site_changes": "1:0.1:0.9"},
}
WARMUP_TICKS = 110  # past the crash at t = 10 s


class _Run:
    """One env and its strategy, stepping on from where it stopped."""

    def __init__(self, n: int, setting: str, one_call: bool) -> None:
        self.one_call = one_call
        self.env = SwarmDecisionEnv(
            n_robots=n, physics="fast", max_cycles=10**7, **SETTINGS[setting]
        )
        self.policy: Any = make("division_of_labor")
        self.policy.reset(self.env.possible_agents, self.env.layout, seed=0)
        self.batch: BatchStep = self.env.reset_batch(seed=0)
        self.ticks(WARMUP_TICKS)

    def ticks(self, count: int) -> float:
        """Step ``count`` ticks; return their CPU seconds."""
        world_tick = env_module.supports_world if self.one_call else (lambda env: False)
        with mock.patch.object(env_module, "supports_world", world_tick):
            start = time.process_time()
            for _ in range(count):
                action = self.policy.act(self.batch.observations)
                action.opinion[:] = 0  # undecided: no consensus ends the episode
                self.batch = self.env.step_batch(action)
            return time.process_time() - start


def measure(n: int, rounds: int, chunk: int) -> dict[str, dict[str, float]]:
    """Return, per run, the median ticks per CPU second and the ratio over ``study`` (IQR)."""
    runs = {"study": _Run(n, "study", True)}
    for setting in SETTINGS:
        if setting != "study":
            runs[setting] = _Run(n, setting, True)
            runs[f"{setting} (World.step)"] = _Run(n, setting, False)
    seconds: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(rounds):
        for name, run in runs.items():
            seconds[name].append(run.ticks(chunk))
    study = np.array(seconds["study"])
    out = {}
    for name, secs in seconds.items():
        ratios = study / np.array(secs)
        q1, med, q3 = np.percentile(ratios, [25, 50, 75])
        out[name] = {
            "ticks_per_s": float(np.median(chunk / np.array(secs))),
            "ratio": float(med),
            "q1": float(q1),
            "q3": float(q3),
        }
    return out


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[20, 150])
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--chunk", type=int, default=100)
    args = parser.parse_args()
    print("| N | run | ticks / CPU s | x study (IQR) |")
    print("| --- | --- | --- | --- |")
    for n in args.sizes:
        for name, row in measure(n, args.rounds, args.chunk).items():
            print(
                f"| {n} | {name} | {row['ticks_per_s']:,.0f} | {row['ratio']:.2f} "
                f"[{row['q1']:.2f}-{row['q3']:.2f}] |"
            )


if __name__ == "__main__":
    main()
