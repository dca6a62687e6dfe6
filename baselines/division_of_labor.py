"""Division of Labor: fixed samplers in each zone, networkers in the nest.

The study's structured strategy (its Approach, "Division of Labor"), tick by
tick as its Buzz script. Roles follow the id: id % 3 == 0 samples zone A,
== 1 samples zone B, == 2 is a networker.

| role | state | behaviour | leaves when | to |
| --- | --- | --- | --- | --- |
| sampler | GO_TO_ZONE | PT (A) / !PT (B) + CA | it hears its zone's beacon | SAMPLE |
| sampler | SAMPLE | DF + CA in the zone, sampling (1) | it loses the beacon (3) | GO_TO_ZONE |
| networker | NETWORK | DF + CA in the nest, reading (2) | it hears a beacon (3) | GO_TO_ZONE |
| networker | GO_TO_ZONE | taxis away from that zone + CA | it hears no beacon | NETWORK |

(1) One sample per tick. Every S_T samples, with b their mean: the sampler's
own running estimate x (0 at first, kept by the sampler, not read from the
replica) becomes x + w (b - x) with w = 0.9 and is put to its zone's key (key
0 zone A, key 1 zone B); it gets both keys, and its opinion becomes its own
zone if x is at least the other key's value (the replica's, or the last one
read; 0.0 while unknown), else the other zone.
(2) Every tick: get both keys, opinion = the zone of the larger aggregate
(a tie keeps the opinion; undecided until one aggregate is larger).
(3) On that tick the robot drives its previous goal again (no ``goto``).

Two bugs of the script are quirks (:mod:`swarm_decision_env.core.quirks`):
``first_put_zero=True``: the update is skipped while the sampler's replica
does not know its own key yet, so a first put then writes 0.0 (the script's
x stays 0 until the key is known); ``networker_tie_reset=True``: a networker
that reads two equal aggregates resets its opinion to undecided.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from swarm_decision_env.baselines import kernels as K
from swarm_decision_env.baselines.kernels import GO_TO_ZONE, NETWORK, division_of_labor_step
from swarm_decision_env.baselines.zone_cycle import (
    ZONE_A,
    ZONE_B,
    ZONE_NEST,
    ZoneCyclePolicy,
)
from swarm_decision_env.core.validation import check_bool, check_float, check_int
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.spaces.observation import ObservationLayout


class DivisionOfLabor(ZoneCyclePolicy):
    """The Division of Labor strategy, vectorised over robots.

    Args:
        samples: S_T, ground samples per update (50).
        weight: w in x <- x + w (belief - x) (0.9).
        roles: Role cycle over ids: robot i takes ``roles[i % len(roles)]``,
            "A" (sample zone A), "B" (sample zone B) or "nest" (networker)
            (the study: ("A", "B", "nest")).
        networker_read_every: A networker gets both aggregates (queues QUERYs)
            every this many ticks (1: "constantly keeps track").
        first_put_zero: The script's bug: no update while the own key is
            unknown locally (a first put of 0.0).
        networker_tie_reset: The script's bug: a networker's tie resets its
            opinion to undecided.
        **motion: The motion keywords every strategy shares (speeds,
            avoidance thresholds, turn limit, creep speed), keyword-only:
            see :class:`~swarm_decision_env.baselines.zone_cycle.MotionParams`.

    Attributes:
        opinion: Declared opinion per robot (0 undecided, 1 A, 2 B).
        puts: Puts made per robot.
    """

    name = "division_of_labor"

    def __init__(
        self,
        samples: int = 50,
        weight: float = 0.9,
        roles: Sequence[str] = ("A", "B", "nest"),
        networker_read_every: int = 1,
        first_put_zero: bool = False,
        networker_tie_reset: bool = False,
        **motion: Any,
    ) -> None:
        check_float("weight", weight, 0.0, 1.0)
        check_int("networker_read_every", networker_read_every, 1)
        check_bool("first_put_zero", first_put_zero)
        check_bool("networker_tie_reset", networker_tie_reset)
        roles = tuple(roles)
        if not roles or any(r not in _ROLE_ZONE for r in roles):
            raise ValueError(
                f"roles={roles!r} is not allowed: a non-empty sequence of {list(_ROLE_ZONE)}"
            )
        self.weight = float(weight)
        self.roles = roles
        self.networker_read_every = networker_read_every
        self.first_put_zero = bool(first_put_zero)
        self.networker_tie_reset = bool(networker_tie_reset)
        super().__init__(samples, **motion)

    def _allocate(self, n: int) -> None:
        super()._allocate(n)
        self.opinion = self._imem[:, K.I_HELD]
        self.puts = self._imem[:, K.I_PUTS]
        self.ticks = self._imem[:, K.I_TICKS]

    def _parameters(self) -> np.ndarray:
        par = super()._parameters()
        par[K.P_WEIGHT] = self.weight
        par[K.P_READ_EVERY] = self.networker_read_every
        par[K.P_FIRST_PUT_ZERO] = float(self.first_put_zero)
        par[K.P_TIE_RESET] = float(self.networker_tie_reset)
        return par

    def reset(
        self, agents: Sequence[str], layout: ObservationLayout, seed: int | None = None
    ) -> None:
        """Start an episode: roles from the ids, every opinion undecided.

        Args:
            agents: Agent names (``robot_<id>``), in observation row order.
            layout: The env's observation layout.
            seed: Seed of the policy's generator (unused: the strategy draws nothing).
        """
        super().reset(agents, layout, seed)
        zone_of_role = np.array([_ROLE_ZONE[r] for r in self.roles], np.int8)
        self.zone[:] = zone_of_role[self.ids % len(self.roles)]
        self.state[:] = np.where(self.zone == ZONE_NEST, NETWORK, GO_TO_ZONE)

    def act(self, observations: np.ndarray) -> SwarmAction:
        """Advance every robot's state machine by one tick and return the actions.

        Args:
            observations: float32 array (N, D), one row per robot in agent order.
        """
        return self._step(division_of_labor_step, observations)


_ROLE_ZONE = {"A": ZONE_A, "B": ZONE_B, "nest": ZONE_NEST}
