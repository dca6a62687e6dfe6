"""The one interface both physics backends meet, and the factory that picks one by name.

The ``pymunk`` backend (:class:`~swarm_decision_env.world.physics.pymunk_backend.SwarmPhysics`)
is the reference model; the ``fast`` backend
(:class:`~swarm_decision_env.world.physics.fast.FastSwarmPhysics`) is its
compiled twin, validated against it. The world talks to either through
:class:`Physics` only.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from swarm_decision_env.world.physics.fast import FastSwarmPhysics
from swarm_decision_env.world.physics.pymunk_backend import SwarmPhysics

BACKENDS = ("pymunk", "fast")


class Physics(Protocol):
    """A rigid-body world of ``n`` robots stepped one 0.1 s tick at a time.

    Attributes:
        n: Number of robots.
        substeps: Physics substeps per tick.
        dt: Length of one substep in seconds.
        positions: Robot centres after the last step, shape (n, 2).
        headings: Robot headings in radians after the last step, shape (n,).
    """

    n: int
    substeps: int
    dt: float
    positions: np.ndarray
    headings: np.ndarray

    def step(self, forward: np.ndarray, turn: np.ndarray) -> None:
        """Advance one tick with each robot's forward speed (m/s) and turn rate (rad/s)."""
        ...


def make_physics(
    backend: str, positions: np.ndarray, headings: np.ndarray, half: float, substeps: int
) -> Physics:
    """Build the rigid-body world of the ``physics`` backend ("pymunk" or "fast").

    Args:
        backend: "pymunk" (the reference) or "fast" (compiled, same model).
        positions: Start centres, shape (N, 2).
        headings: Start headings in radians, shape (N,).
        half: Half the arena side in metres (the walls).
        substeps: Physics substeps per 0.1 s tick.

    Raises:
        ValueError: For a backend name not in :data:`BACKENDS`.
    """
    if backend == "fast":
        return FastSwarmPhysics(positions, headings, half, substeps)
    if backend == "pymunk":
        return SwarmPhysics(positions, headings, half, substeps)
    raise ValueError(f"physics={backend!r} is not allowed: choose one of {list(BACKENDS)}")
