"""The ``learned`` preset, the learned-policy report section and its statements."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pandas as pd
import pytest

from swarm_decision_env.study.learned_findings import (
    comparison_table,
    has_learned,
    statements,
    with_correct_time,
)
from swarm_decision_env.study.presets import preset, shipped_model
from swarm_decision_env.study.spec import PolicyEntry


def test_the_learned_preset_is_the_documented_grid() -> None:
    spec = preset("learned")
    tasks = spec.validate()
    assert len(tasks) == 4 * 2 * 4 * 3 * 20  # policies x qualities x N x R x seeds
    points = pd.DataFrame([{**t.env, "label": t.label} for t in tasks])
    assert sorted(points["n_robots"].unique()) == [6, 20, 60, 150]
    assert sorted(points["comm_range"].unique()) == [0.4, 0.8, 1.2]
    hard = points[points["label"].str.endswith(".hard")]
    assert set(hard["rho_a"]) == {0.4} and set(hard["rho_b"]) == {0.6}
    assert len(hard) == len(points) / 2
    learned = [p for p in spec.policies if p.name == "learned"]
    assert {p.label for p in learned} == {"learned", "learned.hard"}
    assert all(Path(p.params["path"]) == shipped_model() for p in learned)
    assert shipped_model().exists(), "the preset's model is shipped with the package"


def _rows(
    label: str, n: int, times: list[float | None], avoid: float, conflicts: float,
    r: float = 0.8, correct: bool = True, rho: tuple[float, float] = (0.9, 0.1),
) -> list[dict]:  # fmt: skip
    return [
        {"label": label, "n_robots": n, "comm_range": r, "seed": i, "max_cycles": 12_000,
         "converged": t is not None, "correct": correct if t is not None else None,
         "convergence_time_s": t, "collision_time_per_robot_s": avoid,
         "conflicts_per_robot": conflicts, "bytes_per_robot": 100.0,
         "rho_a": rho[0], "rho_b": rho[1]}
        for i, t in enumerate(times)
    ]  # fmt: skip


def _frame(learned_time: float, learned_conflicts: float, hard_correct: int) -> pd.DataFrame:
    rows = []
    for n in (60, 150):
        rows += _rows("division_of_labor", n, [30.0, 40.0, 50.0], 10.0, 60.0)
        rows += _rows("learned", n, [learned_time] * 3, 5.0, learned_conflicts)
    for n in (6, 20, 60, 150):
        rows += _rows("learned.hard", n, [20.0] * hard_correct, 5.0, 1.0, rho=(0.4, 0.6))
        rows += _rows("learned.hard", n, [20.0] * (20 - hard_correct), 5.0, 1.0,
                      correct=False, rho=(0.4, 0.6))  # fmt: skip
    return pd.DataFrame(rows)


def test_statements_hold_when_the_learned_policy_beats_division_of_labor() -> None:
    verdicts = [v for _, v, _ in statements(_frame(20.0, 60.0, 19))]
    assert verdicts == ["holds"] * 4  # equal conflicts are allowed; 19/20 is 95 %


def test_statements_fail_where_the_learned_policy_does_not() -> None:
    verdicts = [v for _, v, _ in statements(_frame(45.0, 61.0, 18))]
    assert verdicts == ["does not hold", "holds", "does not hold", "does not hold"]


def test_a_wrong_consensus_counts_as_the_time_limit() -> None:
    df = pd.DataFrame(_rows("learned", 60, [3.0, 3.0], 1.0, 1.0, correct=False)
                      + _rows("learned", 60, [None], 1.0, 1.0))  # fmt: skip
    out = with_correct_time(df)
    assert list(out["correct_time_s"]) == [1200.0] * 3 and not out["correct_run"].any()


def test_missing_cells_are_not_measured() -> None:
    df = pd.DataFrame(_rows("learned", 20, [5.0], 1.0, 1.0) + _rows("stigmergy", 20, [9.0], 2, 2))
    assert has_learned(df)
    assert [v for _, v, _ in statements(df)] == ["not measured"] * 4
    table = comparison_table(df)
    assert [r[0] for r in table] == ["Stigmergy", "Learned"]  # the study's order, learned last
    assert not has_learned(df[df["label"] == "stigmergy"])


def test_the_report_has_the_learned_section(tmp_path) -> None:
    pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    from swarm_decision_env.study.report import write_report
    from swarm_decision_env.study.runner import run_sweep

    full = preset("learned")
    keep = [p for p in full.policies if p.name in ("division_of_labor", "learned")]
    small = dataclasses.replace(
        full, policies=tuple(PolicyEntry(p.name, p.label, p.params, p.env) for p in keep),
        env={"n_robots": 6, "comm_range": 0.8, "max_cycles": 300, "physics": "fast"},
        seeds=(0,),
    )  # fmt: skip
    run_sweep(small, tmp_path, workers=1, progress=False)
    text = write_report(tmp_path).read_text()
    assert "## Learned policy against the strategies" in text
    assert "### `hard`: rho = (0.4, 0.6)" in text and "### Statements" in text
    for name in ("fig3_learned", "fig3_learned_hard"):  # the learned policy as a fourth curve
        assert (tmp_path / "figures" / f"{name}.png").is_file()
        assert f"figures/{name}.png" in text
