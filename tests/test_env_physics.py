"""Physics: robots stay inside the walls and never overlap beyond a stated tolerance.

Chipmunk resolves contacts once per substep, so two robots closing at full
speed can sink into each other by up to the distance they close in one
substep, 2 * max_speed * (0.1 s / substeps): 0.01 m at ARGoS's 10 substeps.
In a jam several robots push on one, and Chipmunk (as ARGoS configures it:
collision slop 0.1 m) corrects no overlap that small by position, only
stops it from growing by velocity; so an overlap can build over a few
substeps. The tolerance stated here is 1.5 times the one-substep closing
distance, for overlap between robots and for penetration of a wall (its
inner face, 0.025 m inside +-half).

The drive: every robot at full speed, its goal direction redrawn at random
for about a tenth of the robots each tick (seeded); in the last 1,000 ticks
of every period the whole swarm heads for one corner or wall middle, which
jams it against the walls and each other. The full 60,000-tick episode runs
at the default 10 substeps; 2 substeps are checked over 3,000 ticks.
Measured (pymunk 7.4, seed 0, ARGoS's contact friction and moment), deepest
overlap at 10 substeps over 60,000 ticks: 0.0109 m.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.config.env_config import ROBOT_RADIUS
from swarm_decision_env.env.parallel_env import BatchStep
from swarm_decision_env.spaces.actions import SwarmAction

N = 150
TICKS = 60_000
TARGETS = np.array([[1.8, 1.8], [-1.8, -1.8], [0.0, 1.9], [-1.9, 0.0], [1.8, -1.8], [0.0, -1.9]])


@njit(cache=True)
def _worst(pos: np.ndarray, half: float) -> tuple[float, float]:
    """Deepest robot-robot overlap and deepest wall penetration (m) of one state."""
    n = pos.shape[0]
    r = ROBOT_RADIUS
    overlap = 0.0
    wall = 0.0
    for i in range(n):
        wall = max(wall, abs(pos[i, 0]) + r - half, abs(pos[i, 1]) + r - half)
        for j in range(i + 1, n):
            dx = pos[i, 0] - pos[j, 0]
            dy = pos[i, 1] - pos[j, 1]
            d2 = dx * dx + dy * dy
            if d2 < 4.0 * r * r:
                overlap = max(overlap, 2.0 * r - math.sqrt(d2))
    return overlap, wall


def _goal_towards(target: np.ndarray, pos: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """Unit goal vectors in each robot's frame pointing at ``target``."""
    bearing = np.arctan2(target[1] - pos[:, 1], target[0] - pos[:, 0]) - heading
    return np.column_stack([np.cos(bearing), np.sin(bearing)])


def _drive(env, ticks: int, period: int, seed: int = 0) -> tuple[float, int, float, BatchStep]:
    """Drive the swarm as the module docstring says; return the worst overlap seen.

    Returns:
        Deepest overlap (m), the tick it happened, deepest wall penetration (m)
        and the last tick's outcome.
    """
    batch = env.reset_batch(seed=seed)
    half = env.world.arena.wall_face
    n = env.config.n_robots
    rng = np.random.default_rng(seed)
    action = SwarmAction.idle(n, env.config.stigmergy_keys)
    angle = rng.uniform(-math.pi, math.pi, n)
    worst_overlap, worst_wall = _worst(batch.position, half)
    worst_tick = 0
    for tick in range(ticks):
        if tick % period >= period - 1000:  # crowding: everyone heads for the same spot
            target = TARGETS[(tick // period) % len(TARGETS)]
            action.move[:] = _goal_towards(target, batch.position, batch.heading)
        else:  # wandering: full speed, a fresh random direction now and then
            redraw = rng.random(n) < 0.1
            angle[redraw] = rng.uniform(-math.pi, math.pi, int(redraw.sum()))
            action.move[:, 0] = np.cos(angle)
            action.move[:, 1] = np.sin(angle)
        batch = env.step_batch(action)
        overlap, wall = _worst(batch.position, half)
        if overlap > worst_overlap:
            worst_overlap, worst_tick = overlap, tick
        worst_wall = max(worst_wall, wall)
        assert not batch.terminated
    print(f"deepest overlap {worst_overlap:.5f} m (tick {worst_tick}), wall {worst_wall:.5f} m")
    return worst_overlap, worst_tick, worst_wall, batch


def _tolerance(env) -> float:
    """1.5 times the distance two robots close at full speed in one physics substep."""
    return 1.5 * 2.0 * env.config.max_speed * 0.1 / env.config.physics_substeps


def test_full_episode_stays_in_the_arena_without_overlap() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=N)  # the default: ARGoS's 10 substeps
    assert env.config.max_cycles == TICKS
    assert env.config.physics_substeps == 10
    tolerance = _tolerance(env)
    assert tolerance == pytest.approx(0.015)
    overlap, tick, wall, last = _drive(env, TICKS, period=3000)
    assert last.truncated  # the whole default episode ran
    assert wall <= tolerance, f"a robot sank {wall:.4f} m into a wall"
    assert overlap <= tolerance, f"two robots overlapped by {overlap:.4f} m at tick {tick}"


def test_fewer_substeps_overlap_at_most_the_stated_tolerance() -> None:
    # 2 substeps: the cheapest setting in common use, with the deepest overlaps.
    env = swarm_decision_v0.parallel_env(n_robots=N, physics_substeps=2)
    tolerance = _tolerance(env)
    assert tolerance == pytest.approx(0.075)
    overlap, tick, wall, _ = _drive(env, 3000, period=3000)
    assert wall <= tolerance, f"a robot sank {wall:.4f} m into a wall"
    assert overlap <= tolerance, f"two robots overlapped by {overlap:.4f} m at tick {tick}"


def test_contact_constants_are_the_khepera_and_arena_models() -> None:
    """Robot circle: friction 0.7, elasticity 0, moment of a disc of radius 2 r;
    walls: static boxes 0.05 m thick centred on +-half, friction 0.1, elasticity 0."""
    import pymunk

    from swarm_decision_env.world.physics.pymunk_backend import SwarmPhysics

    phys = SwarmPhysics(np.zeros((1, 2)), np.zeros(1), 2.0, 10)
    robots = [b for b in phys.space.bodies if b.body_type == pymunk.Body.DYNAMIC]
    assert len(robots) == 1
    body = robots[0]
    assert body.mass == pytest.approx(0.4)
    assert body.moment == pytest.approx(0.5 * 0.4 * (2 * ROBOT_RADIUS) ** 2)
    (circle,) = body.shapes
    assert (circle.friction, circle.elasticity) == (0.7, 0.0)
    walls = [s for s in phys.space.shapes if s.body is phys.space.static_body]
    assert len(walls) == 4
    for wall in walls:
        assert isinstance(wall, pymunk.Poly)
        assert (wall.friction, wall.elasticity) == (0.1, 0.0)
        bb = wall.bb
        thickness = min(bb.right - bb.left, bb.top - bb.bottom)
        assert thickness == pytest.approx(0.05)
        centre = (bb.left + bb.right) / 2 if bb.right - bb.left < 1 else (bb.bottom + bb.top) / 2
        assert abs(centre) == pytest.approx(2.0)
    assert phys.space.iterations == 10
    joints = phys.space.constraints
    assert sorted(type(c).__name__ for c in joints) == ["GearJoint", "PivotJoint"]
    for c in joints:
        assert (c.max_force, c.max_bias) == (1.5, 0.0)


def test_robot_rests_against_the_inner_face_of_a_wall(placed_env) -> None:
    from conftest import idle

    env = placed_env([(0.0, 0.0)], headings=[math.pi / 2])
    action = idle(env)
    action.move[0] = (1.0, 0.0)
    for _ in range(80):  # 4 m at full speed: far more than the way to the wall
        step = env.step_batch(action)
    # It rests against the box's inner face, 0.025 m inside y = 2, sunk into it by at
    # most the stated tolerance (the joint keeps pushing; see the module docstring).
    face = 2.0 - 0.025 - ROBOT_RADIUS
    assert face - 1e-3 <= step.position[0, 1] <= face + 0.015
