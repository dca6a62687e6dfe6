"""Honey Bee: sample a zone, advertise the belief in the nest for a time proportional to it.

The study's positive-modulation strategy (its Approach, "Honey Bee"), tick by
tick as its Buzz script. Even ids start assigned to zone A, odd ids to B. Each
robot goes to its zone, samples S_T ground readings, returns to the nest and
there, while diffusing, broadcasts {belief, zone sampled} every tick. Its
timer counts the ticks as a decision maker (frozen while it steers back out
of a zone it drifted into); from timer int(100 b) - int(40 b) + 1 on it
listens (what it hears from the next tick on, also while steering back), and
at timer int(100 b) + 1 it compares the mean belief heard for zone A with that
for zone B (its own belief counted for its own zone; a zone nobody was heard
for counts 0.0) and goes to the zone of the larger (ties keep the zone
sampled). Then again.

The radio observation summarises each tick: ``radio_count`` (senders heard,
per zone tag, each at most once a tick) and ``radio_mean`` (their mean
belief). The script keeps the first belief of each distinct neighbour over
the listen window and averages those; we add up count * mean and count over
the window's ticks, so a neighbour heard for k ticks weighs k times. A robot's
belief does not change while it broadcasts and the beliefs carried under one
tag are estimates of the same zone, so both means average nearly the same
values: they differ only in weighting, ours leaning to neighbours that stayed
close longer.
"""

from __future__ import annotations

from typing import Any

from swarm_decision_env.baselines.kernels import MODE_HONEY_BEE
from swarm_decision_env.baselines.travel_cycle import TravelCyclePolicy
from swarm_decision_env.core.validation import check_float


class HoneyBee(TravelCyclePolicy):
    """The Honey Bee strategy, vectorised over robots.

    Args:
        samples: S_T, ground samples per belief (50).
        wait_per_belief: The decision comes at timer int(wait_per_belief *
            belief) + 1 (100: the study's "W_T proportional to the belief").
        listen_fraction: Listen over the last int(wait_per_belief *
            listen_fraction * belief) ticks before it (0.4).
        **motion: The motion keywords every strategy shares (speeds,
            avoidance thresholds, turn limit, creep speed), keyword-only:
            see :class:`~swarm_decision_env.baselines.zone_cycle.MotionParams`.

    Attributes:
        heard_sum: Per robot, sum of beliefs heard in the listen window, columns A, B.
        heard_count: Per robot, number of (sender, tick) heard, columns A, B.
    """

    name = "honey_bee"
    mode = MODE_HONEY_BEE

    def __init__(
        self,
        samples: int = 50,
        wait_per_belief: float = 100.0,
        listen_fraction: float = 0.4,
        **motion: Any,
    ) -> None:
        check_float("wait_per_belief", wait_per_belief, 0.0, 1e6)
        check_float("listen_fraction", listen_fraction, 0.0, 1.0)
        self.wait_per_belief = float(wait_per_belief)
        self.listen_fraction = float(listen_fraction)
        # The script's int(40 b): 100 * 0.4 rounded so that float noise cannot shift it.
        self.listen_per_belief = round(self.wait_per_belief * self.listen_fraction, 9)
        super().__init__(samples, **motion)
