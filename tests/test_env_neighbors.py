"""The cell-grid neighbour query agrees with brute force for every radius, including 0.

It serves the radio (radius R) and the proximity sensors (radius 2 r + 0.12):
row i lists the points within the radius (inclusive) of point i, sorted,
never i itself.
"""

from __future__ import annotations

import numpy as np
import pytest

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.world.comms.radio import TAG_A
from swarm_decision_env.world.neighbors import neighbour_lists

HALF = 2.0


def brute_force(pos: np.ndarray, radius: float) -> list[list[int]]:
    d2 = np.sum((pos[:, None, :] - pos[None, :, :]) ** 2, axis=-1)
    within = d2 <= radius * radius
    np.fill_diagonal(within, False)
    return [np.flatnonzero(row).tolist() for row in within]


def rows(indptr: np.ndarray, indices: np.ndarray) -> list[list[int]]:
    return [indices[indptr[i] : indptr[i + 1]].tolist() for i in range(len(indptr) - 1)]


@pytest.mark.parametrize(
    "radius", [pytest.param(r, id=f"r{r}") for r in (0.0, 0.001, 0.05, 0.26, 0.4, 1.2, 3.0, 10.0)]
)
@pytest.mark.parametrize("n", [pytest.param(n, id=f"N{n}") for n in (1, 2, 150)])
def test_matches_brute_force(n: int, radius: float) -> None:
    rng = np.random.default_rng(n)
    pos = rng.uniform(-HALF, HALF, (n, 2))
    pos[: n // 10] = np.round(pos[: n // 10], 1)  # some points on cell boundaries
    indptr, indices = neighbour_lists(pos, radius, HALF)
    assert rows(indptr, indices) == brute_force(pos, radius)


def test_distance_equal_to_the_radius_counts() -> None:
    pos = np.array([[0.0, 0.0], [0.5, 0.0], [0.0, -0.5], [1.5, 1.5]])
    indptr, indices = neighbour_lists(pos, 0.5, HALF)
    assert rows(indptr, indices) == [[1, 2], [0], [0], []]


def test_points_on_the_walls_and_corners() -> None:
    pos = np.array([[-HALF, -HALF], [HALF, HALF], [HALF, -HALF], [-HALF, HALF], [0.0, 0.0]])
    assert rows(*neighbour_lists(pos, 4.0, HALF)) == brute_force(pos, 4.0)
    assert rows(*neighbour_lists(pos, 2.9, HALF)) == brute_force(pos, 2.9)


def test_zero_comm_range_isolates_every_robot() -> None:
    """comm_range=0 is a valid "no radio" setting: nobody hears anybody."""
    env = swarm_decision_v0.parallel_env(n_robots=150, comm_range=0.0)
    env.reset_batch(seed=0)
    action = SwarmAction.idle(150, 2)
    action.broadcast[:] = TAG_A
    action.put[:, 0] = True
    for _ in range(3):
        obs = env.step_batch(action).observations
        assert not env.layout.field(obs, "radio_count").any()
    assert (env.world.replicas.writer[:, 0] == np.arange(150)).all()  # only its own puts
