"""Neighbour queries on a uniform cell grid (numba), so cost grows with N.

A query bins the points into square cells at least as wide as the radius and
compares each point only with the points of its own and the 8 adjacent cells.
The result is a CSR adjacency: the neighbours of point ``i`` are
``indices[indptr[i]:indptr[i + 1]]``, in increasing order, never ``i`` itself.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _bin(
    pos: np.ndarray, half: float, cell: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
    n = pos.shape[0]
    ncell = max(1, int(2.0 * half / cell))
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
    cell = max(radius, 1e-3)
    cx, cy, starts, order, ncell = _bin(pos, half, cell)
    r2 = radius * radius
    counts = np.zeros(n + 1, np.int64)
    for i in range(n):
        k = 0
        for dy in range(-1, 2):
            y = cy[i] + dy
            if y < 0 or y >= ncell:
                continue
            for dx in range(-1, 2):
                x = cx[i] + dx
                if x < 0 or x >= ncell:
                    continue
                c = y * ncell + x
                for s in range(starts[c], starts[c + 1]):
                    j = order[s]
                    if j == i:
                        continue
                    ddx = pos[j, 0] - pos[i, 0]
                    ddy = pos[j, 1] - pos[i, 1]
                    if ddx * ddx + ddy * ddy <= r2:
                        k += 1
        counts[i + 1] = k
    indptr = np.cumsum(counts)
    indices = np.empty(indptr[n], np.int64)
    for i in range(n):
        k = indptr[i]
        for dy in range(-1, 2):
            y = cy[i] + dy
            if y < 0 or y >= ncell:
                continue
            for dx in range(-1, 2):
                x = cx[i] + dx
                if x < 0 or x >= ncell:
                    continue
                c = y * ncell + x
                for s in range(starts[c], starts[c + 1]):
                    j = order[s]
                    if j == i:
                        continue
                    ddx = pos[j, 0] - pos[i, 0]
                    ddy = pos[j, 1] - pos[i, 1]
                    if ddx * ddx + ddy * ddy <= r2:
                        indices[k] = j
                        k += 1
        indices[indptr[i] : indptr[i + 1]].sort()
    return indptr, indices
