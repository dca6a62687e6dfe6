"""The study harness: sweeps, results, congestion maps, figures and the report.

``swarm-decision sweep --preset paper --out results/`` runs the study's grid;
``swarm-decision plot results/`` and ``swarm-decision report results/`` turn
the results into figures and a Markdown report (see ``docs/study.md``).

The names below are imported on first use, so that importing the package
(as the command line does to register its subcommands) needs nothing of the
``study`` extra; :mod:`.results`, :mod:`.figures` and :mod:`.report` need
pandas, pyarrow and matplotlib.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "PRESETS": "presets",
    "preset": "presets",
    "ResultsDir": "results",
    "ResultsError": "results",
    "SweepSummary": "runner",
    "run_sweep": "runner",
    "MapSpec": "spec",
    "PolicyEntry": "spec",
    "SpecError": "spec",
    "SweepSpec": "spec",
    "load_spec": "spec",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{module}"), name)


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])
