"""The findings checks on synthetic results: each verdict follows the numbers."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from swarm_decision_env.study.findings import FAILS, FINDINGS, HOLDS, NO_DATA, check_all
from swarm_decision_env.study.presets import DOL_SIZES, HB_SIZES

LIMIT_S = 6000.0


def paper_like(seeds: int = 3) -> pd.DataFrame:
    """A table shaped like the paper's results (every finding holds)."""
    rows = []
    base = {"honey_bee": 600.0, "stigmergy": 200.0, "division_of_labor": 80.0}
    avoid = {"honey_bee": 300.0, "stigmergy": 100.0, "division_of_labor": 20.0}
    conflicts = {"honey_bee": 0.0, "stigmergy": 5.0, "division_of_labor": 20.0}
    for label, sizes in (
        ("honey_bee", HB_SIZES),
        ("stigmergy", HB_SIZES),
        ("division_of_labor", DOL_SIZES),
    ):
        for r in (0.4, 0.8, 1.2):
            for n in sizes:
                for seed in range(seeds):
                    u_shape = 1.0 + 0.5 * (np.log(n) - np.log(40.0)) ** 2
                    t = base[label] * u_shape - (100.0 * r if label == "honey_bee" else 0.0)
                    t += seed
                    converged = not (label == "honey_bee" and n >= 120 and r <= 0.8)
                    c = conflicts[label] * (1.0 + (r * n / 100.0 if label == "stigmergy" else 0))
                    rows.append(
                        {
                            "label": label,
                            "policy": label,
                            "comm_range": r,
                            "n_robots": n,
                            "seed": seed,
                            "max_cycles": int(LIMIT_S * 10),
                            "converged": converged,
                            "correct": converged,
                            "convergence_time_s": t if converged else None,
                            "collision_time_per_robot_s": avoid[label] * u_shape
                            - (50.0 * r if label == "honey_bee" else 0.0),
                            "conflicts_per_robot": c,
                            "error": None,
                        }
                    )
    return pd.DataFrame(rows)


def verdicts(df: pd.DataFrame) -> dict[str, str]:
    return {v.key: v.verdict for v in check_all(df)}


def test_every_finding_holds_on_paper_like_results() -> None:
    out = check_all(paper_like())
    assert [v.key for v in out] == [k for k, *_ in FINDINGS]
    assert {v.key: v.verdict for v in out} == {k: HOLDS for k, *_ in FINDINGS}
    for v in out:
        assert any(ch.isdigit() for ch in v.evidence), v.key  # numbers behind each verdict


def test_swapping_strategies_breaks_the_ordering_findings() -> None:
    df = paper_like()
    swap = {"honey_bee": "division_of_labor", "division_of_labor": "honey_bee"}
    df["label"] = df["label"].map(lambda s: swap.get(s, s))
    v = verdicts(df)
    assert v["faster_than_honey_bee"] == FAILS
    assert v["dol_lowest_time_avoidance"] == FAILS
    assert v["versioned_always_converge"] == FAILS  # the failing runs are now labelled DoL
    # HB (formerly DoL) never fails to converge
    assert v["honey_bee_dense_short_range"] == FAILS


def test_range_findings_follow_the_trend() -> None:
    df = paper_like()
    hb = df["label"] == "honey_bee"
    df.loc[hb, "convergence_time_s"] = df.loc[hb, "convergence_time_s"] + 400.0 * df.loc[
        hb, "comm_range"
    ]
    st = df["label"] == "stigmergy"
    df.loc[st, "conflicts_per_robot"] = 10.0 - df.loc[st, "comm_range"]
    v = verdicts(df)
    assert v["range_helps_honey_bee"] == FAILS
    assert v["range_raises_stigmergy_conflicts"] == FAILS


def test_range_helps_honey_bee_needs_the_avoidance_trend_too() -> None:
    df = paper_like()
    hb = df["label"] == "honey_bee"
    # time still falls with range, avoidance now rises with it
    df.loc[hb, "collision_time_per_robot_s"] = 100.0 + 50.0 * df.loc[hb, "comm_range"]
    verdict = next(v for v in check_all(df) if v.key == "range_helps_honey_bee")
    assert verdict.verdict == FAILS
    assert "avoidance time per robot" in verdict.evidence


def test_flat_time_is_not_u_shaped() -> None:
    df = paper_like()
    df["convergence_time_s"] = df["n_robots"].astype(float)  # rises with N: optimum at N min
    assert verdicts(df)["u_shaped_time"] == FAILS


def test_missing_data_is_said_so() -> None:
    df = paper_like()
    small = df[(df["label"] == "stigmergy") & (df["n_robots"] <= 10) & (df["comm_range"] == 0.8)]
    v = verdicts(small)
    assert v["faster_than_honey_bee"] == NO_DATA
    assert v["u_shaped_time"] == NO_DATA
    assert v["range_raises_stigmergy_conflicts"] == NO_DATA
    assert v["versioned_always_converge"] == HOLDS
    assert set(verdicts(df.iloc[:0]).values()) == {NO_DATA}


def test_nothing_converged_is_not_enough_data() -> None:
    df = paper_like()
    df["converged"] = False
    df["convergence_time_s"] = None
    v = verdicts(df)
    assert v["faster_than_honey_bee"] == NO_DATA
    assert v["dol_lowest_time_avoidance"] == NO_DATA
    assert v["u_shaped_time"] == NO_DATA
    assert v["range_helps_honey_bee"] == NO_DATA


def test_timeouts_under_a_shorter_limit_do_not_count_as_the_papers_failures() -> None:
    df = paper_like()
    df["max_cycles"] = 6000  # 600 s: a failed run might have converged within 6000 s
    verdict = next(v for v in check_all(df) if v.key == "honey_bee_dense_short_range")
    assert verdict.verdict == NO_DATA and "shorter than the paper's 6000 s" in verdict.evidence
    # the same for a Stigmergy run that timed out; a wrong consensus is evidence at any limit
    slow = df.index[df["label"] == "stigmergy"][:1]
    df.loc[slow, ["converged", "correct"]] = False
    assert verdicts(df)["versioned_always_converge"] == NO_DATA
    df.loc[slow, "converged"] = True
    assert verdicts(df)["versioned_always_converge"] == FAILS


@pytest.mark.parametrize("key", [k for k, *_ in FINDINGS])
def test_each_finding_has_a_title_and_source(key: str) -> None:
    entry = next(f for f in FINDINGS if f[0] == key)
    assert entry[1] and entry[2]
