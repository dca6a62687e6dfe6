"""Initial placement: in the nest box, without overlap, seeded, for both placement modes."""

from __future__ import annotations

import numpy as np
import pytest

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.config.env_config import ROBOT_RADIUS
from swarm_decision_env.world.arena import ZONE_NEST

BOX = (1.9, 0.9)  # the study: x in [-1.9, 1.9], y in [-0.9, 0.9]


def _start(n: int, placement: str, seed: int):
    env = swarm_decision_v0.parallel_env(n_robots=n, placement=placement)
    batch = env.reset_batch(seed=seed)
    return env, batch


@pytest.mark.parametrize("placement", ["uniform", "normal"])
@pytest.mark.parametrize("n", [pytest.param(n, id=f"N{n}") for n in (2, 20, 150)])
def test_start_in_the_nest_without_overlap(placement: str, n: int) -> None:
    env, batch = _start(n, placement, seed=n)
    pos = batch.position
    assert np.all(np.abs(pos[:, 0]) <= BOX[0] + 1e-9)
    assert np.all(np.abs(pos[:, 1]) <= BOX[1] + 1e-9)
    assert np.all(batch.zone == ZONE_NEST)
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    assert d.min() >= 2 * ROBOT_RADIUS
    assert not batch.contact.any()  # nobody touches anybody at the start
    assert np.all((batch.heading >= -np.pi) & (batch.heading <= np.pi))
    assert np.all(batch.opinion == 0)


@pytest.mark.parametrize("placement", ["uniform", "normal"])
def test_placement_is_seeded(placement: str) -> None:
    _, one = _start(40, placement, seed=3)
    _, two = _start(40, placement, seed=3)
    _, other = _start(40, placement, seed=4)
    np.testing.assert_array_equal(one.position, two.position)
    np.testing.assert_array_equal(one.heading, two.heading)
    assert not np.array_equal(one.position, other.position)


def test_normal_placement_gathers_around_the_nest_centre() -> None:
    spread = {}
    for placement in ("uniform", "normal"):
        radii = [np.hypot(*_start(40, placement, seed=s)[1].position.T) for s in range(3)]
        spread[placement] = float(np.mean(radii))
    assert spread["normal"] < 0.8 * spread["uniform"]


def test_uniform_placement_covers_the_nest() -> None:
    pos = np.concatenate([_start(40, "uniform", seed=s)[1].position for s in range(5)])
    # every quarter of the nest gets its share (200 robots: 50 expected each)
    quarters = np.histogram2d(pos[:, 0], pos[:, 1], bins=2, range=[[-1.9, 1.9], [-0.9, 0.9]])[0]
    assert quarters.min() > 25
