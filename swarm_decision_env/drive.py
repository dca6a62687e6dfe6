"""Differential drive: goal vectors to wheel speeds, as ARGoS/Buzz ``goto`` does.

Buzz's ``goto(x, y)`` on a wheeled robot calls ARGoS's
``SetWheelSpeedsFromVector``: the heading angle of the goal vector picks a
turning mechanism with hysteresis (no turn below 10 deg; a soft turn is entered
from "no turn" above 70 deg; a hard turn, wheels opposite at full speed, above
90 deg), the vector's length (capped at the maximum speed) is the base wheel
speed. This module is that function, vectorised over robots.
"""

from __future__ import annotations

import math

import numpy as np

NO_TURN = 0
SOFT_TURN = 1
HARD_TURN = 2

NO_TURN_ANGLE = math.radians(10.0)
SOFT_TURN_ANGLE = math.radians(70.0)
HARD_TURN_ANGLE = math.radians(90.0)


def wheel_speeds(
    goal: np.ndarray, turning: np.ndarray, max_speed: float
) -> tuple[np.ndarray, np.ndarray]:
    """Turn goal vectors in the robot frame into left and right wheel speeds.

    Args:
        goal: Goal vectors in m/s, robot frame (x forward, y left), shape (N, 2).
        turning: Turning mechanism of each robot (NO_TURN / SOFT_TURN /
            HARD_TURN), shape (N,), updated in place (it has hysteresis).
        max_speed: Wheel speed limit in m/s.

    Returns:
        Left and right wheel speeds in m/s, each of shape (N,).
    """
    angle = np.arctan2(goal[:, 1], goal[:, 0])
    abs_angle = np.abs(angle)
    base = np.minimum(np.hypot(goal[:, 0], goal[:, 1]), max_speed)
    turning[abs_angle <= NO_TURN_ANGLE] = NO_TURN
    turning[abs_angle > HARD_TURN_ANGLE] = HARD_TURN
    turning[(turning == NO_TURN) & (abs_angle > SOFT_TURN_ANGLE)] = SOFT_TURN
    factor = (HARD_TURN_ANGLE - abs_angle) / HARD_TURN_ANGLE
    slow = np.where(turning == SOFT_TURN, base * factor, base)
    fast = np.where(turning == SOFT_TURN, base * (2.0 - factor), base)
    hard = turning == HARD_TURN
    slow[hard] = -max_speed
    fast[hard] = max_speed
    left_turn = angle > 0.0
    left = np.where(left_turn, slow, fast)
    right = np.where(left_turn, fast, slow)
    return left, right


def body_velocity(
    left: np.ndarray, right: np.ndarray, wheel_distance: float
) -> tuple[np.ndarray, np.ndarray]:
    """Return forward speed (m/s) and turn rate (rad/s) of a differential drive."""
    return 0.5 * (left + right), (right - left) / wheel_distance
