"""Motion: goal vectors become wheel speeds as ARGoS/Buzz ``goto`` does, and robots follow.

The kernel (``drive.wheel_speeds``) is checked against the Buzz Khepera IV
rules (each transition of the three-state turning mechanism and each speed
rule, thresholds 10 / 70 / 90 deg); the env checks drive a lone robot
(placed with ``placed_env``) and measure what the physics makes of it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import idle

from swarm_decision_env.world.drive import HARD_TURN, NO_TURN, SOFT_TURN, wheel_speeds

V = 0.5  # max speed


def _wheels(angle_deg: float, state: int, length: float = V) -> tuple[float, float, int]:
    a = math.radians(angle_deg)
    turning = np.array([state], np.int8)
    left, right = wheel_speeds(np.array([[length * math.cos(a), length * math.sin(a)]]), turning, V)
    return float(left[0]), float(right[0]), int(turning[0])


@pytest.mark.parametrize(
    ("angle", "before", "after", "left", "right"),
    [
        pytest.param(0.0, NO_TURN, NO_TURN, V, V, id="ahead"),
        pytest.param(10.0, NO_TURN, NO_TURN, V, V, id="no-turn-stays-up-to-10deg"),
        pytest.param(11.0, NO_TURN, SOFT_TURN, V * 79 / 90, V * 101 / 90, id="no-turn-to-soft"),
        pytest.param(45.0, NO_TURN, SOFT_TURN, 0.25, 0.75, id="no-turn-to-soft-45deg"),
        pytest.param(90.0, NO_TURN, SOFT_TURN, 0.0, 2 * V, id="no-turn-to-soft-at-90deg"),
        pytest.param(100.0, NO_TURN, HARD_TURN, -V, V, id="no-turn-to-hard-left"),
        pytest.param(45.0, SOFT_TURN, SOFT_TURN, 0.25, 0.75, id="soft-stays-left"),
        pytest.param(-45.0, SOFT_TURN, SOFT_TURN, 0.75, 0.25, id="soft-stays-right"),
        pytest.param(80.0, SOFT_TURN, SOFT_TURN, V * 10 / 90, V * 170 / 90, id="soft-stays-80deg"),
        pytest.param(10.0, SOFT_TURN, NO_TURN, V, V, id="soft-to-no-turn-at-10deg"),
        pytest.param(-100.0, SOFT_TURN, HARD_TURN, V, -V, id="soft-to-hard-right"),
        pytest.param(80.0, HARD_TURN, HARD_TURN, -V, V, id="hard-stays-above-70deg"),
        pytest.param(-71.0, HARD_TURN, HARD_TURN, V, -V, id="hard-stays-right"),
        pytest.param(70.0, HARD_TURN, SOFT_TURN, V * 20 / 90, V * 160 / 90, id="hard-to-soft"),
        pytest.param(5.0, HARD_TURN, NO_TURN, V, V, id="hard-through-soft-to-no-turn"),
        pytest.param(-170.0, HARD_TURN, HARD_TURN, V, -V, id="hard-behind-right"),
    ],
)
def test_wheel_speeds_follow_the_argos_rules(
    angle: float, before: int, after: int, left: float, right: float
) -> None:
    got_left, got_right, state = _wheels(angle, before)
    assert state == after
    assert got_left == pytest.approx(left) and got_right == pytest.approx(right)


def test_goal_length_sets_the_base_speed_capped_at_max() -> None:
    assert _wheels(0.0, NO_TURN, length=0.2)[:2] == pytest.approx((0.2, 0.2))
    assert _wheels(0.0, NO_TURN, length=3.0)[:2] == pytest.approx((V, V))
    assert _wheels(0.0, NO_TURN, length=0.0)[:2] == (0.0, 0.0)


def _drive(placed_env, move, ticks: int, heading: float = 0.3, **kwargs):
    env = placed_env([(0.0, 0.0)], headings=[heading], **kwargs)
    action = idle(env)
    action.move[0] = move
    track = [env.step_batch(action) for _ in range(ticks)]
    return np.array([b.position[0] for b in track]), np.array([b.heading[0] for b in track])


@pytest.mark.parametrize(
    ("max_speed", "length"),
    [
        pytest.param(0.5, 1.0, id="full"),
        pytest.param(0.5, 0.5, id="half"),
        pytest.param(0.25, 1.0, id="slow"),
    ],
)
def test_straight_ahead_at_the_commanded_speed(placed_env, max_speed: float, length: float) -> None:
    heading = 0.3
    pos, head = _drive(placed_env, (length, 0.0), 20, heading, max_speed=max_speed)
    np.testing.assert_array_equal(head, heading)  # no turn at all
    direction = np.array([math.cos(heading), math.sin(heading)])
    sideways = pos @ np.array([-direction[1], direction[0]])
    assert np.abs(sideways).max() < 1e-9
    speed = np.diff(pos @ direction)[-5:] / 0.1  # after the pivot joint has accelerated it
    np.testing.assert_allclose(speed, max_speed * length, rtol=0.01)
    assert 0.85 * max_speed * length < pos[9] @ direction < max_speed * length  # 1 s of driving


@pytest.mark.parametrize("side", [pytest.param(1.0, id="left"), pytest.param(-1.0, id="right")])
def test_goal_to_the_side_turns_that_way(placed_env, side: float) -> None:
    pos, head = _drive(placed_env, (0.0, side), 3)
    assert np.sign(head[-1] - 0.3) == side
    assert np.hypot(*pos[-1]) > 0.0  # a soft turn keeps moving


@pytest.mark.parametrize(
    "side", [pytest.param(0.01, id="behind-left"), pytest.param(-0.01, id="behind-right")]
)
def test_goal_behind_turns_on_the_spot(placed_env, side: float) -> None:
    pos, head = _drive(placed_env, (-1.0, side), 5)
    assert np.abs(pos).max() < 1e-9  # wheels opposite at full speed: no translation
    assert np.sign(head[-1] - 0.3) == np.sign(side)
    rate = np.diff(head)[-2:] / 0.1
    np.testing.assert_allclose(np.abs(rate), 2 * V / 0.1054, rtol=0.02)  # 2 v / wheel distance


def test_idle_robots_do_not_move(placed_env) -> None:
    rng = np.random.default_rng(0)
    positions = np.column_stack([np.linspace(-1.5, 1.5, 6), rng.uniform(-1.5, 1.5, 6)])
    env = placed_env(positions, headings=rng.uniform(-3, 3, 6))
    for _ in range(20):
        batch = env.step_batch(idle(env))
    np.testing.assert_array_equal(batch.position, positions)


def test_drive_command_equals_wheel_speeds_then_body_velocity() -> None:
    """The world's one-call drive gives the two-step conversion's values bit for bit."""
    from swarm_decision_env.core.constants import WHEEL_DISTANCE
    from swarm_decision_env.world.drive import body_velocity, drive_command

    rng = np.random.default_rng(2)
    move = rng.uniform(-1.0, 1.0, (400, 2))
    start = rng.integers(0, 3, 400).astype(np.int8)
    a, b = start.copy(), start.copy()
    forward, turn = drive_command(move, a, V, WHEEL_DISTANCE)
    left, right = wheel_speeds(move * V, b, V)
    expected_forward, expected_turn = body_velocity(left, right, WHEEL_DISTANCE)
    np.testing.assert_array_equal(forward, expected_forward)
    np.testing.assert_array_equal(turn, expected_turn)
    np.testing.assert_array_equal(a, b)
