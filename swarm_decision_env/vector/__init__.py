"""The Gymnasium vector env: every robot of K env copies is one sub-env.

``from swarm_decision_env.vector import SwarmVectorEnv`` is the public path.
"""

from swarm_decision_env.vector.vector_env import SwarmVectorEnv

__all__ = ["SwarmVectorEnv"]
