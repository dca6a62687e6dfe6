"""The study's avoidance predicate and the contact flag, as the env reports them in infos.

A robot is avoiding when its obstacle vector, the mean over the 8 sensors of
reading * (cos a, sin a), is at least 0.10 long or points more than 7.5 deg
off straight ahead (the study's collision avoidance, docs/baselines.md).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import idle

from swarm_decision_env.config.env_config import ROBOT_RADIUS
from swarm_decision_env.world.sensing.avoidance import avoiding, obstacle_vector


def _readings(**by_sensor: float) -> np.ndarray:
    p = np.zeros(8)
    for name, value in by_sensor.items():
        p[int(name[1:])] = value
    return p


@pytest.mark.parametrize(
    ("readings", "expected"),
    [
        pytest.param(_readings(), False, id="nothing-seen"),
        pytest.param(_readings(s0=0.7), False, id="ahead-short-0.0875"),
        pytest.param(_readings(s0=0.8), True, id="ahead-exactly-0.10"),
        pytest.param(_readings(s0=1.0), True, id="ahead-long-0.125"),
        pytest.param(_readings(s1=0.05), True, id="45deg-left-weak"),
        pytest.param(_readings(s7=0.05), True, id="45deg-right-weak"),
        pytest.param(_readings(s4=0.3), True, id="behind"),
        pytest.param(_readings(s0=0.7, s1=0.05, s7=0.05), False, id="ahead-symmetric-short"),
        pytest.param(_readings(s0=0.6, s1=0.14), True, id="ahead-8.1deg-off"),
        pytest.param(_readings(s0=0.6, s1=0.12), False, id="ahead-7.1deg-off"),
    ],
)
def test_avoidance_predicate(readings: np.ndarray, expected: bool) -> None:
    assert bool(avoiding(readings)) is expected
    v = obstacle_vector(readings)
    length, angle = math.hypot(*v), math.degrees(math.atan2(v[1], v[0]))
    assert expected == (length >= 0.10 - 1e-12 or abs(angle) > 7.5)


def test_avoidance_predicate_is_vectorised() -> None:
    rows = np.stack([_readings(), _readings(s0=1.0), _readings(s3=0.2)])
    assert avoiding(rows).tolist() == [False, True, True]
    assert avoiding(rows.reshape(3, 1, 8)).shape == (3, 1)


def test_infos_report_avoiding_and_contact(placed_env) -> None:
    r = ROBOT_RADIUS
    positions = [
        (0.0, 0.0),  # alone in the open
        (2.0 - 0.025 - r - 0.02, 0.5),  # a wall (inner face at 1.975) 2 cm ahead of sensor 0
        (-1.0, -0.5),  # touching robot 3
        (-1.0 + 2 * r, -0.5),
    ]
    env = placed_env(positions, headings=[0.0, 0.0, math.pi / 2, math.pi / 2])
    batch = env.step_batch(idle(env))
    assert batch.avoiding.tolist() == [False, True, True, True]
    assert batch.contact.tolist() == [False, False, True, True]
