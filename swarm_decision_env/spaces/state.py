"""The env's global state, for centralised critics: ``env.state()`` and ``env.state_space``.

The robots never observe it; a critic trained centrally (MAPPO, QMIX-style
mixers) may. One float32 vector: a block of F values per robot, rows in
``possible_agents`` order, then one shared block. :class:`StateLayout` (the
env's ``state_layout``) names the fields: ``layout.robots(state)`` is the
(N, F) view, ``layout.robot.field(layout.robots(state), "position")`` one
field of every robot, ``layout.shared.field(layout.shared_part(state), "rho")``
a shared one.

Per robot (F = 13 + 2 K):

| field | size | meaning | low | high |
| --- | --- | --- | --- | --- |
| position | 2 | ground-truth x, y in m | -half | half |
| heading | 2 | cos, sin of the heading | -1 | 1 |
| velocity | 2 | displacement in the last tick / 0.1 s, m/s, clipped | -2 vmax | 2 vmax |
| turn_rate | 1 | heading change in the last tick / 0.1 s, rad/s | -10 pi | 10 pi |
| opinion | 3 | one-hot declared opinion: undecided, A, B | 0 | 1 |
| zone | 3 | one-hot of the ground-truth zone: nest, A, B | 0 | 1 |
| stig_known | K | the robot's stigmergy replica holds key k | 0 | 1 |
| stig_value | K | the replica's value of key k (0 if unknown) | 0 | 1 |

Shared (3 + 3 K):

| field | size | meaning | low | high |
| --- | --- | --- | --- | --- |
| rho | 2 | the floor qualities: fill ratios rho_A, rho_B | 0 | 1 |
| time | 1 | ticks so far / ``max_cycles`` | 0 | 1 |
| stig_known_share | K | share of robots whose replica holds key k | 0 | 1 |
| stig_value_mean | K | mean value of key k over the replicas that hold it (0 if none) | 0 | 1 |
| stig_value_spread | K | max - min of those values: how far the replicas disagree | 0 | 1 |

vmax is ``max_speed``; velocity and turn rate are 0 at reset. A robot that
declares A or B is committed (the env knows no other commitment).
Policies' internal states (a Honey Bee robot's timer, a Division of Labor
role) are not the env's and are not in the state. The tile floor's tiles are
summarised by rho (the probability each tile is white), not listed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

from swarm_decision_env.spaces.observation import FieldLayout

VELOCITY_MARGIN = 2.0  # velocity bound, in units of max_speed (pushes can exceed it)


@dataclass(frozen=True)
class RobotStateLayout(FieldLayout):
    """The fields of one robot's block of the state.

    Attributes:
        keys: Number of stigmergy keys K.
    """

    keys: int

    @property
    def sizes(self) -> dict[str, int]:
        """Field name to width, in block order."""
        return {
            "position": 2,
            "heading": 2,
            "velocity": 2,
            "turn_rate": 1,
            "opinion": 3,
            "zone": 3,
            "stig_known": self.keys,
            "stig_value": self.keys,
        }


@dataclass(frozen=True)
class SharedStateLayout(FieldLayout):
    """The fields of the shared block of the state.

    Attributes:
        keys: Number of stigmergy keys K.
    """

    keys: int

    @property
    def sizes(self) -> dict[str, int]:
        """Field name to width, in block order."""
        return {
            "rho": 2,
            "time": 1,
            "stig_known_share": self.keys,
            "stig_value_mean": self.keys,
            "stig_value_spread": self.keys,
        }


@dataclass(frozen=True)
class StateLayout:
    """Names and bounds of the global state for one configuration.

    Attributes:
        n_robots: Swarm size N.
        keys: Number of stigmergy keys K.
        arena_half: Half the arena side (bounds the positions).
        max_speed: Wheel speed limit (bounds the velocities).
        ticks_per_second: Control ticks per second (turns displacements into rates).
    """

    n_robots: int
    keys: int
    arena_half: float = 2.0
    max_speed: float = 0.5
    ticks_per_second: int = 10

    @property
    def robot(self) -> RobotStateLayout:
        """The layout of one robot's block."""
        return RobotStateLayout(self.keys)

    @property
    def shared(self) -> SharedStateLayout:
        """The layout of the shared block."""
        return SharedStateLayout(self.keys)

    @property
    def size(self) -> int:
        """Length of the state vector: N F + the shared block."""
        return self.n_robots * self.robot.size + self.shared.size

    def robots(self, state: np.ndarray) -> np.ndarray:
        """Return the per-robot part of ``state`` (..., D) as a view (..., N, F)."""
        n, f = self.n_robots, self.robot.size
        return state[..., : n * f].reshape(*state.shape[:-1], n, f)

    def shared_part(self, state: np.ndarray) -> np.ndarray:
        """Return the shared part of ``state`` (..., D) as a view."""
        return state[..., self.n_robots * self.robot.size :]

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the documented (low, high) bounds, float32, shape (D,)."""
        low = np.zeros(self.size, np.float32)
        high = np.ones(self.size, np.float32)
        rs = self.robot.slices
        v = VELOCITY_MARGIN * self.max_speed
        w = math.pi * self.ticks_per_second
        for name, lo, hi in (
            ("position", -self.arena_half, self.arena_half),
            ("heading", -1.0, 1.0),
            ("velocity", -v, v),
            ("turn_rate", -w, w),
        ):
            self.robots(low)[:, rs[name]] = lo
            self.robots(high)[:, rs[name]] = hi
        return low, high

    def space(self) -> spaces.Box:
        """Build the state space."""
        low, high = self.bounds()
        return spaces.Box(low, high, dtype=np.float32)

    def build(
        self,
        position: np.ndarray,
        heading: np.ndarray,
        displacement: np.ndarray,
        heading_change: np.ndarray,
        opinion: np.ndarray,
        zone: np.ndarray,
        known: np.ndarray,
        value: np.ndarray,
        rho: tuple[float, float],
        time_fraction: float,
    ) -> np.ndarray:
        """Assemble the state vector from the world's arrays.

        Args:
            position: (N, 2) positions in m.
            heading: (N,) headings in radians.
            displacement: (N, 2) displacement over the last tick in m.
            heading_change: (N,) heading change over the last tick in radians.
            opinion: (N,) declared opinions (0 undecided, 1 A, 2 B).
            zone: (N,) ground-truth zones (0 nest, 1 A, 2 B).
            known: (N, K) replica flags.
            value: (N, K) replica values.
            rho: (rho_A, rho_B).
            time_fraction: Ticks so far / max_cycles.

        Returns:
            The state, float32, shape (D,).
        """
        n = self.n_robots
        state = np.zeros(self.size, np.float32)
        rows = self.robots(state)
        rs = self.robot.slices
        tps = self.ticks_per_second
        v = VELOCITY_MARGIN * self.max_speed
        rows[:, rs["position"]] = position
        rows[:, rs["heading"]] = np.column_stack([np.cos(heading), np.sin(heading)])
        rows[:, rs["velocity"]] = np.clip(displacement * tps, -v, v)
        wrapped = np.arctan2(np.sin(heading_change), np.cos(heading_change))
        rows[:, rs["turn_rate"].start] = wrapped * tps
        index = np.arange(n)
        rows[index, rs["opinion"].start + np.asarray(opinion, np.int64)] = 1.0
        rows[index, rs["zone"].start + np.asarray(zone, np.int64)] = 1.0
        known = np.asarray(known, bool)
        rows[:, rs["stig_known"]] = known
        rows[:, rs["stig_value"]] = np.where(known, value, 0.0)
        shared = self.shared_part(state)
        ss = self.shared.slices
        shared[ss["rho"]] = rho
        shared[ss["time"]] = min(max(time_fraction, 0.0), 1.0)
        holders = known.sum(axis=0)
        held = np.where(known, value, 0.0)
        shared[ss["stig_known_share"]] = holders / max(n, 1)
        shared[ss["stig_value_mean"]] = held.sum(axis=0) / np.maximum(holders, 1)
        # Values lie in [0, 1]: filling the unknown ones with 0 (for the max) and
        # 1 (for the min) leaves both extremes of the known ones unchanged.
        spread = held.max(axis=0, initial=0.0) - np.where(known, value, 1.0).min(
            axis=0, initial=1.0
        )
        shared[ss["stig_value_spread"]] = np.where(holders > 0, spread, 0.0)
        return state
