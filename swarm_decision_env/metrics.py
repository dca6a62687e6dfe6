"""The study's metrics, measured by the env from ground truth.

- ``avoiding``: the study's avoidance predicate on a robot's own proximity
  readings. The obstacle vector is the mean over the 8 sensors of
  reading * (cos a, sin a); a robot drives straight only while that vector is
  shorter than 0.10 and within +-7.5 deg of straight ahead, and is avoiding
  otherwise. Collision-avoidance time per robot = avoiding ticks / (N * 10) s.
- ``conflicts``: stigmergy conflicts counted by the receiving robot.
- Convergence: the first tick at which every robot declares the same zone
  (every voter, when a scenario takes some robots out of the count).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numba import njit

from swarm_decision_env.constants import OPINION_NAMES, OPINION_UNDECIDED
from swarm_decision_env.sensors import SENSOR_ANGLES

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


def consensus_of(opinions: np.ndarray) -> int:
    """Return OPINION_A or OPINION_B if every robot declares it, else OPINION_UNDECIDED."""
    return int(_consensus(np.asarray(opinions)))


@njit(cache=True)
def _consensus(opinions: np.ndarray) -> int:
    if opinions.shape[0] == 0:
        raise IndexError("consensus of no opinions")
    first = opinions[0]
    if first == OPINION_UNDECIDED:
        return OPINION_UNDECIDED
    for i in range(1, opinions.shape[0]):
        if opinions[i] != first:
            return OPINION_UNDECIDED
    return int(first)


@njit(cache=True)
def total(values: np.ndarray) -> int:
    """The sum of an int array as a Python int (a compiled loop: cheaper than ``.sum()`` here)."""
    out = 0
    for i in range(values.shape[0]):
        out += values[i]
    return out


@njit(cache=True)
def _tally(
    avoiding_now: np.ndarray, bytes_now: np.ndarray, avoid_ticks: np.ndarray,
    bytes_sent: np.ndarray,
) -> tuple[int, int]:  # fmt: skip
    avoiders = 0
    sent = 0
    for i in range(avoiding_now.shape[0]):
        if avoiding_now[i]:
            avoid_ticks[i] += 1
            avoiders += 1
        bytes_sent[i] += bytes_now[i]
        sent += bytes_now[i]
    return avoiders, sent


@dataclass
class EpisodeMetrics:
    """The ``episode`` info of the last tick: the study's headline metrics.

    Attributes:
        converged: Whether every robot declared the same zone before the limit.
        consensus: "A", "B" or None.
        correct: Whether the consensus is the zone with the higher fill ratio;
            None when no zone is better (``rho_a == rho_b``).
        convergence_time_s: Simulated seconds to consensus (None if none).
        collision_time_per_robot_s: Avoiding ticks / (N * 10).
        conflicts_per_robot: Stigmergy conflicts / N.
        ticks: Ticks simulated.
        bytes_per_robot: Radio bytes sent / N.
    """

    converged: bool
    consensus: str | None
    correct: bool | None
    convergence_time_s: float | None
    collision_time_per_robot_s: float
    conflicts_per_robot: float
    ticks: int
    bytes_per_robot: float

    def as_dict(self) -> dict[str, Any]:
        """Return the metrics as a plain dict."""
        return asdict(self)


class MetricsTracker:
    """Accumulates the per-tick measurements of one episode.

    Args:
        n: Number of robots.
        better: The better zone (OPINION_A or OPINION_B), or OPINION_UNDECIDED
            if both zones have the same fill ratio (then no consensus is correct
            or wrong: ``correct`` is None).
        ticks_per_second: Control ticks per simulated second.
    """

    def __init__(self, n: int, better: int, ticks_per_second: int) -> None:
        """Start an episode with every counter at zero."""
        self.n = n
        self.better = better
        self.tps = ticks_per_second
        self.avoid_ticks = np.zeros(n, np.int64)
        self.bytes_sent = np.zeros(n, np.int64)
        self.ticks = 0
        self.consensus = OPINION_UNDECIDED

    def update(
        self, avoiding_now: np.ndarray, bytes_now: np.ndarray, consensus: int
    ) -> tuple[int, int]:
        """Record one tick and the consensus of its opinions (see :func:`consensus_of`).

        Args:
            avoiding_now: Each robot's avoidance predicate this tick, bool (N,).
            bytes_now: Bytes each robot sent this tick, int (N,).
            consensus: The tick's consensus.

        Returns:
            The robots avoiding and the bytes sent this tick, over the swarm.
        """
        self.ticks += 1
        self.consensus = consensus
        avoiders, sent = _tally(avoiding_now, bytes_now, self.avoid_ticks, self.bytes_sent)
        return int(avoiders), int(sent)

    def correct(self) -> bool | None:
        """Whether the current consensus is the better zone.

        Returns:
            True or False for a consensus when one zone is better; False with no
            consensus; None when no zone is better (``rho_a == rho_b``), whatever
            the swarm declares.
        """
        if self.better == OPINION_UNDECIDED:
            return None
        if self.consensus == OPINION_UNDECIDED:
            return False
        return self.consensus == self.better

    def summary(self, conflicts: np.ndarray) -> EpisodeMetrics:
        """Return the episode metrics so far."""
        converged = self.consensus != OPINION_UNDECIDED
        name = OPINION_NAMES[self.consensus]
        return EpisodeMetrics(
            converged=converged,
            consensus=name,
            correct=self.correct(),
            convergence_time_s=self.ticks / self.tps if converged else None,
            collision_time_per_robot_s=float(self.avoid_ticks.sum()) / (self.n * self.tps),
            conflicts_per_robot=float(conflicts.sum()) / self.n,
            ticks=self.ticks,
            bytes_per_robot=float(self.bytes_sent.sum()) / self.n,
        )
