"""Honey Bee: sample a zone, advertise the belief in the nest for a time proportional to it.

The study's positive-modulation strategy (its Approach, "Honey Bee"; DESIGN.md
section 4). Even ids start assigned to zone A, odd ids to B. Each robot goes
to its zone, samples S_T ground readings, returns to the nest and there,
while diffusing, broadcasts {belief, zone tag} every tick for
W_T = 100 * belief ticks. During the last 40 % of W_T it listens; at the end
it compares the mean belief heard for zone A with that for zone B (its own
belief counted for its own zone; a zone nobody was heard for counts 0.0) and
switches zone if the other zone's mean is larger (ties keep). Then again.

The radio observation summarises each tick: ``radio_count`` (senders heard,
per zone tag, each at most once) and ``radio_mean`` (their mean belief). The
reference keeps the latest belief of each neighbour over the listen window
and averages those; we add up count * mean and count over the window's ticks,
so a neighbour heard for k ticks weighs k times. A robot's belief does not
change while it broadcasts, so both means average the same values and differ
only in weighting: ours leans to neighbours that stayed close longer.
"""

from __future__ import annotations

import math

import numpy as np
from swarm_decision_env.baselines.travel_cycle import TravelCyclePolicy, other_zone
from swarm_decision_env.baselines.zone_cycle import ZONE_A, ZONE_B, check_range

from swarm_decision_env.actions import SwarmAction
from swarm_decision_env.metrics import AVOID_ANGLE, AVOID_LENGTH


class HoneyBee(TravelCyclePolicy):
    """The Honey Bee strategy, vectorised over robots.

    Args:
        samples: S_T, ground samples per belief (50).
        wait_per_belief: W_T = round(wait_per_belief * belief) ticks, at least
            1 (100: the study's "W_T proportional to the belief").
        listen_fraction: Listen during this last fraction of W_T (0.4).
        diffusion_speed: Diffusion speed, fraction of max speed (1.0).
        taxis_speed: Phototaxis speed, fraction of max speed (1.0).
        avoidance_speed: Collision-avoidance speed, fraction of max speed (1.0).
        avoid_length: Avoidance threshold on the obstacle-vector length (0.10).
        avoid_angle_deg: Avoidance threshold on its angle, degrees (7.5).
        max_goal_angle_deg: Turn limit of the goal vectors, degrees (89; None
            for none), a workaround of the env's hard-turn overshoot.

    Attributes:
        heard_sum: Per robot, sum of beliefs heard in the listen window, columns A, B.
        heard_count: Per robot, number of (sender, tick) heard, columns A, B.
    """

    name = "honey_bee"

    def __init__(
        self,
        samples: int = 50,
        wait_per_belief: float = 100.0,
        listen_fraction: float = 0.4,
        diffusion_speed: float = 1.0,
        taxis_speed: float = 1.0,
        avoidance_speed: float = 1.0,
        avoid_length: float = AVOID_LENGTH,
        avoid_angle_deg: float = math.degrees(AVOID_ANGLE),
        max_goal_angle_deg: float | None = 89.0,
    ) -> None:
        check_range("wait_per_belief", wait_per_belief, 0.0, 1e6)
        check_range("listen_fraction", listen_fraction, 0.0, 1.0)
        self.wait_per_belief = float(wait_per_belief)
        self.listen_fraction = float(listen_fraction)
        super().__init__(
            samples,
            diffusion_speed,
            taxis_speed,
            avoidance_speed,
            avoid_length,
            avoid_angle_deg,
            max_goal_angle_deg,
        )

    def _allocate(self, n: int) -> None:
        super()._allocate(n)
        self.heard_sum = np.zeros((n, 2), np.float64)
        self.heard_count = np.zeros((n, 2), np.float64)
        self.listen_from = np.zeros(n, np.int64)

    def _wait_ticks(self, belief: np.ndarray) -> np.ndarray:
        return np.maximum(np.rint(self.wait_per_belief * belief).astype(np.int64), 1)

    def _listen(self, observations: np.ndarray, mask: np.ndarray) -> None:
        count = self.layout.field(observations, "radio_count").astype(np.float64)
        mean = self.layout.field(observations, "radio_mean").astype(np.float64)
        listening = mask & (self.timer > self.listen_from)
        self.heard_count[listening] += count[listening]
        self.heard_sum[listening] += (count * mean)[listening]

    def _wait_tick(self, observations: np.ndarray, action: SwarmAction, mask: np.ndarray) -> None:
        starting = mask & (self.timer == 0)
        if starting.any():
            self.heard_sum[starting] = 0.0
            self.heard_count[starting] = 0.0
            self.listen_from[starting] = self._listen_start()[starting]
        self._listen(observations, mask)
        action.broadcast = np.where(mask, self.zone, 0).astype(np.int64)
        action.belief = np.where(mask, self.belief, 0.0)

    def _listen_start(self) -> np.ndarray:
        # Listen in the last L = round(listen_fraction * W_T) ticks: the wait ticks
        # t with W_T - L < t <= W_T read the broadcasts sent in ticks W_T - L .. W_T - 1
        # (an observation holds what was heard during the previous tick).
        listen = np.rint(self.listen_fraction * self.wait_length).astype(np.int64)
        return self.wait_length - listen

    def _decide(self, observations: np.ndarray, action: SwarmAction, mask: np.ndarray) -> None:
        self._listen(observations, mask)
        own_a = self.zone == ZONE_A
        own_b = self.zone == ZONE_B
        sum_a = self.heard_sum[:, 0] + np.where(own_a, self.belief, 0.0)
        cnt_a = self.heard_count[:, 0] + own_a
        sum_b = self.heard_sum[:, 1] + np.where(own_b, self.belief, 0.0)
        cnt_b = self.heard_count[:, 1] + own_b
        mean_a = np.divide(sum_a, cnt_a, out=np.zeros_like(sum_a), where=cnt_a > 0)
        mean_b = np.divide(sum_b, cnt_b, out=np.zeros_like(sum_b), where=cnt_b > 0)
        own_mean = np.where(own_a, mean_a, mean_b)
        other_mean = np.where(own_a, mean_b, mean_a)
        switch = mask & (other_mean > own_mean)
        self.zone[switch] = other_zone(self.zone)[switch]
