"""Scripted baselines of the study and the one policy interface they share.

Installed as ``swarm_decision_env.baselines``: ``make(name, **params)`` builds
a policy, ``run_episode(name_or_policy, seed=..., **env_kwargs)`` evaluates it.
"""

from __future__ import annotations

from swarm_decision_env.baselines.division_of_labor import DivisionOfLabor
from swarm_decision_env.baselines.evaluate import EpisodeResult, run_episode
from swarm_decision_env.baselines.honey_bee import HoneyBee
from swarm_decision_env.baselines.policy import RandomPolicy, SwarmPolicy
from swarm_decision_env.baselines.registry import make, names, register
from swarm_decision_env.baselines.stigmergy import Stigmergy
from swarm_decision_env.core.constants import STRATEGIES

__all__ = [
    "STRATEGIES",
    "DivisionOfLabor",
    "EpisodeResult",
    "HoneyBee",
    "RandomPolicy",
    "Stigmergy",
    "SwarmPolicy",
    "make",
    "names",
    "register",
    "run_episode",
]
