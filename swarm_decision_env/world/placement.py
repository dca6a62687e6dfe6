"""Initial placement of the robots in the nest, without overlap.

Robot centres are drawn in the nest box x in [-half + 0.1, half - 0.1],
y in [-edge + 0.1, edge - 0.1] (the study: x in [-1.9, 1.9], y in [-0.9, 0.9]),
uniformly or from a normal distribution around the nest centre truncated to
that box, each heading uniform. Overlapping draws are rejected; when random
sequential rejection stalls near the jamming density the remaining robots
take random free sites of a hexagonal lattice, so every N up to
:func:`nest_capacity` can be placed. :func:`start_poses` reads given start
poses from ``reset(options=...)`` instead.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from swarm_decision_env.core.constants import ROBOT_RADIUS
from swarm_decision_env.core.nest import GAP, lattice_sites, nest_capacity, placement_box

_MAX_TRIES = 200


def place_robots(
    n: int, arena_size: float, mode: str, std: float, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Draw non-overlapping start positions and headings.

    Args:
        n: Number of robots.
        arena_size: Side of the arena in metres.
        mode: ``"uniform"`` or ``"normal"``.
        std: Standard deviation of the normal placement.
        rng: The env's generator; the only source of randomness.

    Returns:
        Positions of shape (n, 2) and headings of shape (n,), in radians.
    """
    hx, hy = placement_box(arena_size)
    min_d2 = (2.0 * ROBOT_RADIUS + GAP) ** 2
    placed = np.empty((n, 2))
    count = 0
    for _ in range(_MAX_TRIES):
        if count == n:
            break
        batch = 4 * (n - count) + 16
        if mode == "uniform":
            cand = rng.uniform((-hx, -hy), (hx, hy), size=(batch, 2))
        else:
            cand = rng.normal(0.0, std, size=(batch, 2))
            cand = cand[(np.abs(cand[:, 0]) <= hx) & (np.abs(cand[:, 1]) <= hy)]
        for p in cand:
            if count == n:
                break
            if count and np.min(np.sum((placed[:count] - p) ** 2, axis=1)) < min_d2:
                continue
            placed[count] = p
            count += 1
    if count < n:
        sites = lattice_sites(arena_size)
        rng.shuffle(sites)
        for p in sites:
            if count == n:
                break
            if count and np.min(np.sum((placed[:count] - p) ** 2, axis=1)) < min_d2:
                continue
            placed[count] = p
            count += 1
    if count < n:  # only reachable if the lattice is blocked by earlier draws
        placed = lattice_sites(arena_size)[rng.permutation(nest_capacity(arena_size))[:n]]
    headings = rng.uniform(-math.pi, math.pi, size=n)
    return placed, headings


START_OPTIONS = ("positions", "headings")
"""The keys of ``reset(options=...)`` that :func:`start_poses` reads."""


def start_poses(
    n: int, arena_size: float, options: Mapping[str, Any] | None
) -> tuple[np.ndarray, np.ndarray] | None:
    """Read given start poses from the options of ``reset()``.

    Args:
        n: Number of robots.
        arena_size: Side of the arena in metres.
        options: None, or a mapping with ``"positions"`` (N, 2) in metres,
            every centre strictly inside the walls, and optionally
            ``"headings"`` (N,) in radians (default 0: facing +x; zone A
            lies towards +y). Other keys are left to wrappers and ignored here, as
            Gymnasium's ``options`` are free-form.

    Returns:
        ``(positions, headings)`` as float64 copies, or None when no positions
        are given (the world then draws a random placement).

    Raises:
        ValueError: A wrong shape, a value that is not finite
            or a centre outside the walls, naming the option and the range.
    """
    if options is None:
        return None
    if not isinstance(options, Mapping):
        raise ValueError(f"options must be a dict, got {type(options).__name__}")
    if options.get("positions") is None:
        if options.get("headings") is not None:
            raise ValueError("options['headings'] needs options['positions'] as well")
        return None
    half = arena_size / 2.0
    positions = _float_array(options["positions"], "positions", (n, 2))
    outside = np.flatnonzero(np.any(np.abs(positions) >= half, axis=1))
    if outside.size:
        i = int(outside[0])
        raise ValueError(
            f"options['positions'][{i}] = {positions[i].tolist()} is outside the arena: "
            f"each coordinate must lie in (-{half:g}, {half:g}) m"
        )
    raw_headings = options.get("headings")
    headings = np.zeros(n) if raw_headings is None else _float_array(raw_headings, "headings", (n,))
    return positions, headings


def _float_array(value: Any, name: str, shape: tuple[int, ...]) -> np.ndarray:
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"options[{name!r}] must be numbers of shape {shape}: {err}") from None
    if array.shape != shape:
        raise ValueError(f"options[{name!r}] has shape {array.shape}: it must be {shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"options[{name!r}] must be finite numbers")
    return array
