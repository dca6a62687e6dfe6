"""Scenarios beyond the study: sites that change, robots that fail, robots that lie.

:class:`ScenarioTask` is the study's :class:`~swarm_decision_env.tasks.decision.DecisionTask`
with three kinds of events, set by the scenario keywords of
:class:`~swarm_decision_env.config.env_config.EnvConfig`
(:mod:`swarm_decision_env.config.scenario_config` validates them). The env picks it
whenever one is set (:func:`task_for`); without them the study's task runs,
bit for bit as before.

- **Site changes** (``site_changes``): from the tick that starts at each
  change's time, the floor reads the new fill ratios (the Bernoulli floor
  draws with them; the tile floor redraws its tiles) and the better site is
  the new one. The episode ends on a consensus only after the last change.
- **Failures** (``failures``): robots chosen at reset fail from the tick that
  starts at the failure's time. ``crash``: the robot stops (its move is zero:
  its wheels stop and the drive's force limit brakes it within 0.2 s),
  sends and hears nothing on the radio, makes no stigmergy operation and its
  declared opinion stays what it was; it stays in the physics as an obstacle.
  ``mute``: it moves and hears but never transmits. ``motor``: it cannot move
  but its radio works.
- **Stubborn robots** (``stubborn_share``): robots chosen at reset declare
  ``stubborn_opinion`` every tick; every ``stubborn_put_period`` ticks
  (from tick 0) they put 1.0 to its zone's key and 0.0 to the other keys
  (key 0 is zone A, key 1 zone B, as the baselines use them), and on every
  other tick they broadcast it tagged with belief 1.0. (A 75-byte packet
  holds one broadcast or two stigmergy messages, the broadcast first: a
  robot that broadcast on every tick would never send its PUT.) They move
  as their policy says and make its gets; the policy's other choices for
  them are overridden, and every other robot runs the policy unchanged.

Failed and stubborn robots leave the consensus count: the swarm has
converged when every *voter* (every robot that is neither) declares the same
zone. Stubborn robots are drawn first, then each failure's robots from those
left, all from the env's generator after the world's own draws, so the
placement and floor of a seed do not depend on the scenario.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.config.scenario_config import (
    Failure,
    SiteChange,
    failure_plan,
    scenario_active,
    share_count,
    site_schedule,
)
from swarm_decision_env.core.constants import (
    OPINION_A,
    OPINION_B,
    OPINION_UNDECIDED,
    key_of,
    other_site,
    zone_of,
)
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.tasks.decision import DecisionTask, better_of
from swarm_decision_env.world.simulator import World

HEALTHY = 0
CRASHED = 1
MUTE = 2
MOTOR = 3
FAILURE_CODES = {"crash": CRASHED, "mute": MUTE, "motor": MOTOR}
"""Failure kind -> the code of :attr:`ScenarioTask.failed`."""
ROLE_NAMES = ("voter", "crashed", "mute", "motor", "stubborn")
"""Display names of :meth:`ScenarioTask.roles` (its codes index them)."""
ROLE_STUBBORN = 4


def task_for(config: EnvConfig) -> type[DecisionTask]:
    """The task class the env runs for ``config``.

    Returns:
        :class:`ScenarioTask` when a scenario keyword is set, else the study's
        :class:`~swarm_decision_env.tasks.decision.DecisionTask`.
    """
    return ScenarioTask if scenario_active(config) else DecisionTask


@njit(cache=True)
def override_actions(
    stubborn: np.ndarray, zone: int, put_now: bool, key: int, failed: np.ndarray,
    frozen: np.ndarray, move: np.ndarray, broadcast: np.ndarray, belief: np.ndarray,
    put: np.ndarray, put_value: np.ndarray, get: np.ndarray, opinion: np.ndarray,
) -> None:  # fmt: skip
    """Override the stubborn and failed robots' actions of one tick, in place.

    A stubborn robot declares ``zone``, broadcasts it with belief 1 (except on
    its put ticks, ``put_now``: a packet holds one broadcast or two stigmergy
    messages, the broadcast first, so its PUT would never be sent) and puts 1
    for the zone's ``key`` on its put ticks. A crashed or motor-failed robot
    stands still; a crashed or mute one broadcasts nothing; a crashed one puts
    and gets nothing and declares its ``frozen`` opinion.
    """
    keys = put.shape[1]
    for i in range(stubborn.shape[0]):
        if stubborn[i]:
            opinion[i] = zone
            broadcast[i] = 0 if put_now else zone
            belief[i] = 1.0
            for k in range(keys):
                put[i, k] = put_now
                put_value[i, k] = 1.0 if k == key else 0.0
        f = failed[i]
        if f == CRASHED or f == MOTOR:
            move[i, 0] = 0.0
            move[i, 1] = 0.0
        if f == CRASHED or f == MUTE:
            broadcast[i] = 0
        if f == CRASHED:
            for k in range(keys):
                put[i, k] = False
                get[i, k] = False
            opinion[i] = frozen[i]


@njit(cache=True)
def voters_consensus(opinions: np.ndarray, voters: np.ndarray) -> int:
    """The opinion every voter declares, or OPINION_UNDECIDED (``consensus_of`` on the voters).

    Raises:
        IndexError: If no robot votes.
    """
    first = -1
    for i in range(opinions.shape[0]):
        if not voters[i]:
            continue
        if first == -1:
            first = opinions[i]
            if first == OPINION_UNDECIDED:
                return OPINION_UNDECIDED
        elif opinions[i] != first:
            return OPINION_UNDECIDED
    if first == -1:
        raise IndexError("consensus of no opinions")
    return first


@njit(cache=True)
def voter_shares(
    opinion: np.ndarray, zone: np.ndarray, voters: np.ndarray, better: int, better_zone: int
) -> tuple[int, int, int]:
    """Voters, voters declaring ``better`` and voters standing in ``better_zone``."""
    count = declared = present = 0
    for i in range(opinion.shape[0]):
        if voters[i]:
            count += 1
            declared += opinion[i] == better
            present += zone[i] == better_zone
    return count, declared, present


class ScenarioTask(DecisionTask):
    """The study's task with site changes, failures and stubborn robots.

    Args:
        config: The validated env config; its scenario keywords set the events.
    """

    def __init__(self, config: EnvConfig) -> None:
        """Read the schedule; the robots are drawn at :meth:`reset`."""
        super().__init__(config)
        tps = config.ticks_per_second
        self.changes: tuple[SiteChange, ...] = site_schedule(str(config.site_changes), tps)
        self.failures: tuple[Failure, ...] = failure_plan(str(config.failures), tps)
        self.n_stubborn = share_count(config.stubborn_share, config.n_robots)
        self.stubborn_zone = int(self._stubborn_zone())  # a plain int: kernels read it
        self.victims: list[np.ndarray] = []  # per failure, the robots it strikes
        self._start(np.zeros(config.n_robots, np.bool_))

    def _start(self, stubborn: np.ndarray) -> None:
        """The episode state at its first tick, with these robots stubborn."""
        n = self.config.n_robots
        self.stubborn = stubborn
        self.failed = np.zeros(n, np.int8)
        self._any_failed = False
        self._rho = (self.config.rho_a, self.config.rho_b)
        self._frozen = np.zeros(n, np.int8)
        self._last_opinion = np.zeros(n, np.int8)
        self._voters = ~stubborn
        self._reconverged: list[int | None] = []  # per change fired: tick re-converged
        self._declared_better: list[float] = []
        self._in_better_zone: list[float] = []
        self._consensus_since = 0

    def reset(self, world: World, rng: np.random.Generator) -> None:
        """Start an episode: the initial fill ratios, then draw the stubborn and failing robots."""
        n = self.config.n_robots
        self._rho = (self.config.rho_a, self.config.rho_b)  # the tracker's better site
        super().reset(world, rng)
        order = rng.permutation(n)
        stubborn = np.zeros(n, np.bool_)
        stubborn[order[: self.n_stubborn]] = True
        start = self.n_stubborn
        self.victims = []
        for failure in self.failures:
            count = failure.count(n)
            self.victims.append(np.sort(order[start : start + count]))
            start += count
        self._start(stubborn)
        world.silent = None
        world.deaf = None

    def _stubborn_zone(self) -> int:
        choice = self.config.stubborn_opinion
        if choice == "A":
            return OPINION_A
        if choice == "B":
            return OPINION_B
        better = better_of(self.config.rho_a, self.config.rho_b)
        if better == OPINION_UNDECIDED:  # only without stubborn robots (checked by the config)
            return OPINION_UNDECIDED
        return better if choice == "better" else other_site(better)

    def fill_ratios(self) -> tuple[float, float]:
        """The fill ratios in force now (after the site changes so far)."""
        return self._rho

    def role_codes(self) -> np.ndarray:
        """Each robot's role now, an index into :data:`ROLE_NAMES`, shape (N,) int8."""
        role = self.failed.copy()
        role[self.stubborn] = ROLE_STUBBORN
        return role

    def roles(self) -> list[str]:
        """Each robot's role now: "voter", "crashed", "mute", "motor" or "stubborn"."""
        return [ROLE_NAMES[r] for r in self.role_codes().tolist()]

    def voters(self) -> np.ndarray:
        """The robots that count in the consensus: neither stubborn nor failed."""
        return self._voters

    def consensus(self, opinions: np.ndarray) -> int:
        """The voters' consensus this tick; remembers the tick each consensus run began."""
        consensus = int(voters_consensus(opinions, self._voters))
        if consensus != self.tracker.consensus:
            self._consensus_since = self.tick  # the index of the tick being scored
        return consensus

    def begin_tick(self, world: World, action: SwarmAction) -> SwarmAction:
        """Fire the events due at this tick, then override the stubborn and failed robots."""
        tick = self.tick
        for change in self.changes:
            if change.tick == tick:
                self._change_sites(world, change)
        for failure, victims in zip(self.failures, self.victims, strict=True):
            if failure.tick == tick:
                self._fail(world, failure, victims)
        if self.n_stubborn or self._any_failed:
            key = int(key_of(self.stubborn_zone)) if self.n_stubborn else -1
            override_actions(
                self.stubborn, self.stubborn_zone, tick % self.config.stubborn_put_period == 0,
                key, self.failed, self._frozen, action.move, action.broadcast, action.belief,
                action.put, action.put_value, action.get, action.opinion,
            )  # fmt: skip
        return action

    def _change_sites(self, world: World, change: SiteChange) -> None:
        self._rho = (change.rho_a, change.rho_b)
        world.floor.set_fill_ratios(change.rho_a, change.rho_b, world.rng)
        self.tracker.better = self.better_zone()
        self._reconverged.append(None)

    def _fail(self, world: World, failure: Failure, victims: np.ndarray) -> None:
        code = FAILURE_CODES[failure.kind]
        self.failed[victims] = code
        self._any_failed = bool(self.failed.any())
        self._frozen[victims] = self._last_opinion[victims]
        self._voters = ~self.stubborn & (self.failed == HEALTHY)
        world.silent = self.failed == CRASHED
        world.silent |= self.failed == MUTE
        world.deaf = self.failed == CRASHED

    def record(self, world: World, action: SwarmAction) -> None:
        """Record the tick's scenario measures: shares on the better site, re-convergence."""
        self._last_opinion = action.opinion.copy()
        better = self.better_zone()
        if better != OPINION_UNDECIDED:
            count, n_declared, n_present = voter_shares(
                action.opinion, world.readings.zone, self._voters, better, int(zone_of(better))
            )
            declared = float(n_declared) / count
            present = float(n_present) / count
        else:
            declared = present = float("nan")
        self._declared_better.append(declared)
        self._in_better_zone.append(present)
        if self._reconverged and self._reconverged[-1] is None:
            consensus = self.tracker.consensus
            if better == OPINION_UNDECIDED:  # equal sites: any consensus decides (is_final)
                agreed = consensus != OPINION_UNDECIDED
            else:
                agreed = consensus == better
            if agreed:
                self._reconverged[-1] = self.tick

    def summary(self, world: World) -> dict[str, Any]:
        """The study's metrics, with the scenario's under ``"scenario"``.

        ``convergence_time_s`` is when the consensus held at the end was
        reached (an episode with site changes may keep a consensus on the
        old site until ``max_cycles``); ``converged`` and ``correct`` judge
        that consensus against the better site at the end.
        """
        episode = super().summary(world)
        if episode["converged"]:
            tps = self.config.ticks_per_second
            episode["convergence_time_s"] = (self._consensus_since + 1) / tps
        episode["scenario"] = self.scenario_summary()
        return episode

    def is_final(self, consensus: int) -> bool:
        """Whether this tick's consensus ends the episode.

        Without site changes any consensus does, as in the study. With them,
        only a consensus reached on or after the last change's tick, and only
        on the better site then (any, if the last change makes the sites
        equal): a swarm that stays on the old site is what the scenario
        measures, so its episode runs on to ``max_cycles``.
        """
        if consensus == OPINION_UNDECIDED:
            return False
        if not self.changes:
            return True
        if self.tick < self.changes[-1].tick + 1:
            return False
        better = self.better_zone()
        return better == OPINION_UNDECIDED or consensus == better

    def scenario_summary(self) -> dict[str, Any]:
        """The scenario's measures so far (the ``episode["scenario"]`` info).

        Returns:
            ``site_changes``: per change, its time, ratios and
            ``reconvergence_s``, the time from the change to the first tick
            whose consensus is the new better zone (None: not before the end);
            ``stubborn``, ``crash``, ``mute``, ``motor``: robots in each role
            at the end; ``voters``: robots that count in the consensus;
            ``declared_better``, ``in_better_zone``: the share of voters
            declaring the better site and standing in it, once per simulated
            second (at the end of each second's last tick) and on the last
            tick of an episode that ends within a second.
        """
        tps = self.config.ticks_per_second
        changes = []
        for change, done in zip(self.changes, self._reconverged, strict=False):
            changes.append(
                {
                    "time_s": change.time_s,
                    "rho_a": change.rho_a,
                    "rho_b": change.rho_b,
                    "reconvergence_s": None if done is None else (done - change.tick) / tps,
                }
            )
        declared = self._declared_better[tps - 1 :: tps]
        present = self._in_better_zone[tps - 1 :: tps]
        if self.tick % tps:  # the episode ended within a second: its last tick too
            declared.append(self._declared_better[-1])
            present.append(self._in_better_zone[-1])
        return {
            "site_changes": changes,
            "stubborn": int(self.stubborn.sum()),
            "crash": int(np.count_nonzero(self.failed == CRASHED)),
            "mute": int(np.count_nonzero(self.failed == MUTE)),
            "motor": int(np.count_nonzero(self.failed == MOTOR)),
            "voters": int(self._voters.sum()),
            "declared_better": [round(v, 6) for v in declared],
            "in_better_zone": [round(v, 6) for v in present],
        }

    def info(self) -> dict[str, Any]:
        """Per-tick extras for every robot's info: the fill ratios now and the voters."""
        return {"fill_ratios": self._rho, "voters": int(self._voters.sum())}
