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
_RING_COS = np.cos(SENSOR_ANGLES)
_RING_SIN = np.sin(SENSOR_ANGLES)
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
        c0 = math.cos(heading[i])
        s0 = math.sin(heading[i])
        for k in range(8):
            ux = c0 * _RING_COS[k] - s0 * _RING_SIN[k]
            uy = s0 * _RING_COS[k] + c0 * _RING_SIN[k]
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


@njit(cache=True)
def light_readings(pos: np.ndarray, heading: np.ndarray, light: np.ndarray) -> np.ndarray:
    """Return the 8 light readings of every robot, shape (N, 8), in [0, 1]."""
    n = pos.shape[0]
    out = np.empty((n, 8), np.float32)
    for i in range(n):
        to_light = math.atan2(light[1] - pos[i, 1], light[0] - pos[i, 0])
        for k in range(8):
            d = to_light - (heading[i] + k * (math.pi / 4.0))
            d = (d + math.pi) % (2.0 * math.pi) - math.pi  # wrap to [-pi, pi)
            out[i, k] = max(0.0, min(1.0, 1.0 - 2.0 * abs(d) / math.pi))
    return out


@njit(cache=True)
def ground_points(pos: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """Return the world positions of the 4 ground sensors, shape (N, 4, 2)."""
    n = pos.shape[0]
    out = np.empty((n, 4, 2))
    for i in range(n):
        c = math.cos(heading[i])
        s = math.sin(heading[i])
        for k in range(4):
            gx = GROUND_SENSORS[k, 0]
            gy = GROUND_SENSORS[k, 1]
            out[i, k, 0] = pos[i, 0] + c * gx - s * gy
            out[i, k, 1] = pos[i, 1] + s * gx + c * gy
    return out


@njit(cache=True)
def _beacons(pos: np.ndarray, beacons: np.ndarray, zones: np.ndarray, reach: float) -> np.ndarray:
    n = pos.shape[0]
    out = np.full(n, ZONE_NEST, np.int8)
    r2 = reach * reach
    for i in range(n):
        for b in range(beacons.shape[0]):
            dx = pos[i, 0] - beacons[b, 0]
            dy = pos[i, 1] - beacons[b, 1]
            if dx * dx + dy * dy <= r2:
                out[i] = zones[b]
                break
    return out


def beacon_heard(pos: np.ndarray, arena: Arena) -> np.ndarray:
    """Return the zone whose beacon each robot hears (ZONE_NEST if none), shape (N,)."""
    return _beacons(pos, arena.beacons, arena.beacon_zone, arena.beacon_range)
