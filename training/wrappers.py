"""The learnable interface: a PettingZoo ParallelEnv wrapper around the env.

:class:`LearnableSwarmEnv` wraps :class:`~swarm_decision_env.env.parallel_env.SwarmDecisionEnv`
(pass an env, ``LearnableSwarmEnv(env)``, or its keywords,
``LearnableSwarmEnv(n_robots=24)``; both pickle through ``EzPickle``) and
changes only the interface a network learns on:

- observations: the on-board features of :mod:`swarm_decision_env.training.features`;
- actions: a flat mode of :mod:`swarm_decision_env.training.modes`, each
  decision held for ``decision_period`` ticks (one step of the wrapper);
- rewards: the env's team reward summed over those ticks, plus optional
  per-robot shaping terms, per tick: ``reward_undecided`` while the robot
  declares no opinion and ``reward_opinion_wrong`` while it declares the
  worse zone (ground truth is used for the reward only, never observed).
  Make the wrong term the more negative one: if a guess cost no more than
  staying undecided, an uninformed robot would guess, and a deterministic
  policy makes every robot guess the same zone on the first tick;
- tasks: ``rho_pairs`` draws the two zones' fill ratios per episode from a
  list, so that "always declare A" is not a solution (the light is always
  above zone A; a robot must sample the floor to tell the zones apart), and
  ``comm_ranges`` draws the radio range R per episode from a list.

Every robot lives all episode and every robot has the same spaces, as the
batched vec env (and PettingZoo-to-vec adapters such as SuperSuit's)
require. The last step's infos carry the env's episode metrics under
``"swarm_episode"`` and SB3's ``"TimeLimit.truncated"`` flag, so PPO
bootstraps truncated episodes.
``state()`` and ``state_space`` are the wrapped env's global state, for a
centralised critic. :meth:`LearnableSwarmEnv.reset_arrays` and
:meth:`LearnableSwarmEnv.step_arrays` are the same steps on arrays (one row
per robot), the path of the batched training vec env.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle, seeding
from pettingzoo import ParallelEnv

from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.core.constants import OPINION_UNDECIDED, other_site
from swarm_decision_env.core.validation import check_float
from swarm_decision_env.env.parallel_env import SwarmDecisionEnv
from swarm_decision_env.training.features import FeatureLayout
from swarm_decision_env.training.modes import Controller, action_space


def _check_pairs(rho_pairs: Sequence[Sequence[float]] | None) -> list[tuple[float, float]] | None:
    if rho_pairs is None:
        return None
    pairs = [tuple(float(v) for v in pair) for pair in rho_pairs]
    if not pairs or any(len(p) != 2 or not all(0.0 <= v <= 1.0 for v in p) for p in pairs):
        raise ValueError(
            f"rho_pairs={rho_pairs!r} must be a non-empty list of (rho_a, rho_b) in [0, 1]"
        )
    return [(p[0], p[1]) for p in pairs]


def _check_ranges(comm_ranges: Sequence[float] | None) -> list[float] | None:
    if comm_ranges is None:
        return None
    try:
        ranges = [float(r) for r in comm_ranges]
    except (TypeError, ValueError):
        ranges = []
    if not ranges or not all(math.isfinite(r) and r > 0.0 for r in ranges):
        raise ValueError(
            f"comm_ranges={comm_ranges!r} must be a non-empty list of radio ranges > 0 (metres)"
        )
    return ranges


@dataclass
class WrapperStep:
    """One wrapper step (one decision) for all robots, as arrays.

    Attributes:
        features: float32, shape (N, F): the features after the step.
        rewards: float64, shape (N,): each robot's reward summed over the step's ticks.
        terminated: The episode ended on a consensus.
        truncated: The episode hit ``max_cycles``.
        episode: The env's episode metrics on the last step, else None.
    """

    features: np.ndarray
    rewards: np.ndarray
    terminated: bool
    truncated: bool
    episode: dict[str, Any] | None


def _given_env(env: Any, env_kwargs: dict[str, Any]) -> SwarmDecisionEnv | None:
    if env is None:
        return None
    inner = getattr(env, "unwrapped", env)
    if not isinstance(inner, SwarmDecisionEnv):
        raise TypeError(
            f"LearnableSwarmEnv wraps a SwarmDecisionEnv (or takes its keywords), "
            f"got {type(env).__name__}; a mode is a keyword: mode='goal'"
        )
    if env_kwargs:
        raise TypeError(f"pass either an env or env keywords, not both (got {sorted(env_kwargs)})")
    return inner


class LearnableSwarmEnv(ParallelEnv, EzPickle):
    """The env behind a flat, learnable interface (features in, modes out).

    Args:
        env: The env to wrap (default: one built from ``env_kwargs``). With
            ``rho_pairs``, the pairs other than its own run on copies of it
            with those fill ratios.
        mode: ``"primitives"`` (MultiDiscrete) or ``"goal"`` (Box); see
            :mod:`swarm_decision_env.training.modes`.
        decision_period: Env ticks per wrapper step (each decision is held).
        samples: S_T of the features' running sample means.
        avoidance: Collision avoidance under the goal mode's vector.
        reward_undecided: Per-robot reward per tick with no declared opinion.
        reward_opinion_wrong: Per-robot reward per tick declaring the worse zone.
        rho_pairs: Per-episode (rho_a, rho_b) drawn uniformly from this list
            (None: the env's own ``rho_a``, ``rho_b``).
        comm_ranges: Per-episode radio range R (m) drawn uniformly from this
            list, after the pair (None: the env's own ``comm_range``). The env
            of each (pair, range) is built on first use and kept.
        **env_kwargs: Keywords of the env (:class:`EnvConfig`) when no ``env``
            is given; unknown names raise ``TypeError``.

    Raises:
        TypeError: For an ``env`` that is not a :class:`SwarmDecisionEnv`,
            or an ``env`` together with env keywords.
    """

    metadata = {
        "render_modes": ["human", "rgb_array"],
        "render_fps": 10,
        "name": "swarm_decision_learnable_v0",
    }

    def __init__(
        self,
        env: SwarmDecisionEnv | None = None,
        *,
        mode: str = "primitives",
        decision_period: int = 10,
        samples: int = 50,
        avoidance: bool = True,
        reward_undecided: float = 0.0,
        reward_opinion_wrong: float = 0.0,
        rho_pairs: Sequence[Sequence[float]] | None = None,
        comm_ranges: Sequence[float] | None = None,
        **env_kwargs: Any,
    ) -> None:
        EzPickle.__init__(
            self, env, mode=mode, decision_period=decision_period, samples=samples,
            avoidance=avoidance, reward_undecided=reward_undecided,
            reward_opinion_wrong=reward_opinion_wrong, rho_pairs=rho_pairs,
            comm_ranges=comm_ranges, **env_kwargs,
        )  # fmt: skip
        check_float("reward_undecided", reward_undecided, -math.inf)
        check_float("reward_opinion_wrong", reward_opinion_wrong, -math.inf)
        given = _given_env(env, env_kwargs)
        base = given.config if given is not None else EnvConfig.from_kwargs(**env_kwargs)
        pairs = _check_pairs(rho_pairs) or [(base.rho_a, base.rho_b)]
        self.rho_pairs = pairs
        self.comm_ranges = _check_ranges(comm_ranges)
        self._kwargs = base.as_kwargs() if given is not None else dict(env_kwargs)
        for r in self.comm_ranges or []:  # each range within the env's limits, before any episode
            EnvConfig.from_kwargs(**{**self._kwargs, "comm_range": r})
        own = (base.rho_a, base.rho_b, base.comm_range)
        self._envs: dict[tuple[float, float, float], SwarmDecisionEnv] = {}
        if given is not None:
            self._envs[own] = given
        self.env = self.env_for(pairs[0], self.comm_ranges[0] if self.comm_ranges else None)
        self.state_space = self.env.state_space
        self.controller = Controller(mode, decision_period, samples, avoidance)
        self.mode = mode
        self.reward_undecided = float(reward_undecided)
        self.reward_opinion_wrong = float(reward_opinion_wrong)
        self.features_layout = FeatureLayout(base.stigmergy_keys)
        self.possible_agents = list(self.env.possible_agents)
        self.agents: list[str] = []
        self.render_mode = base.render_mode
        self._rng, _ = seeding.np_random(None)
        self._better = 0

    @property
    def envs(self) -> list[SwarmDecisionEnv]:
        """The envs built so far, one per (pair, range) drawn."""
        return list(self._envs.values())

    def env_for(
        self, pair: tuple[float, float], comm_range: float | None = None
    ) -> SwarmDecisionEnv:
        """Return the env of fill ratios ``pair`` and radio range ``comm_range``, built once.

        ``comm_range`` None keeps the wrapped env's own range.
        """
        overrides: dict[str, Any] = {"rho_a": pair[0], "rho_b": pair[1]}
        if comm_range is not None:
            overrides["comm_range"] = comm_range
        kwargs = {**self._kwargs, **overrides}
        key = (pair[0], pair[1], float(kwargs.get("comm_range", EnvConfig().comm_range)))
        if key not in self._envs:
            self._envs[key] = SwarmDecisionEnv(**kwargs)
        return self._envs[key]

    @property
    def unwrapped(self) -> SwarmDecisionEnv:
        """The wrapped env of the current episode."""
        return self.env

    # One space object per agent, as PettingZoo asks, cached on the instance:
    # functools.cache on a method would keep every wrapper (and its env) alive.
    def observation_space(self, agent: str) -> spaces.Box:
        """Return the feature space of ``agent``."""
        cache: dict[str, spaces.Box] = self.__dict__.setdefault("_observation_spaces", {})
        if agent not in cache:
            cache[agent] = self.features_layout.space()
        return cache[agent]

    def action_space(self, agent: str) -> spaces.Space:
        """Return the mode's action space of ``agent``."""
        cache: dict[str, spaces.Space] = self.__dict__.setdefault("_action_spaces", {})
        if agent not in cache:
            cache[agent] = action_space(self.mode)
        return cache[agent]

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """Start an episode; ``seed`` fixes the task draw and the env's own seed."""
        features = self.reset_arrays(seed=seed, options=options)
        return self._split(features), {a: {} for a in self.agents}

    def reset_arrays(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> np.ndarray:
        """Start an episode as :meth:`reset` does; return the features (N, F)."""
        if seed is not None:
            self._rng, _ = seeding.np_random(seed)
        pair = self.rho_pairs[int(self._rng.integers(len(self.rho_pairs)))]
        ranges = self.comm_ranges
        comm_range = ranges[int(self._rng.integers(len(ranges)))] if ranges else None
        self.env = self.env_for(pair, comm_range)
        batch = self.env.reset_batch(seed=int(self._rng.integers(2**31 - 1)), options=options)
        self._better = self.env.task.better_zone()
        features = self.controller.reset(self.env.layout, batch.observations)
        self.agents = list(self.possible_agents)
        return features

    def step(
        self, actions: dict[str, Any]
    ) -> tuple[
        dict[str, np.ndarray],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """Hold every robot's decision for ``decision_period`` ticks (or to the end)."""
        if not self.agents:
            return {}, {}, {}, {}, {}
        agents = self.agents
        try:
            stacked = np.stack([np.asarray(actions[a], np.float64) for a in agents])
        except KeyError as err:
            raise KeyError(
                f"no action for {err.args[0]}: step() needs one for every robot"
            ) from None
        out = self.step_arrays(stacked)
        infos: dict[str, dict[str, Any]] = {a: {} for a in agents}
        if out.episode is not None:
            for info in infos.values():
                info["swarm_episode"] = dict(out.episode)
                info["TimeLimit.truncated"] = out.truncated
        return (
            self._split(out.features),
            dict(zip(agents, out.rewards.tolist(), strict=True)),
            dict.fromkeys(agents, out.terminated),
            dict.fromkeys(agents, out.truncated),
            infos,
        )

    def step_arrays(self, actions: np.ndarray) -> WrapperStep:
        """Step as :meth:`step` does, with one action row per robot (N, A).

        Raises:
            RuntimeError: If the episode has ended (call :meth:`reset_arrays`).
        """
        if not self.agents:
            raise RuntimeError("the episode has ended: call reset_arrays() first")
        ctrl = self.controller
        ctrl.decide(actions)
        rewards = np.zeros(len(self.agents), np.float64)
        while True:
            step = self.env.step_batch(ctrl.act())
            rewards += step.rewards
            if self._better:
                worse = other_site(self._better)
                rewards += self.reward_undecided * (step.opinion == OPINION_UNDECIDED)
                rewards += self.reward_opinion_wrong * (step.opinion == worse)
            ctrl.observe(step.observations)
            if step.episode is not None or ctrl.due():
                break
        if step.episode is not None:
            self.agents = []
        return WrapperStep(
            ctrl.features, rewards, bool(step.terminated), bool(step.truncated),
            dict(step.episode) if step.episode is not None else None,
        )  # fmt: skip

    def state(self) -> np.ndarray:
        """Return the wrapped env's global state (see :mod:`swarm_decision_env.spaces.state`)."""
        return self.env.state()

    def _split(self, features: np.ndarray) -> dict[str, np.ndarray]:
        return dict(zip(self.possible_agents, features, strict=True))

    def render(self) -> np.ndarray | None:
        """Render the wrapped env."""
        return self.env.render()

    def close(self) -> None:
        """Close every wrapped env."""
        for env in self.envs:
            env.close()
