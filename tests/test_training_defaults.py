"""What a newcomer to training meets (issue 11): the package's exports, the wrapper taking
an env as its docs say, the small documented config, no mini-batch warning at any size."""

from __future__ import annotations

import pickle
import warnings
from pathlib import Path

import numpy as np
import pytest

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.training import LearnableSwarmEnv, TrainConfig

SMALL = Path(__file__).resolve().parent.parent / "training" / "configs" / "small.toml"


def test_training_exports_its_public_names() -> None:
    import swarm_decision_env.training as training

    for name in training.__all__:
        assert getattr(training, name) is not None, name
    with pytest.raises(AttributeError):
        training.no_such_name  # noqa: B018


def test_wrapper_takes_an_env() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=4, max_cycles=40)
    wrapped = LearnableSwarmEnv(env, rho_pairs=[[0.9, 0.1], [0.1, 0.9]])
    assert wrapped.envs == [env]  # the others are built on first use
    other = wrapped.env_for((0.1, 0.9))
    assert other.config.rho_a == 0.1 and other.config.n_robots == 4
    assert wrapped.env_for((0.9, 0.1)) is env and wrapped.env_for((0.1, 0.9)) is other
    copy = pickle.loads(pickle.dumps(wrapped))
    obs, _ = copy.reset(seed=0)
    assert set(obs) == set(env.possible_agents)
    assert copy.state_space.contains(copy.state())


def test_wrapper_refuses_what_it_cannot_wrap() -> None:
    with pytest.raises(TypeError, match="mode='goal'"):
        LearnableSwarmEnv("goal")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="not both"):
        LearnableSwarmEnv(swarm_decision_v0.parallel_env(n_robots=2), n_robots=3)


def test_wrapper_state_is_the_envs() -> None:
    wrapped = LearnableSwarmEnv(n_robots=3, max_cycles=30, decision_period=5)
    wrapped.reset(seed=1)
    state = wrapped.state()
    np.testing.assert_array_equal(state, wrapped.unwrapped.state())
    assert wrapped.state_space is wrapped.unwrapped.state_space


def test_small_config_is_small_and_valid() -> None:
    config = TrainConfig.load(SMALL)
    n = config.env["n_robots"]
    rollout = config.ppo["n_steps"] * config.copies * n
    assert config.total_timesteps <= 100 * rollout  # about a minute on 2 cores
    assert config.batch_size() == rollout // 4
    assert config.pinned().ppo["batch_size"] == rollout // 4


@pytest.mark.parametrize("n_robots", [5, 10, 24])
def test_default_batch_size_never_truncates_a_mini_batch(n_robots: int) -> None:
    pytest.importorskip("stable_baselines3")
    from swarm_decision_env.training import build_model

    config = TrainConfig(copies=2, env={"n_robots": n_robots, "max_cycles": 50})
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # SB3's mini-batch warning would raise here
        model = build_model(config)
    assert model.batch_size == model.n_steps * model.n_envs // 4
    model.env.close()


def test_sizes_set_the_robots_and_the_batch() -> None:
    config = TrainConfig(copies=2, sizes=[6, 20], env={"n_robots": 3, "max_cycles": 50})
    assert config.swarm_sizes() == [6, 20] and config.robots() == 52
    assert config.batch_size() == config.ppo["n_steps"] * 52 // 4
    assert TrainConfig(copies=3, env={"n_robots": 4}).robots() == 12  # no sizes: [env] n_robots


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [("sizes", [6, 0], "sizes"), ("sizes", 6, "sizes"), ("workers", 0, "workers"),
     ("sizes", [2.5], "sizes")],
)  # fmt: skip
def test_bad_sizes_and_workers_name_the_field(field: str, value: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        TrainConfig(**{field: value})


def test_scale_config_is_the_documented_grid() -> None:
    config = TrainConfig.load(SMALL.parent / "ppo_scale.toml")
    assert config.sizes == [6, 20, 60, 100, 150] and config.workers == 2
    assert config.wrapper["comm_ranges"] == [0.4, 0.8, 1.2]
    pairs = {tuple(p) for p in config.wrapper["rho_pairs"]}
    assert (0.4, 0.6) in pairs and (0.6, 0.4) in pairs  # the hard contrast, either side
    assert config.env_kwargs()["comm_ranges"] == [0.4, 0.8, 1.2]
