"""Display names of policies in tables and figures.

Results keep registry names (``honey_bee``); figures and reports show the
study's names ("Honey Bee"). A label the study does not know (a sweep's own
``label``) is shown as it is.
"""

from __future__ import annotations

from swarm_decision_env.core.constants import STRATEGIES

STRATEGY_ORDER = STRATEGIES  # the study's order, the one tables and figures follow
DISPLAY_NAMES = {
    "honey_bee": "Honey Bee",
    "stigmergy": "Stigmergy",
    "division_of_labor": "Division of Labor",
    "random": "Random",
    "learned": "Learned",
}


def display_name(label: str) -> str:
    """Return the name to show for a policy label (the label itself if unknown)."""
    return DISPLAY_NAMES.get(label, label)
