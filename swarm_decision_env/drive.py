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
from numba import njit

NO_TURN = 0
SOFT_TURN = 1
HARD_TURN = 2

NO_TURN_ANGLE = math.radians(10.0)
SOFT_TURN_ANGLE = math.radians(70.0)
HARD_TURN_ANGLE = math.radians(90.0)


@njit(cache=True)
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
    n = goal.shape[0]
    left = np.empty(n)
    right = np.empty(n)
    for i in range(n):
        angle = math.atan2(goal[i, 1], goal[i, 0])
        abs_angle = abs(angle)
        base = min(math.hypot(goal[i, 0], goal[i, 1]), max_speed)
        if abs_angle <= NO_TURN_ANGLE:
            turning[i] = NO_TURN
        elif abs_angle > HARD_TURN_ANGLE:
            turning[i] = HARD_TURN
        elif turning[i] == NO_TURN and abs_angle > SOFT_TURN_ANGLE:
            turning[i] = SOFT_TURN
        if turning[i] == HARD_TURN:
            slow = -max_speed
            fast = max_speed
        elif turning[i] == SOFT_TURN:
            factor = (HARD_TURN_ANGLE - abs_angle) / HARD_TURN_ANGLE
            slow = base * factor
            fast = base * (2.0 - factor)
        else:
            slow = base
            fast = base
        if angle > 0.0:  # turn left: the left wheel is the slow one
            left[i] = slow
            right[i] = fast
        else:
            left[i] = fast
            right[i] = slow
    return left, right


def body_velocity(
    left: np.ndarray, right: np.ndarray, wheel_distance: float
) -> tuple[np.ndarray, np.ndarray]:
    """Return forward speed (m/s) and turn rate (rad/s) of a differential drive."""
    return 0.5 * (left + right), (right - left) / wheel_distance
