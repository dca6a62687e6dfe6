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

Subclasses give the wait length W_T, what happens in each wait tick (Honey
Bee broadcasts and listens, Stigmergy puts at tick 45) and the decision at
its end (which zone to go to next). The declared opinion is the assigned zone.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Sequence

import numpy as np
from swarm_decision_env.baselines.primitives import beacon_zone
from swarm_decision_env.baselines.zone_cycle import (
    GOAL_NEST,
    GOAL_ZONE,
    NEST,
    ZONE_A,
    ZONE_B,
    ZoneCyclePolicy,
)

from swarm_decision_env.actions import SwarmAction
from swarm_decision_env.observation import ObservationLayout

GO_TO_ZONE = 0
SAMPLE = 1
RETURN = 2
WAIT = 3
STATE_NAMES = ("GO_TO_ZONE", "SAMPLE", "RETURN", "WAIT")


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

    def _allocate(self, n: int) -> None:
        super()._allocate(n)
        self.timer = np.zeros(n, np.int64)
        self.wait_length = np.zeros(n, np.int64)
        self.cycles = np.zeros(n, np.int64)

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

    @abstractmethod
    def _wait_ticks(self, belief: np.ndarray) -> np.ndarray:
        """Return W_T in ticks (>= 1) for robots with these beliefs."""

    @abstractmethod
    def _wait_tick(self, observations: np.ndarray, action: SwarmAction, mask: np.ndarray) -> None:
        """Fill the messaging of the robots in ``mask`` (WAIT, before their end)."""

    @abstractmethod
    def _decide(self, observations: np.ndarray, action: SwarmAction, mask: np.ndarray) -> None:
        """Update ``self.zone`` of the robots in ``mask`` (their WAIT just ended)."""

    def _restart(self, mask: np.ndarray) -> None:
        """Send the robots in ``mask`` on their next cycle (after a decision)."""
        self.state[mask] = GO_TO_ZONE

    def act(self, observations: np.ndarray) -> SwarmAction:
        """Advance every robot's state machine by one tick and return the actions."""
        obs = np.asarray(observations)
        here = beacon_zone(self.layout, obs)
        state = self.state
        state[(state == GO_TO_ZONE) & (here == self.zone)] = SAMPLE
        sampling = (state == SAMPLE) & (here == self.zone)
        done = self.sampler.add(sampling, self.layout.field(obs, "ground"))
        if done.any():
            self.belief[done] = self.sampler.belief()[done]
            self.sampler.clear(done)
            state[done] = RETURN
        home = (state == RETURN) & (here == NEST)
        if home.any():
            state[home] = WAIT
            self.timer[home] = 0
            self.wait_length[home] = self._wait_ticks(self.belief[home])
        action = self._idle()
        waiting = state == WAIT
        finished = waiting & (self.timer >= self.wait_length)
        active = waiting & ~finished
        self._wait_tick(obs, action, active)
        self.timer[active] += 1
        if finished.any():
            self._decide(obs, action, finished)
            self.cycles[finished] += 1
            self._restart(finished)
        goal_kind = np.where(
            (self.state == GO_TO_ZONE) | (self.state == SAMPLE), GOAL_ZONE, GOAL_NEST
        )
        action.move = self._drive(obs, goal_kind, here)
        action.opinion = self.zone.astype(np.int64)
        return action


def other_zone(zone: np.ndarray) -> np.ndarray:
    """Return zone B for zone A and zone A for zone B (anything else: A)."""
    return np.where(zone == ZONE_A, ZONE_B, ZONE_A).astype(np.int8)
