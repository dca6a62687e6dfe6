"""Shared machinery of the three strategies: motion between the zones and sampling.

Every strategy of the study is built from the same behaviours (DESIGN.md
section 4): go to a zone with phototaxis (zone A, under the light) or
antiphototaxis (zone B), diffuse there while collecting S_T ground samples,
go back to the nest with the opposite taxis, and diffuse in the nest. A robot
knows where it is only from the beacons: no beacon heard means the nest.

:class:`ZoneCyclePolicy` holds the per-robot memory that all three need, as
arrays over robots (assigned zone, state, samples, light memory, avoidance
counter) and turns a per-robot "where to go" decision into goal vectors with
collision avoidance on top. Subclasses decide the states and what to send.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from swarm_decision_env.baselines.policy import SwarmPolicy
from swarm_decision_env.baselines.primitives import (
    GroundSampler,
    LightTracker,
    avoid,
    diffusion,
    limit_turn,
    phototaxis,
)

from swarm_decision_env.actions import OPINION_A, OPINION_B, SwarmAction
from swarm_decision_env.metrics import AVOID_ANGLE, AVOID_LENGTH
from swarm_decision_env.observation import ObservationLayout

ZONE_NONE = 0
ZONE_A = OPINION_A  # 1: beacon tag, broadcast tag and opinion of zone A
ZONE_B = OPINION_B  # 2
NEST = 0  # beacon_zone() value when no beacon is heard

KEY_A = 0  # stigmergy key holding the aggregate of zone A
KEY_B = 1  # stigmergy key holding the aggregate of zone B

# What a robot drives towards this tick (before collision avoidance).
GOAL_ZONE = 0  # taxis towards the assigned zone; diffuse once inside it
GOAL_NEST = 1  # taxis towards the nest; diffuse once inside it


class ZoneCyclePolicy(SwarmPolicy):
    """Base class: zone-directed motion, sampling and the avoidance counter.

    Args:
        samples: S_T, ground samples per belief (50 in the study). A sample is
            the mean of the 4 ground sensors, one per tick, taken only while the
            robot hears its assigned zone's beacon.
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
        max_goal_angle_deg: Goals further than this off straight ahead are
            rotated onto it (89 deg), so the env never hard-turns; None drives
            the raw goals. A workaround: at the env's 0.5 m/s a hard turn spins
            54 deg per tick and oscillates forever around a goal that stays put
            (see :func:`~swarm_decision_env.baselines.primitives.limit_turn`).

    Attributes:
        avoid_ticks: Per robot, the ticks in which it applied collision
            avoidance (the policy's own counter; equals the env's ``avoiding``
            info summed over the same ticks with the default thresholds).
    """

    def __init__(
        self,
        samples: int = 50,
        diffusion_speed: float = 1.0,
        taxis_speed: float = 1.0,
        avoidance_speed: float = 1.0,
        avoid_length: float = AVOID_LENGTH,
        avoid_angle_deg: float = math.degrees(AVOID_ANGLE),
        max_goal_angle_deg: float | None = 89.0,
    ) -> None:
        super().__init__()
        check_int("samples", samples, 1)
        for name, value in (
            ("diffusion_speed", diffusion_speed),
            ("taxis_speed", taxis_speed),
            ("avoidance_speed", avoidance_speed),
        ):
            check_fraction(name, value)
        check_range("avoid_length", avoid_length, 0.0, 1.0)
        check_range("avoid_angle_deg", avoid_angle_deg, 0.0, 180.0)
        self.samples = samples
        self.diffusion_speed = float(diffusion_speed)
        self.taxis_speed = float(taxis_speed)
        self.avoidance_speed = float(avoidance_speed)
        self.avoid_length = float(avoid_length)
        self.avoid_angle = (
            AVOID_ANGLE
            if avoid_angle_deg == math.degrees(AVOID_ANGLE)
            else math.radians(avoid_angle_deg)
        )
        if max_goal_angle_deg is not None:
            check_range("max_goal_angle_deg", max_goal_angle_deg, 0.0, 180.0)
        self.max_goal_angle_deg = max_goal_angle_deg
        self._allocate(0)

    def _allocate(self, n: int) -> None:
        self.zone = np.zeros(n, np.int8)
        self.state = np.zeros(n, np.int8)
        self.sampler = GroundSampler(n, self.samples)
        self.light = LightTracker(n)
        self.belief = np.zeros(n, np.float64)
        self.avoid_ticks = np.zeros(n, np.int64)
        self.last_avoiding = np.zeros(n, np.bool_)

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

    # ----------------------------------------------------------------- helpers
    def _idle(self) -> SwarmAction:
        return SwarmAction.idle(self.n, self.layout.keys)

    def _drive(
        self, observations: np.ndarray, goal_kind: np.ndarray, here: np.ndarray
    ) -> np.ndarray:
        """Goal vectors for this tick, with collision avoidance applied and counted.

        Args:
            observations: (N, D) observations.
            goal_kind: GOAL_ZONE or GOAL_NEST per robot.
            here: Zone heard from the beacons (NEST, ZONE_A, ZONE_B) per robot.

        Returns:
            Goal vectors (N, 2) in the robot frame, length <= 1.
        """
        layout = self.layout
        direction = self.light.update(layout.field(observations, "light").astype(np.float64))
        # Zone A lies towards the light: phototaxis goes to A, antiphototaxis to B.
        # Heading for the assigned zone: towards the light iff the zone is A.
        # Heading for the nest: from A away from the light, from B towards it.
        to_zone = goal_kind == GOAL_ZONE
        toward_light = np.where(to_zone, self.zone == ZONE_A, here == ZONE_B)
        taxis = phototaxis(direction, toward_light) * self.taxis_speed
        arrived = np.where(to_zone, here == self.zone, here == NEST)
        goal = np.where(arrived[:, None], diffusion(self.n) * self.diffusion_speed, taxis)
        moved, flags = avoid(
            layout.field(observations, "proximity"), goal, self.avoid_length, self.avoid_angle
        )
        moved[flags] *= self.avoidance_speed
        if self.max_goal_angle_deg is not None:
            moved = limit_turn(moved, math.radians(self.max_goal_angle_deg))
        self.avoid_ticks += flags
        self.last_avoiding = flags
        return moved


def check_int(name: str, value: object, low: int) -> None:
    """Raise TypeError / ValueError naming ``name`` unless it is an int >= ``low``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{name} must be an int, got {type(value).__name__} {value!r}")
    if value < low:
        raise ValueError(f"{name}={value!r} is out of range: allowed >= {low}")


def check_range(name: str, value: object, low: float, high: float) -> None:
    """Raise TypeError / ValueError naming ``name`` unless it is a number in [low, high]."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
        raise TypeError(f"{name} must be a number, got {type(value).__name__} {value!r}")
    if not (low <= float(value) <= high):
        raise ValueError(f"{name}={value!r} is out of range: allowed [{low}, {high}]")


def check_fraction(name: str, value: object) -> None:
    """Raise TypeError / ValueError naming ``name`` unless it is a number in (0, 1]."""
    check_range(name, value, 0.0, 1.0)
    if float(value) == 0.0:  # type: ignore[arg-type]
        raise ValueError(f"{name}={value!r} is out of range: allowed (0, 1]")
