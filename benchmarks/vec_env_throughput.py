"""Robot-steps per second of the vector envs for K copies on 1 and 2 workers.

Two tables: ``vector``, the Gymnasium ``SwarmVectorEnv`` (the raw env's
observations and actions, one sub-env per robot), and ``training``, the SB3
``SwarmVecEnv`` over the learnable env (its features, primitive actions and a
1-tick decision period). Each copy is N robots (default 20) on the fast
physics backend, so one vector step is one env tick of every copy and
robot-steps/s = K * N * steps/s. Random actions (opinions held undecided, so
no episode ends mid-timing) are drawn before the timer starts; each figure
is the best of ``--repeats`` runs of ``--seconds`` wall seconds, after one
warm-up step. Quote ratios (2 workers against 1 in the same run), not
absolutes: the machine is shared.

    python benchmarks/vec_env_throughput.py [--n 20] [--copies 1 8 64] [--seconds 5]
        [--envs vector training]
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any

import numpy as np

from swarm_decision_env.vector.vector_env import SwarmVectorEnv

ENVS = ("vector", "training")


def _training_env(n: int, copies: int, workers: int) -> tuple[Any, list[Any]]:
    from swarm_decision_env.training.swarm_vec import SwarmVecEnv

    kwargs = {"physics": "fast", "decision_period": 1, "max_cycles": 10**6}
    venv = SwarmVecEnv(kwargs, [n] * copies, workers=workers)
    venv.seed(0)
    venv.reset()
    rng = np.random.default_rng(0)
    nvec = np.asarray(venv.action_space.nvec)
    actions = rng.integers(0, nvec, size=(64, venv.num_envs, len(nvec)))
    actions[:, :, 1] = 0  # undecided
    return venv, list(actions)


def _vector_env(n: int, copies: int, workers: int) -> tuple[Any, list[Any]]:
    venv = SwarmVectorEnv([n] * copies, workers=workers, physics="fast", max_cycles=10**6)
    venv.reset(seed=0)
    venv.action_space.seed(0)
    actions = []
    for _ in range(64):
        action = venv.action_space.sample()
        action["opinion"][:] = 0  # undecided
        actions.append(action)
    return venv, actions


def robot_steps_per_s(
    env: str, n: int, copies: int, workers: int, seconds: float, repeats: int
) -> float:
    """Best robot-steps/s over ``repeats`` timed runs of one vector env."""
    build = _vector_env if env == "vector" else _training_env
    venv, actions = build(n, copies, workers)
    venv.step(actions[0])
    best = 0.0
    for _ in range(repeats):
        steps, start = 0, time.perf_counter()
        while time.perf_counter() - start < seconds:
            venv.step(actions[steps % len(actions)])
            steps += 1
        best = max(best, venv.num_envs * steps / (time.perf_counter() - start))
    venv.close()
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=20)
    parser.add_argument("--copies", type=int, nargs="+", default=[1, 8, 64])
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--envs", nargs="+", choices=ENVS, default=list(ENVS))
    args = parser.parse_args()
    print(f"N = {args.n} per copy, fast physics, load average {os.getloadavg()[0]:.2f}")
    for env in args.envs:
        print(f"\n{env}\n")
        print("| K copies | robot-steps/s, 1 worker | robot-steps/s, 2 workers | 2 / 1 |")
        print("| --- | --- | --- | --- |")
        for k in args.copies:
            one = robot_steps_per_s(env, args.n, k, 1, args.seconds, args.repeats)
            two = robot_steps_per_s(env, args.n, k, 2, args.seconds, args.repeats)
            print(f"| {k} | {one:,.0f} | {two:,.0f} | {two / one:.2f} |", flush=True)
    print(f"\nload average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
