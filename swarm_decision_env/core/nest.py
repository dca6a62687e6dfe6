"""The nest's placement box and how many robots it holds: geometry the config checks.

The box is x in [-half + 0.1, half - 0.1], y in [-edge + 0.1, edge - 0.1]
(the study: x in [-1.9, 1.9], y in [-0.9, 0.9]); its capacity is the number of
sites of a hexagonal packing with a 2 mm gap between robots.
"""

from __future__ import annotations

import math

import numpy as np

from swarm_decision_env.core.constants import ROBOT_RADIUS

MARGIN = 0.1  # distance between the placement box and the zone edges / walls
GAP = 0.002  # minimum free distance between two robots at placement


def placement_box(arena_size: float) -> tuple[float, float]:
    """Return the half-widths (x, y) of the box robot centres are placed in."""
    half = arena_size / 2.0
    return half - MARGIN, half / 2.0 - MARGIN


def lattice_sites(arena_size: float) -> np.ndarray:
    """Return the sites of a hexagonal packing of the placement box, shape (M, 2)."""
    hx, hy = placement_box(arena_size)
    d = 2.0 * ROBOT_RADIUS + GAP
    dy = d * math.sqrt(3.0) / 2.0
    rows = int(math.floor(2.0 * hy / dy)) + 1
    sites = []
    for r in range(rows):
        offset = 0.0 if r % 2 == 0 else d / 2.0
        xs = np.arange(-hx + offset, hx + 1e-9, d)
        sites.append(np.stack([xs, np.full_like(xs, -hy + r * dy)], axis=1))
    return np.concatenate(sites)


def nest_capacity(arena_size: float) -> int:
    """Return the most robots the nest of an arena holds without overlap.

    Args:
        arena_size: Side of the square arena in metres.

    Returns:
        The number of sites of a hexagonal packing of the placement box.
    """
    return int(lattice_sites(arena_size).shape[0])
