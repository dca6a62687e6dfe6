"""A compiled physics backend: the model of the pymunk backend, in numba.

:class:`FastSwarmPhysics` simulates the model that
:class:`~swarm_decision_env.world.physics.pymunk_backend.SwarmPhysics` builds in pymunk (Chipmunk
7 as Munk2D ships it in pymunk 7.4) with Chipmunk's own step order and
arithmetic, on struct-of-arrays state, with a cell grid and a pair list for
robot-robot contacts and no Python per robot or per substep: one compiled
call runs a whole 0.1 s tick.

The model: each robot is a dynamic disc (mass 0.4 kg, radius 0.0704 m,
moment 0.5 m (2 r)^2, friction 0.7, elasticity 0) dragged by a kinematic
control body through a pivot joint (anchors at both centres, max force 1.5 N,
max bias 0) and a gear joint (ratio 1, phase 0, max torque 1.5 N m, max bias
0). Every tick the control body gets the velocity ``forward * (cos h, sin h)``
(h the robot's heading at the start of the tick) and the angular velocity
``turn``, then ``substeps`` Chipmunk steps of ``0.1 / substeps`` s run. Walls
are four static boxes 0.05 m thick centred on +-half (friction 0.1); a pair's
friction is the product. pymunk's space defaults: 10 solver iterations,
collision slop 0.1f, collision bias pow(1.0f - 0.1f, 60), persistence 3
steps, damping 1, no gravity.

One Chipmunk step (``cpSpaceStep``), as reproduced here:

1. integrate positions: ``p += (v + v_bias) dt``, ``a += (w + w_bias) dt``,
   then ``v_bias = w_bias = 0``;
2. collide at the new positions: two robots whose bounding boxes overlap and
   whose centres are closer than 2 r (``CircleToCircle``); a robot and a
   wall box at a distance <= r (``CircleToPoly``: the closest points as
   Chipmunk's GJK interpolates them, so normal and points match pymunk's to
   the last bit); one contact point each;
3. arbiter pre-step: normal and tangent mass, position bias
   ``-(1 - bias^dt) min(0, dist + slop) / dt``, bias impulse 0; joint
   pre-step (the pivot's mass matrix with both anchors at the centres);
4. integrate velocities (a no-op: no gravity, no forces, damping 1);
5. warm start: every contact that also touched in the previous step applies
   its cached impulses, then every joint its accumulated impulse, scaled by
   ``dt / prev_dt`` (0 on the very first step);
6. 10 iterations of: every contact (bias impulse clamped >= 0, normal
   impulse clamped >= 0, friction clamped to +-friction * normal), then every
   joint (the pivot's impulse clamped to a disc of radius max_force * dt,
   the gear's to +-max_torque * dt).

Contact persistence as Chipmunk's arbiter cache: a pair that touched within
the last 3 steps gets its accumulated impulses back; only one that touched in
the step just before is warm-started with them; one that separated for 1 or
2 steps starts its accumulation from the cached values without applying them
(Chipmunk's "first collision" state), a quirk kept for fidelity.

Three shortcuts, all exact: a robot in no contact meets only its own joints,
so its 10 iterations run alone and stop at an exact fixed point (the rest
would repeat it); a step where no overlap is deeper than the slop skips the
bias impulses, which stay exactly 0; and robot pairs are looked for in a
Verlet list (pairs within 2 r + ``SKIN`` when built, rebuilt on a cell grid
once a robot has moved ``SKIN / 2``), which holds every pair that can touch.

What differs from pymunk: the order in which contacts are solved. pymunk
solves them in the order its bounding-box tree reports pairs, which depends on
the tree's history; here they go by robot (ascending index), each robot's
walls (north, south, east, west) first, then its pairs with higher-index
robots (ascending). Where no body has two contacts this is the same
computation, so a lone robot, two robots in one contact or a robot on one
wall follow pymunk to the last bit (``tests/test_physics_fast.py``); in a
jam the Gauss-Seidel order changes the result by rounding-sized amounts that
contact dynamics amplify, so trajectories part while the statistics agree
(``benchmarks/backend_fidelity.py``). A wall contact is exact while the
robot's centre is less than half the wall's thickness past its inner face,
a penetration of r + 2.5 cm (Chipmunk's EPA would then find the box's far
face); the deepest penetration measured is 2.5 cm at 2 substeps and under
0.5 cm at 10 (``tests/test_env_physics.py``).

Memory: every array is allocated at construction; a tick allocates nothing in
the engine (only the two arrays ``positions`` and ``headings`` it publishes,
fresh each tick as the pymunk backend's, so that a caller may keep them). A
buffer that runs out (contacts, pair list) is doubled, as often as needed,
and the tick resumes where it stopped.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from swarm_decision_env.world.arena import WALL_THICKNESS
from swarm_decision_env.world.physics.fast_contacts import _build_pairs, _collide, _list_stale
from swarm_decision_env.world.physics.fast_layout import (
    _A,
    _ACTIVE,
    _B,
    _BIAS,
    _CACHE,
    _CONTACTS_FULL,
    _CVX,
    _CVY,
    _CW,
    _DBL_MIN,
    _EMPTY_STAMP,
    _GEAR_I_SUM,
    _GJ,
    _JBIAS,
    _JN,
    _JN_,
    _JT,
    _JT_,
    _LX,
    _NEXT_STAMP,
    _NMASS,
    _NX,
    _NY,
    _PIVOT_K,
    _PJX,
    _PJY,
    _R1X,
    _R1Y,
    _R2X,
    _R2Y,
    _REACH,
    _SCRATCH_FULL,
    _STAMP,
    _TMASS,
    _TOUCH,
    _U,
    _VBX,
    _VBY,
    _VX,
    _VY,
    _W,
    _WARM,
    _WB,
    COLLISION_BIAS,
    COLLISION_PERSISTENCE,
    COLLISION_SLOP,
    DONE,
    I_INV,
    M_INV,
)
from swarm_decision_env.world.physics.pymunk_backend import (
    JOINT_MAX_FORCE,
    JOINT_MAX_TORQUE,
    SOLVER_ITERATIONS,
)


class _State(NamedTuple):
    """Struct-of-arrays state of one world, allocated up front (few arrays: cheap to pass)."""

    pos: np.ndarray  # (N, 2) robot centres
    ang: np.ndarray  # (N,) robot angles
    dyn: np.ndarray  # (14, N) velocities, bias velocities, control velocities,
    #                  joint impulses, positions at the last list build
    robot: np.ndarray  # int64 (4, N): grid cell, robots by cell, in a contact, touching list
    clock: np.ndarray  # int64 (2,): step stamp; 1 until the first step (dt_coef 0)
    grid: np.ndarray  # int64 (2, cells + 1): CSR offsets of the cells, fill cursors
    pair_start: np.ndarray  # int64 (2, N + 1): CSR offsets of the list (by lower robot), next
    pair_i: np.ndarray  # int64 (4, P): partner (ascending), step of the last touch; next
    pair_f: np.ndarray  # (4, P): cached normal and tangent impulses; next
    scratch: np.ndarray  # int64 (S,) one robot's grid candidates
    wall_stamp: np.ndarray  # int64 (N, 4): wall arbiters' last touch (N, S, E, W)
    wall_j: np.ndarray  # (N, 4, 2): wall arbiters' cached impulses
    con_i: np.ndarray  # int64 (4, C): robot a, robot b (or -1 - wall), cache slot, warm
    con_f: np.ndarray  # (C, 13): normal, offsets, masses, bias, impulses, friction


def _new_state(
    positions: np.ndarray, headings: np.ndarray, cells: int, pairs: int, contacts: int
) -> _State:
    n = positions.shape[0]
    dyn = np.zeros((14, n))
    dyn[_LX:] = np.inf  # no list yet: the first step builds it
    pair_i = np.zeros((4, pairs), np.int64)
    pair_i[_STAMP] = _EMPTY_STAMP
    return _State(
        pos=np.array(positions, np.float64).reshape(n, 2),
        ang=np.array(headings, np.float64).reshape(n),
        dyn=dyn,
        robot=np.zeros((4, n), np.int64),
        clock=np.array([0, 1], np.int64),
        grid=np.zeros((2, cells + 1), np.int64),
        pair_start=np.zeros((2, n + 1), np.int64),
        pair_i=pair_i,
        pair_f=np.zeros((4, pairs)),
        scratch=np.zeros(32, np.int64),
        wall_stamp=np.full((n, 4), _EMPTY_STAMP, np.int64),
        wall_j=np.zeros((n, 4, 2)),
        con_i=np.zeros((4, contacts), np.int64),
        con_f=np.zeros((contacts, 13)),
    )


def grown_state(st: _State, status: int) -> _State:
    """The state with the buffer that ran out doubled (the pair list's contents kept)."""
    if status == _CONTACTS_FULL:
        c = 2 * st.con_i.shape[1]
        return st._replace(con_i=np.zeros((4, c), np.int64), con_f=np.zeros((c, 13)))
    if status == _SCRATCH_FULL:
        return st._replace(scratch=np.zeros(2 * st.scratch.shape[0], np.int64))
    p = st.pair_i.shape[1]
    pair_i = np.zeros((4, 2 * p), np.int64)
    pair_i[[_STAMP, _NEXT_STAMP]] = _EMPTY_STAMP
    pair_i[:, :p] = st.pair_i
    pair_f = np.zeros((4, 2 * p))
    pair_f[:, :p] = st.pair_f
    return st._replace(pair_i=pair_i, pair_f=pair_f)


class FastSwarmPhysics:
    """The robots' rigid-body world in compiled code; same interface as ``SwarmPhysics``.

    Args:
        positions: Start positions, shape (N, 2).
        headings: Start headings in radians, shape (N,).
        half: Half the arena side (wall boxes centred on +-half).
        substeps: Chipmunk steps per 0.1 s control tick.
    """

    def __init__(
        self, positions: np.ndarray, headings: np.ndarray, half: float, substeps: int
    ) -> None:
        """Allocate the state, the cell grid and the contact buffers."""
        n = positions.shape[0]
        self.n = n
        self.substeps = substeps
        self.dt = 0.1 / substeps
        # The walls' inner faces and the boxes' half length, as arena_walls builds them.
        self.face = half - WALL_THICKNESS / 2.0
        self.length = half + WALL_THICKNESS / 2.0
        self.bias_coef = 1.0 - math.pow(COLLISION_BIAS, self.dt)
        # Cells at least the list's reach wide over the inside of the walls: a
        # robot's list partners are in its own cell or the 8 around it.
        self.cells_x = max(1, int(2.0 * self.face // _REACH))
        self.cell = 2.0 * self.face / self.cells_x
        self.state = _new_state(positions, headings, self.cells_x**2, 8 * n + 64, 4 * n + 64)
        self.positions = self.state.pos.copy()
        self.headings = self.state.ang.copy()

    def step(self, forward: np.ndarray, turn: np.ndarray) -> None:
        """Drive every robot for one 0.1 s tick.

        Args:
            forward: Forward speed of each robot in m/s, shape (N,).
            turn: Turn rate of each robot in rad/s, shape (N,).
        """
        forward = np.ascontiguousarray(forward, np.float64)
        turn = np.ascontiguousarray(turn, np.float64)
        if forward.shape != (self.n,) or turn.shape != (self.n,):
            raise ValueError(
                f"forward and turn must have shape ({self.n},), got {forward.shape} and "
                f"{turn.shape}"
            )
        start, resume = 0, False
        while True:
            status, start = step_state(
                self.state, forward, turn, start, resume, self.substeps, self.dt,
                self.bias_coef, self.face, self.length, self.cell, self.cells_x,
            )  # fmt: skip
            if status == DONE:
                break
            self.state = grown_state(self.state, status)
            resume = True  # the stopped substep had integrated its positions
        self.positions = self.state.pos.copy()
        self.headings = self.state.ang.copy()


@njit(cache=True)
def step_state(
    st: _State, forward: np.ndarray, turn: np.ndarray, start: int, resume: bool,
    substeps: int, dt: float, bias_coef: float, face: float, length: float, cell: float,
    cells_x: int,
) -> tuple[int, int]:  # fmt: skip
    """Run substeps ``start`` .. ``substeps - 1`` of a tick; return (status, substep).

    ``resume``: substep ``start`` already integrated its positions (a previous
    call stopped there for lack of buffer space, before it changed any cache).
    """
    pos, ang, dyn, robot, clock, con_i, con_f = (
        st.pos, st.ang, st.dyn, st.robot, st.clock, st.con_i, st.con_f
    )  # fmt: skip
    n = pos.shape[0]
    if start == 0 and not resume:
        for i in range(n):
            h = ang[i]
            dyn[_CVX, i] = forward[i] * math.cos(h)
            dyn[_CVY, i] = forward[i] * math.sin(h)
            dyn[_CW, i] = turn[i]
    max_j = JOINT_MAX_FORCE * dt
    max_t = JOINT_MAX_TORQUE * dt
    for s in range(start, substeps):
        if not (s == start and resume):
            _integrate_positions(pos, ang, dyn, dt)
            clock[0] += 1
        stamp = clock[0]
        if _list_stale(pos, dyn):
            status = _build_pairs(
                pos, dyn, robot, st.grid, st.pair_start, st.pair_i, st.pair_f, st.scratch,
                stamp, face, cell, cells_x,
            )  # fmt: skip
            if status != DONE:
                return status, s
        status, m = _collide(pos, face, length, st.pair_start, st.pair_i, robot, con_i, con_f)
        if status != DONE:
            return status, s
        biased = _prestep_contacts(
            pos, con_i, con_f, st.pair_i, st.pair_f, st.wall_stamp, st.wall_j, stamp, m, dt,
            bias_coef,
        )  # fmt: skip
        # dt_coef = dt / prev_dt: 0 on the space's first step, else exactly 1 (fixed dt).
        coef = 0.0 if clock[1] else dt / dt
        clock[1] = 0
        _warm_start(dyn, con_i, con_f, m, coef)
        # A robot in no contact only meets its own joints: its iterations run
        # alone, stopping at an exact fixed point (the rest would repeat it).
        na = 0
        for i in range(n):
            if robot[_TOUCH, i]:
                robot[_ACTIVE, na] = i
                na += 1
            else:
                for _ in range(SOLVER_ITERATIONS):
                    if not _solve_joint(dyn, i, max_j, max_t):
                        break
        for _ in range(SOLVER_ITERATIONS):
            _solve_contacts(dyn, con_i, con_f, m, biased)
            for k in range(na):
                _solve_joint(dyn, robot[_ACTIVE, k], max_j, max_t)
        for c in range(m):  # keep the accumulated impulses in the arbiter caches
            q = con_i[_CACHE, c]
            if con_i[_B, c] >= 0:
                st.pair_f[_JN_, q] = con_f[c, _JN]
                st.pair_f[_JT_, q] = con_f[c, _JT]
            else:
                st.wall_j[con_i[_A, c], q, 0] = con_f[c, _JN]
                st.wall_j[con_i[_A, c], q, 1] = con_f[c, _JT]
    return DONE, substeps


@njit(cache=True)
def _integrate_positions(pos: np.ndarray, ang: np.ndarray, dyn: np.ndarray, dt: float) -> None:
    """cpBodyUpdatePosition: p += (v + v_bias) dt, a += (w + w_bias) dt; biases reset."""
    for i in range(pos.shape[0]):
        pos[i, 0] = pos[i, 0] + (dyn[_VX, i] + dyn[_VBX, i]) * dt
        pos[i, 1] = pos[i, 1] + (dyn[_VY, i] + dyn[_VBY, i]) * dt
        ang[i] = ang[i] + (dyn[_W, i] + dyn[_WB, i]) * dt
        dyn[_VBX, i] = 0.0
        dyn[_VBY, i] = 0.0
        dyn[_WB, i] = 0.0


@njit(cache=True)
def _prestep_contacts(
    pos: np.ndarray, con_i: np.ndarray, con_f: np.ndarray, pair_i: np.ndarray,
    pair_f: np.ndarray, wall_stamp: np.ndarray, wall_j: np.ndarray, stamp: int, m: int,
    dt: float, bias_coef: float,
) -> bool:  # fmt: skip
    """Chipmunk's cpArbiterUpdate and cpArbiterPreStep: cached impulses, masses, bias.

    Returns:
        Whether any contact has a position bias (an overlap deeper than the slop).
    """
    biased = False
    for c in range(m):
        a = con_i[_A, c]
        b = con_i[_B, c]
        q = con_i[_CACHE, c]
        nx = con_f[c, _NX]
        ny = con_f[c, _NY]
        r1x = con_f[c, _R1X]
        r1y = con_f[c, _R1Y]
        r2x = con_f[c, _R2X]
        r2y = con_f[c, _R2Y]
        # k_scalar: the wall (a static body) adds m_inv = i_inv = 0.
        rcn = r1x * ny - r1y * nx
        kn = M_INV + I_INV * rcn * rcn
        rct = r1x * nx - r1y * -ny
        kt = M_INV + I_INV * rct * rct
        if b >= 0:
            rcn = r2x * ny - r2y * nx
            kn = kn + (M_INV + I_INV * rcn * rcn)
            rct = r2x * nx - r2y * -ny
            kt = kt + (M_INV + I_INV * rct * rct)
            bdx = pos[b, 0] - pos[a, 0]
            bdy = pos[b, 1] - pos[a, 1]
            last = pair_i[_STAMP, q]
            jn = pair_f[_JN_, q]
            jt = pair_f[_JT_, q]
            pair_i[_STAMP, q] = stamp
        else:
            kn = kn + 0.0
            kt = kt + 0.0
            bdx = 0.0 - pos[a, 0]
            bdy = 0.0 - pos[a, 1]
            last = wall_stamp[a, q]
            jn = wall_j[a, q, 0]
            jt = wall_j[a, q, 1]
            wall_stamp[a, q] = stamp
        con_f[c, _NMASS] = 1.0 / kn
        con_f[c, _TMASS] = 1.0 / kt
        dist = ((r2x - r1x) + bdx) * nx + ((r2y - r1y) + bdy) * ny
        con_f[c, _BIAS] = -bias_coef * min(0.0, dist + COLLISION_SLOP) / dt
        con_f[c, _JBIAS] = 0.0
        biased = biased or con_f[c, _BIAS] != 0.0
        # The arbiter lives COLLISION_PERSISTENCE steps past its last touch; only
        # one that touched in the previous step is warm-started.
        if stamp - last <= COLLISION_PERSISTENCE:
            con_f[c, _JN] = jn
            con_f[c, _JT] = jt
        else:
            con_f[c, _JN] = 0.0
            con_f[c, _JT] = 0.0
        con_i[_WARM, c] = stamp - last == 1
    return biased


@njit(cache=True)
def _warm_start(dyn: np.ndarray, con_i: np.ndarray, con_f: np.ndarray, m: int, coef: float) -> None:
    """Apply the cached impulses: contacts that touched in the last step, then joints."""
    for c in range(m):
        if not con_i[_WARM, c]:
            continue
        nx = con_f[c, _NX]
        ny = con_f[c, _NY]
        jn = con_f[c, _JN]
        jt = con_f[c, _JT]
        jx = (nx * jn - ny * jt) * coef
        jy = (nx * jt + ny * jn) * coef
        _apply_impulse(dyn, con_i[_A, c], con_i[_B, c], con_f, c, jx, jy)
    for i in range(dyn.shape[1]):
        dyn[_VX, i] = dyn[_VX, i] + (dyn[_PJX, i] * coef) * M_INV
        dyn[_VY, i] = dyn[_VY, i] + (dyn[_PJY, i] * coef) * M_INV
        dyn[_W, i] += (dyn[_GJ, i] * coef) * I_INV


@njit(cache=True, inline="always")
def _apply_impulse(
    dyn: np.ndarray, a: int, b: int, con_f: np.ndarray, c: int, jx: float, jy: float
) -> None:
    """apply_impulses: -j on robot a at r1, +j on b at r2 (nothing on a wall)."""
    dyn[_VX, a] = dyn[_VX, a] + -jx * M_INV
    dyn[_VY, a] = dyn[_VY, a] + -jy * M_INV
    dyn[_W, a] += I_INV * (con_f[c, _R1X] * -jy - con_f[c, _R1Y] * -jx)
    if b >= 0:
        dyn[_VX, b] = dyn[_VX, b] + jx * M_INV
        dyn[_VY, b] = dyn[_VY, b] + jy * M_INV
        dyn[_W, b] += I_INV * (con_f[c, _R2X] * jy - con_f[c, _R2Y] * jx)


@njit(cache=True)
def _solve_contacts(
    dyn: np.ndarray, con_i: np.ndarray, con_f: np.ndarray, m: int, biased: bool
) -> None:
    """One Gauss-Seidel sweep over the contacts (cpArbiterApplyImpulse).

    ``biased``: some contact has a position bias. Without one every bias
    impulse stays exactly 0 (as do the bias velocities, reset each step), so
    that part of the sweep is skipped.
    """
    for c in range(m):
        a = con_i[_A, c]
        b = con_i[_B, c]
        nx = con_f[c, _NX]
        ny = con_f[c, _NY]
        r1x = con_f[c, _R1X]
        r1y = con_f[c, _R1Y]
        r2x = con_f[c, _R2X]
        r2y = con_f[c, _R2Y]
        if biased:
            _solve_bias(dyn, a, b, con_f, c)
        v1x = dyn[_VX, a] + -r1y * dyn[_W, a]
        v1y = dyn[_VY, a] + r1x * dyn[_W, a]
        if b >= 0:
            v2x = dyn[_VX, b] + -r2y * dyn[_W, b]
            v2y = dyn[_VY, b] + r2x * dyn[_W, b]
        else:
            v2x = 0.0
            v2y = 0.0
        vrx = v2x - v1x
        vry = v2y - v1y
        vrn = vrx * nx + vry * ny
        vrt = vrx * -ny + vry * nx
        jn_old = con_f[c, _JN]
        jn = jn_old + -vrn * con_f[c, _NMASS]
        jn = jn if jn > 0.0 else 0.0
        con_f[c, _JN] = jn
        jt_max = con_f[c, _U] * jn
        jt_old = con_f[c, _JT]
        jt = jt_old + -vrt * con_f[c, _TMASS]
        jt = jt if jt > -jt_max else -jt_max
        jt = jt if jt < jt_max else jt_max
        con_f[c, _JT] = jt
        dn = jn - jn_old
        dtan = jt - jt_old
        _apply_impulse(dyn, a, b, con_f, c, nx * dn - ny * dtan, nx * dtan + ny * dn)


@njit(cache=True, inline="always")
def _solve_bias(dyn: np.ndarray, a: int, b: int, con_f: np.ndarray, c: int) -> None:
    """A contact's bias impulse (clamped >= 0) on the bias velocities, as Chipmunk."""
    nx = con_f[c, _NX]
    ny = con_f[c, _NY]
    r1x = con_f[c, _R1X]
    r1y = con_f[c, _R1Y]
    r2x = con_f[c, _R2X]
    r2y = con_f[c, _R2Y]
    vb1x = dyn[_VBX, a] + -r1y * dyn[_WB, a]
    vb1y = dyn[_VBY, a] + r1x * dyn[_WB, a]
    if b >= 0:
        vb2x = dyn[_VBX, b] + -r2y * dyn[_WB, b]
        vb2y = dyn[_VBY, b] + r2x * dyn[_WB, b]
    else:
        vb2x = 0.0
        vb2y = 0.0
    vbn = (vb2x - vb1x) * nx + (vb2y - vb1y) * ny
    jb_old = con_f[c, _JBIAS]
    jb = jb_old + (con_f[c, _BIAS] - vbn) * con_f[c, _NMASS]
    jb = jb if jb > 0.0 else 0.0
    con_f[c, _JBIAS] = jb
    dbias = jb - jb_old
    if dbias != 0.0:  # apply_bias_impulses (a zero one changes nothing)
        bx = nx * dbias
        by = ny * dbias
        dyn[_VBX, a] = dyn[_VBX, a] + -bx * M_INV
        dyn[_VBY, a] = dyn[_VBY, a] + -by * M_INV
        dyn[_WB, a] += I_INV * (r1x * -by - r1y * -bx)
        if b >= 0:
            dyn[_VBX, b] = dyn[_VBX, b] + bx * M_INV
            dyn[_VBY, b] = dyn[_VBY, b] + by * M_INV
            dyn[_WB, b] += I_INV * (r2x * by - r2y * bx)


@njit(cache=True, inline="always")
def _solve_joint(dyn: np.ndarray, i: int, max_j: float, max_t: float) -> bool:
    """Robot ``i``'s pivot, then its gear; return whether either impulse changed."""
    # Pivot: drive the robot's velocity to the control body's, |impulse| <= max_j.
    jx = _PIVOT_K * (0.0 - (dyn[_VX, i] - dyn[_CVX, i]))
    jy = _PIVOT_K * (0.0 - (dyn[_VY, i] - dyn[_CVY, i]))
    ox = dyn[_PJX, i]
    oy = dyn[_PJY, i]
    ax = ox + jx
    ay = oy + jy
    sq = ax * ax + ay * ay
    if sq > max_j * max_j:  # cpvclamp: v * (1 / (|v| + DBL_MIN)) * max
        inv = 1.0 / (math.sqrt(sq) + _DBL_MIN)
        ax = ax * inv * max_j
        ay = ay * inv * max_j
    dyn[_PJX, i] = ax
    dyn[_PJY, i] = ay
    dx = ax - ox
    dy = ay - oy
    dyn[_VX, i] = dyn[_VX, i] + dx * M_INV
    dyn[_VY, i] = dyn[_VY, i] + dy * M_INV
    # Gear: drive the angular velocity to the control body's, |impulse| <= max_t.
    j = (0.0 - (dyn[_W, i] * 1.0 - dyn[_CW, i])) * _GEAR_I_SUM
    old = dyn[_GJ, i]
    acc = old + j
    acc = acc if acc > -max_t else -max_t
    acc = acc if acc < max_t else max_t
    dyn[_GJ, i] = acc
    dw = acc - old
    dyn[_W, i] += dw * I_INV
    return dx != 0.0 or dy != 0.0 or dw != 0.0
