"""Every way of stepping the env ends its world tick in one function: ``finish_world_tick``.

Two halves. The code: the compiled tick of a copy (``_copy_tick``, which the
single env's ``EnvTick`` and the vector env's ``GroupTick`` run) and
``World.step`` (the pymunk backend) call ``begin_world_tick`` and then
``finish_world_tick`` (compiled callers cannot be spied on at run time, so
this half reads the source). The run: the single env, the Gymnasium vector
env and the training vec env each reach those callers when they step.
"""

from __future__ import annotations

import ast
import inspect
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any
from unittest import mock

import numpy as np

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.batched import group_tick
from swarm_decision_env.batched.group_tick import EnvTick, GroupTick
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.world.simulator import World


def _calls(function: Callable[..., Any]) -> dict[str, list[int]]:
    """The names a function's body calls, each with the source lines that call it."""
    func = getattr(function, "py_func", function)  # a numba dispatcher's Python function
    tree = ast.parse(inspect.getsource(func).lstrip())
    lines: dict[str, list[int]] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            target = node.func
            name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
            lines.setdefault(name, []).append(node.lineno)
    return lines


def test_the_compiled_tick_and_world_step_call_the_world_tick_functions() -> None:
    copy_tick = _calls(group_tick._copy_tick)  # a resume runs step_state without begin
    assert max(copy_tick["begin_world_tick"]) < max(copy_tick["step_state"])
    assert max(copy_tick["step_state"]) < min(copy_tick["finish_world_tick"])
    assert "_copy_tick" in _calls(group_tick._group_step)
    assert "_copy_tick" in _calls(EnvTick.step)
    assert "_group_step" in _calls(GroupTick.step)
    world_step = _calls(World.step)
    assert max(world_step["begin_world_tick"]) < min(world_step["step"])  # physics.step
    assert min(world_step["step"]) < min(world_step["_finish"])
    assert "finish_world_tick" in _calls(World._finish)


@contextmanager
def _spies() -> Iterator[dict[str, int]]:
    """Count the calls of the Python entry points into the world's tick."""
    counts = {"EnvTick.step": 0, "GroupTick.step": 0, "World.step": 0}

    def spy(name: str, original: Callable[..., Any]) -> Callable[..., Any]:
        def wrapper(self: Any, *args: Any, **kwargs: Any) -> Any:
            counts[name] += 1
            return original(self, *args, **kwargs)

        return wrapper

    with (
        mock.patch.object(EnvTick, "step", spy("EnvTick.step", EnvTick.step)),
        mock.patch.object(GroupTick, "step", spy("GroupTick.step", GroupTick.step)),
        mock.patch.object(World, "step", spy("World.step", World.step)),
    ):
        yield counts


def test_the_single_env_steps_through_the_world_tick() -> None:
    for physics, entry in (("fast", "EnvTick.step"), ("pymunk", "World.step")):
        env = swarm_decision_v0.parallel_env(n_robots=4, physics=physics).unwrapped
        env.reset_batch(seed=0)
        with _spies() as counts:
            for _ in range(3):
                env.step_batch(SwarmAction.idle(4, env.config.stigmergy_keys))
        assert counts[entry] == 3, (physics, counts)
    scenario = swarm_decision_v0.parallel_env(n_robots=4, physics="fast", stubborn_share=0.25)
    scenario.unwrapped.reset_batch(seed=0)
    with _spies() as counts:
        scenario.unwrapped.step_batch(SwarmAction.idle(4, scenario.unwrapped.config.stigmergy_keys))
    assert counts["EnvTick.step"] == 1  # a scenario's task keeps the one-call world tick


def test_the_vector_env_steps_through_the_world_tick() -> None:
    venv = swarm_decision_v0.vector_env(copies=3, n_robots=4, workers=1, physics="fast")
    try:
        venv.reset(seed=0)
        with _spies() as counts:
            for _ in range(3):
                venv.step(venv.action_space.sample())
        assert counts["GroupTick.step"] == 3, counts
    finally:
        venv.close()


def test_the_training_vec_env_steps_through_the_world_tick() -> None:
    from swarm_decision_env.training.swarm_vec import SwarmVecEnv

    venv = SwarmVecEnv({"physics": "fast", "decision_period": 1}, [4, 4], workers=1)
    try:
        venv.seed(0)
        venv.reset()
        nvec = np.asarray(venv.action_space.nvec)
        with _spies() as counts:
            for _ in range(3):
                actions = np.zeros((venv.num_envs, nvec.shape[0]), np.int64)
                venv.step(actions)
        assert counts["EnvTick.step"] == 2 * 3, counts  # each copy, each step
    finally:
        venv.close()
