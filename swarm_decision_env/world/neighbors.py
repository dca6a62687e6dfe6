"""Neighbour queries on a uniform cell grid (numba), so cost grows with N.

A query bins the points into square cells at least as wide as the radius (at
most about 2 sqrt(N) + 2 of them per side) and
compares each point only with the points of its own and the 8 adjacent cells.
The result is a CSR adjacency: the neighbours of point ``i`` are
``indices[indptr[i]:indptr[i + 1]]``, in increasing order, never ``i`` itself.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

CELL_MARGIN = 1.0 + 1e-9
"""Cells are at least this factor wider than the query radius."""


@njit(cache=True)
def _bin(
    pos: np.ndarray, half: float, cell: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
    n = pos.shape[0]
    # Cells may be wider than the radius, never narrower; cap their number near
    # 4 N so that a tiny radius (comm_range=0) does not allocate and scan
    # millions of empty cells (4,000 x 4,000 at a 1 mm floor on the cell width).
    # The cells are kept a hair wider than the radius: at exactly the radius
    # (2 half / cell a whole number, R = 0.4 m in the 4 m arena) rounding could
    # put two points exactly R apart two cells apart, and the pair was missed.
    ncell = max(1, min(int(2.0 * half / (cell * CELL_MARGIN)), 2 * int(math.sqrt(n)) + 2))
    size = 2.0 * half / ncell
    cx = np.empty(n, np.int64)
    cy = np.empty(n, np.int64)
    counts = np.zeros(ncell * ncell + 1, np.int64)
    for i in range(n):
        x = int((pos[i, 0] + half) / size)
        y = int((pos[i, 1] + half) / size)
        x = min(max(x, 0), ncell - 1)
        y = min(max(y, 0), ncell - 1)
        cx[i] = x
        cy[i] = y
        counts[y * ncell + x + 1] += 1
    starts = np.cumsum(counts)
    fill = starts[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        c = cy[i] * ncell + cx[i]
        order[fill[c]] = i
        fill[c] += 1
    return cx, cy, starts, order, ncell


@njit(cache=True)
def _candidates(starts: np.ndarray, ncell: int) -> int:
    # How many pairs _scan compares: an upper bound on the pairs it keeps.
    u = 0
    for c in range(ncell * ncell):
        x0 = c % ncell
        y0 = c // ncell
        nc = starts[c + 1] - starts[c]
        u += nc * (nc - 1) // 2
        for dy in range(2):
            y = y0 + dy
            if y >= ncell:
                continue
            for dx in range(-1, 2):
                if dy == 0 and dx <= 0:
                    continue
                x = x0 + dx
                if 0 <= x < ncell:
                    cc = y * ncell + x
                    u += nc * (starts[cc + 1] - starts[cc])
    return u


@njit(cache=True)
def _scan(
    pos: np.ndarray, r2: float, starts: np.ndarray, order: np.ndarray, ncell: int,
    pa: np.ndarray, pb: np.ndarray,
) -> int:  # fmt: skip
    # Each unordered pair once: own cell (j after i) and 4 of the 8 adjacent cells.
    # pa and pb have room for every candidate (_candidates: a few times the
    # pairs kept), so one pass fills them; a separate counting pass was about a
    # fifth of neighbour_lists' time on recorded swarms.
    m = 0
    for c in range(ncell * ncell):
        x0 = c % ncell
        y0 = c // ncell
        for s in range(starts[c], starts[c + 1]):
            i = order[s]
            xi = pos[i, 0]
            yi = pos[i, 1]
            for dy in range(2):
                y = y0 + dy
                if y >= ncell:
                    continue
                for dx in range(-1, 2):
                    if dy == 0 and dx < 0:
                        continue
                    x = x0 + dx
                    if x < 0 or x >= ncell:
                        continue
                    cc = y * ncell + x
                    first = s + 1 if cc == c else starts[cc]
                    for t in range(first, starts[cc + 1]):
                        j = order[t]
                        ex = pos[j, 0] - xi
                        ey = pos[j, 1] - yi
                        if ex * ex + ey * ey <= r2:
                            pa[m] = i
                            pb[m] = j
                            m += 1
    return m


@njit(cache=True)
def _pairs(pos: np.ndarray, radius: float, half: float) -> tuple[np.ndarray, np.ndarray]:
    _, _, starts, order, ncell = _bin(pos, half, max(radius, 1e-3))
    u = _candidates(starts, ncell)
    pa = np.empty(u, np.int64)
    pb = np.empty(u, np.int64)
    m = _scan(pos, radius * radius, starts, order, ncell, pa, pb)
    return pa[:m], pb[:m]


@njit(cache=True)
def neighbour_lists(
    pos: np.ndarray, radius: float, half: float
) -> tuple[np.ndarray, np.ndarray]:
    """Return the CSR lists of the points within ``radius`` of each point.

    Args:
        pos: Points, shape (N, 2), inside [-half, half]^2 (clipped otherwise).
        radius: Inclusive distance limit (>= 0).
        half: Half side of the square that holds the points.

    Returns:
        ``indptr`` of shape (N + 1,) and ``indices`` (int64).
    """
    n = pos.shape[0]
    pa, pb = _pairs(pos, radius, half)
    m = pa.shape[0]
    # Two stable counting sorts (by neighbour id, then by row) give sorted rows.
    counts = np.zeros(n + 1, np.int64)
    for p in range(m):
        counts[pa[p] + 1] += 1
        counts[pb[p] + 1] += 1
    indptr = np.cumsum(counts)
    by_col = indptr[:-1].copy()  # a point's neighbour count equals its column count
    rows = np.empty(2 * m, np.int64)
    for p in range(m):
        rows[by_col[pb[p]]] = pa[p]
        by_col[pb[p]] += 1
        rows[by_col[pa[p]]] = pb[p]
        by_col[pa[p]] += 1
    fill = indptr[:-1].copy()
    indices = np.empty(2 * m, np.int64)
    for col in range(n):
        for q in range(indptr[col], indptr[col + 1]):
            row = rows[q]
            indices[fill[row]] = col
            fill[row] += 1
    return indptr, indices
