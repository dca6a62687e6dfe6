"""Where one env tick's time goes: a profile of ``step_batch`` with a strategy in the loop.

Runs ``--ticks`` ticks of the env (after 200 of warm-up) with the strategy's
policy in the loop through ``env.step_batch(policy.act(obs))`` (opinions held
undecided, so that no consensus ends the episode) under
``cProfile`` and prints the functions with the most own time, as shares of
the whole loop and as microseconds per tick. Numba kernels show up under
their own names (their row is the compiled work plus the call's dispatch);
the last line splits the loop into the compiled kernels and everything else
(the Python that calls them, NumPy's small operations, boxing the arrays
they return). Profiling adds a cost to every Python call, so the Python
share is an upper bound; the CPU time per tick without the profiler is
printed first.

    python benchmarks/tick_profile.py [--n 150] [--strategy division_of_labor]
        [--physics fast] [--ticks 2000] [--top 15]
"""

from __future__ import annotations

import argparse
import cProfile
import importlib
import os
import pkgutil
import pstats
import time

from numba.core.registry import CPUDispatcher

import swarm_decision_env
import swarm_decision_env.baselines as baselines
from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.baselines import make


def _loop(env, policy, batch, ticks: int):  # type: ignore[no-untyped-def]
    for _ in range(ticks):
        action = policy.act(batch.observations)
        action.opinion[:] = 0  # undecided: no consensus ends the episode mid-profile
        batch = env.step_batch(action)
    return batch


def compiled_functions() -> set[tuple[str, int, str]]:
    """The profile keys (file, line, name) of every numba kernel in the package."""
    keys = set()
    names = []
    for package, prefix in ((swarm_decision_env, "swarm_decision_env."),
                            (baselines, "swarm_decision_env.baselines.")):  # fmt: skip
        names += [info.name for info in pkgutil.walk_packages(package.__path__, prefix)]
    for name in names:
        if ".training" in name or name.endswith("__main__"):
            continue  # training needs torch and holds no kernel of the tick; __main__ runs a CLI
        module = importlib.import_module(name)
        for value in vars(module).values():
            if isinstance(value, CPUDispatcher):
                code = value.py_func.__code__
                keys.add((code.co_filename, code.co_firstlineno, code.co_name))
    return keys


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=150)
    parser.add_argument("--strategy", default="division_of_labor")
    parser.add_argument("--physics", default="fast", choices=["fast", "pymunk"])
    parser.add_argument("--comm-range", type=float, default=0.8)
    parser.add_argument("--ticks", type=int, default=2000)
    parser.add_argument("--top", type=int, default=15)
    args = parser.parse_args()
    env = swarm_decision_v0.parallel_env(
        n_robots=args.n, physics=args.physics, comm_range=args.comm_range, max_cycles=10**7
    ).unwrapped
    policy = make(args.strategy)
    policy.reset(env.possible_agents, env.layout, seed=0)
    batch = _loop(env, policy, env.reset_batch(seed=0), 200)
    start = time.process_time()
    batch = _loop(env, policy, batch, args.ticks)
    per_tick = (time.process_time() - start) / args.ticks * 1e6
    print(
        f"N = {args.n}, {args.strategy}, physics={args.physics}, R = {args.comm_range}: "
        f"{per_tick:.0f} us of CPU per tick without the profiler "
        f"(load average {os.getloadavg()[0]:.2f})\n"
    )
    profile = cProfile.Profile()
    profile.enable()
    _loop(env, policy, batch, args.ticks)
    profile.disable()
    stats = pstats.Stats(profile)
    rows = sorted(stats.stats.items(), key=lambda item: -item[1][2])  # type: ignore[attr-defined]
    total = sum(v[2] for _, v in rows)
    print("| function | share of the loop | us per tick (profiled) |")
    print("| --- | --- | --- |")
    for (path, line, name), (_, _, own, _, _) in rows[: args.top]:
        where = f"{os.path.basename(path)}:{name}" if line else name
        print(f"| `{where}` | {own / total:.1%} | {own / args.ticks * 1e6:.1f} |")
    kernels = compiled_functions()
    compiled = sum(v[2] for k, v in rows if k in kernels)
    print(
        f"\ncompiled kernels {compiled / total:.0%} of the profiled loop "
        f"({compiled / args.ticks * 1e6:.0f} us per tick), the rest {1 - compiled / total:.0%}"
    )


if __name__ == "__main__":
    main()
