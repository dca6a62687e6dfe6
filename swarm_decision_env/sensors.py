"""On-board sensors of the Khepera IV: proximity, light, ground and beacons.

- Proximity: 8 infrared rays at angles i * 45 deg, starting on the body ring;
  a reading is 1.0 below 0.04 m, 0 beyond 0.12 m, else 4.14 exp(-33 d) - 0.085
  (the Khepera IV response curve) clamped to [0, 1], for walls and robots alike.
- Light: 8 sensors on the same ring; a sensor reads 1 - 2 |dtheta| / pi where
  dtheta is the angle between its direction and the light, 0 beyond 90 deg.
- Ground: 4 sensors at (0.0614, +-0.01) and (0.0206, +-0.059) m in the robot
  frame read the floor (see :class:`swarm_decision_env.arena.Floor`).
- Beacons: a robot within a beacon's range hears its zone; none means nest.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from swarm_decision_env.arena import ZONE_NEST, Arena
from swarm_decision_env.config import ROBOT_RADIUS
from swarm_decision_env.neighbors import neighbour_lists

N_PROXIMITY = 8
N_LIGHT = 8
N_GROUND = 4
SENSOR_ANGLES = np.arange(8) * (math.pi / 4.0)
PROXIMITY_RANGE = 0.12
PROXIMITY_SATURATION = 0.04
CONTACT_TOLERANCE = 1e-3  # gap (m) under which two bodies count as touching
GROUND_SENSORS = np.array([[0.0614, 0.01], [0.0614, -0.01], [0.0206, 0.059], [0.0206, -0.059]])


@njit(cache=True, inline="always")
def proximity_response(d: float) -> float:
    """Khepera IV infrared reading for an obstacle at distance ``d`` (m), in [0, 1].

    The curve itself exceeds 1 just above 0.04 m (1.02 at 0.04 m) and turns
    negative above 0.1178 m (-0.006 at 0.12 m), so it is clamped to [0, 1].
    """
    if d < PROXIMITY_SATURATION:
        return 1.0
    if d > PROXIMITY_RANGE:
        return 0.0
    return min(1.0, max(0.0, 4.14 * math.exp(-33.0 * d) - 0.085))


@njit(cache=True, inline="always")
def _wall_hit(ox: float, oy: float, ux: float, uy: float, half: float) -> float:
    t = math.inf
    if ux > 1e-12:
        t = min(t, (half - ox) / ux)
    elif ux < -1e-12:
        t = min(t, (-half - ox) / ux)
    if uy > 1e-12:
        t = min(t, (half - oy) / uy)
    elif uy < -1e-12:
        t = min(t, (-half - oy) / uy)
    return max(t, 0.0)


@njit(cache=True)
def proximity_and_contact(
    pos: np.ndarray, heading: np.ndarray, half: float
) -> tuple[np.ndarray, np.ndarray]:
    """Cast the 8 proximity rays of every robot and flag physical contacts.

    Args:
        pos: Robot centres, shape (N, 2).
        heading: Robot headings in radians, shape (N,).
        half: Half the arena side (walls at +-half).

    Returns:
        Readings of shape (N, 8) (float32) and contact flags of shape (N,).
    """
    n = pos.shape[0]
    r = ROBOT_RADIUS
    reach = 2.0 * r + PROXIMITY_RANGE
    indptr, indices = neighbour_lists(pos, reach, half)
    out = np.zeros((n, 8), np.float32)
    contact = np.zeros(n, np.bool_)
    for i in range(n):
        px = pos[i, 0]
        py = pos[i, 1]
        if min(half - abs(px), half - abs(py)) < r + CONTACT_TOLERANCE:
            contact[i] = True
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            dx = pos[j, 0] - px
            dy = pos[j, 1] - py
            if dx * dx + dy * dy < (2.0 * r + CONTACT_TOLERANCE) ** 2:
                contact[i] = True
        for k in range(8):
            a = heading[i] + k * (math.pi / 4.0)
            ux = math.cos(a)
            uy = math.sin(a)
            ox = px + r * ux
            oy = py + r * uy
            best = _wall_hit(ox, oy, ux, uy, half)
            for s in range(indptr[i], indptr[i + 1]):
                j = indices[s]
                cx = ox - pos[j, 0]
                cy = oy - pos[j, 1]
                b = cx * ux + cy * uy
                c = cx * cx + cy * cy - r * r
                if c <= 0.0:  # sensor inside another body (overlap)
                    best = 0.0
                    continue
                disc = b * b - c
                if disc < 0.0 or b > 0.0:
                    continue
                t = -b - math.sqrt(disc)
                if t < best:
                    best = t
            out[i, k] = proximity_response(best)
    return out, contact


def light_readings(pos: np.ndarray, heading: np.ndarray, light: np.ndarray) -> np.ndarray:
    """Return the 8 light readings of every robot, shape (N, 8), in [0, 1]."""
    to_light = np.arctan2(light[1] - pos[:, 1], light[0] - pos[:, 0])
    sensor_dir = heading[:, None] + SENSOR_ANGLES[None, :]
    d = np.angle(np.exp(1j * (to_light[:, None] - sensor_dir)))
    return np.clip(1.0 - 2.0 * np.abs(d) / math.pi, 0.0, 1.0).astype(np.float32)


def ground_points(pos: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """Return the world positions of the 4 ground sensors, shape (N, 4, 2)."""
    c = np.cos(heading)[:, None]
    s = np.sin(heading)[:, None]
    gx = GROUND_SENSORS[None, :, 0]
    gy = GROUND_SENSORS[None, :, 1]
    return np.stack([pos[:, 0:1] + c * gx - s * gy, pos[:, 1:2] + s * gx + c * gy], axis=-1)


def beacon_heard(pos: np.ndarray, arena: Arena) -> np.ndarray:
    """Return the zone whose beacon each robot hears (ZONE_NEST if none), shape (N,)."""
    d2 = np.sum((pos[:, None, :] - arena.beacons[None, :, :]) ** 2, axis=-1)
    heard = d2 <= arena.beacon_range**2
    first = np.argmax(heard, axis=1)
    return np.where(heard.any(axis=1), arena.beacon_zone[first], ZONE_NEST).astype(np.int8)
