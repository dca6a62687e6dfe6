"""The study harness: sweeps, results, congestion maps, figures and the report.

``swarm-decision sweep --preset paper --out results/`` runs the study's grid;
``swarm-decision plot results/`` and ``swarm-decision report results/`` turn
the results into figures and a Markdown report (see ``docs/study.md``).
"""

from __future__ import annotations

from swarm_decision_env.study.presets import PRESETS, preset
from swarm_decision_env.study.results import ResultsDir, ResultsError
from swarm_decision_env.study.runner import SweepSummary, run_sweep
from swarm_decision_env.study.spec import MapSpec, PolicyEntry, SpecError, SweepSpec, load_spec

__all__ = [
    "PRESETS",
    "MapSpec",
    "PolicyEntry",
    "ResultsDir",
    "ResultsError",
    "SpecError",
    "SweepSpec",
    "SweepSummary",
    "load_spec",
    "preset",
    "run_sweep",
]
