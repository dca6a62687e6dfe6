"""Compile (or load) the numba kernels before anything is timed.

The first run of a checkout compiles every kernel (about 30 s); later runs
load them from the cache (:mod:`swarm_decision_env.core.jit_cache`). Either way
the first episode in a process would pay for it, and its ``wall_time_s``
would say so. :func:`warm_up` runs a few ticks of each distinct setting
first, saying so on stderr when the kernels are not cached yet, so that the
timed episodes measure the simulation only.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from typing import Any, TextIO

from swarm_decision_env.core import jit_cache

WARMUP_TICKS = 20
# Keywords that change values, never the kernels compiled: one warm-up covers them all.
_VALUE_KEYWORDS = ("n_robots", "comm_range", "rho_a", "rho_b", "max_cycles", "packet_loss")

Setting = tuple[str, Mapping[str, Any], Mapping[str, Any]]  # policy, params, env keywords


def distinct(settings: Iterable[Setting]) -> list[Setting]:
    """Return one setting per (policy, params, kernel-relevant env keywords)."""
    seen: dict[str, Setting] = {}
    for policy, params, env in settings:
        shape = {k: v for k, v in env.items() if k not in _VALUE_KEYWORDS}
        key = json.dumps([policy, dict(params), shape], sort_keys=True, default=repr)
        seen.setdefault(key, (policy, params, env))
    return list(seen.values())


def _run_briefly(setting: Setting) -> None:
    from swarm_decision_env.baselines.evaluate import run_episode

    policy, params, env = setting
    run_episode(
        policy, seed=0, policy_params=dict(params) or None,
        **{**dict(env), "max_cycles": WARMUP_TICKS},
    )  # fmt: skip


def warm_up(settings: Iterable[Setting], stream: TextIO | None = None) -> bool:
    """Run :data:`WARMUP_TICKS` ticks of each distinct setting, untimed.

    Args:
        settings: (policy name, policy keywords, env keywords) of the episodes to come.
        stream: Where the first-run notice goes (stderr).

    Returns:
        True if the kernels were not cached (the notice was printed).
    """
    cold = jit_cache.compile_notice(stream)
    for setting in distinct(settings):
        _run_briefly(setting)
    return cold


def warm_worker(settings: list[Setting]) -> None:
    """Process-pool initializer: warm a worker up before its first timed episode.

    Cheap after :func:`warm_up` in the parent: a forked worker inherits the
    compiled kernels, a spawned one loads them from the cache.
    """
    for setting in settings:
        _run_briefly(setting)
