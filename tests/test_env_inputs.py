"""Exact inputs: numbers are what the kernels use, actions are taken as given or refused by name."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.config.env_config import EnvConfig, keyword_names
from swarm_decision_env.spaces.actions import SwarmAction


def _env(n: int = 3, **kwargs):
    env = swarm_decision_v0.parallel_env(n_robots=n, max_cycles=50, **kwargs)
    env.reset(seed=0)
    return env


def _idle(env) -> dict:
    return SwarmAction.idle(env.config.n_robots, env.config.stigmergy_keys).to_dicts(env.agents)


FLOAT_KEYWORDS = [f for f in keyword_names() if EnvConfig.__dataclass_fields__[f].type == "float"]


@pytest.mark.parametrize("keyword", FLOAT_KEYWORDS)
def test_every_float_keyword_is_stored_as_a_float(keyword: str) -> None:
    value = int(getattr(EnvConfig(), keyword))
    if keyword in ("tile_size", "max_speed", "placement_std"):
        value = 1
    config = EnvConfig(**{keyword: value})
    assert type(getattr(config, keyword)) is float


def test_a_large_int_comm_range_is_a_float_range_not_an_int64_overflow() -> None:
    assert EnvConfig(comm_range=5).comm_range == 5.0
    for value in (3_037_000_500, 10**30):  # radius squared overflowed int64 / failed in numba
        with pytest.raises(ValueError, match=r"comm_range=.*allowed \[0\.0, 5\.65"):
            EnvConfig(comm_range=value)


def test_a_range_past_the_arena_diagonal_is_rejected_not_clamped() -> None:
    assert EnvConfig(comm_range=4.0 * math.sqrt(2.0)).comm_range == pytest.approx(5.657, abs=1e-3)
    with pytest.raises(ValueError, match=r"comm_range=5\.7 is out of range"):
        EnvConfig(comm_range=5.7)
    assert EnvConfig(comm_range=10.0, arena_size=8.0).comm_range == 10.0  # its diagonal is 11.3


@pytest.mark.parametrize("keyword", ["rho_a", "reward_time", "comm_range", "arena_size"])
def test_an_int_past_float_range_names_the_keyword(keyword: str) -> None:
    with pytest.raises(ValueError, match=f"{keyword}=an int of 401 digits.*too large"):
        EnvConfig(**{keyword: 10**400})


def test_max_cycles_is_bounded_so_the_row_can_be_written() -> None:
    assert EnvConfig(max_cycles=2**31 - 1).max_cycles == 2**31 - 1
    with pytest.raises(ValueError, match=r"max_cycles=.*allowed \[1, 2147483647\]"):
        EnvConfig(max_cycles=10**23)


def test_int_and_float_give_one_config_and_one_sweep_key() -> None:
    from swarm_decision_env.study.spec import config_hash

    assert EnvConfig(comm_range=1) == EnvConfig(comm_range=1.0)
    assert config_hash("random", {}, {"comm_range": 1}, 0) == config_hash(
        "random", {}, {"comm_range": 1.0}, 0
    )


@pytest.mark.parametrize(
    ("value", "what"),
    [
        pytest.param("2", "str", id="string"),
        pytest.param(b"2", "bytes", id="bytes"),
        pytest.param(np.datetime64("2024-01-01"), "datetime64", id="date"),
        pytest.param(1 + 2j, "complex", id="complex"),
        pytest.param(None, "NoneType", id="none"),
    ],
)
def test_non_numeric_opinion_is_a_type_error_naming_robot_and_field(value, what: str) -> None:
    env = _env()
    actions = _idle(env)
    actions["robot_1"]["opinion"] = value
    with pytest.raises(TypeError, match=f"robot_1.*'opinion'.*{what}"):
        env.step(actions)


def test_a_complex_move_is_refused_not_warned_about() -> None:
    env = _env()
    actions = _idle(env)
    actions["robot_0"]["move"] = np.array([0.5 + 1j, 0.0])
    with pytest.raises(TypeError, match="robot_0.*'move'.*numbers"):
        env.step(actions)
    batch = SwarmAction.idle(3, 2)
    batch.move = batch.move.astype(complex)
    with pytest.raises(TypeError, match="'move' must hold numbers.*complex"):
        env.step_batch(batch)


@pytest.mark.parametrize("agent", ["robot_99", "robot_01", 3])
def test_an_unknown_agent_is_a_key_error_naming_it(agent) -> None:
    env = _env()
    actions = _idle(env)
    actions[agent] = actions["robot_0"]
    with pytest.raises(KeyError, match=rf"unknown agent\(s\) \[{re.escape(repr(agent))}\]"):
        env.step(actions)


def test_an_unknown_action_key_is_a_key_error_naming_robot_and_key() -> None:
    env = _env()
    actions = _idle(env)
    actions["robot_2"]["opinon"] = 1
    with pytest.raises(KeyError, match="robot_2.*opinon"):
        env.step(actions)


def test_a_transposed_move_array_is_refused_not_reshaped() -> None:
    env = _env(4)
    batch = SwarmAction.idle(4, 2)
    batch.move = np.zeros((2, 4))
    with pytest.raises(ValueError, match=r"'move' has shape \(2, 4\), expected \(4, 2\)"):
        env.step_batch(batch)
    batch.move = np.zeros(8)
    with pytest.raises(ValueError, match=r"'move' has shape \(8,\)"):
        env.step_batch(batch)


def test_the_space_shapes_are_accepted() -> None:
    env = _env(4)
    batch = SwarmAction.idle(4, 2)
    batch.belief = np.zeros((4, 1))  # the per-robot Box(1,) of the action space
    batch.put = np.zeros((4, 2), np.int8)
    env.step_batch(batch)
    space = env.action_space("robot_0")
    space.seed(0)
    env.step({a: space.sample() | {"opinion": 0} for a in env.agents})


@pytest.mark.parametrize("actions", [None, [], "robot_0", 7])
def test_a_wrong_container_is_a_type_error(actions) -> None:
    env = _env()
    with pytest.raises(TypeError, match="step\\(\\) takes a dict"):
        env.step(actions)


def test_a_robot_action_that_is_not_a_dict_is_a_type_error_naming_it() -> None:
    env = _env()
    actions = _idle(env)
    actions["robot_1"] = [0, 0]
    with pytest.raises(TypeError, match="action of robot_1 must be a dict"):
        env.step(actions)


def test_step_batch_of_something_else_is_a_type_error() -> None:
    env = _env()
    for bad in (None, {}, _idle(env)):
        with pytest.raises(TypeError, match="step_batch\\(\\) takes a SwarmAction"):
            env.step_batch(bad)


def test_the_dict_api_raises_before_reset_and_after_the_end_as_step_batch_does() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=2, max_cycles=1)
    for call in (lambda: env.step({}), lambda: env.step_batch(SwarmAction.idle(2, 2))):
        with pytest.raises(RuntimeError, match="call reset\\(\\) before step\\(\\)"):
            call()
    env.reset(seed=0)
    env.step(_idle(env))
    for call in (lambda: env.step({}), lambda: env.step_batch(SwarmAction.idle(2, 2))):
        with pytest.raises(RuntimeError, match="episode has ended"):
            call()


def test_ragged_values_name_the_robot() -> None:
    env = _env()
    actions = _idle(env)
    actions["robot_2"]["put"] = np.zeros(3)
    with pytest.raises(ValueError, match=r"robot_2.*'put' has shape \(3,\)"):
        env.step(actions)


@pytest.mark.parametrize(
    ("seed", "error", "message"),
    [(1.5, TypeError, "seed must be an int"), (True, TypeError, "seed must be an int"),
     ("3", TypeError, "seed must be an int"),
     (-1, ValueError, "seed=-1 is out of range")],  # fmt: skip
)
def test_a_bad_seed_is_refused_by_name(seed: object, error: type, message: str) -> None:
    env = swarm_decision_v0.parallel_env(n_robots=3)
    with pytest.raises(error, match=message):
        env.reset(seed=seed)  # type: ignore[arg-type]
    env.reset(seed=np.int64(4))  # a NumPy integer is a seed


def test_a_shape_error_names_the_odd_robot_even_when_it_is_the_first() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=4)
    env.reset(seed=0)
    actions = {a: env.action_space(a).sample() for a in env.agents}
    actions["robot_0"]["move"] = np.zeros(3)
    wanted = r"robot_0: 'move' has shape \(3,\), the other robots' \(2,\)"
    with pytest.raises(ValueError, match=wanted):
        env.step(actions)
