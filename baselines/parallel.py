"""Run many independent episodes on a local process pool, with a progress bar.

The small engine behind ``swarm-decision compare`` and the benchmark tables:
each :class:`EpisodeSpec` is one ``run_episode`` call; :func:`run_many` farms
them out to ``workers`` processes through the package's one episode runner
(:func:`swarm_decision_env.runners.episode_runner.run_jobs`) and returns the results
in the order they finished. Before any timed episode the kernels are compiled
or loaded once (:mod:`~swarm_decision_env.baselines.warmup`), so that the
results' ``wall_time_s`` holds no compile time.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from swarm_decision_env.baselines.evaluate import EpisodeResult, run_episode
from swarm_decision_env.baselines.warmup import distinct, warm_up, warm_worker
from swarm_decision_env.runners.episode_runner import run_jobs


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode to run.

    Attributes:
        policy: Registered policy name.
        seed: Episode seed.
        env_kwargs: Env keywords (``n_robots``, ``comm_range``, ...).
        policy_params: Policy constructor keywords.
    """

    policy: str
    seed: int
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    policy_params: dict[str, Any] = field(default_factory=dict)


def run_spec(spec: EpisodeSpec) -> EpisodeResult:
    """Run one episode described by ``spec`` (the pool's worker function)."""
    return run_episode(
        spec.policy, seed=spec.seed, policy_params=spec.policy_params, **spec.env_kwargs
    )


def run_many(
    specs: Sequence[EpisodeSpec],
    workers: int = 2,
    progress: bool = True,
    desc: str = "episodes",
    warm: bool = True,
) -> list[tuple[EpisodeSpec, EpisodeResult]]:
    """Run every spec, ``workers`` at a time; return (spec, result) in the order they finished.

    The pool is :func:`swarm_decision_env.runners.episode_runner.run_jobs`, the one
    that ``sweep`` and ``train-compare`` use.

    Args:
        specs: The episodes.
        workers: Worker processes (1 runs in this process, no pool).
        progress: Show a tqdm progress bar on stderr.
        desc: Label of the progress bar.
        warm: Compile or load the kernels first (saying so on stderr on a
            first run), in this process and in every worker, untimed.

    Raises:
        ValueError: If ``workers`` < 1.
        Exception: The first error an episode raised; the episodes not started
            yet are cancelled and those in flight ended at once.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers={workers!r} is out of range: allowed >= 1")
    settings = distinct((s.policy, s.policy_params, s.env_kwargs) for s in specs) if warm else []
    if settings:
        warm_up(settings)
    done: list[tuple[EpisodeSpec, EpisodeResult]] = []
    run_jobs(
        run_spec,
        specs,
        lambda spec, result: done.append((spec, result)),
        workers=workers,
        progress=progress,
        desc=desc,
        initializer=warm_worker if settings else None,
        initargs=(settings,) if settings else (),
    )
    return done
