"""Versioned entry point of the swarm decision environment (v0).

``parallel_env(**kwargs)`` is the PettingZoo ParallelEnv; ``raw_env`` its AEC
form through ``parallel_to_aec``; ``env`` adds the usual out-of-bounds and
order-enforcing wrappers. Bump the suffix when behaviour changes.
"""

from __future__ import annotations

from typing import Any

from pettingzoo.utils import wrappers
from pettingzoo.utils.conversions import parallel_to_aec
from pettingzoo.utils.env import AECEnv

from swarm_decision_env.env import SwarmDecisionEnv


def parallel_env(**kwargs: Any) -> SwarmDecisionEnv:
    """Return the ParallelEnv; every keyword is a field of ``EnvConfig``."""
    return SwarmDecisionEnv(**kwargs)


def raw_env(**kwargs: Any) -> AECEnv:
    """Return the AEC form of the env (``parallel_to_aec``)."""
    return parallel_to_aec(parallel_env(**kwargs))


def env(**kwargs: Any) -> AECEnv:
    """Return the AEC env with the out-of-bounds and order-enforcing wrappers."""
    aec = raw_env(**kwargs)
    aec = wrappers.AssertOutOfBoundsWrapper(aec)
    return wrappers.OrderEnforcingWrapper(aec)


def _register() -> None:
    # PettingZoo 1.27 has no env registry; newer versions may (pettingzoo.utils.env_registry).
    try:
        from pettingzoo.utils import env_registry
    except ImportError:
        return
    register = getattr(env_registry, "register", None)
    if callable(register):
        register("swarm_decision_v0", f"{__name__}:parallel_env")


_register()

__all__ = ["env", "parallel_env", "raw_env"]
