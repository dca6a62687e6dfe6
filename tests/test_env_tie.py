"""With rho_a == rho_b no zone is better: a consensus is not judged (correct is None)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.baselines import run_episode
from swarm_decision_env.spaces.actions import SwarmAction


def _declare(env, opinion: int):
    action = SwarmAction.idle(env.config.n_robots, env.config.stigmergy_keys)
    action.opinion = np.full(env.config.n_robots, opinion)
    return env.step_batch(action)


@pytest.mark.parametrize("opinion", [1, 2])
def test_a_consensus_on_a_tie_is_neither_correct_nor_wrong(opinion: int) -> None:
    env = swarm_decision_v0.parallel_env(n_robots=3, rho_a=0.5, rho_b=0.5, reward_correct=10.0,
                                         reward_wrong=-10.0)  # fmt: skip
    env.reset(seed=0)
    step = _declare(env, opinion)
    assert step.terminated and step.episode is not None
    assert step.episode["converged"] is True and step.episode["correct"] is None
    assert step.rewards == pytest.approx(env.config.reward_time)  # no bonus, no penalty


def test_a_worse_consensus_stays_wrong_and_no_consensus_stays_false() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=3, rho_a=0.9, rho_b=0.1)
    env.reset(seed=0)
    assert _declare(env, 2).episode["correct"] is False
    env = swarm_decision_v0.parallel_env(n_robots=3, max_cycles=1)
    env.reset(seed=0)
    assert _declare(env, 0).episode["correct"] is False


def test_consumers_count_a_tie_as_neither() -> None:
    from swarm_decision_env.study.report import summary_table
    from swarm_decision_env.training.compare import table

    result = run_episode("random", seed=0, n_robots=1, rho_a=0.5, rho_b=0.5, max_cycles=50)
    row = result.as_dict()
    assert row["correct"] is None
    text = table([{**row, "label": "random", "converged": True}])
    assert "| random | 0/1 | 0/1 |" in text

    flat = {**row.pop("env_kwargs"), **row, "label": "random", "converged": True, "error": None}
    frame = pd.DataFrame([flat])
    assert "n/a" in summary_table(frame)
