"""What the swarm must achieve beside the world: the study's decision task, scenarios, metrics.

``DecisionTask`` (the study's) and ``ScenarioTask`` (sites that change,
robots that fail or lie) score a world each tick; a custom task subclasses
:class:`~swarm_decision_env.tasks.decision.DecisionTask`.
"""

from swarm_decision_env.tasks.decision import DecisionTask
from swarm_decision_env.tasks.scenarios import ScenarioTask

__all__ = ["DecisionTask", "ScenarioTask"]
