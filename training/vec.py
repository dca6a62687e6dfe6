"""Vectorised training env: SuperSuit parameter sharing into an SB3 ``VecEnv``.

Each robot of each env copy is one sub-env of the ``VecEnv``, so one shared
network acts for every robot (parameter sharing):

``LearnableSwarmEnv`` -> ``pettingzoo_env_to_vec_env_v1`` (one sub-env per
robot) -> ``concat_vec_envs_v1(..., base_class="stable_baselines3")`` (several
pickled copies) -> :class:`SeededVecEnv` -> SB3's ``VecMonitor``.

SuperSuit's SB3 wrapper ignores ``VecEnv.seed`` (its ``reset`` calls the inner
reset without a seed), so ``PPO(seed=...)`` would not reach the envs;
:class:`SeededVecEnv` passes the stored seed to the next reset, and copy i
gets ``seed + i``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import supersuit as ss
from stable_baselines3.common.vec_env import VecEnv, VecMonitor
from supersuit.vector.sb3_vector_wrapper import SB3VecEnvWrapper

from swarm_decision_env.training.wrappers import LearnableSwarmEnv


class SeededVecEnv(SB3VecEnvWrapper):
    """SuperSuit's SB3 wrapper with a working ``seed``: the next reset uses it.

    Args:
        venv: SuperSuit's concatenated vector env.
    """

    def __init__(self, venv: Any) -> None:
        super().__init__(venv)
        self._next_seed: int | None = None

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Store ``seed`` for the next reset; return the per-robot seeds."""
        self._next_seed = seed
        if seed is None:
            return [None] * self.num_envs
        return [seed + i for i in range(self.num_envs)]

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """Return an attribute per sub-env (``render_mode`` from the wrapper itself)."""
        if attr_name == "render_mode":
            return [self.render_mode] * self.num_envs
        return super().get_attr(attr_name, indices)

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
        """Reset every copy; a stored or given seed reaches copy i as ``seed + i``."""
        if seed is not None:
            self._next_seed = seed
        observations, self.reset_infos = self.venv.reset(seed=self._next_seed, options=options)
        self._next_seed = None
        return observations


def make_vec_env(env_kwargs: Mapping[str, Any], copies: int = 4, monitor: bool = True) -> VecEnv:
    """Build the SB3 ``VecEnv`` of ``copies`` pickled copies of the learnable env.

    Args:
        env_kwargs: Keywords of :class:`LearnableSwarmEnv` (wrapper and env).
        copies: Env copies; the ``VecEnv`` has ``copies * n_robots`` sub-envs.
        monitor: Wrap in ``VecMonitor`` (episode return and length in infos).

    Returns:
        The vector env, ``num_envs = copies * n_robots``.
    """
    if copies < 1:
        raise ValueError(f"copies={copies} is out of range: allowed >= 1")
    par_env = LearnableSwarmEnv(**dict(env_kwargs))
    markov = ss.pettingzoo_env_to_vec_env_v1(par_env)
    sb3 = ss.concat_vec_envs_v1(markov, copies, num_cpus=0, base_class="stable_baselines3")
    venv: VecEnv = SeededVecEnv(sb3.venv)  # same wrapper, with the seed passed on
    if monitor:
        venv = VecMonitor(venv)
    return venv
