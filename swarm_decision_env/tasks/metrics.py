"""The study's metrics of an episode, measured by the env from ground truth.

- Avoidance: each tick's avoidance predicate (the world's, see
  :mod:`swarm_decision_env.world.sensing.avoidance`) tallied per robot;
  collision-avoidance time per robot = avoiding ticks / (N * 10) s.
- ``conflicts``: stigmergy conflicts counted by the receiving robot.
- Convergence: the first tick at which every robot declares the same zone
  (every voter, when a scenario takes some robots out of the count).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numba import njit

from swarm_decision_env.core.constants import OPINION_NAMES, OPINION_UNDECIDED


def consensus_of(opinions: np.ndarray) -> int:
    """Return OPINION_A or OPINION_B if every robot declares it, else OPINION_UNDECIDED."""
    return int(consensus_code(np.asarray(opinions)))


@njit(cache=True)
def consensus_code(opinions: np.ndarray) -> int:
    """:func:`consensus_of` for compiled callers: the opinion code (raises on no opinions)."""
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
def tally_tick(
    avoiding_now: np.ndarray, bytes_now: np.ndarray, avoid_ticks: np.ndarray,
    bytes_sent: np.ndarray,
) -> tuple[int, int]:  # fmt: skip
    """Add one tick's avoidance and bytes to the per-robot tallies; return the tick's totals."""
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
        avoiders, sent = tally_tick(avoiding_now, bytes_now, self.avoid_ticks, self.bytes_sent)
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
