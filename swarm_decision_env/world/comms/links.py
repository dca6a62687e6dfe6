"""Who hears whom on the radio: a receiver hears a sender within the sender's range.

No occlusion (the study's radio): the links depend on the nodes' positions
and ranges only. The robots share one range; relaying beacons have their own.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from swarm_decision_env.world.neighbors import neighbour_lists


@njit(cache=True)
def radio_links(
    pos: np.ndarray, ranges: np.ndarray, robots: int, half: float
) -> tuple[np.ndarray, np.ndarray]:
    """Who hears whom: receiver r keeps sender s when |r - s| <= ``ranges[s]``.

    The first ``robots`` nodes share one range, ``ranges[0]``: their links to
    each other come from the cell grid at that radius
    (:func:`~swarm_decision_env.world.neighbors.neighbour_lists`), so the grid's
    cost follows the robots' range. The nodes after them (the few relaying
    beacons, with a range of their own) are compared with every node. The
    links are those of the neighbour lists at the largest range filtered by
    the sender's range, rows sorted the same way, bit for bit (a test holds
    them equal).

    Args:
        pos: Node positions, shape (nodes, 2): the robots, then the relays.
        ranges: Each node's radio range.
        robots: How many nodes are robots.
        half: Half side of the arena.

    Returns:
        CSR ``indptr`` (nodes + 1,) and ``indices`` (row: receiver).
    """
    nodes = pos.shape[0]
    rp, ri = neighbour_lists(pos[:robots], ranges[0], half)
    if nodes == robots:
        return rp, ri
    relays = nodes - robots
    # hears[r, k]: robot r hears relay k; relay_hears[k, s]: relay k hears node s.
    hears = np.zeros((robots, relays), np.bool_)
    relay_hears = np.zeros((relays, nodes), np.bool_)
    counts = np.zeros(nodes + 1, np.int64)
    for r in range(nodes):
        if r < robots:
            c = rp[r + 1] - rp[r]
            for k in range(relays):
                s = robots + k
                dx = pos[s, 0] - pos[r, 0]
                dy = pos[s, 1] - pos[r, 1]
                if dx * dx + dy * dy <= ranges[s] * ranges[s]:
                    hears[r, k] = True
                    c += 1
        else:
            c = 0
            for s in range(nodes):
                if s == r:
                    continue
                dx = pos[s, 0] - pos[r, 0]
                dy = pos[s, 1] - pos[r, 1]
                if dx * dx + dy * dy <= ranges[s] * ranges[s]:
                    relay_hears[r - robots, s] = True
                    c += 1
        counts[r + 1] = c
    indptr = np.cumsum(counts)
    indices = np.empty(indptr[-1], np.int64)
    for r in range(nodes):
        m = indptr[r]
        if r < robots:
            for q in range(rp[r], rp[r + 1]):  # robot senders first: they have the lower ids
                indices[m] = ri[q]
                m += 1
            for k in range(relays):
                if hears[r, k]:
                    indices[m] = robots + k
                    m += 1
        else:
            for s in range(nodes):
                if relay_hears[r - robots, s]:
                    indices[m] = s
                    m += 1
    return indptr, indices
