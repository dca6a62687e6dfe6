"""Arena geometry: walls, zones, light, beacons and the floor model.

The study's arena is 4 m x 4 m centred at the origin: zone B for y in [-2, -1],
the nest for y in [-1, 1] and zone A for y in [1, 2], with a light above zone A
and five beacons behind the wall of each zone. Every length here scales with
``arena_size`` so that larger swarms can keep the study's density.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.core.constants import ZONE_A, ZONE_B, ZONE_NAMES, ZONE_NEST  # noqa: F401 - ZONE_NAMES: re-exported

WALL_THICKNESS = 0.05  # the study's wall boxes, centred on +-half
BEACON_RANGE = 1.2
BEACONS_PER_ZONE = 5
GREY = 0.5  # ground reading on the nest floor: neither white (1) nor black (0)


@dataclass(frozen=True)
class Arena:
    """Geometry of one arena.

    Attributes:
        half: Half the side of the square arena (the walls, boxes 0.05 m thick,
            are centred on +-half: see :attr:`wall_face`).
        zone_edge: |y| beyond which a point is in zone A (y > 0) or B (y < 0).
        light: Position (x, y) of the light, above zone A.
        beacons: Beacon positions, shape (2 * 5, 2); rows 0-4 zone A, 5-9 zone B.
        beacon_zone: Zone of each beacon (ZONE_A or ZONE_B), shape (10,).
        beacon_range: Radio range of a beacon in metres.
    """

    half: float
    zone_edge: float
    light: np.ndarray
    beacons: np.ndarray
    beacon_zone: np.ndarray
    beacon_range: float

    @classmethod
    def from_config(cls, config: EnvConfig) -> Arena:
        """Build the arena for ``config.arena_size`` (the study: 4 m)."""
        half = config.arena_size / 2.0
        scale = config.arena_size / 4.0
        inset = 0.2 * scale  # the study: 0.2 m in from the corners, 0.2 m behind the walls
        xs = np.linspace(-half + inset, half - inset, BEACONS_PER_ZONE)
        beacons = np.concatenate(
            [
                np.stack([xs, np.full_like(xs, half + inset)], axis=1),
                np.stack([xs, np.full_like(xs, -half - inset)], axis=1),
            ]
        )
        zones = np.array([ZONE_A] * BEACONS_PER_ZONE + [ZONE_B] * BEACONS_PER_ZONE, np.int8)
        return cls(
            half=half,
            zone_edge=half / 2.0,
            light=np.array([0.0, half - 0.05]),
            beacons=beacons,
            beacon_zone=zones,
            beacon_range=BEACON_RANGE * scale,
        )

    @property
    def wall_face(self) -> float:
        """|x| or |y| of the walls' inner faces: the boxes are centred on +-half."""
        return self.half - WALL_THICKNESS / 2.0

    def zone_of(self, positions: np.ndarray) -> np.ndarray:
        """Return the ground-truth zone (ZONE_NEST / ZONE_A / ZONE_B) of each point.

        Args:
            positions: Points, shape (..., 2).

        Returns:
            int8 array of shape (...).
        """
        y = positions[..., 1]
        zone = np.full(y.shape, ZONE_NEST, np.int8)
        zone[y > self.zone_edge] = ZONE_A
        zone[y < -self.zone_edge] = ZONE_B
        return zone


class Floor:
    """The floor of the two sampling zones.

    With ``floor="bernoulli"`` every ground reading in zone A (B) is white with
    probability rho_A (rho_B), drawn afresh each tick, as the study's reference
    configuration does. With ``floor="tiles"`` a grid of square tiles is drawn
    once per episode, each white with the zone's probability, as the paper's
    text describes; readings are then fixed by position. The nest reads grey.
    """

    def __init__(self, config: EnvConfig, arena: Arena) -> None:
        """Prepare the floor model; draw the tiles with :meth:`reset`."""
        self._config = config
        self._arena = arena
        self._rho = np.array([GREY, config.rho_a, config.rho_b])
        self._tiles: np.ndarray | None = None
        self._n_tiles = int(np.ceil(2.0 * arena.half / config.tile_size))

    def reset(self, rng: np.random.Generator) -> None:
        """Draw the episode's tile grid (only for the tile floor model)."""
        if self._config.floor != "tiles":
            return
        n = self._n_tiles
        size = self._config.tile_size
        bottom = np.arange(n) * size - self._arena.half
        edge = self._arena.zone_edge
        # A row takes the fill ratio of the zone it reaches into; a row that
        # straddles a zone edge reads grey on its nest side (see ``read``).
        eps = 1e-9 * size
        zone = np.full(n, ZONE_NEST, np.int8)
        zone[bottom + size > edge + eps] = ZONE_A
        zone[bottom < -edge - eps] = ZONE_B
        rho = self._rho[zone][:, None]
        white = rng.random((n, n)) < rho
        self._tiles = np.where(zone[:, None] == ZONE_NEST, GREY, white.astype(np.float64))

    def set_fill_ratios(self, rho_a: float, rho_b: float, rng: np.random.Generator) -> None:
        """Change the zones' fill ratios mid-episode (a scenario's site change).

        The Bernoulli floor draws with the new ratios from the next reading;
        the tile floor redraws its whole grid with them.
        """
        self._rho = np.array([GREY, rho_a, rho_b])
        self.reset(rng)

    @property
    def tiles(self) -> np.ndarray | None:
        """The tile grid, indexed [row (y), column (x)]; None for the Bernoulli floor."""
        return self._tiles

    @property
    def rho(self) -> np.ndarray:
        """The reading probabilities per zone: (grey, rho_A, rho_B), indexed by zone."""
        return self._rho

    def uniform_draws(self, points: int, rng: np.random.Generator) -> np.ndarray:
        """Draw what :meth:`read` draws for ``points`` points (none for the tile floor)."""
        if self._tiles is None:
            return rng.random(points)
        return np.empty(0)

    def read(self, points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return the ground reading (1 white, 0 black, 0.5 grey) under each point.

        Args:
            points: Sensor positions in the world frame, shape (..., 2).
            rng: The env's generator (used by the Bernoulli floor).

        Returns:
            float32 readings of shape (...).
        """
        flat = np.ascontiguousarray(points, np.float64).reshape(-1, 2)
        if self._tiles is None:
            u = self.uniform_draws(flat.shape[0], rng)
            out = _bernoulli_reading(flat, u, self._arena.zone_edge, self._rho)
        else:
            out = _tile_reading(
                flat, self._tiles, self._arena.half, self._arena.zone_edge, self._config.tile_size
            )
        return out.reshape(points.shape[:-1])


@njit(cache=True, inline="always")
def bernoulli_point(y: float, u: float, edge: float, rho: np.ndarray) -> float:
    """The Bernoulli floor's reading at height ``y`` for the uniform draw ``u``."""
    if y > edge:
        return 1.0 if u < rho[ZONE_A] else 0.0
    if y < -edge:
        return 1.0 if u < rho[ZONE_B] else 0.0
    return GREY


@njit(cache=True, inline="always")
def tile_point(x: float, y: float, tiles: np.ndarray, half: float, edge: float,
               size: float) -> float:  # fmt: skip
    """The tile floor's reading at ``(x, y)`` (grey in the nest, also under a straddling tile)."""
    if -edge <= y <= edge:
        return GREY
    n_tiles = tiles.shape[0]
    col = min(max(int(math.floor((x + half) / size)), 0), n_tiles - 1)
    row = min(max(int(math.floor((y + half) / size)), 0), n_tiles - 1)
    return tiles[row, col]


@njit(cache=True)
def _bernoulli_reading(
    points: np.ndarray, u: np.ndarray, edge: float, rho: np.ndarray
) -> np.ndarray:
    out = np.empty(points.shape[0], np.float32)
    for i in range(points.shape[0]):
        out[i] = bernoulli_point(points[i, 1], u[i], edge, rho)
    return out


@njit(cache=True)
def _tile_reading(
    points: np.ndarray, tiles: np.ndarray, half: float, edge: float, size: float
) -> np.ndarray:
    out = np.empty(points.shape[0], np.float32)
    for i in range(points.shape[0]):
        out[i] = tile_point(points[i, 0], points[i, 1], tiles, half, edge, size)
    return out
