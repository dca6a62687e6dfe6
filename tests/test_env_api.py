"""PettingZoo's own API checks on swarm_decision_v0 (issue 2, "Done when").

Each check runs for N in {2, 20, 150} and R in {0.4, 1.2} where it takes env
keywords; ``max_cycles_test`` and ``render_test`` build their own envs and run
once. Cycle counts are kept modest: the checks sample a Dict action space per
robot per tick, which costs far more than the env step itself.
"""

from __future__ import annotations

import functools
import gc
import pickle
import warnings
import weakref

import numpy as np
import pytest
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    render_test,
)

from swarm_decision_env import swarm_decision_v0

SIZES = [2, 20, 150]
RANGES = [0.4, 1.2]
GRID = [pytest.param(n, r, id=f"N{n}-R{r}") for n in SIZES for r in RANGES]


def _cycles(n: int) -> int:
    return 40 if n <= 20 else 15


@pytest.mark.parametrize(("n", "r"), GRID)
def test_parallel_api(n: int, r: float) -> None:
    env = swarm_decision_v0.parallel_env(n_robots=n, comm_range=r)
    parallel_api_test(env, num_cycles=_cycles(n))


@pytest.mark.parametrize(("n", "r"), GRID)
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
