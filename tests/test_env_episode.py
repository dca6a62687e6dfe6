"""Episode end, rewards and infos, through the PettingZoo dict API.

Termination: every robot declares the same zone. Truncation: ``max_cycles``
ticks pass first. Either way every robot's last info holds ``episode`` with
the study's metrics, and ``agents`` is emptied.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.world.arena import ZONE_NAMES

EPISODE_KEYS = {
    "converged",
    "consensus",
    "correct",
    "convergence_time_s",
    "collision_time_per_robot_s",
    "conflicts_per_robot",
}
INFO_KEYS = {"avoiding", "contact", "conflicts", "opinion", "zone", "position", "heading"}


def _idle(agents, opinion: int | dict[str, int] = 0, keys: int = 2) -> dict[str, dict]:
    return {
        agent: {
            "move": np.zeros(2, np.float32),
            "broadcast": 0,
            "belief": np.zeros(1, np.float32),
            "put": np.zeros(keys, np.int8),
            "put_value": np.zeros(keys, np.float32),
            "get": np.zeros(keys, np.int8),
            "opinion": opinion if isinstance(opinion, int) else opinion[agent],
        }
        for agent in agents
    }


def _env(n: int = 5, **kwargs):
    env = swarm_decision_v0.parallel_env(n_robots=n, **kwargs)
    env.reset(seed=0)
    return env


@pytest.mark.parametrize(
    ("opinion", "name", "correct", "bonus"),
    [
        pytest.param(1, "A", True, 10.0, id="all-A-correct"),
        pytest.param(2, "B", False, -10.0, id="all-B-wrong"),
    ],
)
@pytest.mark.parametrize("undecided_ticks", [0, 7])
def test_consensus_terminates_every_robot(
    opinion: int, name: str, correct: bool, bonus: float, undecided_ticks: int
) -> None:
    env = _env()
    agents = list(env.agents)
    for _ in range(undecided_ticks):
        _, rewards, terms, truncs, _ = env.step(_idle(env.agents))
        assert not any(terms.values()) and not any(truncs.values())
        assert all(r == pytest.approx(-0.01) for r in rewards.values())
    obs, rewards, terms, truncs, infos = env.step(_idle(env.agents, opinion))
    assert set(obs) == set(terms) == set(truncs) == set(infos) == set(rewards) == set(agents)
    assert all(terms.values()) and not any(truncs.values())
    assert env.agents == []
    assert all(r == pytest.approx(-0.01 + bonus) for r in rewards.values())
    for info in infos.values():
        episode = info["episode"]
        assert EPISODE_KEYS <= set(episode)
        assert episode["converged"] is True
        assert episode["consensus"] == name
        assert episode["correct"] is correct
        assert episode["convergence_time_s"] == pytest.approx((undecided_ticks + 1) / 10)
        assert info["opinion"] == name


@pytest.mark.parametrize(
    "opinions",
    [
        pytest.param({"robot_4": 2}, id="one-dissenter"),
        pytest.param({"robot_0": 0}, id="one-undecided"),
    ],
)
def test_no_termination_without_unanimity(opinions: dict[str, int]) -> None:
    env = _env()
    choice = {a: opinions.get(a, 1) for a in env.agents}
    _, _, terms, truncs, infos = env.step(_idle(env.agents, choice))
    assert not any(terms.values()) and not any(truncs.values())
    assert len(env.agents) == 5
    assert all("episode" not in info for info in infos.values())


def test_truncation_at_max_cycles() -> None:
    env = _env(max_cycles=5)
    for tick in range(1, 6):
        _, _, terms, truncs, infos = env.step(_idle(env.agents))
        assert not any(terms.values())
        assert all(truncs.values()) == (tick == 5)
        assert any(truncs.values()) == (tick == 5)
    assert env.agents == []
    for info in infos.values():
        episode = info["episode"]
        assert EPISODE_KEYS <= set(episode)
        assert episode["converged"] is False
        assert episode["consensus"] is None
        assert episode["correct"] is False
        assert episode["convergence_time_s"] is None


def test_consensus_on_the_last_tick_is_a_termination() -> None:
    env = _env(max_cycles=3)
    env.step(_idle(env.agents))
    env.step(_idle(env.agents))
    _, _, terms, _, infos = env.step(_idle(env.agents, 1))
    assert all(terms.values())
    assert infos["robot_0"]["episode"]["converged"] is True


def test_after_the_end_step_raises_and_reset_restarts() -> None:
    env = _env(max_cycles=2)
    env.step(_idle(env.agents))
    env.step(_idle(env.agents))
    with pytest.raises(RuntimeError, match="episode has ended.*reset"):
        env.step({})
    with pytest.raises(RuntimeError, match="reset"):
        env.step_batch(None)
    observations, infos = env.reset(seed=1)
    assert env.agents == env.possible_agents == list(observations) == list(infos)


def test_infos_every_tick_and_episode_metrics_add_up() -> None:
    """The ``episode`` metrics agree with the per-tick infos they summarise."""
    n, ticks = 20, 150
    env = swarm_decision_v0.parallel_env(n_robots=n, max_cycles=ticks)
    _, infos = env.reset(seed=2)
    rng = np.random.default_rng(2)
    avoiding_ticks = 0
    for _ in range(ticks):
        actions = _idle(env.agents)
        for i, agent in enumerate(env.agents):
            actions[agent]["move"] = rng.uniform(-1, 1, 2).astype(np.float32)
            actions[agent]["put"] = np.array([1, 0], np.int8)  # everyone puts key 0 at once
            actions[agent]["put_value"] = np.array([rng.random(), 0.0], np.float32)
            actions[agent]["opinion"] = i % 3
        _, _, _, _, infos = env.step(actions)
        for agent, info in infos.items():
            assert INFO_KEYS <= set(info)
            assert isinstance(info["avoiding"], bool) and isinstance(info["contact"], bool)
            assert info["zone"] in ZONE_NAMES and info["opinion"] in (None, "A", "B")
            assert np.shape(info["position"]) == (2,) and math.isfinite(info["heading"])
            assert info["opinion"] == (None, "A", "B")[int(agent.split("_")[1]) % 3]
        avoiding_ticks += sum(info["avoiding"] for info in infos.values())
    world = env.world
    zones = world.arena.zone_of(world.positions)
    assert [infos[a]["zone"] for a in env.possible_agents] == [ZONE_NAMES[z] for z in zones]
    np.testing.assert_array_equal(
        np.array([infos[a]["position"] for a in env.possible_agents]), world.positions
    )
    episode = infos["robot_0"]["episode"]
    assert episode["collision_time_per_robot_s"] == pytest.approx(avoiding_ticks / (n * 10))
    conflicts = sum(info["conflicts"] for info in infos.values())
    assert conflicts > 0  # simultaneous puts of one key do conflict
    assert episode["conflicts_per_robot"] == pytest.approx(conflicts / n)
    assert all(info["episode"] == episode for info in infos.values())
