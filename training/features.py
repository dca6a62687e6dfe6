"""On-board observation features for learned policies.

A memoryless network sees one vector per robot per decision. The raw sensor
observation of one tick does not say what a robot has learned so far, so
:class:`FeatureTracker` keeps, per robot and as arrays over robots, what a
Khepera could compute on board from its own observation history:

| field | size | meaning | low | high |
| --- | --- | --- | --- | --- |
| obstacle | 2 | obstacle vector (mean of reading * (cos a, sin a)) times 4, clipped | -1 | 1 |
| avoiding | 1 | the study's avoidance predicate holds this tick | 0 | 1 |
| light_dir | 2 | last trusted unit light direction (the phototaxis memory) | -1 | 1 |
| light_level | 1 | mean light reading | 0 | 1 |
| beacon | 3 | one-hot: nest, zone A, zone B (the beacon heard this tick) | 0 | 1 |
| sample_mean | 2 | mean of the robot's last S_T ground samples taken in zone A, B | 0 | 1 |
| sample_fill | 2 | how many of those S_T slots are filled, / S_T | 0 | 1 |
| beacon_age | 2 | ticks since the robot last heard a zone A, B beacon, / 600, clipped | 0 | 1 |
| radio_heard | 2 | broadcasts heard this tick tagged A, B, squashed: 1 - exp(-count / 4) | 0 | 1 |
| radio_last | 2 | mean value of the last broadcasts heard tagged A, B | 0 | 1 |
| radio_age | 2 | ticks since a broadcast tagged A, B was heard, / 600, clipped | 0 | 1 |
| stig_known | K | the stigmergy replica holds key k | 0 | 1 |
| stig_value | K | the replica's value of key k | 0 | 1 |
| opinion | 3 | one-hot of the robot's own declared opinion: undecided, A, B | 0 | 1 |

A ground sample is the mean of the 4 ground sensors, one per tick, as the
scripted strategies take it (:func:`~swarm_decision_env.baselines.primitives.ground_sample`);
a sample counts for the zone whose beacon the robot hears that tick, and the
nest's grey floor is never sampled. Nothing here depends on N (counts are
squashed, not divided by N), so a policy trained at one swarm size runs at
another. Stigmergy timestamps are left out: they grow without bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

from swarm_decision_env.baselines.primitives import LightTracker, beacon_zone
from swarm_decision_env.spaces.observation import FieldLayout, ObservationLayout
from swarm_decision_env.world.sensing.avoidance import avoiding, obstacle_vector

AGE_CAP = 600  # ticks (60 s): ages saturate at 1 beyond it
OBSTACLE_GAIN = 4.0
RADIO_SCALE = 4.0
ZONES = 2  # the two candidate zones, A and B


@dataclass(frozen=True)
class FeatureLayout(FieldLayout):
    """Names and sizes of the feature vector for ``keys`` stigmergy keys.

    Attributes:
        keys: Number of stigmergy keys K.
    """

    keys: int

    @property
    def sizes(self) -> dict[str, int]:
        """Field name to width, in vector order."""
        return {
            "obstacle": 2,
            "avoiding": 1,
            "light_dir": 2,
            "light_level": 1,
            "beacon": 3,
            "sample_mean": ZONES,
            "sample_fill": ZONES,
            "beacon_age": ZONES,
            "radio_heard": ZONES,
            "radio_last": ZONES,
            "radio_age": ZONES,
            "stig_known": self.keys,
            "stig_value": self.keys,
            "opinion": 3,
        }

    def space(self) -> spaces.Box:
        """The observation space of one robot in the learnable wrapper."""
        low = np.zeros(self.size, np.float32)
        high = np.ones(self.size, np.float32)
        for name in ("obstacle", "light_dir"):
            low[self.slices[name]] = -1.0
        return spaces.Box(low, high, dtype=np.float32)


class FeatureTracker:
    """Per-robot on-board memory, updated once per tick from the raw observation.

    Args:
        n: Number of robots.
        layout: The env's observation layout.
        samples: S_T, the ground samples each zone's running mean covers.
    """

    def __init__(self, n: int, layout: ObservationLayout, samples: int = 50) -> None:
        if samples < 1:
            raise ValueError(f"samples={samples!r} is out of range: allowed >= 1")
        self.n = n
        self.layout = layout
        self.samples = samples
        self.features_layout = FeatureLayout(layout.keys)
        self.light = LightTracker(n)
        self.buffer = np.zeros((n, ZONES, samples), np.float64)
        self.count = np.zeros((n, ZONES), np.int64)
        self.slot = np.zeros((n, ZONES), np.int64)
        self.beacon_age = np.full((n, ZONES), AGE_CAP, np.int64)
        self.radio_last = np.zeros((n, ZONES), np.float64)
        self.radio_age = np.full((n, ZONES), AGE_CAP, np.int64)
        self.opinion = np.zeros(n, np.int64)
        self.light_dir = self.light.last.copy()
        self._rows = np.arange(n)
        space = self.features_layout.space()
        self._low, self._high = space.low, space.high
        self._slices = self.features_layout.slices
        self._obs_slices = layout.slices

    def sample_mean(self) -> np.ndarray:
        """Mean of each robot's stored samples per zone, 0 where none, shape (N, 2)."""
        total = self.buffer.sum(axis=2)
        return np.divide(total, self.count, out=np.zeros_like(total), where=self.count > 0)

    def update(self, obs: np.ndarray) -> None:
        """Take one tick's raw observations (N, D) into the memory."""
        s = self._obs_slices
        zone = beacon_zone(self.layout, obs).astype(np.int64)
        sample = obs[:, s["ground"]].mean(axis=1)
        in_zone = zone > 0
        rows = self._rows[in_zone]
        z = zone[in_zone] - 1
        self.buffer[rows, z, self.slot[rows, z]] = sample[in_zone]
        self.slot[rows, z] = (self.slot[rows, z] + 1) % self.samples
        self.count[rows, z] = np.minimum(self.count[rows, z] + 1, self.samples)
        heard_zone = zone[:, None] == np.arange(1, ZONES + 1)[None, :]
        self.beacon_age = np.where(heard_zone, 0, np.minimum(self.beacon_age + 1, AGE_CAP))
        heard = obs[:, s["radio_count"]] > 0
        self.radio_last = np.where(heard, obs[:, s["radio_mean"]], self.radio_last)
        self.radio_age = np.where(heard, 0, np.minimum(self.radio_age + 1, AGE_CAP))
        self.light_dir = self.light.update(obs[:, s["light"]])

    def features(self, obs: np.ndarray) -> np.ndarray:
        """Assemble the feature matrix (N, F) from the memory and the latest observation."""
        lay = self.layout
        f = self.features_layout
        s = self._slices
        prox = lay.field(obs, "proximity")
        counts = lay.field(obs, "radio_count").astype(np.float64)
        out = np.zeros((self.n, f.size), np.float32)
        out[:, s["obstacle"]] = np.clip(obstacle_vector(prox) * OBSTACLE_GAIN, -1.0, 1.0)
        out[:, s["avoiding"]] = avoiding(prox)[:, None]
        out[:, s["light_dir"]] = self.light_dir
        out[:, s["light_level"]] = lay.field(obs, "light").mean(axis=1, keepdims=True)
        out[:, s["beacon"]] = lay.field(obs, "beacon")
        out[:, s["sample_mean"]] = self.sample_mean()
        out[:, s["sample_fill"]] = self.count / self.samples
        out[:, s["beacon_age"]] = self.beacon_age / AGE_CAP
        out[:, s["radio_heard"]] = 1.0 - np.exp(-counts / RADIO_SCALE)
        out[:, s["radio_last"]] = self.radio_last
        out[:, s["radio_age"]] = self.radio_age / AGE_CAP
        out[:, s["stig_known"]] = lay.field(obs, "stig_known")
        out[:, s["stig_value"]] = lay.field(obs, "stig_value")
        out[self._rows, s["opinion"].start + np.clip(self.opinion, 0, 2)] = 1.0
        return np.clip(out, self._low, self._high)
