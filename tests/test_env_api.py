"""PettingZoo's own API checks on swarm_decision_v0 (issue 2, "Done when").

Each check runs for N in {2, 20, 150} and R in {0.4, 1.2} where it takes env
keywords; ``max_cycles_test`` and ``render_test`` build their own envs and run
once. Cycle counts are kept modest: the checks sample a Dict action space per
robot per tick, which costs far more than the env step itself.

``parallel_seed_test`` runs at N in {2, 20} only: at N = 150 PettingZoo's
checker spends minutes in its own Dict sampling and ``data_equivalence``
(its cost grows much faster than N). The project's determinism test
(``test_env_determinism.py``) replays seeded episodes at N = 150 instead.
"""

from __future__ import annotations

import functools
import gc
import pickle
import warnings
import weakref

import numpy as np
import pettingzoo
import pytest
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    render_test,
    state_test,
)

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.env.parallel_env import SwarmDecisionEnv

SIZES = [2, 20, 150]
RANGES = [0.4, 1.2]
GRID = [pytest.param(n, r, id=f"N{n}-R{r}") for n in SIZES for r in RANGES]
SMALL_GRID = [pytest.param(n, r, id=f"N{n}-R{r}") for n in SIZES if n <= 20 for r in RANGES]


def _cycles(n: int) -> int:
    return 40 if n <= 20 else 15


@pytest.mark.parametrize(("n", "r"), GRID)
def test_parallel_api(n: int, r: float) -> None:
    env = swarm_decision_v0.parallel_env(n_robots=n, comm_range=r)
    parallel_api_test(env, num_cycles=_cycles(n))


@pytest.mark.parametrize(("n", "r"), SMALL_GRID)
def test_parallel_seed(n: int, r: float) -> None:
    parallel_seed_test(
        functools.partial(swarm_decision_v0.parallel_env, n_robots=n, comm_range=r),
        num_cycles=_cycles(n),
    )


@pytest.mark.parametrize(("n", "r"), GRID)
def test_aec_api(n: int, r: float) -> None:
    env = swarm_decision_v0.env(n_robots=n, comm_range=r)
    with warnings.catch_warnings():
        # api_test suggests Box or Discrete action spaces; ours is a documented Dict.
        warnings.filterwarnings("ignore", message="Action space for each agent")
        api_test(env, num_cycles=_cycles(n))


def test_max_cycles() -> None:
    max_cycles_test(swarm_decision_v0)


@pytest.mark.parametrize(
    "env_kwargs",
    [
        pytest.param({}, id="default"),
        pytest.param(
            {"n_robots": 150, "comm_range": 1.2, "render_radio_links": True}, id="N150-links"
        ),
        pytest.param({"n_robots": 20, "floor": "tiles"}, id="N20-tiles"),
    ],
)
def test_render(env_kwargs: dict, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")  # "human" mode without a display
    render_test(functools.partial(swarm_decision_v0.env, **env_kwargs))


def test_rgb_array_frame_shape() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=20, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame is not None
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype.name == "uint8"
    assert frame.shape[0] > 100 and frame.shape[1] > 100
    assert frame.std() > 0  # not a blank canvas


@pytest.mark.parametrize(
    "env_kwargs",
    [
        pytest.param({"n_robots": 12, "comm_range": 0.4, "floor": "tiles"}, id="tiles-R0.4"),
        pytest.param({"n_robots": 12, "conflict_handler": "min_value"}, id="min-handler"),
    ],
)
def test_pickled_env_is_the_same_env(env_kwargs: dict) -> None:
    env = swarm_decision_v0.parallel_env(**env_kwargs)
    env.reset(seed=0)
    copy = pickle.loads(pickle.dumps(env))
    assert copy.config == env.config
    first, _ = env.reset(seed=5)
    again, _ = copy.reset(seed=5)
    for agent in first:
        np.testing.assert_array_equal(first[agent], again[agent])


def test_agents_and_spaces() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=4)
    assert env.possible_agents == ["robot_0", "robot_1", "robot_2", "robot_3"]
    assert env.agents == []
    observations, infos = env.reset(seed=0)
    assert env.agents == env.possible_agents and env.agents is not env.possible_agents
    assert list(observations) == list(infos) == env.possible_agents
    assert env.observation_space("robot_0") is env.observation_space("robot_0")
    assert env.observation_space("robot_0") is not env.observation_space("robot_1")
    assert env.action_space("robot_2") is not env.action_space("robot_3")
    for agent, obs in observations.items():
        assert obs.dtype == np.float32
        assert env.observation_space(agent).contains(obs)


def test_a_dropped_env_is_freed_after_its_spaces_were_asked_for() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=4)
    env.reset(seed=0)
    env.observation_space("robot_0")
    env.action_space("robot_1")
    ref = weakref.ref(env)
    del env
    gc.collect()
    assert ref() is None  # a method-level cache would pin it, its world and pymunk space


def test_spaces_of_an_unknown_agent_are_a_key_error() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=3)
    with pytest.raises(KeyError, match="robot_9"):
        env.observation_space("robot_9")
    with pytest.raises(KeyError, match="robot_9"):
        env.action_space("robot_9")


@pytest.mark.parametrize(("n", "r"), GRID)
def test_state_matches_the_state_space(n: int, r: float) -> None:
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Action space for each agent")
        state_test(
            swarm_decision_v0.env(n_robots=n, comm_range=r),
            swarm_decision_v0.parallel_env(n_robots=n, comm_range=r),
            num_cycles=_cycles(n),
        )


def test_state_fields_follow_the_world() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=6, rho_a=0.7, rho_b=0.2, max_cycles=100)
    with pytest.raises(RuntimeError, match="reset"):
        env.state()
    env.reset(seed=1)
    layout = env.state_layout
    assert env.state_space.shape == (layout.size,) == (6 * (13 + 2 * 2) + 3 + 3 * 2,)
    state = env.state()
    rows, shared = layout.robots(state), layout.shared_part(state)
    np.testing.assert_allclose(layout.robot.field(rows, "position"), env.world.positions, atol=1e-6)
    assert np.all(layout.robot.field(rows, "velocity") == 0.0)  # nothing moved yet
    np.testing.assert_array_equal(layout.robot.field(rows, "opinion"), [[1, 0, 0]] * 6)
    np.testing.assert_allclose(layout.shared.field(shared, "rho"), [0.7, 0.2])
    assert layout.shared.field(shared, "time")[0] == 0.0
    before = env.world.positions.copy()
    forward = {"move": np.array([1.0, 0.0], np.float32), "put": np.array([1, 0])}
    idle = {"broadcast": 0, "belief": np.zeros(1, np.float32), "put_value": np.ones(2, np.float32),
            "get": np.zeros(2, np.int8)}  # fmt: skip
    for _ in range(5):  # even robots declare A, odd ones B: no consensus
        env.step({a: {**idle, **forward, "opinion": 1 + i % 2} for i, a in enumerate(env.agents)})
    state = env.state()
    assert env.state_space.contains(state)
    rows, shared = layout.robots(state), layout.shared_part(state)
    speed = np.hypot(*layout.robot.field(rows, "velocity").T)
    assert np.all(speed > 0.05) and np.all(speed <= 2 * env.config.max_speed)
    assert not np.allclose(env.world.positions, before)
    np.testing.assert_array_equal(layout.robot.field(rows, "opinion"), [[0, 1, 0], [0, 0, 1]] * 3)
    assert layout.shared.field(shared, "time")[0] == pytest.approx(5 / 100)
    known_share, mean = (layout.shared.field(shared, k) for k in ("stig_known_share",
                                                                  "stig_value_mean"))  # fmt: skip
    assert known_share[0] == 1.0 and mean[0] > 0.0  # every robot put key 0
    np.testing.assert_array_equal(layout.robot.field(rows, "stig_known")[:, 0], np.ones(6))


def test_registry_builds_both_forms() -> None:
    env = pettingzoo.make("parallel", "swarm_decision_v0", n_robots=5, comm_range=0.4)
    assert isinstance(env, SwarmDecisionEnv)
    assert env.config.n_robots == 5 and env.config.comm_range == 0.4
    limited = pettingzoo.make("parallel", "swarm_decision_v0", max_cycles=7)
    assert limited.config.max_cycles == 7
    aec = pettingzoo.make("aec", "swarm_decision_v0", n_robots=3)
    aec.reset(seed=0)
    assert aec.possible_agents == ["robot_0", "robot_1", "robot_2"]
