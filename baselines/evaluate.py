"""Run one episode of a policy and return the study's metrics.

``run_episode("division_of_labor", seed=0, n_robots=24, comm_range=0.8)``
builds the env with the given keywords, resets it and the policy with the
same seed, steps through the array fast path until termination or
truncation, and returns an :class:`EpisodeResult`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

from swarm_decision_env.baselines.policy import SwarmPolicy
from swarm_decision_env.env.parallel_env import BatchStep, SwarmDecisionEnv
from swarm_decision_env.tasks.metrics import EpisodeMetrics


@dataclass
class EpisodeResult(EpisodeMetrics):
    """The outcome of one episode: the episode's :class:`EpisodeMetrics` and what ran it.

    Every metric of :class:`~swarm_decision_env.tasks.metrics.EpisodeMetrics`
    (``converged``, ``consensus``, ``correct``, ``convergence_time_s``,
    ``collision_time_per_robot_s``, ``conflicts_per_robot``, ``ticks``,
    ``bytes_per_robot``) is an attribute, as the episode info holds it, plus:

    Attributes:
        policy: Policy name.
        seed: Seed of the env and the policy.
        wall_time_s: Wall-clock seconds of the episode.
        env_kwargs: Every env keyword of the episode, defaults resolved.
        scenario: The scenario's measures (``episode["scenario"]``, see
            :class:`swarm_decision_env.tasks.scenarios.ScenarioTask`), None without one.
    """

    policy: str
    seed: int
    wall_time_s: float
    env_kwargs: dict[str, Any]
    scenario: dict[str, Any] | None = None

    @classmethod
    def from_episode(cls, episode: Mapping[str, Any], **run: Any) -> EpisodeResult:
        """Build it from an ``episode`` info dict and the run's fields (``policy``, ...)."""
        metrics = {f.name: episode[f.name] for f in fields(EpisodeMetrics)}
        return cls(**metrics, scenario=episode.get("scenario"), **run)

    def as_dict(self) -> dict[str, Any]:
        """Return the result as a flat dict."""
        return asdict(self)


def run_episode(
    policy: str | SwarmPolicy,
    *,
    seed: int = 0,
    policy_params: Mapping[str, Any] | None = None,
    on_step: Callable[[BatchStep], None] | None = None,
    env: SwarmDecisionEnv | None = None,
    **env_kwargs: Any,
) -> EpisodeResult:
    """Run one episode and return its metrics.

    Args:
        policy: A policy, or a name for :func:`swarm_decision_env.baselines.make`;
            a named strategy gets the env's active policy quirks (``profile``,
            ``quirks``) as its flags unless ``policy_params`` set them.
        seed: Seeds the env (placement, floor, packet loss) and the policy.
        policy_params: Constructor keywords when ``policy`` is a name.
        on_step: Called with every tick's :class:`BatchStep` (e.g. a recorder of
            congestion maps); it sees what the infos hold, nothing more.
        env: An env to reuse (then ``env_kwargs`` must be empty).
        **env_kwargs: Any keyword of the env (``n_robots``, ``comm_range``, ...).

    Returns:
        The episode's :class:`EpisodeResult`.

    Raises:
        TypeError: If ``policy_params`` come with a built policy, or ``env``
            with env keywords.
    """
    from swarm_decision_env.baselines.registry import make, quirk_params

    if not isinstance(policy, str) and policy_params:
        raise TypeError("policy_params apply to a policy name only: the policy is already built")
    if env is None:
        env = SwarmDecisionEnv(**env_kwargs)
    elif env_kwargs:
        raise TypeError("pass either env or env keywords, not both")
    if isinstance(policy, str):
        params = quirk_params(policy, env.config.active_quirks)
        params.update(policy_params or {})
        policy = make(policy, **params)
    start = time.perf_counter()
    step = env.reset_batch(seed=seed)
    policy.reset(env.possible_agents, env.layout, seed=seed)
    if on_step is not None:
        on_step(step)
    while step.episode is None:
        step = env.step_batch(policy.act(step.observations))
        if on_step is not None:
            on_step(step)
    wall = time.perf_counter() - start
    return EpisodeResult.from_episode(
        step.episode, policy=policy.name, seed=seed, wall_time_s=wall,
        env_kwargs=env.config.as_kwargs(),
    )  # fmt: skip
