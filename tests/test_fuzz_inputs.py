"""Property-based fuzzing of what users hand the package: env keywords, actions, sweep specs.

Every generated input either works or raises the documented error type with
a message that names the field; nothing crashes elsewhere. The default
profile is short and seeded (the same examples every run, as CI runs it);
``HYPOTHESIS_PROFILE=long pytest tests/test_fuzz_inputs.py`` runs a longer,
randomised search (see docs/safety.md).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from swarm_decision_env import swarm_decision_v0  # noqa: E402
from swarm_decision_env.config.env_config import EnvConfig, keyword_names  # noqa: E402
from swarm_decision_env.spaces.actions import ACTION_KEYS, SwarmAction  # noqa: E402
from swarm_decision_env.study.spec import SpecError, SweepSpec, spec_from_dict  # noqa: E402

settings.register_profile(
    "ci", max_examples=60, derandomize=True, deadline=None, database=None,
    suppress_health_check=[HealthCheck.too_slow],
)  # fmt: skip
settings.register_profile(
    "long", max_examples=3000, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
PROFILE = settings.get_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

NUMBERS = st.one_of(
    st.integers(-(2**70), 2**70),
    st.sampled_from([0, 1, 2, 3, 10**23, 10**400, -(10**400), 3_037_000_500]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-2.0, 2.0),
)
ODD = st.one_of(
    st.none(),
    st.booleans(),
    st.text(max_size=4),
    st.binary(max_size=3),
    st.complex_numbers(max_magnitude=5, allow_nan=False),
    st.lists(st.integers(0, 3), max_size=3),
    st.sampled_from([np.float32(0.5), np.int64(3), np.bool_(True), np.datetime64("2024-01-01"),
                     "max_value", "tiles", "normal", "rgb_array", "study",
                     ("keep_local_on_equal",)]),
)  # fmt: skip
VALUES = st.one_of(NUMBERS, ODD)
FLOAT_KEYWORDS = {f for f in keyword_names() if EnvConfig.__dataclass_fields__[f].type == "float"}
INT_KEYWORDS = {f for f in keyword_names() if EnvConfig.__dataclass_fields__[f].type == "int"}


@PROFILE
@given(keyword=st.sampled_from(keyword_names()), value=VALUES)
def test_every_keyword_value_is_taken_exactly_or_refused_by_name(keyword: str, value) -> None:
    try:
        config = EnvConfig.from_kwargs(**{keyword: value})
    except (TypeError, ValueError) as exc:
        assert keyword in str(exc), f"{type(exc).__name__} does not name {keyword}: {exc}"
        return
    stored = getattr(config, keyword)
    if keyword in FLOAT_KEYWORDS:
        assert type(stored) is float and math.isfinite(stored)
    if keyword in INT_KEYWORDS:
        assert type(stored) is int
    if keyword in ("render_mode", "n_robots", "max_cycles"):
        return
    env = swarm_decision_v0.parallel_env(**{keyword: value, "max_cycles": 3})
    env.reset(seed=0)
    env.step_batch(SwarmAction.idle(config.n_robots, config.stigmergy_keys))  # no kernel error


N = 3
AGENTS = [f"robot_{i}" for i in range(N)]


@pytest.fixture(scope="module")
def env():
    env = swarm_decision_v0.parallel_env(n_robots=N, max_cycles=10**6)
    env.reset(seed=0)
    return env


ARRAYS = st.builds(
    lambda dtype, shape, fill: np.full(shape, fill).astype(dtype),
    st.sampled_from(["float64", "float32", "int8", "int64", "uint8", "bool", "complex128", "<U2",
                     "S2", "datetime64[D]", "object"]),
    st.sampled_from([(), (1,), (2,), (3,), (N,), (N, 2), (2, N), (N, 1), (1, 2)]),
    st.sampled_from([0, 1, 2]),
)  # fmt: skip
FIELD_VALUES = st.one_of(ARRAYS, VALUES, st.lists(st.floats(-2, 2), max_size=3))


@st.composite
def action_containers(draw):  # noqa: ANN001, ANN201
    actions = SwarmAction.idle(N, 2).to_dicts(AGENTS)
    kind = draw(st.sampled_from(["value", "value", "drop_key", "add_key", "add_agent",
                                 "drop_agent", "robot_not_dict", "container"]))  # fmt: skip
    agent = draw(st.sampled_from(AGENTS))
    key = draw(st.sampled_from(ACTION_KEYS))
    if kind == "value":
        actions[agent][key] = draw(FIELD_VALUES)
    elif kind == "drop_key":
        del actions[agent][key]
    elif kind == "add_key":
        actions[agent][draw(st.text(min_size=1, max_size=6))] = 0
    elif kind == "add_agent":
        actions[draw(st.one_of(st.text(max_size=9), st.integers(), st.none()))] = actions[agent]
    elif kind == "drop_agent":
        del actions[agent]
    elif kind == "robot_not_dict":
        actions[agent] = draw(VALUES)
    else:
        return draw(st.one_of(VALUES, st.lists(st.none(), max_size=2)))
    return actions


@PROFILE
@given(actions=action_containers())
def test_every_action_container_works_or_is_refused_by_name(env, actions) -> None:
    if not env.agents:
        env.reset(seed=0)
    try:
        env.step(actions)
    except (TypeError, KeyError, ValueError) as exc:
        message = str(exc)
        named = [w for w in (*ACTION_KEYS, *AGENTS, "step()", "unknown agent") if w in message]
        assert named, f"{type(exc).__name__} names no field or agent: {message}"


JSON = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-5, 2**64), st.floats(), st.text(max_size=6)),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner,
                                                                 max_size=3),
    max_leaves=6,
)  # fmt: skip
ENV_TABLES = st.dictionaries(
    st.sampled_from(["n_robots", "comm_range", "max_cycles", "rho_a", "floor", "bogus"]),
    st.one_of(JSON, st.lists(st.integers(1, 6), max_size=3), st.just([])),
    max_size=3,
)
POLICIES = st.lists(
    st.fixed_dictionaries(
        {"name": st.sampled_from(["random", "honey_bee", "nope", 3])},
        optional={"label": st.one_of(st.text(max_size=8), st.just("../x"), JSON),
                  "params": st.one_of(st.just({}), JSON), "env": ENV_TABLES},
    ),
    max_size=3,
)  # fmt: skip
SPECS = st.fixed_dictionaries(
    {"policies": st.one_of(POLICIES, JSON)},
    optional={
        "name": st.one_of(st.text(max_size=12), st.sampled_from(["../../outside", "a/b"]), JSON),
        "seeds": st.one_of(st.integers(-2, 20), st.lists(st.integers(-2, 20), max_size=4),
                           st.sampled_from([10**12, 2**63, True]), JSON),
        "env": st.one_of(ENV_TABLES, JSON),
        "maps": st.one_of(st.dictionaries(st.sampled_from(["enabled", "cell", "stagnation_s",
                                                           "intervals", "subsets"]), JSON,
                                          max_size=3), JSON),
        "imports": st.sampled_from([[], ["no_such_module_xyz"], "math", [3]]),
        "colour": JSON,
    },
)  # fmt: skip


@PROFILE
@given(data=SPECS)
def test_every_spec_is_built_and_validated_or_refused_with_a_spec_error(data) -> None:
    try:
        spec = spec_from_dict(data)
    except SpecError:
        return
    assert isinstance(spec, SweepSpec)
    try:
        tasks = spec.validate()
    except SpecError:
        return
    assert tasks and len({t.key for t in tasks}) == len(tasks)
