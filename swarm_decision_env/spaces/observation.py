"""Layout of a robot's observation vector: named fields, never magic slices.

A robot's observation is one float32 vector. :class:`ObservationLayout` names
its fields; read them with ``layout.field(obs, "proximity")`` (works on one
robot's vector or on a stacked (N, D) array) or with the slices in
``layout.slices``. The fields, in order:

| field | size | meaning | low | high |
| --- | --- | --- | --- | --- |
| proximity | 8 | infrared readings, sensor i at i * 45 deg | 0 | 1 |
| light | 8 | light readings, same ring | 0 | 1 |
| ground | 4 | ground readings (1 white, 0 black, 0.5 nest grey) | 0 | 1 |
| beacon | 3 | one-hot: no beacon (nest), zone A, zone B | 0 | 1 |
| radio_count | 2 | belief broadcasts heard this tick tagged A, B | 0 | N - 1 |
| radio_mean | 2 | mean value of those broadcasts (0 if none) | 0 | 1 |
| stig_known | K | the replica holds key k | 0 | 1 |
| stig_value | K | the replica's value for key k (0 if unknown) | 0 | 1 |
| stig_timestamp | K | the replica's Lamport timestamp for key k | 0 | 2^31 |
| privileged | 4 | only with ``privileged_observations``: x, y, cos, sin | -half | half |
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gymnasium import spaces
from numba import njit

STIG_TIMESTAMP_BOUND = float(2**31)
KERNEL_FIELDS = (
    "proximity", "light", "ground", "beacon", "radio_count", "radio_mean",
    "stig_known", "stig_value", "stig_timestamp",
)  # fmt: skip
"""The fields that :func:`fill_observations` writes, in the order of its offsets."""


class FieldLayout:
    """Named fields laid out one after another in a flat vector.

    Subclasses define ``sizes``: field name to width, in vector order.
    """

    @property
    def sizes(self) -> dict[str, int]:
        """Field name to width, in vector order."""
        raise NotImplementedError

    @property
    def slices(self) -> dict[str, slice]:
        """Field name to slice of the vector."""
        out: dict[str, slice] = {}
        start = 0
        for name, size in self.sizes.items():
            out[name] = slice(start, start + size)
            start += size
        return out

    @property
    def size(self) -> int:
        """Length of the vector."""
        return sum(self.sizes.values())

    def field(self, vectors: np.ndarray, name: str) -> np.ndarray:
        """Return field ``name`` of one vector (D,) or of a stack (N, D)."""
        return vectors[..., self.slices[name]]


@dataclass(frozen=True)
class ObservationLayout(FieldLayout):
    """Names and bounds of the observation fields for one configuration.

    Attributes:
        keys: Number of stigmergy keys K.
        n_robots: Swarm size (bounds the radio counts).
        privileged: Whether the privileged ground-truth fields are present.
        arena_half: Half the arena side (bounds the privileged position).
    """

    keys: int
    n_robots: int
    privileged: bool = False
    arena_half: float = 2.0

    @property
    def sizes(self) -> dict[str, int]:
        """Field name to width, in vector order."""
        sizes = {
            "proximity": 8,
            "light": 8,
            "ground": 4,
            "beacon": 3,
            "radio_count": 2,
            "radio_mean": 2,
            "stig_known": self.keys,
            "stig_value": self.keys,
            "stig_timestamp": self.keys,
        }
        if self.privileged:
            sizes["privileged"] = 4
        return sizes

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the documented (low, high) bounds, float32, shape (D,)."""
        low = np.zeros(self.size, np.float32)
        high = np.ones(self.size, np.float32)
        s = self.slices
        high[s["radio_count"]] = max(self.n_robots - 1, 0)
        high[s["stig_timestamp"]] = STIG_TIMESTAMP_BOUND
        if self.privileged:
            p = s["privileged"]
            low[p] = [-self.arena_half, -self.arena_half, -1.0, -1.0]
            high[p] = [self.arena_half, self.arena_half, 1.0, 1.0]
        return low, high

    def kernel_offsets(self) -> np.ndarray:
        """Where each field of :data:`KERNEL_FIELDS` starts, for :func:`fill_observations`."""
        s = self.slices
        return np.array([s[name].start for name in KERNEL_FIELDS], np.int64)

    def space(self) -> spaces.Box:
        """Build the observation space of one robot."""
        low, high = self.bounds()
        return spaces.Box(low, high, dtype=np.float32)


@njit(cache=True)
def fill_observations(
    out: np.ndarray, offsets: np.ndarray, proximity: np.ndarray, light: np.ndarray,
    ground: np.ndarray, beacon: np.ndarray, heard: np.ndarray, known: np.ndarray,
    value: np.ndarray, ts: np.ndarray,
) -> None:  # fmt: skip
    """Write the sensor, radio and replica fields into ``out`` (N, D) in layout order.

    Args:
        out: Observation array to fill; privileged fields (if any) are left alone.
        offsets: Where each field of :data:`KERNEL_FIELDS` starts
            (:meth:`ObservationLayout.kernel_offsets`).
        proximity: (N, 8) readings.
        light: (N, 8) readings.
        ground: (N, 4) readings.
        beacon: (N,) zone heard (0 none, 1 A, 2 B).
        heard: (N, 4) count A, sum A, count B, sum B of this tick's broadcasts.
        known: (N, K) replica flags.
        value: (N, K) replica values.
        ts: (N, K) replica timestamps.
    """
    n, keys = known.shape
    o_prox, o_light, o_ground, o_beacon = offsets[0], offsets[1], offsets[2], offsets[3]
    o_count, o_mean, o_known, o_value, o_ts = (
        offsets[4], offsets[5], offsets[6], offsets[7], offsets[8],
    )  # fmt: skip
    for i in range(n):
        for k in range(proximity.shape[1]):
            out[i, o_prox + k] = proximity[i, k]
        for k in range(light.shape[1]):
            out[i, o_light + k] = light[i, k]
        for k in range(ground.shape[1]):
            out[i, o_ground + k] = ground[i, k]
        for k in range(3):
            out[i, o_beacon + k] = 1.0 if beacon[i] == k else 0.0
        for z in range(2):
            count = heard[i, 2 * z]
            out[i, o_count + z] = count
            out[i, o_mean + z] = heard[i, 2 * z + 1] / count if count > 0 else 0.0
        for k in range(keys):
            out[i, o_known + k] = 1.0 if known[i, k] else 0.0
            out[i, o_value + k] = value[i, k] if known[i, k] else 0.0
            out[i, o_ts + k] = ts[i, k]
