"""The env's configuration: every keyword, validated, and the scenario keywords.

``from swarm_decision_env.config import EnvConfig`` is the public path.
"""

from swarm_decision_env.config.env_config import EnvConfig

__all__ = ["EnvConfig"]
