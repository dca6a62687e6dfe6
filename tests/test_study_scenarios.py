"""The ``scenarios`` preset, its sweep rows, figures and report section."""

from __future__ import annotations

import dataclasses

import pandas as pd
import pytest

from swarm_decision_env.study.presets import preset
from swarm_decision_env.study.report import write_report
from swarm_decision_env.study.results import ResultsDir
from swarm_decision_env.study.runner import run_sweep
from swarm_decision_env.study.scenario_figures import scenario_rows, variant_of
from swarm_decision_env.study.spec import PolicyEntry


def test_the_scenarios_preset_covers_every_variant() -> None:
    spec = preset("scenarios")
    tasks = spec.validate()
    assert len(tasks) == 216
    points = pd.DataFrame([{**t.env, "policy": t.policy} for t in tasks]).astype(object).fillna("")
    assert sorted(points["n_robots"].unique()) == [20, 60]
    assert set(points["policy"]) == {"honey_bee", "stigmergy", "division_of_labor"}
    shares = points.loc[points["stubborn_share"] != "", "stubborn_share"]
    assert sorted(set(shares)) == [0.0, 0.05, 0.1, 0.2]
    assert set(points["site_changes"]) == {"", "200:0.1:0.9"}
    assert set(points["failures"]) == {"", "crash:0.1@10"}


def test_variants_are_read_from_the_env_columns() -> None:
    assert variant_of(pd.Series({"stubborn_share": 0.0})) == "stubborn"
    assert variant_of(pd.Series({"stubborn_share": 0.1})) == "stubborn"
    assert variant_of(pd.Series({"site_changes": "1.0:0.1:0.9"})) == "swap"
    assert variant_of(pd.Series({"failures": "crash:1@0.0"})) == "crash"
    assert variant_of(pd.Series({"failures": "crash:1@0.0", "stubborn_share": 0.1})) is None


@pytest.fixture(scope="module")
def small_sweep(tmp_path_factory: pytest.TempPathFactory):
    """A few seconds of the scenarios preset: N = 6, 2 seeds, 60 s, events early."""
    full = preset("scenarios")
    small = []
    for p in full.policies:
        env = dict(p.env)
        if "site_changes" in env:
            env["site_changes"] = "20:0.1:0.9"
        if "failures" in env:
            env["failures"] = "crash:0.2@2"
        if "stubborn_share" in env:
            env["stubborn_share"] = [0.0, 0.2]
        small.append(PolicyEntry(p.name, label=p.label, env=env))
    spec = dataclasses.replace(
        full, policies=tuple(small), env={"n_robots": 6, "max_cycles": 600}, seeds=(0, 1)
    )
    out = tmp_path_factory.mktemp("scenarios")
    run_sweep(spec, out, workers=1, progress=False)
    return out


def test_scenario_rows_carry_the_scenario_columns(small_sweep) -> None:
    df = scenario_rows(ResultsDir(small_sweep).read())
    assert df["error"].isna().all()
    healthy = df[(df["variant"] == "stubborn") & (df["stubborn_share"] == 0.0)]
    assert healthy["stubborn_robots"].isna().all()  # no scenario: the columns stay null
    stubborn = df[df["stubborn_share"] == 0.2]
    assert (stubborn["stubborn_robots"] == 1).all() and (stubborn["voters"] == 5).all()
    crash = df[df["variant"] == "crash"]
    assert (crash["failed_robots"] == 1).all()
    swap = df[df["variant"] == "swap"]
    assert (swap["site_changes_done"] == 1).all() and swap["site_change_log"].notna().all()
    assert swap["declared_better_log"].notna().all()


def test_the_report_has_the_scenario_figures_and_section(small_sweep) -> None:
    text = write_report(small_sweep).read_text()
    for name in ("scenario_stubborn", "scenario_swap", "scenario_crash"):
        assert (small_sweep / "figures" / f"{name}.png").is_file()
        assert f"figures/{name}.png" in text
    assert "## Scenarios beyond the study" in text
    for heading in ("### Stubborn robots", "### Sites that swap qualities", "### Crashed robots"):
        assert heading in text
    section = text[text.index("## Scenarios beyond the study") :]
    # Three statements, each judged per strategy (3) and N (1).
    assert section.count("**holds**") + section.count("**does not hold**") == 9
    assert "**Warning:**" not in text  # the study's tables see only rows without a scenario
