"""Learnable action interfaces, decoded into the env's per-robot actions.

Two modes, each a flat space SB3 can learn on, both decoded by
:class:`Controller` into a :class:`~swarm_decision_env.spaces.actions.SwarmAction`
every tick. A decision is held for ``decision_period`` ticks; the features
and the primitives' memory update every tick in between.

``"primitives"``: ``MultiDiscrete([3, 3, 3, 3, 2])``, one choice per column:

- column 0, motion: 0 diffuse, 1 phototaxis, 2 antiphototaxis (the study's
  behaviour primitives, collision avoidance applied underneath, goals
  limited to 89 deg off straight ahead by ``limit_turn``, as the scripted
  strategies drove before the turning logic followed the current Buzz
  controller; the shipped models learned with it, so the modes keep it);
- column 1, opinion: 0 undecided, 1 A, 2 B;
- column 2, broadcast: 0 none, 1 tag A, 2 tag B, carrying the robot's own
  running sample mean of that zone, every tick of the decision;
- column 3, put: 0 none, 1 key A, 2 key B: on the decision's first tick, put
  x + 0.9 (mean - x) to that zone's key (x: the replica's value, the robot's
  own mean if the key is unknown);
- column 4, get: 0 no, 1 yes: on the decision's first tick, get both keys.

``"goal"``: ``Box(-1, 1, (12,))``: a goal vector (2) in the robot frame,
driven as Buzz ``goto`` (collision avoidance underneath unless
``avoidance=False``), then scores whose argmax picks opinion (3),
broadcast (3) and put (3) as above, and a get flag (get when > 0).

Stigmergy key 0 holds the zone A aggregate and key 1 zone B, as in the
scripted strategies, so both modes need ``stigmergy_keys >= 2``. The
primitives are :mod:`swarm_decision_env.baselines.primitives`, the code the
scripted baselines run.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from swarm_decision_env.baselines.primitives import avoid, diffusion, limit_turn, phototaxis
from swarm_decision_env.core.constants import KEY_A, KEY_B, ZONE_A, ZONE_B
from swarm_decision_env.core.validation import check_int
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.spaces.observation import ObservationLayout
from swarm_decision_env.training.features import FeatureTracker

MODES = ("primitives", "goal")
PRIMITIVE_NVEC = (3, 3, 3, 3, 2)
GOAL_SIZE = 12
STIG_GAIN = 0.9  # x <- x + 0.9 (belief - x), the study's aggregate update
MAX_GOAL_ANGLE = math.radians(89.0)  # limit_turn: what the shipped models learned with


def action_space(mode: str) -> spaces.Space:
    """Return the flat action space of one robot in ``mode``."""
    if mode == "primitives":
        return spaces.MultiDiscrete(np.array(PRIMITIVE_NVEC, np.int64))
    if mode == "goal":
        return spaces.Box(-1.0, 1.0, (GOAL_SIZE,), np.float32)
    raise ValueError(f"mode={mode!r} is not allowed: choose one of {list(MODES)}")


class Controller:
    """Features in, env actions out: the shared core of the wrapper and the learned policy.

    Call :meth:`reset` with the first raw observation, then per decision
    :meth:`decide`, and per tick :meth:`act` followed by :meth:`observe` on
    the next raw observation. :meth:`due` says when the next decision is due.

    Args:
        mode: ``"primitives"`` or ``"goal"``.
        decision_period: Ticks each decision is held (>= 1).
        samples: S_T of the running sample means.
        avoidance: Apply collision avoidance under the goal mode's vector (the
            primitives mode always applies it, as the baselines do).
    """

    def __init__(
        self, mode: str = "primitives", decision_period: int = 10, samples: int = 50,
        avoidance: bool = True,
    ) -> None:  # fmt: skip
        action_space(mode)  # validates the mode
        check_int("decision_period", decision_period, 1)
        self.mode = mode
        self.decision_period = decision_period
        self.samples = samples
        self.avoidance = avoidance
        self.tracker: FeatureTracker | None = None
        self.layout = ObservationLayout(keys=2, n_robots=1)
        self._features: np.ndarray | None = None
        self._obs = np.zeros((0, 0), np.float32)
        self._since = 0
        self._choice = np.zeros((0, 0))

    def reset(self, layout: ObservationLayout, obs: np.ndarray) -> np.ndarray:
        """Start an episode from the first raw observations (N, D); return the features."""
        if layout.keys < 2:
            raise ValueError("the learnable modes need stigmergy_keys >= 2 (keys A and B)")
        n = obs.shape[0]
        self.layout = layout
        self.tracker = FeatureTracker(n, layout, self.samples)
        width = len(PRIMITIVE_NVEC) if self.mode == "primitives" else GOAL_SIZE
        self._choice = np.zeros((n, width))
        self._since = self.decision_period  # a decision is due at once
        self.observe(obs)
        return self.features

    def observe(self, obs: np.ndarray) -> None:
        """Update the memory with one tick's raw observations."""
        assert self.tracker is not None, "call reset() first"
        self._obs = obs
        self.tracker.update(obs)
        self._features = None

    @property
    def features(self) -> np.ndarray:
        """The features (N, F) of the latest observation (assembled on first use)."""
        assert self.tracker is not None, "call reset() first"
        if self._features is None:
            self._features = self.tracker.features(self._obs)
        return self._features

    def due(self) -> bool:
        """Whether the held decision has run its ``decision_period`` ticks."""
        return self._since >= self.decision_period

    def decide(self, actions: np.ndarray) -> None:
        """Hold new decisions, one row per robot in the mode's action space."""
        assert self.tracker is not None, "call reset() first"
        choice = np.asarray(actions, np.float64).reshape(self._choice.shape)
        if self.mode == "primitives":
            nvec = np.array(PRIMITIVE_NVEC)
            choice = np.clip(np.rint(choice), 0, nvec - 1)
        else:
            choice = np.clip(np.nan_to_num(choice), -1.0, 1.0)
        self._choice = choice
        self._since = 0
        self.tracker.opinion = self._opinion()

    def _opinion(self) -> np.ndarray:
        if self.mode == "primitives":
            return self._choice[:, 1].astype(np.int64)
        return np.argmax(self._choice[:, 2:5], axis=1).astype(np.int64)

    def act(self) -> SwarmAction:
        """Decode the held decisions into this tick's env action (vectorised)."""
        tracker = self.tracker
        assert tracker is not None, "call reset() first"
        c = self._choice
        n, keys = tracker.n, self.layout.keys
        prox = self.layout.field(self._obs, "proximity")
        if self.mode == "primitives":
            motion = c[:, 0].astype(np.int64)
            goal = np.where(
                (motion == 0)[:, None], diffusion(n), phototaxis(tracker.light_dir, motion == 1)
            )
            goal, _ = avoid(prox, goal)
            broadcast, put, get = c[:, 2], c[:, 3], c[:, 4] > 0
        else:
            goal = c[:, 0:2]
            if self.avoidance:
                goal, _ = avoid(prox, goal)
            broadcast = np.argmax(c[:, 5:8], axis=1)
            put = np.argmax(c[:, 8:11], axis=1)
            get = c[:, 11] > 0
        goal = limit_turn(goal, MAX_GOAL_ANGLE)
        first = self._since == 0
        means = tracker.sample_mean()
        action = SwarmAction.idle(n, keys)
        action.move = goal
        action.opinion = tracker.opinion.copy()
        action.broadcast = broadcast.astype(np.int64)
        action.belief = np.where(broadcast == 2, means[:, 1], means[:, 0])
        if first:
            known = self.layout.field(self._obs, "stig_known") > 0
            value = self.layout.field(self._obs, "stig_value")
            for key, zone in ((KEY_A, ZONE_A), (KEY_B, ZONE_B)):
                own = means[:, zone - 1]
                x = np.where(known[:, key], value[:, key], own)
                action.put[:, key] = put == zone
                action.put_value[:, key] = x + STIG_GAIN * (own - x)
            action.get[:, KEY_A] = get
            action.get[:, KEY_B] = get
        self._since += 1
        return action
