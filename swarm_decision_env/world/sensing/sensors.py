"""On-board sensors of the Khepera IV: proximity, light, ground and beacons.

- Proximity: 8 infrared rays at angles i * 45 deg, starting on the body ring;
  a reading is 1.0 below 0.04 m, 0 beyond 0.12 m, else 4.14 exp(-33 d) - 0.085
  (the Khepera IV response curve) clamped to [0, 1], for walls and robots alike.
  A ray that starts inside another robot (the two overlap) reads 1.0; with the
  ``proximity_inside_miss`` quirk it misses that robot, as ARGoS's ray test does.
- Light: 8 sensors on the same ring, as the Khepera IV plugin's rotation-only
  light sensor: unless another robot's body lies on the segment from the
  robot's centre (at floor level) to the light (2 m up), the light adds
  exp(-2 d / 1000) (d the 3D distance, 1000 the study's light intensity; 0
  when d / 1000 > 2.5) times 1 - 2 |dtheta| / pi (0 beyond 90 deg) to the 5
  sensors centred on the one nearest to the light's bearing, dtheta being the
  angle between a sensor's direction and the light; readings are clamped to
  [0, 1]. The ``light_index`` quirk finds that centre sensor with a 15 deg
  spacing instead of 45 deg, the plugin's bug.
- Ground: 4 sensors at (0.0614, +-0.01) and (0.0206, +-0.059) m in the robot
  frame read the floor (see :class:`swarm_decision_env.world.arena.Floor`).
- Beacons: a robot within a beacon's range hears its zone; none means nest.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from swarm_decision_env.core.constants import ROBOT_RADIUS, ZONE_A, ZONE_B, ZONE_NEST
from swarm_decision_env.world.arena import Arena, bernoulli_point, tile_point
from swarm_decision_env.world.neighbors import neighbour_lists

N_PROXIMITY = 8
LIGHT_HEIGHT = 2.0  # m, the study's light above zone A
LIGHT_INTENSITY = 1000.0  # the study's light: distances are divided by it
LIGHT_CUTOFF = 2.5  # scaled distance beyond which the light reads nothing
BODY_TOP = 0.0577  # m, top of the Khepera IV body (occludes the light below it)
LIGHT_SPACING = math.pi / 4.0  # the sensors' real spacing
QUIRK_LIGHT_SPACING = math.pi / 12.0  # the plugin's spacing in its index formula
N_LIGHT = 8
N_GROUND = 4
SENSOR_ANGLES = np.arange(8) * (math.pi / 4.0)
PROXIMITY_RANGE = 0.12
PROXIMITY_SATURATION = 0.04
CONTACT_TOLERANCE = 1e-3  # gap (m) under which two bodies count as touching
# Neighbour reach of the proximity rays: two radii plus the range.
SENSING_REACH = 2.0 * ROBOT_RADIUS + PROXIMITY_RANGE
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


def proximity_and_contact(
    pos: np.ndarray, heading: np.ndarray, wall: float, inside_miss: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Cast the 8 proximity rays of every robot and flag physical contacts.

    Args:
        pos: Robot centres, shape (N, 2).
        heading: Robot headings in radians, shape (N,).
        wall: |x| or |y| of the walls' inner faces.
        inside_miss: The ``proximity_inside_miss`` quirk.

    Returns:
        Readings of shape (N, 8) (float32) and contact flags of shape (N,).
    """
    indptr, indices = neighbour_lists(pos, SENSING_REACH, wall)
    return proximity_kernel(pos, heading, wall, inside_miss, indptr, indices)


@njit(cache=True)
def proximity_kernel(
    pos: np.ndarray, heading: np.ndarray, wall: float, inside_miss: bool,
    indptr: np.ndarray, indices: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`proximity_and_contact` on given neighbour lists (reach >= SENSING_REACH)."""
    n = pos.shape[0]
    r = ROBOT_RADIUS
    out = np.zeros((n, 8), np.float32)
    contact = np.zeros(n, np.bool_)
    for i in range(n):
        px = pos[i, 0]
        py = pos[i, 1]
        if min(wall - abs(px), wall - abs(py)) < r + CONTACT_TOLERANCE:
            contact[i] = True
        for s in range(indptr[i], indptr[i + 1]):
            j = indices[s]
            dx = pos[j, 0] - px
            dy = pos[j, 1] - py
            if dx * dx + dy * dy < (2.0 * r + CONTACT_TOLERANCE) ** 2:
                contact[i] = True
        c0 = math.cos(heading[i])
        s0 = math.sin(heading[i])
        # A sensor on the ring is at least this far from every wall along any
        # ray: beyond the range, no wall can be read, so none is cast at.
        walls_out_of_range = min(wall - abs(px), wall - abs(py)) - r > PROXIMITY_RANGE
        for k in range(8):
            ux = c0 * _RING_COS[k] - s0 * _RING_SIN[k]
            uy = s0 * _RING_COS[k] + c0 * _RING_SIN[k]
            ox = px + r * ux
            oy = py + r * uy
            best = math.inf if walls_out_of_range else _wall_hit(ox, oy, ux, uy, wall)
            for s in range(indptr[i], indptr[i + 1]):
                j = indices[s]
                cx = ox - pos[j, 0]
                cy = oy - pos[j, 1]
                b = cx * ux + cy * uy
                c = cx * cx + cy * cy - r * r
                if c <= 0.0:  # sensor inside another body (overlap)
                    if not inside_miss:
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


def occluder_reach(half: float) -> float:
    """Centre distance within which a robot can occlude another's light in the arena.

    A body cuts the segment to the light below BODY_TOP only within the first
    BODY_TOP / LIGHT_HEIGHT of its horizontal length, at most the arena's
    diagonal (0.23 m in the study's 4 m arena, under SENSING_REACH).
    """
    return ROBOT_RADIUS + BODY_TOP / LIGHT_HEIGHT * 2.0 * math.sqrt(2.0) * half


def light_readings(
    pos: np.ndarray, heading: np.ndarray, light: np.ndarray, half: float,
    index_quirk: bool = False,
) -> np.ndarray:  # fmt: skip
    """Return the 8 light readings of every robot, shape (N, 8), in [0, 1].

    Args:
        pos: Robot centres, shape (N, 2).
        heading: Robot headings in radians, shape (N,).
        light: The light's (x, y); it hangs LIGHT_HEIGHT above the floor.
        half: Half the arena side.
        index_quirk: The ``light_index`` quirk (the plugin's 15 deg index bug).
    """
    indptr, indices = neighbour_lists(pos, occluder_reach(half), half)
    return light_kernel(pos, heading, light, index_quirk, indptr, indices)


@njit(cache=True, inline="always")
def _occluded(pos: np.ndarray, i: int, lx: float, ly: float,
              indptr: np.ndarray, indices: np.ndarray) -> bool:  # fmt: skip
    # Does another body cut the segment from robot i's centre (z = 0) to the light?
    # Along it z = LIGHT_HEIGHT * t for the horizontal fraction t, so a body
    # occludes where the segment enters it below BODY_TOP.
    dx = lx - pos[i, 0]
    dy = ly - pos[i, 1]
    a = dx * dx + dy * dy
    if a == 0.0:
        return False
    t_top = BODY_TOP / LIGHT_HEIGHT
    r2 = ROBOT_RADIUS * ROBOT_RADIUS
    for s in range(indptr[i], indptr[i + 1]):
        j = indices[s]
        cx = pos[i, 0] - pos[j, 0]
        cy = pos[i, 1] - pos[j, 1]
        b = cx * dx + cy * dy
        c = cx * cx + cy * cy - r2
        disc = b * b - a * c
        if disc < 0.0:
            continue
        root = math.sqrt(disc)
        t_in = (-b - root) / a
        t_out = (-b + root) / a
        if t_out >= 0.0 and t_in <= t_top:
            return True
    return False


TWO_PI = 2.0 * math.pi


@njit(cache=True, inline="always")
def _wrap_angle(x: float) -> float:
    # (x + pi) % (2 pi) - pi, bit for bit: when |x + pi| < 2 pi, fmod returns
    # it unchanged, so Python's modulo is at most one addition of 2 pi.
    y = x + math.pi
    if 0.0 <= y < TWO_PI:
        return y - math.pi
    if -TWO_PI < y < 0.0:
        return (y + TWO_PI) - math.pi
    return y % TWO_PI - math.pi


@njit(cache=True)
def light_kernel(
    pos: np.ndarray, heading: np.ndarray, light: np.ndarray, index_quirk: bool,
    indptr: np.ndarray, indices: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """:func:`light_readings` on given neighbour lists (reach >= :func:`occluder_reach`)."""
    n = pos.shape[0]
    out = np.zeros((n, 8), np.float32)
    spacing = QUIRK_LIGHT_SPACING if index_quirk else LIGHT_SPACING
    lx = light[0]
    ly = light[1]
    for i in range(n):
        if _occluded(pos, i, lx, ly, indptr, indices):
            continue
        dx = lx - pos[i, 0]
        dy = ly - pos[i, 1]
        d = math.sqrt(dx * dx + dy * dy + LIGHT_HEIGHT * LIGHT_HEIGHT) / LIGHT_INTENSITY
        if d > LIGHT_CUTOFF:
            continue
        strength = math.exp(-2.0 * d)
        # The light's bearing in the robot frame, in [-pi, pi); the centre sensor
        # is round(bearing / spacing) mod 8, rounding half away from zero.
        bearing = _wrap_angle(math.atan2(dy, dx) - heading[i])
        f_idx = bearing / spacing
        centre = int(f_idx + 0.5) if f_idx > 0.0 else int(f_idx - 0.5)
        for offset in range(-2, 3):
            k = (centre + offset) % 8
            dtheta = _wrap_angle(bearing - k * LIGHT_SPACING)
            scale = 1.0 - 2.0 * abs(dtheta) / math.pi
            if scale > 0.0:
                out[i, k] += strength * scale
        for k in range(8):
            out[i, k] = min(out[i, k], 1.0)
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


@njit(cache=True, inline="always")
def _beacon_of(pos: np.ndarray, i: int, beacons: np.ndarray, zones: np.ndarray, r2: float) -> int:
    # The zone of the first beacon within sqrt(r2) of robot i, ZONE_NEST if none.
    for b in range(beacons.shape[0]):
        dx = pos[i, 0] - beacons[b, 0]
        dy = pos[i, 1] - beacons[b, 1]
        if dx * dx + dy * dy <= r2:
            return zones[b]
    return ZONE_NEST


@njit(cache=True)
def _beacons(pos: np.ndarray, beacons: np.ndarray, zones: np.ndarray, reach: float) -> np.ndarray:
    n = pos.shape[0]
    out = np.empty(n, np.int8)
    r2 = reach * reach
    for i in range(n):
        out[i] = _beacon_of(pos, i, beacons, zones, r2)
    return out


def beacon_heard(pos: np.ndarray, arena: Arena) -> np.ndarray:
    """Return the zone whose beacon each robot hears (ZONE_NEST if none), shape (N,)."""
    return _beacons(pos, arena.beacons, arena.beacon_zone, arena.beacon_range)


@njit(cache=True)
def ground_beacon_zone_kernel(
    pos: np.ndarray, heading: np.ndarray, u: np.ndarray, rho: np.ndarray, tiles: np.ndarray,
    half: float, edge: float, tile_size: float, beacons: np.ndarray, beacon_zone: np.ndarray,
    beacon_reach: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The ground readings, the beacon heard and the zone of every robot in one pass.

    The same values as ``Floor.read(ground_points(pos, heading), rng)``,
    :func:`beacon_heard` and ``Arena.zone_of(pos)``, without their calls.

    Args:
        pos: Robot centres, shape (N, 2).
        heading: Headings in radians, shape (N,).
        u: The Bernoulli floor's 4 N uniform draws (robot by robot, sensor by
            sensor: ``Floor.uniform_draws``); empty for the tile floor.
        rho: ``Floor.rho``.
        tiles: The tile grid (used when ``u`` is empty).
        half: Half the arena's side.
        edge: |y| of the zone edges.
        tile_size: Tile edge in metres.
        beacons: Beacon positions, shape (B, 2).
        beacon_zone: Each beacon's zone, shape (B,).
        beacon_reach: Beacon range in metres.

    Returns:
        Ground readings (N, 4) float32, beacon zones (N,) int8, zones (N,) int8.
    """
    n = pos.shape[0]
    ground = np.empty((n, N_GROUND), np.float32)
    beacon = np.empty(n, np.int8)
    zone = np.full(n, ZONE_NEST, np.int8)
    bernoulli = u.shape[0] > 0
    r2 = beacon_reach * beacon_reach
    for i in range(n):
        c = math.cos(heading[i])
        s = math.sin(heading[i])
        for k in range(N_GROUND):
            gx = GROUND_SENSORS[k, 0]
            gy = GROUND_SENSORS[k, 1]
            x = pos[i, 0] + c * gx - s * gy
            y = pos[i, 1] + s * gx + c * gy
            if bernoulli:
                ground[i, k] = bernoulli_point(y, u[i * N_GROUND + k], edge, rho)
            else:
                ground[i, k] = tile_point(x, y, tiles, half, edge, tile_size)
        beacon[i] = _beacon_of(pos, i, beacons, beacon_zone, r2)
        if pos[i, 1] > edge:
            zone[i] = ZONE_A
        elif pos[i, 1] < -edge:
            zone[i] = ZONE_B
    return ground, beacon, zone


@njit(cache=True)
def sense_kernel(
    pos: np.ndarray, heading: np.ndarray, wall: float, inside_miss: bool, reach: float,
    half: float, light: np.ndarray, light_quirk: bool, u: np.ndarray, rho: np.ndarray,
    tiles: np.ndarray, edge: float, tile_size: float, beacons: np.ndarray,
    beacon_zone: np.ndarray, beacon_reach: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Every robot's sensors in one call: what the world reads after each tick.

    The neighbour lists within ``reach`` (>= SENSING_REACH and
    :func:`occluder_reach`), then :func:`proximity_kernel`, :func:`light_kernel`
    and :func:`ground_beacon_zone_kernel` on them (see those for the other
    arguments); one call instead of four.

    Returns:
        Proximity (N, 8), contact (N,), light (N, 8), ground (N, 4), beacon
        zone (N,) and ground-truth zone (N,).
    """
    indptr, indices = neighbour_lists(pos, reach, half)
    proximity, contact = proximity_kernel(pos, heading, wall, inside_miss, indptr, indices)
    lights = light_kernel(pos, heading, light, light_quirk, indptr, indices)
    ground, beacon, zone = ground_beacon_zone_kernel(
        pos, heading, u, rho, tiles, half, edge, tile_size, beacons, beacon_zone, beacon_reach
    )
    return proximity, contact, lights, ground, beacon, zone
