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

from swarm_decision_env.baselines.kernels import MODE_HONEY_BEE
from swarm_decision_env.baselines.travel_cycle import TravelCyclePolicy
from swarm_decision_env.baselines.zone_cycle import check_range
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
        listen_from: Per robot, the wait tick after which it listens.
    """

    name = "honey_bee"
    mode = MODE_HONEY_BEE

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
