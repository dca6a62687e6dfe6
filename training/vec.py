"""The training vec env: the batched :class:`~swarm_decision_env.training.swarm_vec.SwarmVecEnv`.

Each robot of each env copy is one sub-env of the ``VecEnv``, so one shared
network acts for every robot (parameter sharing):
``LearnableSwarmEnv`` copies (one per entry of ``sizes``, ``copies`` times)
-> :class:`~swarm_decision_env.training.swarm_vec.SwarmVecEnv` (arrays in and
out, the copies in ``workers`` processes) -> SB3's ``VecMonitor``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from stable_baselines3.common.vec_env import VecEnv, VecMonitor

from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.core.validation import check_int
from swarm_decision_env.training.swarm_vec import SwarmVecEnv


def make_vec_env(
    env_kwargs: Mapping[str, Any],
    copies: int = 4,
    monitor: bool = True,
    sizes: Sequence[int] | None = None,
    workers: int = 1,
) -> VecEnv:
    """Build the SB3 ``VecEnv`` of the learnable env's copies.

    Args:
        env_kwargs: Keywords of :class:`LearnableSwarmEnv` (wrapper and env).
        copies: Copies of each size.
        monitor: Wrap in ``VecMonitor`` (episode return and length in infos).
        sizes: Swarm sizes, one group of ``copies`` copies each (default: the
            env keywords' ``n_robots``, or the env's default).
        workers: Processes the copies are stepped in (1: in this process).

    Returns:
        The vector env, ``num_envs = copies * sum(sizes)``.
    """
    check_int("copies", copies, 1)
    if not sizes:
        sizes = [int(env_kwargs.get("n_robots", EnvConfig().n_robots))]
    per_copy = [int(n) for n in sizes for _ in range(copies)]
    venv: VecEnv = SwarmVecEnv(env_kwargs, per_copy, workers=workers)
    if monitor:
        venv = VecMonitor(venv)
    return venv
