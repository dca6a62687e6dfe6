"""Helpers shared by the environment tests.

Most behaviour tests need robots standing at known places, which the env's
random nest placement never gives. The ``placed_env`` fixture builds an env
and resets it with ``options={"positions": ..., "headings": ...}``, the
public way to start from given poses; :func:`place` moves the robots of a
running episode (:meth:`swarm_decision_env.world.simulator.World.move_robots`). Robots
given zero move actions (:func:`idle`) then stay exactly where they were
put: the control bodies get zero velocity and the joints have no bias to
correct.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pytest

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.env.parallel_env import SwarmDecisionEnv
from swarm_decision_env.spaces.actions import SwarmAction


def place(
    env: SwarmDecisionEnv,
    positions: Sequence[Sequence[float]] | np.ndarray,
    headings: Sequence[float] | np.ndarray | None = None,
) -> None:
    """Put the robots of a reset env at ``positions`` (N, 2) with ``headings`` (N,).

    The env's physics is rebuilt with bodies at these poses and the sensors are
    read again, so ``env.world.readings`` matches the new poses at once. The
    radio queues and stigmergy replicas are kept: moving robots mid-episode is
    allowed (it is how a test brings a robot into range).
    """
    world = env.world
    assert world is not None, "reset the env before placing robots"
    pos = np.asarray(positions, np.float64).reshape(-1, 2)
    n = env.config.n_robots
    assert pos.shape[0] == n, f"{pos.shape[0]} positions for {n} robots"
    head = np.zeros(n) if headings is None else np.asarray(headings, np.float64).reshape(n)
    world.move_robots(pos, head)


def idle(env: SwarmDecisionEnv) -> SwarmAction:
    """Return the all-robots action that stands still, sends nothing, declares nothing."""
    return SwarmAction.idle(env.config.n_robots, env.config.stigmergy_keys)


@pytest.fixture
def placed_env() -> Callable[..., SwarmDecisionEnv]:
    """Return a factory ``make(positions, headings=None, seed=0, **env_kwargs)``.

    It builds ``swarm_decision_v0.parallel_env(n_robots=len(positions), **env_kwargs)``
    and resets it with ``seed`` and the robots at these poses.
    """

    def make(
        positions: Sequence[Sequence[float]] | np.ndarray,
        headings: Sequence[float] | np.ndarray | None = None,
        seed: int = 0,
        **env_kwargs: Any,
    ) -> SwarmDecisionEnv:
        pos = np.asarray(positions, np.float64).reshape(-1, 2)
        env = swarm_decision_v0.parallel_env(n_robots=pos.shape[0], **env_kwargs)
        head = None if headings is None else np.asarray(headings, np.float64)
        env.reset(seed=seed, options={"positions": pos, "headings": head})
        return env

    return make
