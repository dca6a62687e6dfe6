"""The cycle shared by Honey Bee and Stigmergy: go, sample, return, wait, decide.

Each robot runs the same state machine (the paper's Fig. 1, left and middle):

| state | behaviour | leaves when | to |
| --- | --- | --- | --- |
| GO_TO_ZONE | PT (zone A) / !PT (zone B) + CA | it hears its zone's beacon | SAMPLE |
| SAMPLE | DF + CA, sampling (1) | S_T samples taken | RETURN |
| RETURN | the opposite taxis + CA | it hears no beacon (nest) | WAIT |
| WAIT | DF + CA in the nest (2), messaging | W_T ticks passed | GO_TO_ZONE |

(1) One ground sample per tick while it hears its zone's beacon (taxis back
if it drifts out). (2) Taxis back if it drifts into a zone. At the end of
WAIT the robot decides which zone to go to next.

Subclasses set the wait: Honey Bee broadcasts and listens for a W_T that
grows with the belief, Stigmergy waits a fixed W_T and puts at tick 45. The
tick itself is one call of
:func:`~swarm_decision_env.baselines.kernels.travel_cycle_step`. The declared
opinion is the assigned zone.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from swarm_decision_env.actions import SwarmAction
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
from swarm_decision_env.observation import ObservationLayout

STATE_NAMES = ("GO_TO_ZONE", "SAMPLE", "RETURN", "WAIT")
__all__ = ["GO_TO_ZONE", "RETURN", "SAMPLE", "STATE_NAMES", "WAIT", "TravelCyclePolicy"]


class TravelCyclePolicy(ZoneCyclePolicy):
    """Go to the assigned zone, sample S_T, return, wait W_T ticks in the nest, decide.

    Robots with an even id start assigned to zone A, odd ids to zone B (the
    study's initial split); every robot starts in GO_TO_ZONE. See
    :class:`~swarm_decision_env.baselines.zone_cycle.ZoneCyclePolicy` for the
    motion and sampling arguments.

    Attributes:
        timer: Wait ticks elapsed in the current WAIT, per robot.
        wait_length: The current W_T of each robot, in ticks.
        cycles: Completed decisions per robot.
    """

    mode = MODE_HONEY_BEE
    # The wait's parameters, set by the subclasses.
    wait_per_belief = 100.0
    listen_fraction = 0.4
    wait_ticks_fixed = 50
    update_tick = 45
    weight = 0.9
    tie_leaves_no_group = False

    def _allocate(self, n: int) -> None:
        super()._allocate(n)
        self.timer = self._imem[:, K.I_TIMER]
        self.wait_length = self._imem[:, K.I_WAIT]
        self.listen_from = self._imem[:, K.I_LISTEN]
        self.cycles = self._imem[:, K.I_CYCLES]
        self.heard_sum = self._mem[:, K.S_SUM_A : K.S_SUM_B + 1]
        self.heard_count = self._mem[:, K.S_COUNT_A : K.S_COUNT_B + 1]

    def _parameters(self) -> np.ndarray:
        par = super()._parameters()
        par[K.P_MODE] = self.mode
        par[K.P_WAIT_PER_BELIEF] = self.wait_per_belief
        par[K.P_LISTEN_FRACTION] = self.listen_fraction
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
