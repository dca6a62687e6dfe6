"""Contact detection of the compiled physics backend: pair list, robot and wall contacts.

The Verlet pair list on a cell grid (rebuilt once a robot has moved half the
skin), Chipmunk's circle-circle and circle-box collision (the closest points
as its GJK interpolates them) and its arbiter cache, for
:mod:`~swarm_decision_env.world.physics.fast`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from swarm_decision_env.core.constants import ROBOT_RADIUS
from swarm_decision_env.world.physics.fast_layout import (
    _A,
    _B,
    _CACHE,
    _CELL,
    _CONTACTS_FULL,
    _DBL_MIN,
    _EMPTY_STAMP,
    _ITEM,
    _JN_,
    _JT_,
    _LX,
    _LY,
    _NEXT_JN,
    _NEXT_JT,
    _NEXT_OTHER,
    _NEXT_STAMP,
    _NX,
    _NY,
    _OTHER,
    _PAIRS_FULL,
    _R1X,
    _R1Y,
    _R2X,
    _R2Y,
    _REACH,
    _SCRATCH_FULL,
    _STAMP,
    _TOUCH,
    _U,
    COLLISION_PERSISTENCE,
    DONE,
    ROBOT_PAIR_FRICTION,
    ROBOT_WALL_FRICTION,
    SKIN,
)


@njit(cache=True)
def _list_stale(pos: np.ndarray, dyn: np.ndarray) -> bool:
    """Whether a robot moved SKIN / 2 (less a rounding margin) since the list was built."""
    limit = (0.5 * SKIN - 1e-9) ** 2
    for i in range(pos.shape[0]):
        dx = pos[i, 0] - dyn[_LX, i]
        dy = pos[i, 1] - dyn[_LY, i]
        if not dx * dx + dy * dy < limit:  # (also true for the initial inf)
            return True
    return False


@njit(cache=True)
def _build_pairs(
    pos: np.ndarray, dyn: np.ndarray, robot: np.ndarray, grid: np.ndarray,
    pair_start: np.ndarray, pair_i: np.ndarray, pair_f: np.ndarray, cand: np.ndarray,
    stamp: int, face: float, cell: float, cells_x: int,
) -> int:  # fmt: skip
    """Rebuild the pair list: pairs within the reach, plus every pair whose arbiter lives.

    Cached impulses move to the new list. It is built in the ``next`` rows and
    copied over only once complete, so a call that runs out of space leaves
    the state as it was.
    """
    n = pos.shape[0]
    cells = cells_x * cells_x
    # Counting sort of the robots into the grid (stable: ascending index per cell).
    for c in range(cells + 1):
        grid[0, c] = 0
    for i in range(n):
        cx = min(max(int(math.floor((pos[i, 0] + face) / cell)), 0), cells_x - 1)
        cy = min(max(int(math.floor((pos[i, 1] + face) / cell)), 0), cells_x - 1)
        c = cy * cells_x + cx
        robot[_CELL, i] = c
        grid[0, c + 1] += 1
    for c in range(cells):
        grid[0, c + 1] += grid[0, c]
        grid[1, c] = grid[0, c]
    for i in range(n):
        c = robot[_CELL, i]
        robot[_ITEM, grid[1, c]] = i
        grid[1, c] += 1
    reach_sq = _REACH * _REACH
    capacity = pair_i.shape[1]
    p = 0
    pair_start[1, 0] = 0
    for i in range(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        c = robot[_CELL, i]
        cx = c % cells_x
        cy = c // cells_x
        k = 0
        for gy in range(max(cy - 1, 0), min(cy + 2, cells_x)):
            for gx in range(max(cx - 1, 0), min(cx + 2, cells_x)):
                g = gy * cells_x + gx
                for s in range(grid[0, g], grid[0, g + 1]):
                    j = robot[_ITEM, s]
                    if j <= i:
                        continue
                    dx = pos[j, 0] - xi
                    dy = pos[j, 1] - yi
                    if dx * dx + dy * dy < reach_sq:
                        if k == cand.shape[0]:
                            return _SCRATCH_FULL
                        q = k  # insertion sort: partners ascending
                        while q > 0 and cand[q - 1] > j:
                            cand[q] = cand[q - 1]
                            q -= 1
                        cand[q] = j
                        k += 1
        # Merge with the old row (ascending too): keep cached impulses, and keep an
        # out-of-reach pair while its arbiter lives (it may touch again).
        a = 0
        b = pair_start[0, i]
        b_end = pair_start[0, i + 1]
        while a < k or b < b_end:
            if b < b_end and (a == k or pair_i[_OTHER, b] <= cand[a]):
                same = a < k and pair_i[_OTHER, b] == cand[a]
                if same or stamp - pair_i[_STAMP, b] <= COLLISION_PERSISTENCE:
                    if p == capacity:
                        return _PAIRS_FULL
                    pair_i[_NEXT_OTHER, p] = pair_i[_OTHER, b]
                    pair_i[_NEXT_STAMP, p] = pair_i[_STAMP, b]
                    pair_f[_NEXT_JN, p] = pair_f[_JN_, b]
                    pair_f[_NEXT_JT, p] = pair_f[_JT_, b]
                    p += 1
                if same:
                    a += 1
                b += 1
            else:
                if p == capacity:
                    return _PAIRS_FULL
                pair_i[_NEXT_OTHER, p] = cand[a]
                pair_i[_NEXT_STAMP, p] = _EMPTY_STAMP
                pair_f[_NEXT_JN, p] = 0.0
                pair_f[_NEXT_JT, p] = 0.0
                p += 1
                a += 1
        pair_start[1, i + 1] = p
    for i in range(n + 1):
        pair_start[0, i] = pair_start[1, i]
    for q in range(p):
        pair_i[_OTHER, q] = pair_i[_NEXT_OTHER, q]
        pair_i[_STAMP, q] = pair_i[_NEXT_STAMP, q]
        pair_f[_JN_, q] = pair_f[_NEXT_JN, q]
        pair_f[_JT_, q] = pair_f[_NEXT_JT, q]
    for i in range(n):
        dyn[_LX, i] = pos[i, 0]
        dyn[_LY, i] = pos[i, 1]
    return DONE


@njit(cache=True)
def _collide(
    pos: np.ndarray, face: float, length: float, pair_start: np.ndarray, pair_i: np.ndarray,
    robot: np.ndarray, con_i: np.ndarray, con_f: np.ndarray,
) -> tuple[int, int]:  # fmt: skip
    """Find every contact at the current positions; return (status, count).

    Contacts come by robot (ascending): each robot's walls (north, south, east,
    west), then its partners of higher index (ascending). Writes only this
    step's contact buffers and flags.
    """
    n = pos.shape[0]
    r = ROBOT_RADIUS
    mindist = r + r
    mindist_sq = mindist * mindist
    capacity = con_i.shape[1]
    for i in range(n):
        robot[_TOUCH, i] = 0
    m = 0
    for i in range(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        for wall in range(4):
            # Broad phase as cpBBIntersects of the circle's and the box's boxes.
            if wall == 0:
                near = face <= yi + r
            elif wall == 1:
                near = yi - r <= -face
            elif wall == 2:
                near = face <= xi + r
            else:
                near = xi - r <= -face
            if not near:
                continue
            gap, nx, ny, p2x, p2y, h0, h1 = _wall_closest(xi, yi, wall, face, length)
            if gap > r:  # CircleToPoly: a contact at a distance <= r (+ the box's 0)
                continue
            if m == capacity:
                return _CONTACTS_FULL, 0
            con_f[m, _NX] = nx
            con_f[m, _NY] = ny
            # The circle's point: GJK's interpolation of its centre, plus n r.
            con_f[m, _R1X] = (xi * h0 + xi * h1 + nx * r) - xi
            con_f[m, _R1Y] = (yi * h0 + yi * h1 + ny * r) - yi
            con_f[m, _R2X] = p2x + nx * -0.0  # the static body sits at the origin
            con_f[m, _R2Y] = p2y + ny * -0.0
            con_f[m, _U] = ROBOT_WALL_FRICTION
            con_i[_A, m] = i
            con_i[_B, m] = -1 - wall
            con_i[_CACHE, m] = wall
            robot[_TOUCH, i] = 1
            m += 1
        for q in range(pair_start[0, i], pair_start[0, i + 1]):
            j = pair_i[_OTHER, q]
            xj = pos[j, 0]
            yj = pos[j, 1]
            dx = xj - xi
            dy = yj - yi
            distsq = dx * dx + dy * dy
            if not distsq < mindist_sq:
                continue
            # cpBBIntersects of the two circles' boxes (differs from the distance
            # test only by rounding)
            if not (xi - r <= xj + r and xj - r <= xi + r):
                continue
            if not (yi - r <= yj + r and yj - r <= yi + r):
                continue
            if m == capacity:
                return _CONTACTS_FULL, 0
            # CircleToCircle: the normal from a to b, a point on each surface.
            dist = math.sqrt(distsq)
            if dist != 0.0:
                inv = 1.0 / dist
                nx = dx * inv
                ny = dy * inv
            else:
                nx = 1.0
                ny = 0.0
            con_f[m, _NX] = nx
            con_f[m, _NY] = ny
            con_f[m, _R1X] = (xi + nx * r) - xi
            con_f[m, _R1Y] = (yi + ny * r) - yi
            con_f[m, _R2X] = (xj + nx * -r) - xj
            con_f[m, _R2Y] = (yj + ny * -r) - yj
            con_f[m, _U] = ROBOT_PAIR_FRICTION
            con_i[_A, m] = i
            con_i[_B, m] = j
            con_i[_CACHE, m] = q
            robot[_TOUCH, i] = 1
            robot[_TOUCH, j] = 1
            m += 1
    return DONE, m


@njit(cache=True, inline="always")
def _wall_closest(
    x: float, y: float, wall: int, face: float, length: float
) -> tuple[float, float, float, float, float, float, float]:  # fmt: skip
    """Chipmunk's closest points of a circle's centre and a wall box, as its GJK finds them.

    The Minkowski difference of a point and the box is the box moved by -c;
    GJK (EPA if the centre is inside the box) ends on the inner face's edge
    (v0, v1), oriented so that n = normalize(rperp(v1 - v0)) points into the
    wall, and interpolates the support points with ClosestT / LerpT. The same
    arithmetic gives pymunk's contact to the last bit while the inner face is
    the box's nearest face.

    Returns:
        Signed distance d, normal (nx, ny), the wall's point (x, y), and the
        two LerpT weights (0.5 - t / 2, 0.5 + t / 2) of the circle's point.
    """
    if wall == 0:
        ax, ay, bx, by = length, face, -length, face
    elif wall == 1:
        ax, ay, bx, by = -length, -face, length, -face
    elif wall == 2:
        ax, ay, bx, by = face, -length, face, length
    else:
        ax, ay, bx, by = -face, length, -face, -length
    v0x = ax - x
    v0y = ay - y
    v1x = bx - x
    v1y = by - y
    dx = v1x - v0x  # ClosestT(v0, v1)
    dy = v1y - v0y
    d2 = dx * dx + dy * dy
    t = 0.0
    if d2 != 0.0:
        u = (dx * (v0x + v1x) + dy * (v0y + v1y)) / d2
        u = u if u > -1.0 else -1.0
        u = u if u < 1.0 else 1.0
        t = -u
    ht = 0.5 * t
    h0 = 0.5 - ht
    h1 = 0.5 + ht
    px = v0x * h0 + v1x * h1
    py = v0y * h0 + v1y * h1
    inv = 1.0 / (math.sqrt(dy * dy + -dx * -dx) + _DBL_MIN)  # cpvnormalize(cpvrperp(delta))
    nx = dy * inv
    ny = -dx * inv
    return nx * px + ny * py, nx, ny, ax * h0 + bx * h1, ay * h0 + by * h1, h0, h1
