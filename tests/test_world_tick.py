"""The world's fused tick equals its parts called one by one, bit for bit."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from swarm_decision_env.actions import SwarmAction
from swarm_decision_env.env import BatchStep, SwarmDecisionEnv

FIELDS = ("observations", "rewards", "terminated", "truncated", "avoiding", "contact",
          "conflicts", "opinion", "zone", "position", "heading")  # fmt: skip


def _actions(n: int, keys: int, ticks: int) -> list[SwarmAction]:
    rng = np.random.default_rng(11)
    return [
        SwarmAction(
            move=rng.uniform(-1.0, 1.0, (n, 2)), broadcast=rng.integers(0, 3, n),
            belief=rng.random(n), put=rng.random((n, keys)) < 0.3,
            put_value=rng.random((n, keys)), get=rng.random((n, keys)) < 0.3,
            opinion=np.zeros(n, np.int8),
        )  # fmt: skip
        for _ in range(ticks)
    ]


def _rollout(kwargs: dict[str, Any], by_parts: bool, ticks: int = 120) -> list[BatchStep]:
    env = SwarmDecisionEnv(max_cycles=10**6, **kwargs)
    env.reset_batch(seed=4)
    assert env.world is not None
    if by_parts:
        env.world.step = env.world.step_by_parts  # type: ignore[method-assign]
    actions = _actions(env.config.n_robots, env.config.stigmergy_keys, ticks)
    return [env.step_batch(action) for action in actions]


@pytest.mark.parametrize(
    "kwargs",
    [
        {"n_robots": 20, "physics": "fast", "comm_range": 1.2},
        {"n_robots": 12, "physics": "pymunk", "packet_loss": 0.3, "floor": "tiles"},
        {"n_robots": 16, "physics": "fast", "profile": "study", "failures": "mute:3@1+crash:2@2",
         "conflict_handler": "min_value"},  # fmt: skip
    ],
    ids=["fast", "pymunk-loss-tiles", "study-failures-min"],
)
def test_fused_tick_equals_the_parts(kwargs: dict[str, Any]) -> None:
    fused = _rollout(kwargs, by_parts=False)
    parts = _rollout(kwargs, by_parts=True)
    assert any(s.conflicts.any() for s in fused)  # the stigmergy path was exercised
    for tick, (a, b) in enumerate(zip(fused, parts, strict=True)):
        for field in FIELDS:
            np.testing.assert_array_equal(
                getattr(a, field), getattr(b, field), err_msg=f"{field} at tick {tick}"
            )
