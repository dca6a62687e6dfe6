"""The throughput benchmark runs at every swarm size, the smallest included.

Random opinions make a small swarm agree by chance (two robots: 2 / 9 of the
ticks); the benchmark must keep timing a live episode, not crash in
``step_batch`` or time ``step`` calls that return nothing after the end.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "step_throughput.py"


def _load(name: str) -> Any:
    """Import the benchmark script ``benchmarks/<name>.py`` as a module."""
    spec = importlib.util.spec_from_file_location(name, SCRIPT.parent / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_benchmark_times_live_episodes_at_small_n() -> None:
    module = _load("step_throughput")
    rates = module.measure(2, ticks=60, substeps=1, physics="pymunk")
    assert set(rates) == {"dict", "batch", "pymunk"}
    assert all(rate > 0 for rate in rates.values())
    fast = module.measure(2, ticks=60, substeps=1, physics="fast")
    assert set(fast) == {"dict", "batch"} and all(rate > 0 for rate in fast.values())


def test_one_call_tick_benchmark_times_both_paths_at_small_n() -> None:
    module = _load("one_call_tick")
    figures = module.measure(3, "division_of_labor", rounds=2, chunk=5)
    assert figures["one_us"] > 0 and figures["separate_us"] > 0
    assert figures["q1"] <= figures["ratio"] <= figures["q3"]
