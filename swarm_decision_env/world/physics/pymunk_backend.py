"""Rigid-body physics of the swarm, on pymunk (Chipmunk, as ARGoS's 2D engine).

Each Khepera IV is a dynamic circle dragged by a kinematic control body
through a pivot joint (max force 1.5 N) and a gear joint (max torque 1.5 N m),
both with max bias 0, exactly as ARGoS's ``dynamics2d`` differential steering
model: every tick the control body gets the linear and angular velocity of the
wheels, and the solver lets the robot follow it unless something pushes back.

Contact constants are the Khepera IV model's and the arena's: the robot's
circle has friction 0.7 and elasticity 0, its moment of inertia is that of a
solid disc of twice its radius (ARGoS passes the diameter where Chipmunk
expects the radius; kept, since it is the model the study ran), and the walls
are static boxes 0.05 m thick centred on +-half (so their inner faces are at
+-(half - 0.025)) with friction 0.1 and elasticity 0. Chipmunk combines a
pair's friction as the product (0.49 robot-robot, 0.07 robot-wall). All
per-robot data goes through ``pymunk.batch`` so that no per-robot Python loop
runs per tick.
"""

from __future__ import annotations

import math
import weakref

import numpy as np
import pymunk
import pymunk.batch as batch
from numba import njit

from swarm_decision_env.core.constants import ROBOT_MASS, ROBOT_RADIUS
from swarm_decision_env.world.arena import WALL_THICKNESS

JOINT_MAX_FORCE = 1.5
JOINT_MAX_TORQUE = 1.5
SOLVER_ITERATIONS = 10
ROBOT_FRICTION = 0.7
ROBOT_ELASTICITY = 0.0
WALL_FRICTION = 0.1
WALL_ELASTICITY = 0.0
# ARGoS's Khepera IV model: cpMomentForCircle(mass, 0, diameter), a solid disc of radius 2 r.
ROBOT_MOMENT = 0.5 * ROBOT_MASS * (2.0 * ROBOT_RADIUS) ** 2
_STATE_FIELDS = batch.BodyFields.POSITION | batch.BodyFields.ANGLE
_VELOCITY_FIELDS = batch.BodyFields.VELOCITY | batch.BodyFields.ANGULAR_VELOCITY
_ALL_FIELDS = _STATE_FIELDS | _VELOCITY_FIELDS
# pymunk 7.4's batch.Buffer never frees its C arrays, so a Buffer made per reset
# leaks (about 5.5 KiB per reset at N = 40). Buffers are recycled instead: an
# instance takes one from a free list and its finalizer gives it back. "owned"
# buffers hold arrays that pymunk fills (get_space_bodies); "view" buffers point
# at a NumPy array through set_float_buf and are only read by pymunk.
_FREE_OWNED: list[batch.Buffer] = []
_FREE_VIEW: list[batch.Buffer] = []


def _take(free: list[batch.Buffer]) -> batch.Buffer:
    try:
        buf = free.pop()  # atomic under the GIL; finalizers may run in any thread
    except IndexError:
        buf = batch.Buffer()
    buf.clear()
    return buf


def _give_back(free: list[batch.Buffer], *buffers: batch.Buffer) -> None:
    free.extend(buffers)


class SwarmPhysics:
    """A pymunk world of N robots in a walled square arena.

    Args:
        positions: Start positions, shape (N, 2).
        headings: Start headings in radians, shape (N,).
        half: Half the arena side (wall boxes centred on +-half).
        substeps: Chipmunk steps per 0.1 s control tick.
    """

    def __init__(
        self, positions: np.ndarray, headings: np.ndarray, half: float, substeps: int
    ) -> None:
        """Build a fresh space (one per episode, as Pistonball does)."""
        n = positions.shape[0]
        self.n = n
        self.substeps = substeps
        self.dt = 0.1 / substeps
        self.space = pymunk.Space(threaded=False)
        self.space.iterations = SOLVER_ITERATIONS
        robots: list[pymunk.Body] = []
        controls: list[pymunk.Body] = []
        for (x, y), angle in zip(positions.tolist(), headings.tolist(), strict=True):
            body = pymunk.Body(ROBOT_MASS, ROBOT_MOMENT)
            body.position = (x, y)
            body.angle = angle
            shape = pymunk.Circle(body, ROBOT_RADIUS)
            shape.friction = ROBOT_FRICTION
            shape.elasticity = ROBOT_ELASTICITY
            control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            control.position = (x, y)
            control.angle = angle
            pivot = pymunk.PivotJoint(control, body, (0.0, 0.0), (0.0, 0.0))
            pivot.max_bias = 0.0
            pivot.max_force = JOINT_MAX_FORCE
            gear = pymunk.GearJoint(control, body, 0.0, 1.0)
            gear.max_bias = 0.0
            gear.max_force = JOINT_MAX_TORQUE
            self.space.add(body, shape, control, pivot, gear)
            robots.append(body)
            controls.append(control)
        for wall in arena_walls(self.space.static_body, half):
            self.space.add(wall)
        self._state = _take(_FREE_OWNED)
        self._vel_buffer = _take(_FREE_VIEW)
        weakref.finalize(self, _give_back, _FREE_OWNED, self._state)
        weakref.finalize(self, _give_back, _FREE_VIEW, self._vel_buffer)
        # Record order of the batch API follows the space's own body order.
        ids = self._body_ids()
        row = {body_id: i for i, body_id in enumerate(ids)}
        self._robot_rows = np.array([row[b.id] for b in robots], np.intp)
        self._control_rows = np.array([row[c.id] for c in controls], np.intp)
        self._n_records = len(ids)
        self._bodies = robots + controls  # keep the Python objects alive
        layout = batch.get_body_layout(_ALL_FIELDS)
        self._stride = layout.float_stride
        p0, _ = layout[batch.BodyFields.POSITION]
        v0, _ = layout[batch.BodyFields.VELOCITY]
        w0, _ = layout[batch.BodyFields.ANGULAR_VELOCITY]
        self._pos_cols = np.array([p0, p0 + 1], np.intp)
        self._angle_col = layout[batch.BodyFields.ANGLE][0]
        self._vel_cols = np.array([v0, v0 + 1, w0], np.intp)
        vel_layout = batch.get_body_layout(_VELOCITY_FIELDS)
        v0, _ = vel_layout[batch.BodyFields.VELOCITY]
        w0, _ = vel_layout[batch.BodyFields.ANGULAR_VELOCITY]
        self._vel_out_cols = np.array([v0, v0 + 1, w0], np.intp)
        self._vel_out = np.zeros((self._n_records, vel_layout.float_stride))
        self._vel_buffer.set_float_buf(self._vel_out.reshape(-1))  # a view: set once
        self.positions = np.empty((n, 2))
        self.headings = np.empty(n)
        self._rec = np.empty((self._n_records, self._stride))
        self._read_state()

    def _body_ids(self) -> list[int]:
        buf = self._state  # borrowed: _read_state clears it before its own use
        buf.clear()
        batch.get_space_bodies(self.space, batch.BodyFields.BODY_ID, buf)
        ids = list(memoryview(buf.int_buf()).cast("P"))
        buf.clear()
        return ids

    def step(self, forward: np.ndarray, turn: np.ndarray) -> None:
        """Drive every robot for one 0.1 s tick.

        Args:
            forward: Forward speed of each robot in m/s, shape (N,).
            turn: Turn rate of each robot in rad/s, shape (N,).
        """
        # The set call writes every body: the robots get back their own velocities,
        # the control bodies the wheels' velocities.
        _pack_velocities(self._rec, self._vel_cols, self._control_rows, self.headings,
                         forward, turn, self._vel_out, self._vel_out_cols)  # fmt: skip
        batch.set_space_bodies(self.space, _VELOCITY_FIELDS, self._vel_buffer)
        for _ in range(self.substeps):
            self.space.step(self.dt)
        self._read_state()

    def _read_state(self) -> None:
        self._state.clear()
        batch.get_space_bodies(self.space, _ALL_FIELDS, self._state)
        self._rec = np.frombuffer(self._state.float_buf(), np.float64).reshape(
            self._n_records, self._stride
        )
        self.positions, self.headings = _unpack_robots(
            self._rec, self._robot_rows, self._pos_cols, self._angle_col
        )


def arena_walls(static: pymunk.Body, half: float) -> list[pymunk.Poly]:
    """The four wall boxes of a square arena: 0.05 m thick, centred on +-half.

    Each box runs the arena's full side plus the thickness, so the corners are
    closed (as the study's boxes, 4.05 m long).
    """
    t = WALL_THICKNESS / 2.0
    length = half + t
    boxes = [
        ((-length, half - t), (length, half + t)),  # north
        ((-length, -half - t), (length, -half + t)),  # south
        ((half - t, -length), (half + t, length)),  # east
        ((-half - t, -length), (-half + t, length)),  # west
    ]
    walls = []
    for (x0, y0), (x1, y1) in boxes:
        wall = pymunk.Poly(static, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
        wall.friction = WALL_FRICTION
        wall.elasticity = WALL_ELASTICITY
        walls.append(wall)
    return walls


@njit(cache=True)
def _pack_velocities(
    rec: np.ndarray, vel_cols: np.ndarray, control_rows: np.ndarray, headings: np.ndarray,
    forward: np.ndarray, turn: np.ndarray, out: np.ndarray, out_cols: np.ndarray,
) -> None:  # fmt: skip
    for r in range(rec.shape[0]):
        for c in range(3):
            out[r, out_cols[c]] = rec[r, vel_cols[c]]
    for i in range(control_rows.shape[0]):
        r = control_rows[i]
        out[r, out_cols[0]] = forward[i] * math.cos(headings[i])
        out[r, out_cols[1]] = forward[i] * math.sin(headings[i])
        out[r, out_cols[2]] = turn[i]


@njit(cache=True)
def _unpack_robots(
    rec: np.ndarray, robot_rows: np.ndarray, pos_cols: np.ndarray, angle_col: int
) -> tuple[np.ndarray, np.ndarray]:
    n = robot_rows.shape[0]
    positions = np.empty((n, 2))
    headings = np.empty(n)
    for i in range(n):
        r = robot_rows[i]
        positions[i, 0] = rec[r, pos_cols[0]]
        positions[i, 1] = rec[r, pos_cols[1]]
        headings[i] = rec[r, angle_col]
    return positions, headings
