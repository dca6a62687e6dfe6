"""Behaviour primitives shared by the scripted strategies (and the learned modes).

All functions work on arrays over robots and read observations by field name.
They are the study's behaviours (its Approach section, DESIGN.md section 4):

- Collision avoidance (CA): obstacle vector = mean over the 8 proximity sensors
  of reading * (cos a, sin a); a robot drives its behaviour's goal only while
  that vector is shorter than 0.10 and within +-7.5 deg of straight ahead,
  otherwise it steers along minus the obstacle vector at full speed. The
  predicate is the env's own (:func:`swarm_decision_env.metrics.avoiding`),
  so a strategy's avoidance counter and the env's ``avoiding`` info agree.
- Phototaxis (PT) / antiphototaxis (!PT): steer along (against) the summed
  light vector when more than 2 light sensors read non-zero, otherwise keep
  the last light vector.
- Diffusion (DF): straight ahead at full speed.
- Sampling: one ground sample per tick, the mean of the 4 ground sensors;
  the belief is the mean of S_T samples.
"""

from __future__ import annotations

import numpy as np

from swarm_decision_env.metrics import AVOID_ANGLE, AVOID_LENGTH, avoiding, obstacle_vector
from swarm_decision_env.observation import ObservationLayout
from swarm_decision_env.sensors import SENSOR_ANGLES

_COS = np.cos(SENSOR_ANGLES)
_SIN = np.sin(SENSOR_ANGLES)
MIN_LIT_SENSORS = 2  # phototaxis trusts the light vector when more sensors than this read > 0
FORWARD = np.array([1.0, 0.0])


def _unit(v: np.ndarray) -> np.ndarray:
    length = np.hypot(v[:, 0], v[:, 1])[:, None]
    return np.divide(v, length, out=np.zeros_like(v), where=length > 0)


def avoidance_flags(
    proximity: np.ndarray,
    length_threshold: float = AVOID_LENGTH,
    angle_threshold: float = AVOID_ANGLE,
) -> np.ndarray:
    """Return which robots avoid this tick, shape (N,).

    Args:
        proximity: Proximity readings, shape (N, 8).
        length_threshold: Obstacle-vector length from which a robot avoids
            (0.10, the env's predicate).
        angle_threshold: Obstacle-vector angle off straight ahead, in radians,
            beyond which a robot avoids (7.5 deg, the env's predicate). With
            both thresholds at their defaults this is exactly the env's
            ``avoiding`` info (its own function is called).
    """
    if length_threshold == AVOID_LENGTH and angle_threshold == AVOID_ANGLE:
        return avoiding(proximity)
    vec = obstacle_vector(proximity)
    length = np.hypot(vec[..., 0], vec[..., 1])
    angle = np.arctan2(vec[..., 1], vec[..., 0])
    return (length >= length_threshold) | (np.abs(angle) > angle_threshold)


def avoid(
    proximity: np.ndarray,
    goal: np.ndarray,
    length_threshold: float = AVOID_LENGTH,
    angle_threshold: float = AVOID_ANGLE,
) -> tuple[np.ndarray, np.ndarray]:
    """Apply collision avoidance on top of a behaviour's goal vectors.

    Args:
        proximity: Proximity readings, shape (N, 8).
        goal: The behaviour's goal vectors in the robot frame, shape (N, 2).
        length_threshold: See :func:`avoidance_flags`.
        angle_threshold: See :func:`avoidance_flags`.

    Returns:
        The goal vectors to drive (avoiding robots steer along minus their
        obstacle vector at full speed) and the avoidance flags, shape (N,).
    """
    flags = avoidance_flags(proximity, length_threshold, angle_threshold)
    away = -_unit(obstacle_vector(proximity))
    return np.where(flags[:, None], away, goal), flags


def diffusion(n: int) -> np.ndarray:
    """Goal vectors of diffusion: straight ahead at full speed, shape (n, 2)."""
    return np.tile(FORWARD, (n, 1))


class LightTracker:
    """Phototaxis memory: each robot's last trusted light direction.

    Args:
        n: Number of robots.
    """

    def __init__(self, n: int) -> None:
        self.last = np.tile(FORWARD, (n, 1))

    def update(self, light: np.ndarray) -> np.ndarray:
        """Update from light readings (N, 8); return unit light directions (N, 2)."""
        vec = np.stack([light @ _COS, light @ _SIN], axis=1)
        trusted = (np.count_nonzero(light > 0.0, axis=1) > MIN_LIT_SENSORS) & (
            np.hypot(vec[:, 0], vec[:, 1]) > 0.0
        )
        self.last[trusted] = _unit(vec[trusted])
        return self.last.copy()


def phototaxis(direction: np.ndarray, toward: np.ndarray) -> np.ndarray:
    """Goal vectors along (``toward`` True) or against the light direction, full speed."""
    return np.where(toward[:, None], direction, -direction)


class GroundSampler:
    """Collects S_T ground samples per robot; a sample is the mean of 4 sensors.

    Args:
        n: Number of robots.
        samples: S_T, samples per belief (50 in the study).
    """

    def __init__(self, n: int, samples: int = 50) -> None:
        self.samples = samples
        self.count = np.zeros(n, np.int64)
        self.total = np.zeros(n, np.float64)

    def add(self, mask: np.ndarray, ground: np.ndarray) -> np.ndarray:
        """Add one sample for each robot in ``mask``; return who has S_T samples now."""
        self.count[mask] += 1
        self.total[mask] += ground[mask].mean(axis=1)
        return mask & (self.count >= self.samples)

    def belief(self) -> np.ndarray:
        """Mean sample of each robot (0 where none yet), shape (N,)."""
        out = np.zeros_like(self.total)
        return np.divide(self.total, self.count, out=out, where=self.count > 0)

    def clear(self, mask: np.ndarray) -> None:
        """Forget the samples of the robots in ``mask``."""
        self.count[mask] = 0
        self.total[mask] = 0.0


def beacon_zone(layout: ObservationLayout, obs: np.ndarray) -> np.ndarray:
    """Zone heard from the beacons (0 nest, 1 A, 2 B) from the one-hot field, shape (N,)."""
    return np.argmax(layout.field(obs, "beacon"), axis=1).astype(np.int8)


def limit_turn(goal: np.ndarray, max_angle: float) -> np.ndarray:
    """Rotate goal vectors whose angle off straight ahead exceeds ``max_angle`` onto it.

    The env drives goals as ARGoS ``goto`` does: above 90 deg a hard turn spins
    the robot at full wheel speed, which at 0.5 m/s and 0.1 s ticks is 54 deg
    per tick, more than the +-10 deg window that ends a hard turn; a goal that
    stays put in the world (the light, an obstacle) then makes the robot spin
    back and forth forever. Keeping goals within ``max_angle`` < 90 deg turns
    with the soft turn instead, which closes in on the goal.

    Args:
        goal: Goal vectors in the robot frame, shape (N, 2).
        max_angle: Largest angle off straight ahead, radians.

    Returns:
        The goals, same lengths, angles clipped to [-max_angle, max_angle].
    """
    angle = np.arctan2(goal[:, 1], goal[:, 0])
    wide = np.abs(angle) > max_angle
    if not wide.any():
        return goal
    length = np.hypot(goal[:, 0], goal[:, 1])
    clipped = np.sign(angle) * max_angle
    out = goal.copy()
    out[wide, 0] = length[wide] * np.cos(clipped[wide])
    out[wide, 1] = length[wide] * np.sin(clipped[wide])
    return out
