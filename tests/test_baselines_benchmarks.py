"""The baseline benchmarks run on tiny settings and refuse bad input up front (issue 3)."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path
from types import ModuleType

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"


def _load(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_policy_throughput_times_live_episodes_even_for_one_robot() -> None:
    # A single robot's declared opinion is a consensus: the timed episode must not end.
    module = _load("policy_throughput")
    assert module.time_random(1, ticks=20, warmup=5, seed=0) > 0
    steps_per_s, act_us, _ = module.time_strategy("stigmergy", 1, ticks=20, warmup=5, seed=0)
    assert steps_per_s > 0 and act_us > 0


def test_convergence_table_refuses_an_unknown_strategy_before_running() -> None:
    # The pool would otherwise run every other episode of the table before the error showed.
    script = str(BENCHMARKS / "convergence_table.py")
    small = ["--n", "6", "--seeds", "1", "--max-cycles", "10"]  # quick even if it ran
    argv = [sys.executable, script, "--strategies", "ants", *small]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "invalid choice: 'ants'" in done.stderr
