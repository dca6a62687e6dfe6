"""The batched training vec env: every robot of every env copy is one SB3 sub-env.

:class:`SwarmVecEnv` is an SB3 ``VecEnv`` over env copies, which may differ in
swarm size (``sizes``), so one shared network learns from swarms of several
N at once (parameter sharing). Each copy is a
:class:`~swarm_decision_env.training.wrappers.LearnableSwarmEnv` stepped
through its array methods, so nothing per robot goes through dicts: a step
sends one action array per copy and gets back one feature array, and the
copies can run in ``workers`` processes (one per core), which exchange only
these arrays with the trainer.

Sub-env order: copy by copy, robots in ``possible_agents`` order inside a
copy; copies in ``sizes`` order (one copy per entry). A copy whose
episode ends resets itself at once (SB3's convention): the returned
observation is the new episode's, and every robot's info holds
``terminal_observation`` and ``TimeLimit.truncated``; the copy's first
robot also carries the env's metrics, with the copy's ``n_robots``, as
``swarm_episode``. ``seed(s)`` makes copy
i start from seed ``s + i``; each copy then draws its later episodes (task
and env seed) from its own generator, so a seeded run repeats.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import (
    VecEnv,
    VecEnvIndices,
    VecEnvObs,
    VecEnvStepReturn,
)

from swarm_decision_env.core.validation import check_int
from swarm_decision_env.runners.copy_pool import CopyPool, split_copies  # noqa: F401 - split_copies: re-exported
from swarm_decision_env.training.wrappers import LearnableSwarmEnv


@dataclass
class CopyStep:
    """What one copy returns for one step.

    Attributes:
        features: The observation to act on next (the new episode's after an end).
        rewards: Per-robot rewards of the step.
        done: The episode ended on this step.
        truncated: It ended on the limit.
        terminal: The last features of the ended episode (None if not done).
        episode: The env's episode metrics (None if not done).
    """

    features: np.ndarray
    rewards: np.ndarray
    done: bool
    truncated: bool
    terminal: np.ndarray | None
    episode: dict[str, Any] | None


class LearnableCopies:
    """Copies of the learnable env stepped one after the other in one process.

    The :class:`~swarm_decision_env.runners.copy_pool.CopyPool` group of
    :class:`SwarmVecEnv`.

    Args:
        env_kwargs: Keywords of :class:`LearnableSwarmEnv` shared by the copies.
        sizes: Swarm size of each copy.
    """

    def __init__(self, env_kwargs: Mapping[str, Any], sizes: Sequence[int]) -> None:
        self.envs = [LearnableSwarmEnv(**{**env_kwargs, "n_robots": n}) for n in sizes]

    def reset(self, seeds: Sequence[int | None]) -> list[np.ndarray]:
        """Start every copy's episode; return each copy's features."""
        return [env.reset_arrays(seed=s) for env, s in zip(self.envs, seeds, strict=True)]

    def step(self, actions: Sequence[np.ndarray]) -> list[CopyStep]:
        """Step every copy once, resetting those whose episode ended."""
        out = []
        for env, action in zip(self.envs, actions, strict=True):
            step = env.step_arrays(action)
            done = step.episode is not None
            features = env.reset_arrays() if done else step.features
            out.append(
                CopyStep(
                    features, step.rewards, done, step.truncated,
                    step.features if done else None, step.episode,
                )
            )  # fmt: skip
        return out

    def close(self) -> None:
        """Close every copy."""
        for env in self.envs:
            env.close()


class SwarmVecEnv(VecEnv):
    """An SB3 ``VecEnv`` with one sub-env per robot of several env copies.

    Args:
        env_kwargs: Keywords of :class:`LearnableSwarmEnv` (wrapper options and
            env keywords); ``n_robots`` is taken from ``sizes``.
        sizes: Swarm size of each copy (one copy per entry).
        workers: Processes the copies run in (1: in this process). Copies are
            split between them by :func:`~swarm_decision_env.runners.copy_pool.split_copies`.
        start_method: ``multiprocessing`` start method of the workers
            (default: ``"forkserver"`` where available, else ``"spawn"``).

    Raises:
        ValueError: For no sizes, a size < 1 or ``workers`` < 1.
        TypeError: For a size or ``workers`` that is not an int.
        RuntimeError: If a worker fails (its traceback in the message); the
            vec env is then closed.
    """

    def __init__(
        self,
        env_kwargs: Mapping[str, Any],
        sizes: Sequence[int],
        workers: int = 1,
        start_method: str | None = None,
    ) -> None:
        if not sizes:
            raise ValueError("sizes must list at least one swarm size")
        for n in sizes:
            check_int("sizes[]", n, 1)
        check_int("workers", workers, 1)
        kwargs = {k: v for k, v in env_kwargs.items() if k != "n_robots"}
        self.sizes = [int(n) for n in sizes]
        self.offsets = np.concatenate([[0], np.cumsum(self.sizes)]).astype(int)
        probe = LearnableSwarmEnv(**{**kwargs, "n_robots": 1})
        agent = probe.possible_agents[0]
        obs_space, act_space = probe.observation_space(agent), probe.action_space(agent)
        probe.close()
        super().__init__(int(self.offsets[-1]), obs_space, act_space)
        self.render_mode = None
        self._actions: np.ndarray | None = None
        self._pool = CopyPool(
            LearnableCopies, (kwargs,), self.sizes, workers, start_method, "SwarmVecEnv"
        )

    def _call(self, command: str, per_copy: Sequence[Any]) -> list[Any]:
        """Send each worker its copies' part of ``per_copy``; return results in copy order."""
        return self._pool.call(command, per_copy)

    def reset(self) -> VecEnvObs:
        """Reset every copy (copy i with the stored seed + i, if one was set).

        Raises:
            ValueError: If reset options were set (``set_options``): start
                poses are per swarm, not per robot sub-env.
        """
        if any(self._options):
            raise ValueError(
                "SwarmVecEnv takes no reset options: start poses are per swarm, not per robot"
            )
        first = self._seeds[0]
        seeds = [None if first is None else first + i for i in range(len(self.sizes))]
        features = self._call("reset", seeds)
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return np.concatenate(features).astype(np.float32, copy=False)

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Store ``seed`` for the next reset (copy i gets ``seed + i``)."""
        if seed is None:
            seed = int(np.random.randint(0, np.iinfo(np.uint32).max, dtype=np.uint32))
        self._seeds = [seed + i for i in range(self.num_envs)]
        return self._seeds

    def step_async(self, actions: np.ndarray) -> None:
        """Store the actions (one row per sub-env) for :meth:`step_wait`."""
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        """Step every copy once; see the module docstring for resets and infos."""
        actions = self._actions
        assert actions is not None, "step_async() first"
        rows = actions.reshape(self.num_envs, -1)
        if rows.dtype.kind not in "biuf":
            raise TypeError(f"actions must be numbers, got dtype {rows.dtype}")
        finite = np.isfinite(rows).all(axis=1)
        if not finite.all():  # refused before any copy steps
            bad = int(np.argmin(finite))
            raise ValueError(f"actions must be finite: sub-env {bad} has {rows[bad]!r}")
        per_copy = [rows[a:b] for a, b in zip(self.offsets[:-1], self.offsets[1:], strict=True)]
        steps: list[CopyStep] = self._call("step", per_copy)
        infos: list[dict[str, Any]] = []
        dones = np.zeros(self.num_envs, bool)
        for i, step in enumerate(steps):
            a, n = int(self.offsets[i]), self.sizes[i]
            if not step.done:
                infos += [{} for _ in range(n)]
                continue
            dones[a : a + n] = True
            assert step.terminal is not None
            copy_infos = [
                {"terminal_observation": step.terminal[r], "TimeLimit.truncated": step.truncated}
                for r in range(n)
            ]
            copy_infos[0]["swarm_episode"] = {**(step.episode or {}), "n_robots": n}
            infos += copy_infos
        obs = np.concatenate([s.features for s in steps]).astype(np.float32, copy=False)
        rewards = np.concatenate([s.rewards for s in steps]).astype(np.float32)
        self._actions = None
        return obs, rewards, dones, infos

    def close(self) -> None:
        """Close the copies and stop the workers."""
        self._pool.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """Return ``render_mode`` (None) per sub-env; other attributes are not shared."""
        n = len(list(self._get_indices(indices)))
        if attr_name == "render_mode":
            return [None] * n
        raise AttributeError(f"SwarmVecEnv sub-envs expose only render_mode, not {attr_name!r}")

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Not supported: a sub-env is one robot of a shared swarm."""
        raise NotImplementedError("SwarmVecEnv sub-envs are robots of shared swarms: no set_attr")

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **kwargs: Any
    ) -> list[Any]:
        """Not supported: a sub-env is one robot of a shared swarm."""
        raise NotImplementedError("SwarmVecEnv sub-envs are robots of shared swarms: no env_method")

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        """No sub-env is wrapped in a ``gymnasium.Wrapper``."""
        return [False] * len(list(self._get_indices(indices)))
