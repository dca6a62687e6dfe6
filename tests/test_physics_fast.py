"""The compiled physics backend (``physics="fast"``) against pymunk, the reference.

``FastSwarmPhysics`` reproduces Chipmunk's step with Chipmunk's arithmetic, so
wherever no body has two contacts at once (a lone robot, two robots in one
contact, a robot on one wall, contacts lost and regained, an overlap deep
enough for the position bias) it follows pymunk to the last bit: the
measured error of every scenario below is 0 (pymunk 7.4). The tolerances are
nevertheless not 0, so that a harmless change of rounding (another libm,
another compiler's contraction) does not fail them: 1e-6 m for the lone
robot (the issue's bound) and 1e-9 m for the contact scenarios, well below
anything the sensors resolve (1 mm of contact tolerance) yet far above
rounding (1e-16 m per operation, a few thousand operations per tick). Where
a body has several contacts the two backends solve them in another order
(pymunk's bounding-box tree decides its own), so jams are compared
statistically: the last test here, ``benchmarks/backend_fidelity.py`` at
full size.
"""

from __future__ import annotations

import hashlib
import math
import subprocess
import sys

import numpy as np
import pytest

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.baselines import run_episode
from swarm_decision_env.config.env_config import ROBOT_RADIUS, WHEEL_DISTANCE, EnvConfig
from swarm_decision_env.world.drive import body_velocity
from swarm_decision_env.world.physics.backends import make_physics
from swarm_decision_env.world.physics.fast import (
    COLLISION_BIAS,
    COLLISION_PERSISTENCE,
    COLLISION_SLOP,
    FastSwarmPhysics,
)
from swarm_decision_env.world.physics.pymunk_backend import SOLVER_ITERATIONS, SwarmPhysics

HALF = 2.0
CONTACT_TOLERANCE = 1e-9  # m; the measured error is 0 (see the module docstring)


def _compare(
    positions: np.ndarray, headings: np.ndarray, drive, ticks: int, substeps: int = 10,
    half: float = HALF,
) -> tuple[float, list[np.ndarray]]:  # fmt: skip
    """Run both backends with ``drive(tick) -> (forward, turn)``; return the worst gap.

    Returns:
        The largest difference (m) over all ticks and robots of a position or
        of a heading (as the arc it sweeps at the robot's rim), and the pymunk
        positions of every tick.
    """
    ref = SwarmPhysics(positions, headings, half, substeps)
    fast = FastSwarmPhysics(positions, headings, half, substeps)
    worst = 0.0
    path = []
    for tick in range(ticks):
        forward, turn = drive(tick)
        ref.step(forward, turn)
        fast.step(forward, turn)
        worst = max(worst, float(np.abs(ref.positions - fast.positions).max()))
        worst = max(worst, float(np.abs(ref.headings - fast.headings).max()) * ROBOT_RADIUS)
        path.append(ref.positions.copy())
    return worst, path


def test_space_constants_are_pymunks_defaults() -> None:
    import pymunk

    space = pymunk.Space()
    assert COLLISION_SLOP == space.collision_slop
    assert COLLISION_BIAS == space.collision_bias
    assert COLLISION_PERSISTENCE == space.collision_persistence
    ref = SwarmPhysics(np.zeros((1, 2)), np.zeros(1), HALF, 1)
    assert SOLVER_ITERATIONS == ref.space.iterations
    assert space.damping == 1.0 and tuple(space.gravity) == (0.0, 0.0)


def test_single_robot_follows_pymunk_over_1000_ticks() -> None:
    """Straight, soft turns both ways, spins both ways, stops, reversing: 1e-6 m.

    In a 16 m arena, so that the robot stays in the open (walls: the tests below).
    """
    v = 0.5
    segments = [  # (left, right) wheel speeds in m/s, 50 ticks each
        (v, v), (0.2, v), (v, 0.2), (-v, v), (0.0, 0.0), (v, -v), (0.3, 0.3),
        (0.05, 0.45), (0.0, 0.0), (-0.3, -0.3), (0.45, 0.05), (v, v), (-v, v),
        (0.1, 0.4), (0.0, 0.0), (0.4, 0.1), (v, -v), (0.25, 0.25), (0.0, v), (0.0, 0.0),
    ]  # fmt: skip

    def drive(tick: int) -> tuple[np.ndarray, np.ndarray]:
        left, right = segments[(tick // 50) % len(segments)]
        return body_velocity(np.array([left]), np.array([right]), WHEEL_DISTANCE)

    worst, path = _compare(np.array([[-0.3, 0.2]]), np.array([0.4]), drive, 1000, half=8.0)
    track = np.array(path)[:, 0]
    assert np.linalg.norm(np.diff(track, axis=0), axis=1).sum() > 10.0  # it really drove
    assert np.abs(track).max() < 8.0 - 0.025 - ROBOT_RADIUS  # in the open
    assert worst <= 1e-6, f"the fast backend is {worst:.3g} m off pymunk's trajectory"


def test_two_robots_pushing_head_on_match_pymunk() -> None:
    """One robot-robot contact, held for 20 s while both push (slightly off-axis, so they
    also slide and turn each other): the same arithmetic in the same order as Chipmunk,
    the one difference being which robot Chipmunk calls 'a', which only permutes
    rounding. Tolerance 1e-9 m (measured: 0)."""
    start = np.array([[-0.5, 0.0], [0.5, 0.03]])

    def drive(tick: int) -> tuple[np.ndarray, np.ndarray]:
        return np.array([0.4, 0.3]), np.array([0.0, 0.2 * math.sin(tick / 20)])

    worst, path = _compare(start, np.array([0.0, math.pi]), drive, 250)
    gaps = [np.linalg.norm(p[0] - p[1]) for p in path]
    assert sum(g < 2 * ROBOT_RADIUS for g in gaps) > 200  # they pushed, in contact
    assert np.abs(np.array(path)).max() < HALF - 0.025 - ROBOT_RADIUS  # off the walls
    assert worst <= CONTACT_TOLERANCE, f"{worst:.3g} m off pymunk"


@pytest.mark.parametrize("substeps", [10, 2])
def test_robot_sliding_along_a_wall_at_an_angle_matches_pymunk(substeps: int) -> None:
    """A robot driving at 60 deg into the north wall slides along it (wall friction
    0.07): Chipmunk's CircleToPoly contact (its GJK's closest points, reproduced bit
    for bit) on one wall. Tolerance 1e-9 m (measured: 0)."""
    forward = np.array([0.4])
    turn = np.array([0.0])
    worst, path = _compare(
        np.array([[-1.6, 1.5]]), np.array([math.radians(60)]), lambda _: (forward, turn),
        150, substeps,
    )  # fmt: skip
    track = np.array(path)[:, 0]
    face = HALF - 0.025
    on_wall = track[:, 1] > face - ROBOT_RADIUS - 1e-3
    assert on_wall.sum() > 120 and track[-1, 0] - track[on_wall][0, 0] > 0.5  # it slid
    assert worst <= CONTACT_TOLERANCE, f"{worst:.3g} m off pymunk"


def test_deep_overlap_pushed_apart_by_the_position_bias_matches_pymunk() -> None:
    """Two robots placed 12 cm into each other (beyond the 0.1 m collision slop), so
    Chipmunk's position bias (1 - bias^dt) separates them through the bias velocities:
    the slop and bias constants as pymunk's space holds them. Tolerance 1e-9 m
    (measured: 0)."""
    start = np.array([[0.0, 0.0], [0.02, 0.01]])

    def drive(tick: int) -> tuple[np.ndarray, np.ndarray]:
        return np.array([0.1, 0.0]), np.zeros(2)

    worst, path = _compare(start, np.array([0.0, 1.0]), drive, 60)
    gaps = [float(np.linalg.norm(p[0] - p[1])) for p in path]
    assert gaps[0] < 2 * ROBOT_RADIUS - COLLISION_SLOP < gaps[-1]  # the bias acted
    assert worst <= CONTACT_TOLERANCE, f"{worst:.3g} m off pymunk"


def _retouches(touching: np.ndarray) -> int:
    """Contacts regained 2 or 3 steps after the last touch (Chipmunk's cached arbiters)."""
    last = None
    count = 0
    for step, on in enumerate(touching):
        if on:
            count += last is not None and 2 <= step - last <= 3
            last = step
    return count


def test_contacts_that_come_and_go_match_pymunk() -> None:
    """Chipmunk's arbiter cache: a robot bumping into a wall, and one bumping into a
    robot that pushes back, at 1 substep (so that a tick is one step and a contact is
    lost for whole steps). A contact regained 2 or 3 steps after the last touch starts
    from its cached impulses without applying them; one regained after more starts
    from 0. Each body has at most one contact at a time. Tolerance 1e-9 m (measured: 0)."""
    start = np.array([[1.85, -1.0], [1.2, 1.0], [1.36, 1.0]])

    def drive(tick: int) -> tuple[np.ndarray, np.ndarray]:
        bump = -0.5 if tick % 4 == 0 else 0.5
        return np.array([bump, bump, 0.3]), np.zeros(3)

    worst, path = _compare(start, np.array([0.0, 0.0, math.pi]), drive, 100, substeps=1)
    face = HALF - 0.025
    wall = np.array([p[0, 0] >= face - ROBOT_RADIUS for p in path])
    pair = np.array([np.linalg.norm(p[1] - p[2]) < 2 * ROBOT_RADIUS for p in path])
    assert _retouches(wall) >= 10 and _retouches(pair) >= 10
    assert worst <= CONTACT_TOLERANCE, f"{worst:.3g} m off pymunk"


def test_growing_buffers_mid_tick_changes_nothing() -> None:
    """A tick that runs out of contact or pair-list space resumes where it stopped."""
    rng = np.random.default_rng(3)
    n = 60
    start = rng.uniform(-0.6, 0.6, (n, 2))  # a heap: many overlaps, many contacts
    heading = rng.uniform(-math.pi, math.pi, n)
    roomy = FastSwarmPhysics(start, heading, HALF, 10)
    tight = FastSwarmPhysics(start, heading, HALF, 10)
    st = tight.state  # buffers of 1 contact, 2 listed pairs, 1 grid candidate
    tight.state = st._replace(
        con_i=st.con_i[:, :1].copy(), con_f=st.con_f[:1].copy(),
        pair_i=st.pair_i[:, :2].copy(), pair_f=st.pair_f[:, :2].copy(),
        scratch=np.zeros(1, np.int64),
    )  # fmt: skip
    for tick in range(30):
        forward = np.full(n, 0.5)
        turn = np.full(n, math.sin(tick))
        roomy.step(forward, turn)
        tight.step(forward, turn)
        np.testing.assert_array_equal(roomy.positions, tight.positions)
        np.testing.assert_array_equal(roomy.headings, tight.headings)
    grown = tight.state
    assert grown.con_i.shape[1] > 1 and grown.pair_i.shape[1] > 2 and grown.scratch.shape[0] > 1


def _episode_digest(seed: int) -> str:
    digest = hashlib.sha256()
    result = run_episode(
        "division_of_labor", seed=seed, n_robots=40, physics="fast", max_cycles=300,
        on_step=lambda step: digest.update(step.position.tobytes() + step.heading.tobytes()),
    )  # fmt: skip
    digest.update(repr((result.converged, result.conflicts_per_robot)).encode())
    return digest.hexdigest()


def test_same_seed_same_result() -> None:
    first = swarm_decision_v0.parallel_env(n_robots=40, physics="fast")
    second = swarm_decision_v0.parallel_env(n_robots=40, physics="fast")
    a = run_episode("stigmergy", seed=5, env=first)
    b = run_episode("stigmergy", seed=5, env=second)
    assert (a.ticks, a.convergence_time_s, a.conflicts_per_robot) == (
        b.ticks, b.convergence_time_s, b.conflicts_per_robot
    )  # fmt: skip
    np.testing.assert_array_equal(first.world.positions, second.world.positions)
    np.testing.assert_array_equal(first.world.headings, second.world.headings)
    assert _episode_digest(1) == _episode_digest(1)


def test_same_result_in_another_process() -> None:
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); "
        "from test_physics_fast import _episode_digest; print(_episode_digest(2))"
    )
    here = __file__.rsplit("/", 1)[0]
    out = subprocess.run(
        [sys.executable, "-c", code, here], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == _episode_digest(2)


def test_physics_keyword_selects_the_backend(placed_env) -> None:
    assert EnvConfig().physics == "pymunk"
    env = swarm_decision_v0.parallel_env(n_robots=5, physics="fast")
    env.reset(seed=0)
    assert isinstance(env.world.physics, FastSwarmPhysics)
    env = swarm_decision_v0.parallel_env(n_robots=5)
    env.reset(seed=0)
    assert isinstance(env.world.physics, SwarmPhysics)
    placed = placed_env([(0.0, 0.0), (0.5, 0.0)], physics="fast")
    assert isinstance(placed.world.physics, FastSwarmPhysics)
    np.testing.assert_array_equal(placed.world.positions, [[0.0, 0.0], [0.5, 0.0]])
    assert isinstance(make_physics("pymunk", np.zeros((1, 2)), np.zeros(1), 2.0, 1), SwarmPhysics)


def test_unknown_backend_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match=r"physics='bullet' is not allowed.*'pymunk', 'fast'"):
        EnvConfig(physics="bullet")
    with pytest.raises(ValueError, match="physics="):
        swarm_decision_v0.parallel_env(physics="Fast")


def test_small_fidelity_table_stigmergy_n20() -> None:
    """Stigmergy, N = 20, R = 0.8, seeds 0-9 on both backends (a few seconds).

    The medians over seeds of convergence time and avoidance time per robot
    must agree within 10 %, and every metric's median (conflicts per robot
    too) lie inside the other backend's inter-quartile range. 10 % is below
    the seed-to-seed spread (the IQR spans about -3 % to +16 % of the median
    convergence time here) and far below what a real physics change does: 3
    substeps instead of 10 move these medians by +60 % and +110 % at N = 20
    (docs/physics_fidelity.md). Measured: 33.75 / 33.45 s convergence, 9.18 /
    9.22 s avoidance (pymunk / fast); 9 of the 10 seeds give identical
    episodes, the other parts after a jam.
    """
    names = ("convergence time", "avoidance time per robot", "conflicts per robot")
    metrics: dict[str, list[tuple[float, float, float]]] = {"pymunk": [], "fast": []}
    for backend, rows in metrics.items():
        for seed in range(10):
            r = run_episode(
                "stigmergy", seed=seed, n_robots=20, comm_range=0.8, physics=backend,
                max_cycles=6000,
            )  # fmt: skip
            assert r.converged and r.convergence_time_s is not None
            rows.append((r.convergence_time_s, r.collision_time_per_robot_s, r.conflicts_per_robot))
    ref, fast = np.array(metrics["pymunk"]), np.array(metrics["fast"])
    for k, name in enumerate(names):
        ref_median, fast_median = np.median(ref[:, k]), np.median(fast[:, k])
        if k < 2:
            assert abs(fast_median - ref_median) <= 0.10 * ref_median, (name, ref_median,
                                                                        fast_median)  # fmt: skip
        lo, hi = np.percentile(ref[:, k], [25, 75])
        assert lo <= fast_median <= hi, (name, fast_median, (lo, hi))
        lo, hi = np.percentile(fast[:, k], [25, 75])
        assert lo <= ref_median <= hi, (name, ref_median, (lo, hi))
