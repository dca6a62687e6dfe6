"""Run many independent episodes on a local process pool, with a progress bar.

The small engine behind ``swarm-decision compare`` and the benchmark tables:
each :class:`EpisodeSpec` is one ``run_episode`` call; :func:`run_many` farms
them out to ``workers`` processes (``concurrent.futures``) and yields the
results as they finish. Before any timed episode the kernels are compiled
or loaded once (:mod:`~swarm_decision_env.baselines.warmup`), so that the
results' ``wall_time_s`` holds no compile time.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from concurrent.futures import as_completed
from dataclasses import dataclass, field
from typing import Any

from tqdm import tqdm

from swarm_decision_env.baselines.evaluate import EpisodeResult, run_episode
from swarm_decision_env.baselines.warmup import distinct, warm_up, warm_worker
from swarm_decision_env.workers import kill_workers, process_pool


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
) -> Iterator[tuple[EpisodeSpec, EpisodeResult]]:
    """Run every spec, ``workers`` at a time; yield (spec, result) as each finishes.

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
            yet are cancelled (also when the caller stops iterating early).
    """
    if workers < 1:
        raise ValueError(f"workers={workers!r} is out of range: allowed >= 1")
    settings = distinct((s.policy, s.policy_params, s.env_kwargs) for s in specs) if warm else []
    if settings:
        warm_up(settings)
    bar = tqdm(total=len(specs), desc=desc, disable=not progress, unit="ep")
    try:
        if workers == 1:
            for spec in specs:
                result = run_spec(spec)
                bar.update()
                yield spec, result
            return
        workers = max(1, min(workers, len(specs)))
        initargs: tuple[Any, ...] = (settings,) if settings else ()
        pool = process_pool(
            workers, initializer=warm_worker if settings else None, initargs=initargs
        )  # workers die with this process and ignore Ctrl-C
        finished = False
        try:
            futures = {pool.submit(run_spec, spec): spec for spec in specs}
            for future in as_completed(futures):
                bar.update()
                yield futures[future], future.result()
            finished = True
        finally:
            if finished:
                pool.shutdown(wait=True)
            else:
                # An episode that raised, Ctrl-C or a caller that stops iterating:
                # cancel the episodes not started and end those in flight at once.
                kill_workers(pool)
    finally:
        bar.close()
