"""Env steps per second, next to the bare physics step, on both physics backends.

Two tables. For each swarm size N (for N > 150 the arena grows so that the
nest keeps the density of N = 150 in the study's 4 m arena):

1. ``backends`` (``physics="pymunk"`` and ``physics="fast"``):

   - ``physics``: the bare physics step (``physics.step(forward, turn)``, the
     backend's whole tick: ``physics_substeps`` Chipmunk steps and reading the
     state back) replaying the same recorded drive on both backends: the
     wheels Division of Labor commanded in an episode, from the state where
     the recording started;
   - ``env + DoL``: the whole env through ``env.step_batch(policy.act(obs))``
     with Division of Labor in the loop (opinions held undecided, so that no
     consensus ends the episode mid-timing), after a warm-up;

   each as ticks per second of process CPU time (``time.process_time()``,
   which other processes on a loaded machine disturb far less than the wall
   clock; everything here runs on one thread), the fast / pymunk ratio, and
   the fast backend's cost per robot-step. The backends alternate and each
   figure is the best of ``--repeats`` runs, so that load from other
   processes biases the ratios as little as possible (``os.getloadavg()`` is
   printed per row).
   A last row compares the fast backend's cost per robot-step at N = 1000 with
   N = 100 at the same density (arena 4 sqrt(N / 150) m for both).

2. ``api`` (random actions drawn from the action spaces before timing,
   opinions undecided), on both backends: ``dict`` (``env.step`` through the
   PettingZoo dict API) and ``batch`` (``env.step_batch``, the fast path),
   each backend's ratio, and the bare pymunk step of the same bodies
   (``physics_substeps`` calls of ``space.step``, nothing else), in ticks per
   CPU second.
3. ``strategies``: the whole env with each of the three strategies in the
   loop (as ``env + DoL`` above) on both backends, at ``--strategy-sizes``.

Figures are ticks per second on one core: quote ratios measured in one run,
not absolute numbers across runs.

Usage: ``python benchmarks/step_throughput.py [--ticks 1000] [--sizes 10 20 50 150 500 1000]
[--tables backends api strategies] [--repeats 3] [--substeps K] [--strategy-sizes 20 150]``
"""

from __future__ import annotations

import argparse
import math
import os
import time
from typing import Any

import numpy as np

from swarm_decision_env import SwarmAction, swarm_decision_v0
from swarm_decision_env.baselines import make
from swarm_decision_env.cli.values import parse_sets
from swarm_decision_env.env.parallel_env import SwarmDecisionEnv
from swarm_decision_env.world.physics.backends import make_physics
from swarm_decision_env.world.physics.pymunk_backend import SwarmPhysics

BACKENDS = ("pymunk", "fast")
STRATEGIES = ("honey_bee", "stigmergy", "division_of_labor")
TABLES = ("backends", "api", "strategies")
EXTRA_ENV: dict[str, Any] = {}
"""Env keywords from ``--set`` (e.g. ``beacon_relay=false``), given to every env built here."""
TABLE_KEYWORDS = (
    "n_robots", "arena_size", "physics", "physics_substeps", "max_cycles", "comm_range",
)  # fmt: skip
"""Env keywords the tables set themselves (and label their rows with): not for ``--set``."""


def arena_for(n: int) -> float:
    """Arena side that keeps the nest density of 150 robots in 4 m."""
    return 4.0 if n <= 150 else 4.0 * math.sqrt(n / 150.0)


def measure(n: int, ticks: int, substeps: int | None, physics: str) -> dict[str, float]:
    """Return steps per CPU second of the dict API and the batch path at size ``n``.

    With ``physics="pymunk"`` also the bare pymunk step of the same bodies.
    """
    kwargs: dict[str, Any] = {
        "n_robots": n, "arena_size": arena_for(n), "max_cycles": 10 * ticks + 100,
        "physics": physics,
    }  # fmt: skip
    if substeps is not None:
        kwargs["physics_substeps"] = substeps
    kwargs.update(EXTRA_ENV)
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
    start = time.process_time()
    for i in range(ticks):
        env.step(dicts[i % 20])
    out = {"dict": ticks / (time.process_time() - start)}
    env.reset(seed=0)
    start = time.process_time()
    for i in range(ticks):
        env.step_batch(batches[i % 20])
    out["batch"] = ticks / (time.process_time() - start)
    if physics == "pymunk":
        assert env.world is not None
        bodies = env.world.physics
        assert isinstance(bodies, SwarmPhysics)
        start = time.process_time()
        for _ in range(ticks):
            for _ in range(bodies.substeps):
                bodies.space.step(bodies.dt)
        out["pymunk"] = ticks / (time.process_time() - start)
    return out


def _undecided(action: SwarmAction) -> SwarmAction:
    action.opinion = np.zeros(len(action.opinion), np.int64)
    return action


def _policy_env(
    n: int, arena: float, physics: str, ticks: int, substeps: int | None,
    strategy: str = "division_of_labor",
) -> tuple[SwarmDecisionEnv, Any, Any]:  # fmt: skip
    kwargs: dict[str, Any] = {
        "n_robots": n, "comm_range": 0.8, "arena_size": arena, "physics": physics,
        "max_cycles": 10 * ticks + 10_000,
    }  # fmt: skip
    if substeps is not None:
        kwargs["physics_substeps"] = substeps
    kwargs.update(EXTRA_ENV)
    env = SwarmDecisionEnv(**kwargs)
    policy = make(strategy)
    step = env.reset_batch(seed=0)
    policy.reset(env.possible_agents, env.layout, seed=0)
    return env, policy, step


def record_drive(
    n: int, arena: float, ticks: int, warmup: int, substeps: int | None
) -> tuple[np.ndarray, np.ndarray, list[tuple[np.ndarray, np.ndarray]]]:
    """The start state and ``ticks`` ticks of (forward, turn) that DoL drove, after a warm-up."""
    env, policy, step = _policy_env(n, arena, "pymunk", ticks + warmup, substeps)
    for _ in range(warmup):
        step = env.step_batch(_undecided(policy.act(step.observations)))
    assert env.world is not None
    physics = env.world.physics
    start_pos, start_head = physics.positions.copy(), physics.headings.copy()
    drive: list[tuple[np.ndarray, np.ndarray]] = []
    inner = physics.step

    def recorder(forward: np.ndarray, turn: np.ndarray) -> None:
        drive.append((forward.copy(), turn.copy()))
        inner(forward, turn)

    physics.step = recorder  # type: ignore[method-assign]
    for _ in range(ticks):
        step = env.step_batch(_undecided(policy.act(step.observations)))
    return start_pos, start_head, drive


def time_physics(
    backend: str, start: tuple[np.ndarray, np.ndarray], drive: list, arena: float, substeps: int
) -> float:
    """Ticks per CPU second of the bare physics step replaying ``drive`` from ``start``."""
    physics = make_physics(backend, start[0], start[1], arena / 2.0, substeps)
    physics.step(*drive[0])  # compiled or loaded from the cache before the timer
    physics = make_physics(backend, start[0], start[1], arena / 2.0, substeps)
    begin = time.process_time()
    for forward, turn in drive:
        physics.step(forward, turn)
    return len(drive) / (time.process_time() - begin)


def time_env(
    backend: str, n: int, arena: float, ticks: int, warmup: int, substeps: int | None,
    strategy: str = "division_of_labor",
) -> float:  # fmt: skip
    """Ticks per CPU second of the whole env with a strategy in the loop."""
    env, policy, step = _policy_env(n, arena, backend, ticks + warmup, substeps, strategy)
    for _ in range(warmup):
        step = env.step_batch(_undecided(policy.act(step.observations)))
    begin = time.process_time()
    for _ in range(ticks):
        step = env.step_batch(_undecided(policy.act(step.observations)))
    return ticks / (time.process_time() - begin)


def compare_backends(
    n: int, arena: float, ticks: int, warmup: int, repeats: int, substeps: int | None
) -> dict[str, float]:
    """Best-of-``repeats`` ticks/s of the bare physics and the whole env on both backends."""
    k = substeps if substeps is not None else 10
    start_pos, start_head, drive = record_drive(n, arena, ticks, warmup, substeps)
    best = dict.fromkeys([f"{kind} {b}" for kind in ("physics", "env") for b in BACKENDS], 0.0)
    for _ in range(repeats):
        for b in BACKENDS:  # alternate, so that a change of load hits both alike
            rate = time_physics(b, (start_pos, start_head), drive, arena, k)
            best[f"physics {b}"] = max(best[f"physics {b}"], rate)
        for b in BACKENDS:
            rate = time_env(b, n, arena, ticks, warmup, substeps)
            best[f"env {b}"] = max(best[f"env {b}"], rate)
    return best


def backends_table(sizes: list[int], ticks: int, repeats: int, substeps: int | None) -> None:
    """Print the backend comparison (table 1)."""
    print(
        f"Backends: ticks per CPU second, best of {repeats}, {ticks} timed ticks after a "
        f"100-tick warm-up; substeps {substeps or 10}; R = 0.8 m; Division of Labor drives"
    )
    print(
        "| N | arena m | physics pymunk t/s | physics fast t/s | physics fast/pymunk "
        "| env+DoL pymunk t/s | env+DoL fast t/s | env fast/pymunk "
        "| fast physics us/robot-step | fast env us/robot-step | load 1 min |"
    )
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for n in sizes:
        r = compare_backends(n, arena_for(n), ticks, 100, repeats, substeps)
        print(
            f"| {n} | {arena_for(n):.2f} | {r['physics pymunk']:.0f} | {r['physics fast']:.0f} "
            f"| {r['physics fast'] / r['physics pymunk']:.2f} | {r['env pymunk']:.0f} "
            f"| {r['env fast']:.0f} | {r['env fast'] / r['env pymunk']:.2f} "
            f"| {1e6 / (r['physics fast'] * n):.2f} | {1e6 / (r['env fast'] * n):.2f} "
            f"| {os.getloadavg()[0]:.2f} |",
            flush=True,
        )
    # Scaling of the fast backend at one density (that of 150 robots in 4 m).
    cost = {}
    for n in (100, 1000):
        arena = 4.0 * math.sqrt(n / 150.0)
        r = compare_backends(n, arena, ticks, 100, repeats, substeps)
        cost[n] = (1e6 / (r["physics fast"] * n), 1e6 / (r["env fast"] * n))
    print(
        f"\nFast backend, us per robot-step at the density of 150 robots in 4 m: physics "
        f"{cost[100][0]:.2f} (N = 100) -> {cost[1000][0]:.2f} (N = 1000), ratio "
        f"{cost[1000][0] / cost[100][0]:.2f}; whole env {cost[100][1]:.2f} -> "
        f"{cost[1000][1]:.2f}, ratio {cost[1000][1] / cost[100][1]:.2f}; load "
        f"{os.getloadavg()[0]:.2f}",
        flush=True,
    )


def api_table(sizes: list[int], ticks: int, substeps: int | None) -> None:
    """Print the dict / batch table on both backends, with the bare pymunk step (table 2)."""
    print(f"\nAPI: steps per CPU second, random actions, {ticks} timed ticks")
    print(
        "| N | arena m | dict pymunk | dict fast | dict fast/pymunk | batch pymunk "
        "| batch fast | batch fast/pymunk | bare pymunk step | dict pymunk / bare | load 1 min |"
    )
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for n in sizes:
        p = measure(n, ticks, substeps, "pymunk")
        f = measure(n, ticks, substeps, "fast")
        print(
            f"| {n} | {arena_for(n):.2f} | {p['dict']:.0f} | {f['dict']:.0f} "
            f"| {f['dict'] / p['dict']:.2f} | {p['batch']:.0f} | {f['batch']:.0f} "
            f"| {f['batch'] / p['batch']:.2f} | {p['pymunk']:.0f} "
            f"| {p['dict'] / p['pymunk']:.2f} | {os.getloadavg()[0]:.2f} |",
            flush=True,
        )


def strategies_table(sizes: list[int], ticks: int, repeats: int, substeps: int | None) -> None:
    """Print the whole env with each strategy in the loop on both backends (table 3)."""
    print(
        f"\nStrategies: env + strategy through step_batch, ticks per CPU second, best of "
        f"{repeats}, R = 0.8 m"
    )
    print("| strategy | N | pymunk | fast | fast / pymunk | load 1 min |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for strategy in STRATEGIES:
        for n in sizes:
            best = dict.fromkeys(BACKENDS, 0.0)
            for _ in range(repeats):
                for b in BACKENDS:
                    rate = time_env(b, n, arena_for(n), ticks, 100, substeps, strategy)
                    best[b] = max(best[b], rate)
            print(
                f"| {strategy} | {n} | {best['pymunk']:.0f} | {best['fast']:.0f} "
                f"| {best['fast'] / best['pymunk']:.2f} | {os.getloadavg()[0]:.2f} |",
                flush=True,
            )


def main() -> None:
    """Print the throughput tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=1000, help="timed ticks per size")
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 50, 150, 500, 1000])
    parser.add_argument("--tables", nargs="+", default=list(TABLES), choices=TABLES)
    parser.add_argument("--strategy-sizes", type=int, nargs="+", default=[20, 150],
                        help="swarm sizes of the strategies table")  # fmt: skip
    parser.add_argument("--repeats", type=int, default=3, help="best of, per backend figure")
    parser.add_argument(
        "--substeps", type=int, default=None, help="physics substeps (default: env default)"
    )
    parser.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE",
        help="an env keyword for every env (TOML value, repeatable), e.g. beacon_relay=false",
    )
    args = parser.parse_args()
    try:
        EXTRA_ENV.update(parse_sets(args.set))
    except ValueError as exc:
        parser.error(str(exc))
    fixed = sorted(set(EXTRA_ENV) & set(TABLE_KEYWORDS))
    if fixed:
        parser.error(f"--set cannot change {', '.join(fixed)}: the tables set and label them")
    print(f"env keywords set: {EXTRA_ENV}" if EXTRA_ENV else "env keywords: the defaults")
    print(f"load average at start (1, 5, 15 min): {os.getloadavg()}")
    if "backends" in args.tables:
        backends_table(args.sizes, args.ticks, args.repeats, args.substeps)
    if "api" in args.tables:
        api_table(args.sizes, args.ticks, args.substeps)
    if "strategies" in args.tables:
        strategies_table(args.strategy_sizes, args.ticks, args.repeats, args.substeps)
    print(f"\nload average at end (1, 5, 15 min): {os.getloadavg()}")


if __name__ == "__main__":
    main()
