"""The compiled-tick ceiling benchmark times the env's own tick, not a lighter one.

``benchmarks/compiled_tick_ceiling.py`` loops the world's kernels inside one
compiled call to measure what a batched world could reach; its figures only
mean something if the loop moves the robots as ``step_batch`` does, including
when a physics buffer runs out mid-tick and the loop resumes after growing it.
The benchmark checks the first on every run; these are ``slow`` tests (``pytest
-m slow``): they check a benchmark, not what a user runs, and its loop's
compilation would add about 15-40 s to every suite run.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from swarm_decision_env import swarm_decision_v0

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "compiled_tick_ceiling.py"


def _benchmark():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("compiled_tick_ceiling", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_the_loop_moves_the_robots_as_the_env_does() -> None:
    bench = _benchmark()
    bench.check_same_motion(12, 3, ticks=60)
    assert bench.compiled_rate(12, 3, seconds=0.05) > 0


@pytest.mark.slow
def test_the_loop_resumes_a_tick_after_growing_a_physics_buffer() -> None:
    bench = _benchmark()
    world = bench.CompiledWorld(20, 0)
    st = world.physics._state
    # Room for two contacts only: the first crowded substep stops the loop mid-tick.
    world.physics._state = st._replace(con_i=np.zeros((4, 2), np.int64), con_f=np.zeros((2, 13)))
    world.run(80)
    assert world.physics._state.con_i.shape[1] > 2  # it grew
    env = swarm_decision_v0.parallel_env(
        n_robots=20, physics="fast", comm_range=0.8, max_cycles=10**8
    ).unwrapped
    env.reset_batch(seed=0)
    acts = bench.random_actions(env, 0)
    for t in range(80):
        env.step_batch(acts[t % bench.ACTION_SETS])
    assert env.world is not None
    assert np.array_equal(env.world.positions, world.physics._state.pos)
