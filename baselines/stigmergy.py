"""Stigmergy: the Honey Bee cycle with the aggregates kept in the virtual stigmergy.

The study's versioned-communication strategy (its Approach, "Stigmergy"),
tick by tick as its Buzz script. The cycle is Honey Bee's (go to the assigned
zone, sample S_T, return to the nest, a decision makers' timer frozen while
steering back out of a zone) but the wait is fixed and nothing is broadcast.
At timer 46 (``update_tick`` + 1) a robot reads its own zone's aggregate x
from its stigmergy replica (key 0 holds zone A's, key 1 zone B's; the read is
a ``get``, which queues a QUERY) and puts x + w (belief - x) with w = 0.9. At
timer 51 (``wait_ticks`` + 1) it gets both aggregates and follows the larger
(ties keep its zone).

An aggregate the replica does not hold yet reads 0.0, as the script's
``stigmergy.get`` of a missing key does (``nil`` replaced by 0.0).

The script's decision is two strict comparisons (A larger -> A, B larger ->
B), so a tie leaves the robot in no group; ``tie_leaves_no_group=True``
approximates that: the robot declares no opinion, stays in the nest and
decides again every W_T ticks until the aggregates differ (the script's robot
stays in no group for good). By default a tie keeps the robot's zone.
"""

from __future__ import annotations

from typing import Any

from swarm_decision_env.baselines.kernels import MODE_STIGMERGY
from swarm_decision_env.baselines.travel_cycle import TravelCyclePolicy
from swarm_decision_env.core.validation import check_bool, check_float, check_int


class Stigmergy(TravelCyclePolicy):
    """The Stigmergy strategy, vectorised over robots.

    Args:
        samples: S_T, ground samples per belief (50).
        wait_ticks: W_T: the decision comes at timer wait_ticks + 1 (50).
        update_tick: The own zone's aggregate is read and updated at timer
            update_tick + 1 (45: the script's timer 46).
        weight: w in x <- x + w (belief - x) (0.9).
        tie_leaves_no_group: Reproduce the reference's tie bug (see the module
            docstring); False keeps the zone on a tie.
        **motion: The motion keywords every strategy shares (speeds,
            avoidance thresholds, turn limit, creep speed), keyword-only:
            see :class:`~swarm_decision_env.baselines.zone_cycle.MotionParams`.
    """

    name = "stigmergy"
    mode = MODE_STIGMERGY

    def __init__(
        self,
        samples: int = 50,
        wait_ticks: int = 50,
        update_tick: int = 45,
        weight: float = 0.9,
        tie_leaves_no_group: bool = False,
        **motion: Any,
    ) -> None:
        check_int("wait_ticks", wait_ticks, 1)
        check_int("update_tick", update_tick, 0)
        if update_tick >= wait_ticks:
            raise ValueError(
                f"update_tick={update_tick!r} is out of range: "
                f"allowed [0, wait_ticks - 1 = {wait_ticks - 1}]"
            )
        check_float("weight", weight, 0.0, 1.0)
        check_bool("tie_leaves_no_group", tie_leaves_no_group)
        self.wait_ticks_fixed = wait_ticks
        self.update_tick = update_tick
        self.weight = float(weight)
        self.tie_leaves_no_group = bool(tie_leaves_no_group)
        super().__init__(samples, **motion)
