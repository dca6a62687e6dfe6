"""Differential drive: goal vectors to wheel speeds, as the Buzz Khepera IV ``goto`` does.

Buzz's ``goto(x, y)`` on the Khepera IV turns a goal vector in the robot's own
frame into wheel speeds with a three-state turning mechanism that has
hysteresis, with the thresholds of the study's configuration (no turn 10 deg,
soft turn 70 deg, hard turn 90 deg). Each call checks three rules in this
order, so one call can go from a hard turn through a soft turn to no turn:

1. hard turn -> soft turn when abs(angle) <= 70 deg;
2. soft turn -> hard turn when abs(angle) > 90 deg, else -> no turn when
   abs(angle) <= 10 deg;
3. no turn -> hard turn when abs(angle) > 90 deg, else -> soft turn when
   abs(angle) > 10 deg.

Speeds, with base = min(length of the goal, max speed):

- no turn: both wheels at base;
- soft turn: with f = (90 deg - abs(angle)) / 90 deg, the inner wheel at
  base * f and the outer one at base * (2 - f);
- hard turn: the inner wheel at -max speed, the outer at +max speed (the
  robot spins in place).

The inner wheel is the left one for a goal to the left (positive angle).
This module is that function, vectorised over robots.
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


@njit(cache=True, inline="always")
def next_turning(state: int, abs_angle: float) -> int:
    """The turning mechanism after one call, for a goal ``abs_angle`` rad off ahead."""
    if state == HARD_TURN and abs_angle <= SOFT_TURN_ANGLE:
        state = SOFT_TURN
    if state == SOFT_TURN:
        if abs_angle > HARD_TURN_ANGLE:
            state = HARD_TURN
        elif abs_angle <= NO_TURN_ANGLE:
            state = NO_TURN
    if state == NO_TURN:
        if abs_angle > HARD_TURN_ANGLE:
            state = HARD_TURN
        elif abs_angle > NO_TURN_ANGLE:
            state = SOFT_TURN
    return state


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
        state = next_turning(turning[i], abs_angle)
        turning[i] = state
        if state == HARD_TURN:
            slow = -max_speed
            fast = max_speed
        elif state == SOFT_TURN:
            factor = (HARD_TURN_ANGLE - abs_angle) / HARD_TURN_ANGLE
            slow = base * factor
            fast = base * (2.0 - factor)
        else:
            slow = base
            fast = base
        if angle > 0.0:  # turn left: the left wheel is the inner one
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


@njit(cache=True)
def drive_command(
    move: np.ndarray, turning: np.ndarray, max_speed: float, wheel_distance: float
) -> tuple[np.ndarray, np.ndarray]:
    """Turn unit goal vectors into the body's forward speed and turn rate in one call.

    The same as ``body_velocity(*wheel_speeds(move * max_speed, turning,
    max_speed), wheel_distance)``, bit for bit.

    Args:
        move: Goal vectors in units of the max speed, robot frame, shape (N, 2).
        turning: Turning mechanism of each robot, updated in place.
        max_speed: Wheel speed limit in m/s.
        wheel_distance: Distance between the wheels in m.

    Returns:
        Forward speed (m/s) and turn rate (rad/s), each of shape (N,).
    """
    left, right = wheel_speeds(move * max_speed, turning, max_speed)
    return 0.5 * (left + right), (right - left) / wheel_distance
