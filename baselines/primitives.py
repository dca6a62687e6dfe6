"""Behaviour primitives shared by the scripted strategies (and the learned modes).

All functions work on arrays over robots and read observations by field name.
They are the study's behaviours (its Approach section; docs/baselines.md,
"Shared behaviours"):

- Collision avoidance (CA): obstacle vector = mean over the 8 proximity sensors
  of reading * (cos a, sin a); a robot drives its behaviour's goal only while
  that vector is shorter than 0.10 and within +-7.5 deg of straight ahead,
  otherwise it steers along minus the obstacle vector at full speed. The
  predicate is the env's own (:func:`swarm_decision_env.world.sensing.avoidance.avoiding`),
  so a strategy's avoidance counter and the env's ``avoiding`` info agree.
- Phototaxis (PT) / antiphototaxis (!PT): steer along (against) the summed
  light vector when more than 2 light sensors read non-zero, otherwise keep
  the last light vector (:func:`taxis_row` is the scripts' version, which
  remembers the signed goal; :class:`LightTracker` the learned modes', which
  remembers the direction).
- Diffusion (DF): straight ahead at full speed.
- Sampling: one ground sample per tick, :func:`ground_sample`, the mean of
  the 4 ground sensors; the belief is the mean of S_T samples.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from swarm_decision_env.spaces.observation import ObservationLayout
from swarm_decision_env.world.sensing.avoidance import AVOID_ANGLE, AVOID_LENGTH
from swarm_decision_env.world.sensing.sensors import SENSOR_ANGLES

_COS = np.cos(SENSOR_ANGLES)
_SIN = np.sin(SENSOR_ANGLES)
MIN_LIT_SENSORS = 2  # phototaxis trusts the light vector when more sensors than this read > 0
FORWARD = np.array([1.0, 0.0])


# Per-robot behaviours. The strategies' kernels (baselines/kernels.py) call these
# functions for one robot at a time and the array functions below loop them over
# robots, so the scripted strategies and the learned modes run the same code.


@njit(cache=True, inline="always")
def obstacle_row(
    proximity: np.ndarray, length_threshold: float, angle_threshold: float
) -> tuple[bool, float, float]:
    """Avoidance predicate and obstacle vector of one robot's 8 proximity readings.

    The env's predicate (:func:`swarm_decision_env.world.sensing.avoidance.avoiding`) in the same
    arithmetic, so the flags agree bit for bit at the default thresholds.

    Returns:
        (avoiding, vx, vy); nothing in sight gives a zero vector, not avoiding.
    """
    vx = 0.0
    vy = 0.0
    nothing = True
    for k in range(8):
        v = float(proximity[k])
        if v != 0.0:
            nothing = False
        vx += v * _COS[k]
        vy += v * _SIN[k]
    if nothing:
        return False, 0.0, 0.0
    vx /= 8.0
    vy /= 8.0
    flag = math.hypot(vx, vy) >= length_threshold or abs(math.atan2(vy, vx)) > angle_threshold
    return flag, vx, vy


@njit(cache=True, inline="always")
def taxis_row(light: np.ndarray, speed: float) -> tuple[bool, float, float]:
    """One robot's (anti)phototaxis goal from its 8 light readings, as the scripts do.

    Args:
        light: The robot's light readings.
        speed: Signed speed: > 0 towards the light, < 0 away from it.

    Returns:
        (valid, gx, gy): valid when more than 2 sensors read > 0; the goal is
        the summed light vector scaled to ``speed``, (0, 0) when not valid.
    """
    lx = 0.0
    ly = 0.0
    lit = 0
    for k in range(8):
        v = float(light[k])
        if v > 0.0:
            lit += 1
        lx += v * _COS[k]
        ly += v * _SIN[k]
    norm = math.hypot(lx, ly)
    if lit > MIN_LIT_SENSORS and norm > 0.0:
        return True, lx / norm * speed, ly / norm * speed
    return False, 0.0, 0.0


@njit(cache=True, inline="always")
def light_row(light: np.ndarray, last_x: float, last_y: float) -> tuple[float, float]:
    """One robot's light direction, a unit vector.

    The summed light vector when more than 2 sensors read > 0, else the last
    direction (``last_x``, ``last_y``).
    """
    valid, lx, ly = taxis_row(light, 1.0)
    if valid:
        return lx, ly
    return last_x, last_y


@njit(cache=True, inline="always")
def clip_goal_angle(gx: float, gy: float, cos_max: float, sin_max: float) -> tuple[float, float]:
    """Rotate a goal more than max_angle off straight ahead onto max_angle (same length).

    The goal is wider iff gx < |g| cos(max_angle); it turns to the side of gy
    (gy >= 0, including -0.0, is the left).
    """
    length = math.sqrt(gx * gx + gy * gy)
    if gx < length * cos_max:
        return length * cos_max, (length * sin_max if gy >= 0.0 else -length * sin_max)
    return gx, gy


@njit(cache=True, inline="always")
def ground_sample(ground: np.ndarray) -> float:
    """One ground sample of one robot: the mean of its 4 ground readings."""
    s = 0.0
    for k in range(4):
        s += float(ground[k])
    return s / 4.0


@njit(cache=True)
def _avoid_rows(
    proximity: np.ndarray, goal: np.ndarray, length_threshold: float, angle_threshold: float
) -> tuple[np.ndarray, np.ndarray]:
    n = proximity.shape[0]
    out = np.empty((n, 2))
    flags = np.empty(n, np.bool_)
    for i in range(n):
        flag, vx, vy = obstacle_row(proximity[i], length_threshold, angle_threshold)
        flags[i] = flag
        norm = math.hypot(vx, vy)
        if not flag:
            out[i, 0] = goal[i, 0]
            out[i, 1] = goal[i, 1]
        elif norm > 0.0:
            out[i, 0] = -vx / norm
            out[i, 1] = -vy / norm
        else:
            out[i, 0] = 0.0
            out[i, 1] = 0.0
    return out, flags


def avoid(
    proximity: np.ndarray,
    goal: np.ndarray,
    length_threshold: float = AVOID_LENGTH,
    angle_threshold: float = AVOID_ANGLE,
) -> tuple[np.ndarray, np.ndarray]:
    """Apply collision avoidance on top of a behaviour's goal vectors.

    Args:
        proximity: Proximity readings, shape (N, 8).
        goal: The behaviour's goal vectors in the robot frame, shape (N, 2).
        length_threshold: Obstacle-vector length from which a robot avoids
            (0.10, the env's predicate).
        angle_threshold: Obstacle-vector angle off straight ahead, in radians,
            beyond which a robot avoids (7.5 deg, the env's predicate). With
            both thresholds at their defaults the flags are exactly the env's
            ``avoiding`` info.

    Returns:
        The goal vectors to drive (avoiding robots steer along minus their
        obstacle vector at full speed) and the avoidance flags, shape (N,).
    """
    p = np.asarray(proximity, np.float64)
    g = np.asarray(goal, np.float64)
    return _avoid_rows(p, g, length_threshold, angle_threshold)


def diffusion(n: int) -> np.ndarray:
    """Goal vectors of diffusion: straight ahead at full speed, shape (n, 2)."""
    return np.tile(FORWARD, (n, 1))


class LightTracker:
    """Phototaxis memory: each robot's last trusted light direction.

    Args:
        n: Number of robots.
    """

    def __init__(self, n: int) -> None:
        self.last = np.tile(FORWARD, (n, 1))

    def update(self, light: np.ndarray) -> np.ndarray:
        """Update from light readings (N, 8); return unit light directions (N, 2)."""
        _track_light(np.asarray(light, np.float64), self.last)
        return self.last.copy()


@njit(cache=True)
def _track_light(light: np.ndarray, last: np.ndarray) -> None:
    for i in range(light.shape[0]):
        last[i, 0], last[i, 1] = light_row(light[i], last[i, 0], last[i, 1])


def phototaxis(direction: np.ndarray, toward: np.ndarray) -> np.ndarray:
    """Goal vectors along (``toward`` True) or against the light direction, full speed."""
    return np.where(toward[:, None], direction, -direction)


def beacon_zone(layout: ObservationLayout, obs: np.ndarray) -> np.ndarray:
    """Zone heard from the beacons (0 nest, 1 A, 2 B) from the one-hot field, shape (N,)."""
    return np.argmax(layout.field(obs, "beacon"), axis=1).astype(np.int8)


def limit_turn(goal: np.ndarray, max_angle: float) -> np.ndarray:
    """Rotate goal vectors whose angle off straight ahead exceeds ``max_angle`` onto it.

    With ``max_angle`` < 90 deg the env never hard-turns: the robot turns
    with the soft turn instead of spinning in place. The scripted strategies
    no longer use it (they drive the raw goals, as the study's scripts); the
    learned policies' motion modes do (their shipped models were trained with
    it, under the older two-state turning, where a hard turn overshot a goal
    that stays put and could oscillate forever).

    Args:
        goal: Goal vectors in the robot frame, shape (N, 2).
        max_angle: Largest angle off straight ahead, radians.

    Returns:
        The goals, same lengths, angles clipped to [-max_angle, max_angle].
    """
    g = np.asarray(goal, np.float64)
    return _clip_rows(g, math.cos(max_angle), math.sin(max_angle))


@njit(cache=True)
def _clip_rows(goal: np.ndarray, cos_max: float, sin_max: float) -> np.ndarray:
    out = np.empty_like(goal)
    for i in range(goal.shape[0]):
        out[i, 0], out[i, 1] = clip_goal_angle(goal[i, 0], goal[i, 1], cos_max, sin_max)
    return out
