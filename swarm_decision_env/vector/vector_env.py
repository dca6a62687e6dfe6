"""A Gymnasium ``VectorEnv`` in which every robot of K env copies is one sub-env.

:class:`SwarmVectorEnv` holds K copies of the swarm env (they may differ in
N) and presents their robots as ``num_envs = sum(N)`` sub-envs, each with one
robot's observation (``single_observation_space``, the env's Box, with the
bounds of the largest copy) and action (``single_action_space``, the env's
Dict), as parameter sharing needs: a
shared policy maps a (M, D) batch of observations to a batch of actions, a
dict of arrays with M rows (``action_space`` is the Dict space batched).
Each group of copies steps in one compiled call
(:class:`~swarm_decision_env.batched.group_tick.GroupTick`) where its copies' worlds
allow it (:func:`~swarm_decision_env.batched.group_tick.supports`: fast physics, no
packet loss, the study's task, a built-in conflict handler, no privileged
observations), else copy by
copy through ``step_validated``, bit for bit the same either way; nothing
per robot goes through Python dicts, and copies can run in ``workers``
processes (one per core; this process steps the first group while the
worker processes step theirs). The actions, observations, rewards and
per-robot infos travel through arrays in shared memory
(:mod:`swarm_decision_env.runners.shared_arrays`), not through pipes.

Sub-env order: copy by copy, robots in ``possible_agents`` order inside a
copy. Rewards are each copy's team reward, given to each of its robots.

Episodes end per copy. A copy whose episode ended resets itself in the same
step (``AutoresetMode.SAME_STEP``, Gymnasium's convention): the step returns
the new episode's first observations and per-robot infos, and for that
copy's robots ``infos["final_obs"]`` (an object array of the last
observation rows) and ``infos["final_info"]`` (the last tick's per-robot
arrays and ``swarm_episode``, an object array of the copy's episode metrics
dicts), each with its ``_key`` mask. Every step's ``infos`` holds the
per-robot arrays ``avoiding``, ``contact``, ``conflicts``, ``opinion``,
``zone`` and ``copy`` (the copy's index). Gymnasium's stock vector
observation wrappers (and ``RecordEpisodeStatistics``) expect next-step
auto-reset: ``autoreset_mode=AutoresetMode.NEXT_STEP`` gives it (the step
that ends an episode returns its last observations, with ``swarm_episode``
in the infos, and the next step resets the copy, ignoring its actions).

Seeding: ``reset(seed=s)`` starts copy k from seed ``s + k`` (or ``seed[k]``
for a list); its later episodes continue its own generator, so copy k gives
exactly what one env seeded the same way gives when reset after each
episode without a seed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from swarm_decision_env.batched.group_tick import GroupTick, supports
from swarm_decision_env.core.validation import check_int
from swarm_decision_env.env.parallel_env import BatchStep, SwarmDecisionEnv
from swarm_decision_env.runners.copy_pool import CopyPool
from swarm_decision_env.runners.shared_arrays import ArraySpec, SharedArrays, SharedHandle
from swarm_decision_env.spaces.actions import ACTION_KEYS, SwarmAction

ROBOT_INFO_KEYS = ("avoiding", "contact", "conflicts", "opinion", "zone")


@dataclass
class CopyEnd:
    """What a copy whose episode ended on this step sends back (the rest is in the shared arrays).

    Attributes:
        episode: The ended episode's metrics.
        final_obs: Its last observations (same-step auto-reset; None in next-step mode).
        final_robot_info: Its last per-robot arrays of :data:`ROBOT_INFO_KEYS` (likewise).
    """

    episode: dict[str, Any]
    final_obs: np.ndarray | None = None
    final_robot_info: tuple[np.ndarray, ...] | None = None


def _robot_info(batch: BatchStep) -> tuple[np.ndarray, ...]:
    return tuple(getattr(batch, key) for key in ROBOT_INFO_KEYS)


def shared_specs(
    sizes: Sequence[int], obs_size: int, action: SwarmAction, info: Sequence[np.ndarray]
) -> list[ArraySpec]:
    """The arrays that the driver and the copy groups exchange each step.

    Args:
        sizes: Swarm size of each copy (M = their sum rows per robot array).
        obs_size: Length D of a robot's observation.
        action: A validated action of any row count (each field's dtype and row shape).
        info: One robot's-worth example of each :data:`ROBOT_INFO_KEYS` array (their dtypes).
    """
    m, k = int(sum(sizes)), len(sizes)
    specs = [ArraySpec("obs", (m, obs_size), "float32")]
    for key in ACTION_KEYS:
        field = getattr(action, key)
        specs.append(ArraySpec(f"action_{key}", (m, *field.shape[1:]), field.dtype.str))
    for key, example in zip(ROBOT_INFO_KEYS, info, strict=True):
        specs.append(ArraySpec(key, (m,), example.dtype.str))
    specs += [ArraySpec("reward", (k,), "float64"), ArraySpec("terminated", (k,), "bool"),
              ArraySpec("truncated", (k,), "bool")]  # fmt: skip
    return specs


class EnvCopies:
    """Copies of the swarm env stepped one after the other in one process.

    The :class:`~swarm_decision_env.runners.copy_pool.CopyPool` group of
    :class:`SwarmVectorEnv`. Each step's actions are read from, and the
    observations, rewards, flags and per-robot infos written to, the driver's
    shared arrays, at the rows of each copy; only an ended episode's extras
    travel back as :class:`CopyEnd`.

    Args:
        env_kwargs: Env keywords shared by the copies (no ``n_robots``).
        next_step: Next-step auto-reset (else same-step).
        handle: The shared arrays (:func:`shared_specs`).
        all_sizes: Swarm size of every copy of the vector env (gives the rows).
        sizes: Swarm size of each copy of this group.
    """

    def __init__(
        self, env_kwargs: Mapping[str, Any], next_step: bool, handle: SharedHandle,
        all_sizes: Sequence[int], sizes: Sequence[int],
    ) -> None:  # fmt: skip
        self.shared = SharedArrays.attach(handle)
        self.rows = np.concatenate([[0], np.cumsum(all_sizes)]).astype(int)
        self.envs = [SwarmDecisionEnv(**{**env_kwargs, "n_robots": n}) for n in sizes]
        self.next_step = next_step
        self.ended = [False] * len(self.envs)  # next-step mode: reset on the next step
        # One compiled call steps the whole group where every copy allows it (set at reset).
        self.group: GroupTick | None = None

    def _write(self, k: int, batch: BatchStep, reward: float, terminated: bool,
               truncated: bool) -> None:  # fmt: skip
        a, b = self.rows[k], self.rows[k + 1]
        shared = self.shared
        shared["obs"][a:b] = batch.observations
        for key in ROBOT_INFO_KEYS:
            shared[key][a:b] = getattr(batch, key)
        shared["reward"][k] = reward
        shared["terminated"][k] = terminated
        shared["truncated"][k] = truncated

    def reset(self, items: Sequence[tuple[int, int | None]]) -> list[None]:
        """Start every copy's episode: items are (copy index, seed)."""
        for env, (k, seed) in zip(self.envs, items, strict=True):
            self._write(k, env.reset_batch(seed=seed), 0.0, False, False)
        self.ended = [False] * len(self.envs)
        if all(supports(env) for env in self.envs):  # checked on the worlds: their handlers
            if self.group is None:
                self.group = GroupTick(self.envs, [k for k, _ in items], self.rows)
            self.group.refresh()
        else:
            self.group = None
        return [None] * len(self.envs)

    def _reset_copy(self, j: int) -> BatchStep:
        # A copy's next episode (its generator goes on); the group gathers its new arrays.
        batch = self.envs[j].reset_batch()
        if self.group is not None:
            self.group.refresh(j)
        return batch

    def _step_group(self, items: Sequence[int]) -> list[CopyEnd | None]:
        # The batched step: one compiled call for every copy, then the ends in Python.
        group = self.group
        assert group is not None
        shared = self.shared
        live = np.array([not e for e in self.ended], np.bool_)
        out: list[CopyEnd | None] = [None] * len(self.envs)
        for j, k in enumerate(items):
            if self.ended[j]:  # next-step mode: this step's actions are ignored
                self.ended[j] = False
                self._write(k, self._reset_copy(j), 0.0, False, False)
        for j in group.step(live, shared):
            env, k = self.envs[j], items[j]
            env.agents = []
            assert env.world is not None
            episode = env.task.summary(env.world)
            a, b = self.rows[k], self.rows[k + 1]
            if self.next_step:  # it resets on the next step
                self.ended[j] = True
                out[j] = CopyEnd(episode)
                continue
            info = tuple(shared[key][a:b].copy() for key in ROBOT_INFO_KEYS)
            out[j] = CopyEnd(episode, shared["obs"][a:b].copy(), info)
            first = self._reset_copy(j)  # same step: the new episode's first batch
            reward, terminated, truncated = (
                float(shared["reward"][k]), bool(shared["terminated"][k]),
                bool(shared["truncated"][k]),
            )  # fmt: skip
            self._write(k, first, reward, terminated, truncated)
        return out

    def step(self, items: Sequence[int]) -> list[CopyEnd | None]:
        """Step every copy (items: copy indices) with its rows of the shared actions."""
        if self.group is not None:
            return self._step_group(items)
        out: list[CopyEnd | None] = []
        shared = self.shared
        for j, (env, k) in enumerate(zip(self.envs, items, strict=True)):
            if self.ended[j]:  # next-step mode: this step's actions are ignored
                self.ended[j] = False
                self._write(k, env.reset_batch(), 0.0, False, False)
                out.append(None)
                continue
            a, b = self.rows[k], self.rows[k + 1]
            action = SwarmAction(*(shared[f"action_{key}"][a:b] for key in ACTION_KEYS))
            batch = env.step_validated(action)  # validated by the driver
            end: CopyEnd | None = None
            shown = batch  # what the step returns for this copy
            if batch.episode is not None and self.next_step:  # it resets on the next step
                self.ended[j] = True
                end = CopyEnd(batch.episode)
            elif batch.episode is not None:  # same step: the new episode's first batch
                end = CopyEnd(batch.episode, batch.observations, _robot_info(batch))
                shown = env.reset_batch()
            self._write(k, shown, batch.rewards, batch.terminated, batch.truncated)
            out.append(end)
        return out

    def close(self) -> None:
        """Close every copy."""
        for env in self.envs:
            env.close()


class SwarmVectorEnv(VectorEnv):
    """A Gymnasium ``VectorEnv`` with one sub-env per robot of several env copies.

    Args:
        sizes: Swarm size of each copy (one copy per entry), e.g. ``[20] * 64``.
        workers: Processes the copies run in (1: in this process); copies are
            split between them by :func:`~swarm_decision_env.runners.copy_pool.split_copies`.
        start_method: ``multiprocessing`` start method of the workers.
        autoreset_mode: ``AutoresetMode.SAME_STEP`` (default: an ended copy
            resets within the step, ``final_obs`` / ``final_info`` in the
            infos) or ``AutoresetMode.NEXT_STEP`` (the step returns the last
            observations with ``swarm_episode`` in the infos; the next step
            ignores that copy's actions and returns its new episode's first
            observations with reward 0), as Gymnasium's vector wrappers
            (``RecordEpisodeStatistics``, ``NormalizeObservation``) expect.
            The enum or its value (``"SameStep"``, ``"NextStep"``).
        **env_kwargs: Env keywords shared by the copies (every field of
            :class:`~swarm_decision_env.config.env_config.EnvConfig` but ``n_robots``,
            which ``sizes`` gives; ``render_mode`` must stay None).

    Raises:
        ValueError: For no sizes, a size or ``workers`` < 1, ``n_robots`` or a
            render mode among the keywords, or a bad env keyword (named).
        RuntimeError: If a worker fails (its traceback in the message); its
            copies are then closed and every later call raises.
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self, sizes: Sequence[int], workers: int = 1, start_method: str | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.SAME_STEP, **env_kwargs: Any,
    ) -> None:  # fmt: skip
        modes = (AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP)
        mode = next((m for m in modes if autoreset_mode in (m, m.value)), None)
        if mode is None:
            raise ValueError(
                f"autoreset_mode={autoreset_mode!r} is not allowed: choose one of "
                f"{[m.value for m in modes]}"
            )
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        if "n_robots" in env_kwargs:
            raise ValueError("n_robots is not a SwarmVectorEnv keyword: sizes gives each copy's N")
        if env_kwargs.get("render_mode") is not None:
            raise ValueError("SwarmVectorEnv does not render: leave render_mode at None")
        if not sizes:
            raise ValueError("sizes must list at least one swarm size")
        for n in sizes:
            check_int("sizes[]", n, 1)
        # The largest copy's space: the radio counts' bound grows with N.
        probe = SwarmDecisionEnv(**{**env_kwargs, "n_robots": int(max(sizes))})
        agent = probe.possible_agents[0]
        self.single_observation_space = probe.observation_space(agent)
        self.single_action_space: spaces.Dict = probe.action_space(agent)
        self.keys = probe.config.stigmergy_keys
        example = _robot_info(probe.reset_batch(seed=0))
        probe.close()
        self.sizes = [int(n) for n in sizes]
        self._robot_names = [
            f"robot_{i} of copy {k}" for k, n in enumerate(self.sizes) for i in range(n)
        ]
        zero = {key: np.zeros(1) for key in ACTION_KEYS}  # one row: the fields' dtypes, shapes
        zero["move"] = np.zeros((1, 2))
        zero["put"] = zero["put_value"] = zero["get"] = np.zeros((1, self.keys))
        action = SwarmAction(**zero).validated(self._robot_names[:1], self.keys)
        obs_size = int(self.single_observation_space.shape[0])
        self._shared = SharedArrays.create(shared_specs(self.sizes, obs_size, action, example))
        try:
            next_step = mode == AutoresetMode.NEXT_STEP
            self._pool = CopyPool(
                EnvCopies, (dict(env_kwargs), next_step, self._shared.handle, self.sizes),
                self.sizes, workers, start_method, "SwarmVectorEnv",
            )  # fmt: skip
        finally:
            self._shared.unlink()  # every group has mapped it (or none will)
        self.offsets = np.concatenate([[0], np.cumsum(self.sizes)]).astype(int)
        self.num_envs = int(self.offsets[-1])
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None
        self.copy_of_robot = np.repeat(np.arange(len(self.sizes)), self.sizes)

    @property
    def copies(self) -> int:
        """The number of env copies K."""
        return len(self.sizes)

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:  # fmt: skip
        """Start every copy's episode: copy k from ``seed + k``, or from ``seed[k]``.

        Raises:
            ValueError: For reset options (start poses are per swarm, not
                per robot sub-env), a seed list of another length than K or a
                seed that is not an int >= 0; no copy resets then.
        """
        if options:
            raise ValueError(
                "SwarmVectorEnv.reset takes no options: start poses are per swarm, not per "
                "robot; reset a single env with options instead"
            )
        if seed is None or isinstance(seed, (int, np.integer)):
            seeds: list[int | None] = [
                None if seed is None else int(seed) + k for k in range(self.copies)
            ]
        else:
            seeds = list(seed)
            if len(seeds) != self.copies:
                raise ValueError(
                    f"seed lists one seed per copy: got {len(seeds)} for {self.copies} copies"
                )
        for k, value in enumerate(seeds):  # checked here, so that no copy resets on a bad one
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
                raise ValueError(
                    f"seed of copy {k} must be an int >= 0 or None, got {value!r}"
                )
            seeds[k] = int(value)
        if isinstance(seed, (int, np.integer)):
            super().reset(seed=int(seed))  # np_random and np_random_seed follow the seed
        ends: list[CopyEnd | None] = self._pool.call("reset", list(enumerate(seeds)))
        obs, _, _, _, infos = self._gather(ends)
        return obs, infos

    def step(
        self, actions: Mapping[str, Any] | SwarmAction
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every copy once with one action row per sub-env.

        Args:
            actions: A dict with the action keys (``move``, ``broadcast``,
                ``belief``, ``put``, ``put_value``, ``get``, ``opinion``), each
                an array with one row per sub-env (a sample of
                ``action_space``), or a :class:`SwarmAction` of ``num_envs`` rows.

        Returns:
            Observations (M, D), rewards (M,), terminations (M,), truncations
            (M,) and the infos described in the module docstring.

        Raises:
            TypeError, KeyError, ValueError: For a malformed action, naming the
                field (and the robot and its copy for a value that is not finite);
                no copy steps then.
        """
        for key, field in zip(ACTION_KEYS, self._fields(actions), strict=True):
            self._shared[f"action_{key}"][:] = field
        ends: list[CopyEnd | None] = self._pool.call("step", list(range(self.copies)))
        return self._gather(ends)

    def _fields(self, actions: Mapping[str, Any] | SwarmAction) -> list[np.ndarray]:
        if isinstance(actions, SwarmAction):
            raw = [getattr(actions, key) for key in ACTION_KEYS]
        elif isinstance(actions, Mapping):
            missing = [key for key in ACTION_KEYS if key not in actions]
            extra = [key for key in actions if key not in ACTION_KEYS]
            if missing or extra:
                raise KeyError(
                    f"actions must have exactly the keys {list(ACTION_KEYS)}; missing "
                    f"{missing}, unknown {extra}"
                )
            raw = [actions[key] for key in ACTION_KEYS]
        else:
            raise TypeError(
                "SwarmVectorEnv.step takes a dict of action arrays (a sample of action_space) "
                f"or a SwarmAction, got {type(actions).__name__}"
            )
        # Validated here, for all copies at once, so a bad action steps no copy
        # (and leaves the workers running); the copies' own checks then pass.
        action = SwarmAction(*raw).validated(self._robot_names, self.keys)
        return [getattr(action, key) for key in ACTION_KEYS]

    def _gather(
        self, ends: list[CopyEnd | None]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        m = self.num_envs
        shared = self._shared
        obs = shared["obs"].copy()
        sizes = self.sizes
        rewards = np.repeat(shared["reward"], sizes)
        terminated = np.repeat(shared["terminated"], sizes)
        truncated = np.repeat(shared["truncated"], sizes)
        infos: dict[str, Any] = {}
        for key in ROBOT_INFO_KEYS:
            infos[key] = shared[key].copy()
            infos[f"_{key}"] = np.ones(m, np.bool_)
        infos["copy"] = self.copy_of_robot.copy()
        infos["_copy"] = np.ones(m, np.bool_)
        ended = [(k, end) for k, end in enumerate(ends) if end is not None]
        if not ended:
            return obs, rewards, terminated, truncated, infos
        mask = np.zeros(m, np.bool_)
        episode = np.full(m, None, dtype=object)
        for k, end in ended:
            a, b = int(self.offsets[k]), int(self.offsets[k + 1])
            mask[a:b] = True
            episode[a:b] = [end.episode] * (b - a)
        if self.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP:
            # The episode ended on this step; the copy resets on the next.
            infos.update(swarm_episode=episode, _swarm_episode=mask)
            return obs, rewards, terminated, truncated, infos
        final_obs = np.full(m, None, dtype=object)
        final: dict[str, Any] = {key: np.zeros_like(infos[key]) for key in ROBOT_INFO_KEYS}
        final["swarm_episode"] = episode
        for k, end in ended:
            a, b = int(self.offsets[k]), int(self.offsets[k + 1])
            assert end.final_obs is not None and end.final_robot_info is not None
            for row in range(a, b):
                final_obs[row] = end.final_obs[row - a]
            for key, values in zip(ROBOT_INFO_KEYS, end.final_robot_info, strict=True):
                final[key][a:b] = values
        for key in (*ROBOT_INFO_KEYS, "swarm_episode"):
            final[f"_{key}"] = mask.copy()
        infos.update(final_obs=final_obs, _final_obs=mask.copy(), final_info=final,
                     _final_info=mask.copy())  # fmt: skip
        return obs, rewards, terminated, truncated, infos

    def close_extras(self, **kwargs: Any) -> None:
        """Close the copies and stop the workers."""
        pool = getattr(self, "_pool", None)  # None when the constructor failed before it
        if pool is not None:
            pool.close()
