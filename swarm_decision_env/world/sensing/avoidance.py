"""The study's avoidance predicate on a robot's own proximity readings.

The obstacle vector is the mean over the 8 sensors of reading * (cos a, sin a);
a robot drives straight only while that vector is shorter than 0.10 and within
+-7.5 deg of straight ahead, and is avoiding otherwise. The world measures it
every tick (``Readings.avoiding``); the strategies steer by the same vector.
Collision-avoidance time per robot = avoiding ticks / (N * 10) s.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from swarm_decision_env.world.sensing.sensors import SENSOR_ANGLES

AVOID_LENGTH = 0.10
AVOID_ANGLE = math.radians(7.5)
_COS = np.cos(SENSOR_ANGLES)
_SIN = np.sin(SENSOR_ANGLES)


def obstacle_vector(proximity: np.ndarray) -> np.ndarray:
    """Return the mean of reading * (cos a, sin a) over the 8 sensors, shape (..., 2)."""
    p = np.asarray(proximity, np.float64)
    return np.stack([p @ _COS, p @ _SIN], axis=-1) / 8.0


@njit(cache=True)
def avoiding_rows(p: np.ndarray) -> np.ndarray:
    """:func:`avoiding` on readings of shape (N, 8) (float32 or float64), shape (N,)."""
    out = np.empty(p.shape[0], np.bool_)
    for i in range(p.shape[0]):
        vx = 0.0
        vy = 0.0
        for k in range(8):
            vx += p[i, k] * _COS[k]
            vy += p[i, k] * _SIN[k]
        vx /= 8.0
        vy /= 8.0
        out[i] = math.hypot(vx, vy) >= AVOID_LENGTH or abs(math.atan2(vy, vx)) > AVOID_ANGLE
    return out


def avoiding(proximity: np.ndarray) -> np.ndarray:
    """Apply the study's avoidance predicate to proximity readings of shape (..., 8)."""
    p = np.asarray(proximity, np.float64)
    return avoiding_rows(p.reshape(-1, 8)).reshape(p.shape[:-1])
