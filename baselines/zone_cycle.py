"""Shared machinery of the three strategies: motion between the zones and sampling.

Every strategy of the study is built from the same behaviours (the study's
Approach section): go to a zone with phototaxis (zone A, under the light) or
antiphototaxis (zone B), diffuse there while collecting S_T ground samples,
go back to the nest with the opposite taxis, and diffuse in the nest. A robot
knows where it is only from the beacons: no beacon heard means the nest.

:class:`ZoneCyclePolicy` holds the per-robot memory that all three need, as
arrays over robots (assigned zone, state, samples, light memory, avoidance
counter) and turns a per-robot "where to go" decision into goal vectors with
collision avoidance on top. Subclasses decide the states and what to send.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from swarm_decision_env.baselines import kernels as K
from swarm_decision_env.baselines.policy import SwarmPolicy
from swarm_decision_env.core.constants import KEY_A, KEY_B, ZONE_A, ZONE_B, ZONE_NEST  # noqa: F401 - re-exported
from swarm_decision_env.core.validation import check_float, check_int
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.spaces.observation import ObservationLayout
from swarm_decision_env.world.sensing.avoidance import AVOID_ANGLE, AVOID_LENGTH


@dataclass(frozen=True)
class MotionParams:
    """The motion keywords every strategy shares, validated once.

    The strategies take them as keyword-only arguments (``HoneyBee(taxis_speed=0.8)``);
    their signatures list them (``inspect.signature``), so a sweep spec's
    params are checked against them before anything runs.

    Attributes:
        diffusion_speed: Diffusion speed as a fraction of the max speed (1.0:
            "straight ahead at maximum speed").
        taxis_speed: Phototaxis / antiphototaxis speed as a fraction of the max
            speed (1.0, the study's S_l scaling to full speed).
        avoidance_speed: Collision-avoidance speed as a fraction of the max
            speed (1.0, the study's S_o scaling to full speed).
        avoid_length: Obstacle-vector length from which a robot avoids (0.10,
            the env's predicate).
        avoid_angle_deg: Obstacle-vector angle off straight ahead, in degrees,
            beyond which a robot avoids (7.5, the env's predicate). Change
            either threshold and the policy's avoidance counter no longer
            matches the env's ``avoiding`` info (which keeps the study's).
        creep_speed: Speed, as a fraction of the max speed, at which a robot
            that has never had a valid light reading creeps straight ahead when
            it should follow the light (0.1: the scripts' 5 cm/s).
        max_goal_angle_deg: Goals further than this off straight ahead are
            rotated onto it; None (default, as the scripts) drives the raw
            goals, hard turns included (see
            :func:`~swarm_decision_env.baselines.primitives.limit_turn`).
    """

    diffusion_speed: float = 1.0
    taxis_speed: float = 1.0
    avoidance_speed: float = 1.0
    avoid_length: float = AVOID_LENGTH
    avoid_angle_deg: float = math.degrees(AVOID_ANGLE)
    max_goal_angle_deg: float | None = None
    creep_speed: float = 0.1

    def __post_init__(self) -> None:
        """Check every keyword; raise TypeError / ValueError naming it."""
        for name in ("diffusion_speed", "taxis_speed", "avoidance_speed", "creep_speed"):
            check_float(name, getattr(self, name), 0.0, 1.0, low_open=True)
        check_float("avoid_length", self.avoid_length, 0.0, 1.0)
        check_float("avoid_angle_deg", self.avoid_angle_deg, 0.0, 180.0)
        if self.max_goal_angle_deg is not None:
            check_float("max_goal_angle_deg", self.max_goal_angle_deg, 0.0, 180.0)

    @classmethod
    def from_keywords(cls, owner: str, motion: dict[str, Any]) -> MotionParams:
        """Build them from a strategy's ``**motion``, naming any unknown keyword."""
        allowed = [f.name for f in fields(cls)]
        unknown = sorted(set(motion) - set(allowed))
        if unknown:
            raise TypeError(f"{owner} got unknown keyword(s) {unknown}; motion keywords: {allowed}")
        return cls(**motion)


def _with_motion_keywords(init: Any) -> inspect.Signature:
    """The signature of a strategy class: its own parameters, then the motion keywords."""
    own = [
        p for name, p in inspect.signature(init).parameters.items()
        if name != "self" and p.kind is not inspect.Parameter.VAR_KEYWORD
    ]  # fmt: skip
    motion = [
        inspect.Parameter(f.name, inspect.Parameter.KEYWORD_ONLY, default=f.default,
                          annotation=f.type)
        for f in fields(MotionParams)
    ]  # fmt: skip
    return inspect.Signature([*own, *motion])


class ZoneCyclePolicy(SwarmPolicy):
    """Base class: zone-directed motion, sampling and the avoidance counter.

    Args:
        samples: S_T, ground samples per belief (50 in the study). A sample is
            the mean of the 4 ground sensors, one per tick, taken only while the
            robot hears its assigned zone's beacon.
        **motion: The motion keywords (:class:`MotionParams`), keyword-only.

    Attributes:
        avoid_ticks: Per robot, the ticks in which it applied collision
            avoidance (the policy's own counter; equals the env's ``avoiding``
            info summed over the same ticks with the default thresholds).
    """

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Give each strategy class the signature that lists the motion keywords."""
        super().__init_subclass__(**kwargs)
        cls.__signature__ = _with_motion_keywords(cls.__init__)

    def __init__(self, samples: int = 50, **motion: Any) -> None:
        super().__init__()
        check_int("samples", samples, 1)
        self.motion = MotionParams.from_keywords(type(self).__name__, motion)
        m = self.motion
        self.samples = samples
        self.diffusion_speed = float(m.diffusion_speed)
        self.taxis_speed = float(m.taxis_speed)
        self.avoidance_speed = float(m.avoidance_speed)
        self.creep_speed = float(m.creep_speed)
        self.avoid_length = float(m.avoid_length)
        self.avoid_angle = (
            AVOID_ANGLE
            if m.avoid_angle_deg == math.degrees(AVOID_ANGLE)
            else math.radians(m.avoid_angle_deg)
        )
        self.max_goal_angle_deg = m.max_goal_angle_deg
        self._allocate(0)

    def _allocate(self, n: int) -> None:
        # Each robot's memory: one row of an int64 and of a float64 array (the
        # kernels' packed layout); the named attributes are views of columns.
        self._imem = np.zeros((n, K.I_COLUMNS), np.int64)
        self._mem = np.zeros((n, K.S_COLUMNS), np.float64)
        # No light goal remembered yet (0, 0): the robot creeps straight ahead.
        self.zone = self._imem[:, K.I_ZONE]
        self.state = self._imem[:, K.I_STATE]
        self.sample_count = self._imem[:, K.I_COUNT]
        self.avoid_ticks = self._imem[:, K.I_AVOID]
        self.sample_total = self._mem[:, K.S_TOTAL]
        self.belief = self._mem[:, K.S_BELIEF]
        self.light_goal = self._mem[:, K.S_LIGHT_X : K.S_LIGHT_Y + 1]
        self.last_avoiding = np.zeros(n, np.bool_)

    def _parameters(self) -> np.ndarray:
        """The kernel's parameter vector (subclasses add their own entries)."""
        par = np.zeros(K.P_COUNT, np.float64)
        par[K.P_SAMPLES] = self.samples
        par[K.P_DIFFUSION_SPEED] = self.diffusion_speed
        par[K.P_TAXIS_SPEED] = self.taxis_speed
        par[K.P_AVOIDANCE_SPEED] = self.avoidance_speed
        par[K.P_CREEP_SPEED] = self.creep_speed
        par[K.P_AVOID_LENGTH] = self.avoid_length
        par[K.P_AVOID_ANGLE] = self.avoid_angle
        if self.max_goal_angle_deg is None:
            par[K.P_MAX_ANGLE] = -1.0
        else:
            par[K.P_MAX_ANGLE] = math.radians(self.max_goal_angle_deg)
            par[K.P_COS_MAX_ANGLE] = math.cos(par[K.P_MAX_ANGLE])
            par[K.P_SIN_MAX_ANGLE] = math.sin(par[K.P_MAX_ANGLE])
        return par

    def reset(
        self, agents: Sequence[str], layout: ObservationLayout, seed: int | None = None
    ) -> None:
        """Start an episode: every robot's memory is cleared.

        Args:
            agents: Agent names (``robot_<id>``), in observation row order.
            layout: The env's observation layout.
            seed: Seed of the policy's generator (the strategies draw nothing).

        Raises:
            ValueError: If the layout has fewer than the two stigmergy keys the
                strategies use.
        """
        super().reset(agents, layout, seed)
        if layout.keys < 2:
            raise ValueError(
                f"stigmergy_keys={layout.keys} is too few: the strategies use key "
                f"{KEY_A} (zone A) and key {KEY_B} (zone B)"
            )
        self._allocate(self.n)
        slices = layout.slices
        self._offsets = np.array([slices[f].start for f in K.FIELD_ORDER], np.int64)
        self._params = self._parameters()

    # ----------------------------------------------------------------- helpers
    def _step(self, kernel: Callable[..., None], observations: np.ndarray) -> SwarmAction:
        """Run one tick of ``kernel`` on the observations; return the actions.

        The avoidance flags of this tick (the env's predicate on each robot's
        own proximity readings) are left in ``last_avoiding``.
        """
        obs = np.ascontiguousarray(observations, np.float32)
        n, keys = self.n, self.layout.keys
        if obs.shape != (n, self.layout.size):
            raise ValueError(
                f"observations have shape {obs.shape}, expected {(n, self.layout.size)} "
                "(one row per robot, in agent order)"
            )
        out = np.empty((n, K.A_VALUE + keys), np.float64)
        action = SwarmAction(
            move=out[:, K.A_MOVE_X : K.A_MOVE_Y + 1],
            broadcast=np.empty(n, np.int64),
            belief=out[:, K.A_BELIEF],
            put=np.empty((n, keys), np.bool_),
            put_value=out[:, K.A_VALUE : K.A_VALUE + keys],
            get=np.empty((n, keys), np.bool_),
            opinion=np.empty(n, np.int64),
        )
        self.last_avoiding = np.empty(n, np.bool_)
        kernel(
            obs, self._offsets, self._params, keys, self._imem, self._mem, out,
            action.broadcast, action.put, action.get, action.opinion, self.last_avoiding,
        )  # fmt: skip
        return action
