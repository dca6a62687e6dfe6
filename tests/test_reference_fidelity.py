"""The study's own stack as the target: the reference cells and a few fast checks of them.

``benchmarks/reference_fidelity.py`` runs every cell of the reference tables
(``benchmarks/reference/``) with 10 seeds; these tests load the same tables
and run a handful of cheap cells with 5 seeds, so that a change of the
dynamics that moves them out of the reference's range fails in CI.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from swarm_decision_env.baselines import run_episode
from swarm_decision_env.core.quirks import QUIRKS, study_quirks

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "reference_fidelity.py"


def _benchmark():
    spec = importlib.util.spec_from_file_location("reference_fidelity", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclass looks its module up there
    spec.loader.exec_module(module)
    return module


def test_reference_tables_load_with_every_cell() -> None:
    bench = _benchmark()
    published = bench.load_cells(bench.TABLES["published"][0])
    fixed = bench.load_cells(bench.TABLES["light-fixed"][0])
    assert len(published) == 12 and len(fixed) == 12
    for cell in published:
        assert len(cell.values["convergence_time_s"]) == 3
        has_stigmergy = cell.strategy != "honey_bee"
        assert bool(cell.values["conflicts_per_robot"]) == has_stigmergy
    assert set(bench.TABLES["published"][1]) == set(QUIRKS)
    assert set(bench.TABLES["light-fixed"][1]) == set(QUIRKS) - {"light_index"}


def test_in_range_rules() -> None:
    bench = _benchmark()
    ref = [40.0, 50.0, 60.0]
    assert bench.time_in_range(30.0, ref) and bench.time_in_range(75.0, ref)
    assert not bench.time_in_range(29.9, ref) and not bench.time_in_range(75.1, ref)
    assert bench.conflicts_in_range(2.0, [1.0, 4.0, 9.0]) is True
    assert bench.conflicts_in_range(1.9, [1.0, 4.0, 9.0]) is False
    assert bench.conflicts_in_range(5.0, [0.0, 0.0, 1.0]) is None


def test_verdicts_on_fewer_seeds_use_the_first_seeds_only() -> None:
    # The table prints its counts on seeds 0-9, 0-19, ... beside the full run, so
    # that a cell that goes in and out with our sampling shows it.
    bench = _benchmark()
    cell = bench.Cell("stigmergy", 6, 0.4, {
        "convergence_time_s": [40.0, 50.0, 60.0],
        "avoidance_time_per_robot_s": [4.0, 5.0, 6.0],
        "conflicts_per_robot": [1.0, 1.0, 1.0],
    })  # fmt: skip
    # Seeds 0-9 converge at 100 s (out of 30-75 s), seeds 10-29 at 50 s.
    ours = {("stigmergy", 6, 0.4): {
        "convergence_time_s": [100.0] * 10 + [50.0] * 20,
        "avoidance_time_per_robot_s": [5.0] * 30,
        "conflicts_per_robot": [1.0] * 30,
    }}  # fmt: skip
    (full,) = bench.judge([cell], ours)
    (first,) = bench.judge([cell], ours, 10)
    assert full["time_in"] and not first["time_in"]
    assert first["ours"]["convergence_time_s"][1] == 100.0
    lines = bench.seed_stability([full])
    assert lines == [
        "seeds 0-9: time in: 0/1, avoidance in: 1/1, conflicts in: 1/1",
        "seeds 0-19: time in: 1/1, avoidance in: 1/1, conflicts in: 1/1",
    ]


@pytest.mark.parametrize(
    ("table", "strategy", "n", "r"),
    [
        pytest.param("published", "division_of_labor", 24, 1.2, id="published-DoL-24-1.2"),
        pytest.param("published", "stigmergy", 6, 1.2, id="published-ST-6-1.2"),
        pytest.param("light-fixed", "division_of_labor", 24, 1.2, id="fixed-DoL-24-1.2"),
        pytest.param("light-fixed", "honey_bee", 6, 1.2, id="fixed-HB-6-1.2"),
    ],
)
def test_cheap_cells_lie_in_the_reference_range(
    table: str, strategy: str, n: int, r: float
) -> None:
    bench = _benchmark()
    path, quirks = bench.TABLES[table]
    (cell,) = [
        c for c in bench.load_cells(path)
        if (c.strategy, c.n_robots, c.comm_range) == (strategy, n, r)
    ]  # fmt: skip
    results = [
        run_episode(strategy, seed=seed, n_robots=n, comm_range=r, quirks=quirks, max_cycles=3000)
        for seed in range(5)
    ]
    times = [x.convergence_time_s if x.converged else math.inf for x in results]
    avoid = [x.collision_time_per_robot_s for x in results]
    assert bench.time_in_range(float(np.median(times)), cell.values["convergence_time_s"])
    assert bench.time_in_range(float(np.median(avoid)), cell.values["avoidance_time_per_robot_s"])


def _dol_time(seed: int, r: float, quirks: tuple[str, ...]) -> float | None:
    result = run_episode(
        "division_of_labor", seed=seed, n_robots=24, comm_range=r, quirks=quirks, max_cycles=2000
    )
    return result.convergence_time_s


@pytest.mark.parametrize("seed", [1, 2])
def test_division_of_labor_time_does_not_depend_on_range_under_the_light_bug(seed: int) -> None:
    # In the study's stack the swarm waits for the slowest zone-B sampler's batch,
    # which the light bug makes last at both ranges: the time is the same at 0.4 and
    # 1.2 m. With the light index corrected the range matters again.
    study = study_quirks()
    assert _dol_time(seed, 0.4, study) == _dol_time(seed, 1.2, study)
    fixed = study_quirks(("light_index",))
    assert _dol_time(seed, 0.4, fixed) != _dol_time(seed, 1.2, fixed)
