"""Versioned entry point of the swarm decision environment (v0).

``parallel_env(**kwargs)`` is the PettingZoo ParallelEnv; ``raw_env`` its AEC
form through ``parallel_to_aec``; ``env`` adds the usual out-of-bounds and
order-enforcing wrappers; ``vector_env`` is the Gymnasium vector env over
env copies, one sub-env per robot. Bump the suffix when behaviour changes.

Importing this module (any import of ``swarm_decision_env`` does) registers
both forms in PettingZoo's registry under ``swarm_decision_v0``::

    import pettingzoo
    import swarm_decision_env  # noqa: F401 - registers the env

    env = pettingzoo.make("parallel", "swarm_decision_v0", n_robots=60)
    aec = pettingzoo.make("aec", "swarm_decision_v0", n_robots=60)
"""

from __future__ import annotations

from typing import Any

from pettingzoo.utils import wrappers
from pettingzoo.utils.conversions import parallel_to_aec
from pettingzoo.utils.env import AECEnv

from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.core.validation import check_int
from swarm_decision_env.env.parallel_env import SwarmDecisionEnv
from swarm_decision_env.vector.vector_env import SwarmVectorEnv


def parallel_env(**kwargs: Any) -> SwarmDecisionEnv:
    """Return the ParallelEnv; every keyword is a field of ``EnvConfig``."""
    return SwarmDecisionEnv(**kwargs)


def vector_env(copies: int = 1, workers: int = 1, **kwargs: Any) -> SwarmVectorEnv:
    """Return a Gymnasium ``VectorEnv`` of ``copies`` swarms, every robot one sub-env.

    Args:
        copies: Env copies K, each of ``n_robots`` robots (default 20).
        workers: Processes the copies run in (1: this process).
        **kwargs: Every other ``EnvConfig`` field, shared by the copies.

    See :class:`swarm_decision_env.vector.vector_env.SwarmVectorEnv` (copies of
    different sizes, seeding, auto-reset, infos).
    """
    check_int("copies", copies, 1)
    n = kwargs.pop("n_robots", EnvConfig.n_robots)
    check_int("n_robots", n, 1)
    return SwarmVectorEnv([n] * copies, workers=workers, **kwargs)


def raw_env(**kwargs: Any) -> AECEnv:
    """Return the AEC form of the env (``parallel_to_aec``)."""
    return parallel_to_aec(parallel_env(**kwargs))


def env(**kwargs: Any) -> AECEnv:
    """Return the AEC env with the out-of-bounds and order-enforcing wrappers."""
    aec = raw_env(**kwargs)
    aec = wrappers.AssertOutOfBoundsWrapper(aec)
    return wrappers.OrderEnforcingWrapper(aec)


ENV_ID = "swarm_decision_v0"


def _register() -> None:
    """Register the parallel and AEC forms in PettingZoo's registry (PettingZoo >= 1.28).

    ``pettingzoo.make("parallel", "swarm_decision_v0", n_robots=60)`` then
    builds the env once ``swarm_decision_env`` has been imported (PettingZoo
    finds no third-party env by itself).
    """
    import pettingzoo
    from pettingzoo.env_registry.exceptions import PettingZooRegistryError

    for env_type, factory in (("parallel", "parallel_env"), ("aec", "env")):
        try:
            pettingzoo.spec(env_type, ENV_ID)
            continue  # registered already (a module reload)
        except PettingZooRegistryError:
            pettingzoo.register(env_type, ENV_ID, f"{__name__}:{factory}")


_register()

__all__ = ["ENV_ID", "env", "parallel_env", "raw_env", "vector_env"]
