"""Every bad argument fails at construction with the named error, and bad actions fail clearly.

A keyword that is unknown is a TypeError; a value of the wrong type a
TypeError; a value out of range a ValueError. Each message names the
argument, so a user sees which keyword to fix. Bad actions: NaN or inf is a
ValueError naming the robot, a missing robot a KeyError naming it, and
out-of-range numbers are clipped (the same tick as the clipped action).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.config.env_config import ROBOT_RADIUS
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.world.placement import nest_capacity

CAPACITY = nest_capacity(4.0)


def _plain_python_handler(local_value, local_writer, value, writer):
    return value > local_value


@njit
def _three_argument_handler(local_value, value, writer):
    return value > local_value


@njit
def _untypable_handler(local_value, local_writer, value, writer):
    return local_value.no_such_attribute > value


@njit
def _non_bool_handler(local_value, local_writer, value, writer):
    return (value, local_value)


BAD_ARGUMENTS = [
    # (keyword, value, error, id)
    ("n_robots", 0, ValueError, "n_robots-zero"),
    ("n_robots", -3, ValueError, "n_robots-negative"),
    ("n_robots", CAPACITY + 1, ValueError, "n_robots-over-nest-capacity"),
    ("n_robots", 2.5, TypeError, "n_robots-float"),
    ("n_robots", "20", TypeError, "n_robots-str"),
    ("n_robots", True, TypeError, "n_robots-bool"),
    ("comm_range", -0.1, ValueError, "comm_range-negative"),
    ("comm_range", math.nan, ValueError, "comm_range-nan"),
    ("comm_range", math.inf, ValueError, "comm_range-inf"),
    ("comm_range", "0.8", TypeError, "comm_range-str"),
    ("rho_a", -0.01, ValueError, "rho_a-below-0"),
    ("rho_a", 1.01, ValueError, "rho_a-above-1"),
    ("rho_b", -0.5, ValueError, "rho_b-below-0"),
    ("rho_b", 2.0, ValueError, "rho_b-above-1"),
    ("rho_b", None, TypeError, "rho_b-none"),
    ("max_cycles", 0, ValueError, "max_cycles-zero"),
    ("max_cycles", 10.0, TypeError, "max_cycles-float"),
    ("floor", "tile", ValueError, "floor-misspelt"),
    ("floor", "Bernoulli", ValueError, "floor-wrong-case"),
    ("placement", "grid", ValueError, "placement-unknown"),
    ("placement", "", ValueError, "placement-empty"),
    ("tile_size", 0.0, ValueError, "tile_size-zero"),
    ("tile_size", -0.1, ValueError, "tile_size-negative"),
    ("packet_bytes", 67, ValueError, "packet_bytes-below-broadcast"),
    ("packet_bytes", 0, ValueError, "packet_bytes-zero"),
    ("packet_bytes", 75.0, TypeError, "packet_bytes-float"),
    ("packet_loss", 1.0, ValueError, "packet_loss-one"),
    ("packet_loss", -0.1, ValueError, "packet_loss-negative"),
    ("physics_substeps", 0, ValueError, "physics_substeps-zero"),
    ("max_speed", 0.0, ValueError, "max_speed-zero"),
    ("stigmergy_keys", 0, ValueError, "stigmergy_keys-zero"),
    ("conflict_handler", "largest", ValueError, "conflict_handler-unknown-name"),
    ("conflict_handler", 5, TypeError, "conflict_handler-int"),
    ("conflict_handler", _plain_python_handler, TypeError, "conflict_handler-not-njit"),
    ("conflict_handler", _three_argument_handler, TypeError, "conflict_handler-wrong-arity"),
    ("conflict_handler", _untypable_handler, TypeError, "conflict_handler-typing-error"),
    ("conflict_handler", _non_bool_handler, TypeError, "conflict_handler-not-bool"),
    ("render_mode", "ansi", ValueError, "render_mode-unsupported"),
    ("privileged_observations", 1, TypeError, "privileged_observations-int"),
    ("reward_time", math.nan, ValueError, "reward_time-nan"),
]


@pytest.mark.parametrize(
    ("keyword", "value", "error"),
    [pytest.param(k, v, e, id=i) for k, v, e, i in BAD_ARGUMENTS],
)
def test_bad_argument_raises_naming_it(keyword: str, value: object, error: type) -> None:
    with pytest.raises(error, match=keyword):
        swarm_decision_v0.parallel_env(**{keyword: value})


def test_out_of_range_message_gives_value_and_allowed_range() -> None:
    with pytest.raises(ValueError) as err:
        swarm_decision_v0.parallel_env(rho_a=1.5)
    message = str(err.value)
    assert "rho_a" in message and "1.5" in message and "[0.0, 1.0]" in message


@pytest.mark.parametrize(
    ("arena_size", "tile_size"),
    [pytest.param(4.0, 1e-4, id="4m-0.1mm"), pytest.param(100.0, 0.02, id="100m-2cm")],
)
def test_tile_grid_too_fine_fails_at_construction(arena_size: float, tile_size: float) -> None:
    # The grid is drawn at reset: 40,000 x 40,000 tiles would exhaust memory there.
    with pytest.raises(ValueError, match="tile_size.*allowed"):
        swarm_decision_v0.parallel_env(floor="tiles", arena_size=arena_size, tile_size=tile_size)
    swarm_decision_v0.parallel_env(arena_size=arena_size, tile_size=tile_size)  # unused: fine
    swarm_decision_v0.parallel_env(floor="tiles", arena_size=4.0, tile_size=0.001)


def test_numpy_scalars_are_accepted_as_the_numbers_they_hold() -> None:
    env = swarm_decision_v0.parallel_env(
        n_robots=np.int64(20),
        comm_range=np.float32(0.4),
        rho_a=np.float64(0.8),
        privileged_observations=np.bool_(True),
    )
    plain = swarm_decision_v0.parallel_env(
        n_robots=20, comm_range=float(np.float32(0.4)), rho_a=0.8, privileged_observations=True
    )
    assert env.config == plain.config
    assert type(env.config.n_robots) is int and type(env.config.comm_range) is float
    assert type(env.config.privileged_observations) is bool
    with pytest.raises(ValueError, match="n_robots"):
        swarm_decision_v0.parallel_env(n_robots=np.int64(0))
    with pytest.raises(TypeError, match="n_robots"):
        swarm_decision_v0.parallel_env(n_robots=np.float64(20.0))


def test_nest_capacity_is_the_limit() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=CAPACITY)
    observations, _ = env.reset(seed=0)
    assert len(observations) == CAPACITY
    pos = env.world.positions
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    assert d.min() >= 2 * ROBOT_RADIUS  # a full nest without overlap
    with pytest.raises(ValueError, match=f"n_robots={CAPACITY + 1}"):
        swarm_decision_v0.parallel_env(n_robots=CAPACITY + 1)


@pytest.mark.parametrize(
    "factory",
    [
        pytest.param(swarm_decision_v0.parallel_env, id="parallel_env"),
        pytest.param(swarm_decision_v0.raw_env, id="raw_env"),
        pytest.param(swarm_decision_v0.env, id="env"),
    ],
)
def test_unknown_keyword_is_type_error_naming_it(factory) -> None:
    with pytest.raises(TypeError, match="n_robot"):
        factory(n_robot=20)


def _env(n: int = 3, **kwargs):
    env = swarm_decision_v0.parallel_env(n_robots=n, **kwargs)
    env.reset(seed=1)
    return env


def _dict_actions(env) -> dict:
    """Idle per-robot action dicts, each inside the robot's action space."""
    k = env.config.stigmergy_keys
    return {
        agent: {
            "move": np.zeros(2, np.float32),
            "broadcast": 0,
            "belief": np.zeros(1, np.float32),
            "put": np.zeros(k, np.int8),
            "put_value": np.zeros(k, np.float32),
            "get": np.zeros(k, np.int8),
            "opinion": 0,
        }
        for agent in env.agents
    }


@pytest.mark.parametrize(
    ("key", "bad"),
    [
        pytest.param("move", [math.nan, 0.0], id="move-nan"),
        pytest.param("move", [0.0, math.inf], id="move-inf"),
        pytest.param("belief", [-math.inf], id="belief-minus-inf"),
        pytest.param("put_value", [0.5, math.nan], id="put_value-nan"),
    ],
)
def test_non_finite_action_raises_naming_the_robot(key: str, bad: list) -> None:
    env = _env()
    actions = _dict_actions(env)
    actions["robot_2"][key] = np.asarray(bad, np.float32)
    with pytest.raises(ValueError, match="robot_2"):
        env.step(actions)


def test_non_finite_batch_action_raises_naming_the_robot() -> None:
    env = _env(5)
    action = SwarmAction.idle(5, 2)
    action.move[3, 0] = np.nan
    with pytest.raises(ValueError, match="robot_3"):
        env.step_batch(action)


def test_missing_robot_is_key_error_naming_it() -> None:
    env = _env()
    actions = _dict_actions(env)
    del actions["robot_1"]
    with pytest.raises(KeyError, match="robot_1"):
        env.step(actions)


def test_missing_action_key_is_key_error_naming_robot_and_key() -> None:
    env = _env()
    actions = _dict_actions(env)
    del actions["robot_0"]["opinion"]
    with pytest.raises(KeyError, match="robot_0.*opinion"):
        env.step(actions)


def test_out_of_range_actions_are_clipped() -> None:
    """A wild action gives exactly the tick of its clipped version."""
    wild = _env(4)
    tame = _env(4)
    a = _dict_actions(wild)
    b = _dict_actions(tame)
    a["robot_0"]["move"] = np.array([0.0, -9.0], np.float32)  # length 9 -> scaled to 1
    b["robot_0"]["move"] = np.array([0.0, -1.0], np.float32)
    a["robot_1"]["broadcast"] = 7  # -> 2 (zone B tag)
    b["robot_1"]["broadcast"] = 2
    a["robot_1"]["belief"] = np.array([3.0], np.float32)  # -> 1
    b["robot_1"]["belief"] = np.array([1.0], np.float32)
    a["robot_2"]["put"] = np.array([1, 1], np.int8)
    b["robot_2"]["put"] = np.array([1, 1], np.int8)
    a["robot_2"]["put_value"] = np.array([-2.0, 5.0], np.float32)  # -> [0, 1]
    b["robot_2"]["put_value"] = np.array([0.0, 1.0], np.float32)
    a["robot_3"]["opinion"] = -4  # -> 0 (undecided)
    b["robot_3"]["opinion"] = 0
    for _ in range(3):
        obs_a, rew_a, *_ = wild.step(a)
        obs_b, rew_b, *_ = tame.step(b)
        for agent in obs_a:
            np.testing.assert_array_equal(obs_a[agent], obs_b[agent])
        assert rew_a == rew_b
    np.testing.assert_array_equal(wild.world.positions, tame.world.positions)
    np.testing.assert_array_equal(wild.world.replicas.value[2], [0.0, 1.0])
    assert wild.world.radio.bc_tag[1] == 2


def test_huge_finite_actions_are_clipped_not_rejected() -> None:
    """Finite values whose sum or length overflows are out of range, not non-finite."""
    wild = _env(3)
    tame = _env(3)
    a = _dict_actions(wild)
    b = _dict_actions(tame)
    a["robot_0"]["move"] = np.array([1.5e308, 0.0])  # length finite, sum of squares not
    b["robot_0"]["move"] = np.array([1.0, 0.0], np.float32)
    a["robot_1"]["move"] = np.array([1.5e308, -1.5e308])  # its length overflows
    b["robot_1"]["move"] = np.array([math.sqrt(0.5), -math.sqrt(0.5)])
    a["robot_2"]["put"] = np.array([1, 1], np.int8)
    b["robot_2"]["put"] = np.array([1, 1], np.int8)
    a["robot_2"]["put_value"] = np.array([1e308, 1e308])  # their sum overflows -> [1, 1]
    b["robot_2"]["put_value"] = np.array([1.0, 1.0], np.float32)
    obs_a, *_ = wild.step(a)
    obs_b, *_ = tame.step(b)
    for agent in obs_a:
        np.testing.assert_array_equal(obs_a[agent], obs_b[agent])
    np.testing.assert_array_equal(wild.world.positions, tame.world.positions)


def _Config(**kwargs):  # noqa: N802 - reads as the class it builds
    from swarm_decision_env.config.env_config import EnvConfig

    return EnvConfig(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "error", "field"),
    [
        pytest.param({"profile": "argos"}, ValueError, "profile", id="profile-unknown"),
        pytest.param({"quirks": ("light_index", "nope")}, ValueError, "quirks", id="quirk-unknown"),
        pytest.param({"quirks": "light_index+nope"}, ValueError, "quirks", id="quirk-string-bad"),
        pytest.param({"quirks": 3}, TypeError, "quirks", id="quirks-not-a-tuple"),
        pytest.param({"quirks": (1, 2)}, TypeError, "quirks", id="quirks-not-names"),
    ],
)
def test_bad_profile_or_quirks_name_the_field(kwargs: dict, error: type, field: str) -> None:
    with pytest.raises(error, match=field):
        _Config(**kwargs)


def test_keep_local_quirk_needs_a_built_in_conflict_handler() -> None:
    from numba import njit

    @njit
    def newer_writer(local_value, local_writer, value, writer):
        return writer > local_writer

    with pytest.raises(ValueError, match="keep_local_on_equal"):
        _Config(quirks=("keep_local_on_equal",), conflict_handler=newer_writer)
    assert _Config(conflict_handler=newer_writer).active_quirks == frozenset()


def test_profiles_and_explicit_quirks_resolve() -> None:
    from swarm_decision_env.core.quirks import QUIRKS, study_quirks

    assert _Config().active_quirks == frozenset()
    assert _Config(profile="study").active_quirks == frozenset(QUIRKS)
    only = _Config(profile="study", quirks=("light_index",))  # explicit replaces the profile's
    assert only.active_quirks == {"light_index"}
    joined = _Config(quirks="light_index+first_put_zero")  # a sweep file's form
    assert joined.quirks == ("first_put_zero", "light_index")
    assert _Config(quirks="").active_quirks == frozenset()
    assert set(study_quirks(("light_index",))) == set(QUIRKS) - {"light_index"}
    with pytest.raises(ValueError, match="quirks"):
        study_quirks(("nope",))
