"""The PettingZoo boundary: the ParallelEnv, its drawing and its videos.

``from swarm_decision_env.env import SwarmDecisionEnv`` is the public path.
"""

from swarm_decision_env.env.parallel_env import BatchStep, SwarmDecisionEnv

__all__ = ["BatchStep", "SwarmDecisionEnv"]
