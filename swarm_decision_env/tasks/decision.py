"""The decision task beside the world: the better site, consensus, termination, reward.

The env composes a :class:`~swarm_decision_env.world.simulator.World` (robots, floor,
radio, stigmergy: what exists) with a :class:`DecisionTask` (what the swarm
must achieve and how it is scored), as MPE and VMAS split world and
scenario. :class:`DecisionTask` is the study's task and the env's default: the
swarm must declare the zone of the higher fill ratio, every robot the same;
the episode ends at that consensus or at ``max_cycles``; the team reward is
a time penalty, optional congestion terms and a bonus or malus on the tick of
consensus. A second task (for example the scenarios of
:mod:`swarm_decision_env.tasks.scenarios`) reuses the world unchanged by
overriding the hooks: :meth:`~DecisionTask.begin_tick` (events and action
overrides before the world moves), :meth:`~DecisionTask.voters` (who counts
in the consensus) and :meth:`~DecisionTask.better_zone`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.core.constants import OPINION_UNDECIDED, ZONE_A, ZONE_B, ZONE_NEST
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.tasks.metrics import MetricsTracker, consensus_of, total
from swarm_decision_env.world.simulator import World


@njit(cache=True)
def tick_reward(
    time: float, avoidance: float, conflict: float, radio_byte: float, n: int, avoiders: int,
    new_conflicts: int, sent: int,
) -> float:  # fmt: skip
    """The team reward of a tick before any consensus bonus (the config's reward weights).

    Args:
        time: ``reward_time``, per tick.
        avoidance: ``reward_avoidance``, per robot avoiding, over ``n``.
        conflict: ``reward_conflict``, per new stigmergy conflict, over ``n``.
        radio_byte: ``reward_radio_byte``, per byte sent, over ``n``.
        n: Robots.
        avoiders: Robots avoiding this tick.
        new_conflicts: Conflicts counted this tick, over the swarm.
        sent: Bytes sent this tick, over the swarm.
    """
    return (time + avoidance * float(avoiders) / n + conflict * new_conflicts / n
            + radio_byte * float(sent) / n)  # fmt: skip


@njit(cache=True)
def tick_verdict(
    time: float, avoidance: float, conflict: float, radio_byte: float, correct_bonus: float,
    wrong_penalty: float, n: int, avoiders: int, new_conflicts: int, sent: int, final: bool,
    consensus: int, better: int, ticks: int, max_cycles: int,
) -> tuple[float, bool, bool]:  # fmt: skip
    """The task's verdict on a tick: reward, terminated, truncated (the one formula).

    :meth:`DecisionTask.end_tick` calls it, and so does the one-call tick of
    :mod:`swarm_decision_env.batched.group_tick`.

    Args:
        time: ``reward_time``, per tick (see :func:`tick_reward`).
        avoidance: ``reward_avoidance``, per robot avoiding, over ``n``.
        conflict: ``reward_conflict``, per new stigmergy conflict, over ``n``.
        radio_byte: ``reward_radio_byte``, per byte sent, over ``n``.
        correct_bonus: ``reward_correct``, added when a final consensus is the
            better zone.
        wrong_penalty: ``reward_wrong``, added when it is the other zone.
        n: Robots.
        avoiders: Robots avoiding this tick.
        new_conflicts: Conflicts counted this tick, over the swarm.
        sent: Bytes sent this tick, over the swarm.
        final: Whether this tick's consensus ends the episode (the task's
            :meth:`DecisionTask.is_final`).
        consensus: This tick's consensus (OPINION_UNDECIDED: none).
        better: The better zone; OPINION_UNDECIDED when neither is (no bonus).
        ticks: Ticks completed, this one included.
        max_cycles: The episode's tick limit.
    """
    reward = tick_reward(time, avoidance, conflict, radio_byte, n, avoiders, new_conflicts, sent)
    if final and better != OPINION_UNDECIDED:
        reward += correct_bonus if consensus == better else wrong_penalty
    return reward, final, not final and ticks >= max_cycles


@dataclass(frozen=True)
class TaskStep:
    """The task's verdict on one tick.

    Attributes:
        reward: The team reward of the tick, the same for every robot.
        terminated: The swarm reached the consensus that ends the episode.
        truncated: ``max_cycles`` ticks passed first.
        episode: The episode metrics (a plain dict) on the last tick, else None.
    """

    reward: float
    terminated: bool
    truncated: bool
    episode: dict[str, Any] | None


def better_of(rho_a: float, rho_b: float) -> int:
    """The zone of the higher fill ratio (ZONE_A / ZONE_B), ZONE_NEST if they are equal."""
    if rho_a > rho_b:
        return ZONE_A
    if rho_b > rho_a:
        return ZONE_B
    return ZONE_NEST


class DecisionTask:
    """The study's collective decision task; subclass it for other tasks.

    Args:
        config: The validated env config (rewards, ``max_cycles``, fill ratios).
    """

    def __init__(self, config: EnvConfig) -> None:
        """Keep the config; the episode state starts at :meth:`reset`."""
        self.config = config
        self.tracker = MetricsTracker(
            config.n_robots, better_of(config.rho_a, config.rho_b), config.ticks_per_second
        )

    def reset(self, world: World, rng: np.random.Generator) -> None:
        """Start an episode on a freshly built ``world``.

        Args:
            world: The episode's world, robots placed.
            rng: The env's generator; a task that draws (which robots fail,
                for example) draws from it, after the world's own draws.
        """
        cfg = self.config
        self.tracker = MetricsTracker(cfg.n_robots, self.better_zone(), cfg.ticks_per_second)

    @property
    def tick(self) -> int:
        """Ticks completed in this episode."""
        return self.tracker.ticks

    def better_zone(self) -> int:
        """The zone with the higher fill ratio now (ZONE_A / ZONE_B), ZONE_NEST if equal."""
        return better_of(*self.fill_ratios())

    def fill_ratios(self) -> tuple[float, float]:
        """The fill ratios (rho_a, rho_b) in force now."""
        return self.config.rho_a, self.config.rho_b

    def begin_tick(self, world: World, action: SwarmAction) -> SwarmAction:
        """Apply the task's events before the world moves; return the action to run.

        The study's task has no events: the policy's action runs unchanged.

        Args:
            world: The episode's world, before this tick.
            action: The validated actions of all robots.
        """
        return action

    def voters(self) -> np.ndarray | None:
        """The robots whose opinions count in the consensus (a bool mask), None for all."""
        return None

    def consensus(self, opinions: np.ndarray) -> int:
        """The zone every voter declares, or OPINION_UNDECIDED."""
        voters = self.voters()
        return consensus_of(opinions if voters is None else opinions[voters])

    def end_tick(
        self, world: World, action: SwarmAction, avoid: np.ndarray, conflicts_before: int
    ) -> TaskStep:
        """Score the tick that the world just ran.

        Args:
            world: The episode's world, after the tick.
            action: The actions that ran (after :meth:`begin_tick`).
            avoid: The avoidance predicate of each robot this tick, shape (N,).
            conflicts_before: The swarm's stigmergy conflicts before the tick.
        """
        cfg = self.config
        tracker = self.tracker
        sent = world.radio.outbox.bytes
        avoiders, sent_total = tracker.update(avoid, sent, self.consensus(action.opinion))
        self.record(world, action)
        reward, terminated, truncated = tick_verdict(
            cfg.reward_time, cfg.reward_avoidance, cfg.reward_conflict, cfg.reward_radio_byte,
            cfg.reward_correct, cfg.reward_wrong, cfg.n_robots, avoiders,
            total(world.replicas.conflicts) - conflicts_before, sent_total,
            self.is_final(tracker.consensus), tracker.consensus, tracker.better, tracker.ticks,
            cfg.max_cycles,
        )  # fmt: skip
        reward, terminated, truncated = float(reward), bool(terminated), bool(truncated)
        episode = self.summary(world) if terminated or truncated else None
        return TaskStep(reward=reward, terminated=terminated, truncated=truncated, episode=episode)

    def record(self, world: World, action: SwarmAction) -> None:
        """Record a subclass's own measures of the tick, after the tracker's, before scoring."""

    def is_final(self, consensus: int) -> bool:
        """Whether the consensus of this tick ends the episode (any consensus does here)."""
        return consensus != OPINION_UNDECIDED

    def summary(self, world: World) -> dict[str, Any]:
        """The episode's ``episode`` info: the study's metrics as a plain dict."""
        return self.tracker.summary(world.replicas.conflicts).as_dict()

    def roles(self) -> list[str] | None:
        """Each robot's role now (for the info dicts and the render), None: all alike."""
        return None

    def info(self) -> dict[str, Any] | None:
        """Per-tick extras the task adds to every robot's info (None: nothing)."""
        return None

