"""swarm_decision_env: the collective decision study of Soma et al. as a PettingZoo env.

Use ``from swarm_decision_env import swarm_decision_v0`` then
``swarm_decision_v0.parallel_env(n_robots=60, comm_range=0.4)``.
"""

from __future__ import annotations

from swarm_decision_env.core import jit_cache

jit_cache.configure()  # before any kernel is defined: numba reads the folder then

from swarm_decision_env import swarm_decision_v0  # noqa: E402
from swarm_decision_env.config.env_config import EnvConfig  # noqa: E402
from swarm_decision_env.env.parallel_env import BatchStep, SwarmDecisionEnv  # noqa: E402
from swarm_decision_env.spaces.actions import SwarmAction  # noqa: E402
from swarm_decision_env.spaces.observation import ObservationLayout  # noqa: E402
from swarm_decision_env.tasks import DecisionTask, ScenarioTask  # noqa: E402
from swarm_decision_env.vector import SwarmVectorEnv  # noqa: E402

__version__ = "0.1.0"

__all__ = [
    "BatchStep",
    "DecisionTask",
    "EnvConfig",
    "ObservationLayout",
    "ScenarioTask",
    "SwarmAction",
    "SwarmDecisionEnv",
    "SwarmVectorEnv",
    "__version__",
    "swarm_decision_v0",
]
