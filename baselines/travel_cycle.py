"""The cycle shared by Honey Bee and Stigmergy: go, sample, return, wait, decide.

Each robot runs the same state machine (the paper's Fig. 1, left and middle):

| state (script group) | behaviour | leaves when | to |
| --- | --- | --- | --- |
| GO_TO_ZONE (followers) | PT (zone A) / !PT (zone B) + CA | it hears its zone's beacon | SAMPLE |
| SAMPLE (exploration) | DF + CA, one sample a tick | S_T samples taken | RETURN |
| | | it hears no beacon of its zone (1) | GO_TO_ZONE |
| RETURN (nesters) | taxis away from the zone heard + CA | it hears no beacon (1) | WAIT |
| WAIT (decision makers) | timer + 1, DF + CA, messaging | the decision (2) | GO_TO_ZONE |
| | | it hears a beacon (timer kept) | RETURN |

(1) On that tick the robot drives its previous goal again (the script calls no
``goto``). (2) Honey Bee at timer int(100 b) + 1, Stigmergy at 51.

Subclasses set the wait: Honey Bee broadcasts every tick and listens over the
last int(40 b) ticks, Stigmergy puts at timer 46. The tick itself is one call of
:func:`~swarm_decision_env.baselines.kernels.travel_cycle_step`. The declared
opinion is the assigned zone.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from swarm_decision_env.baselines import kernels as K
from swarm_decision_env.baselines.kernels import (
    GO_TO_ZONE,
    MODE_HONEY_BEE,
    RETURN,
    SAMPLE,
    WAIT,
    travel_cycle_step,
)
from swarm_decision_env.baselines.zone_cycle import ZONE_A, ZONE_B, ZoneCyclePolicy
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.spaces.observation import ObservationLayout

__all__ = ["GO_TO_ZONE", "RETURN", "SAMPLE", "WAIT", "TravelCyclePolicy"]


class TravelCyclePolicy(ZoneCyclePolicy):
    """Go to the assigned zone, sample S_T, return, wait W_T ticks in the nest, decide.

    Robots with an even id start assigned to zone A, odd ids to zone B (the
    study's initial split); every robot starts in GO_TO_ZONE. See
    :class:`~swarm_decision_env.baselines.zone_cycle.ZoneCyclePolicy` for the
    motion and sampling arguments.

    Attributes:
        timer: Decision-maker ticks counted in the current wait, per robot.
        cycles: Completed decisions per robot.
    """

    mode = MODE_HONEY_BEE
    # The wait's parameters, set by the subclasses.
    wait_per_belief = 100.0
    listen_per_belief = 40.0
    wait_ticks_fixed = 50
    update_tick = 45
    weight = 0.9
    tie_leaves_no_group = False

    def _allocate(self, n: int) -> None:
        super()._allocate(n)
        self.timer = self._imem[:, K.I_TIMER]
        self.cycles = self._imem[:, K.I_CYCLES]
        self.heard_sum = self._mem[:, K.S_SUM_A : K.S_SUM_B + 1]
        self.heard_count = self._mem[:, K.S_COUNT_A : K.S_COUNT_B + 1]

    def _parameters(self) -> np.ndarray:
        par = super()._parameters()
        par[K.P_MODE] = self.mode
        par[K.P_WAIT_PER_BELIEF] = self.wait_per_belief
        par[K.P_LISTEN_PER_BELIEF] = self.listen_per_belief
        par[K.P_WAIT_FIXED] = self.wait_ticks_fixed
        par[K.P_UPDATE_TICK] = self.update_tick
        par[K.P_WEIGHT] = self.weight
        par[K.P_TIE_NO_GROUP] = float(self.tie_leaves_no_group)
        return par

    def reset(
        self, agents: Sequence[str], layout: ObservationLayout, seed: int | None = None
    ) -> None:
        """Start an episode: even ids assigned to zone A, odd ids to zone B.

        Args:
            agents: Agent names (``robot_<id>``), in observation row order.
            layout: The env's observation layout.
            seed: Seed of the policy's generator (unused: the cycle draws nothing).
        """
        super().reset(agents, layout, seed)
        self.zone[:] = np.where(self.ids % 2 == 0, ZONE_A, ZONE_B)
        self.state[:] = GO_TO_ZONE

    def act(self, observations: np.ndarray) -> SwarmAction:
        """Advance every robot's state machine by one tick and return the actions.

        Args:
            observations: float32 array (N, D), one row per robot in agent order.
        """
        return self._step(travel_cycle_step, observations)
