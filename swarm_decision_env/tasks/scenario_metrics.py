"""The scenario measures of one episode as flat, nullable columns of a results row.

:class:`~swarm_decision_env.tasks.scenarios.ScenarioTask` reports its measures in
the episode info's ``"scenario"`` dict (per change, per second);
:func:`scenario_row` flattens them into the scalar columns a sweep row holds,
all None for an episode without a scenario.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any


@dataclass(frozen=True)
class ScenarioRow:
    """The scenario columns of a results row (each None without a scenario).

    Attributes:
        stubborn_robots: Stubborn robots in the swarm.
        failed_robots: Robots failed by the end (crashed, mute or motor).
        voters: Robots that counted in the consensus at the end.
        site_changes_done: Site changes that happened before the end.
        reconverged: Whether the swarm re-converged after every change
            (None without site changes).
        reconvergence_s: Seconds from the last change to the first consensus
            on the new better site (None if never, or no change).
        final_declared_better: Share of voters declaring the better site on
            the last full second.
        site_change_log: The per-change record (time, ratios, re-convergence
            time) as JSON.
        declared_better_log: The share of voters declaring the better site,
            once per simulated second, as a JSON list (NaN as null).
    """

    stubborn_robots: int | None = None
    failed_robots: int | None = None
    voters: int | None = None
    site_changes_done: int | None = None
    reconverged: bool | None = None
    reconvergence_s: float | None = None
    final_declared_better: float | None = None
    site_change_log: str | None = None
    declared_better_log: str | None = None


def scenario_columns() -> list[str]:
    """The names of the scenario columns, in schema order."""
    return [f.name for f in fields(ScenarioRow)]


def scenario_row(summary: Mapping[str, Any] | None) -> dict[str, Any]:
    """Flatten an episode's ``"scenario"`` info into the scenario columns.

    Args:
        summary: ``episode["scenario"]``, or None for an episode without one.

    Returns:
        A dict with every column of :class:`ScenarioRow`.
    """
    if summary is None:
        return asdict(ScenarioRow())
    changes = list(summary["site_changes"])
    declared = [v for v in summary["declared_better"] if v is not None]
    final = declared[-1] if declared and not math.isnan(declared[-1]) else None  # NaN: no better
    last = changes[-1]["reconvergence_s"] if changes else None
    return asdict(
        ScenarioRow(
            stubborn_robots=int(summary["stubborn"]),
            failed_robots=int(summary["crash"] + summary["mute"] + summary["motor"]),
            voters=int(summary["voters"]),
            site_changes_done=len(changes),
            reconverged=all(c["reconvergence_s"] is not None for c in changes) if changes else None,
            reconvergence_s=last,
            final_declared_better=final,
            site_change_log=json.dumps(changes) if changes else None,
            declared_better_log=json.dumps(
                [None if v is None or math.isnan(v) else v for v in summary["declared_better"]]
            ),
        )
    )
