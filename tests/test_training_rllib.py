"""The learnable env trains under Ray RLlib's multi-agent PPO on a local cluster (smoke test)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("ray.rllib")
pytest.importorskip("torch")

import ray  # noqa: E402

from swarm_decision_env.training.rllib import SHARED, make_rllib_env, ppo_config  # noqa: E402

SMALL = {"n_robots": 3, "max_cycles": 60, "decision_period": 5}


def test_the_adapter_exposes_every_robot() -> None:
    env = make_rllib_env(SMALL)
    obs, _ = env.reset(seed=0)
    assert sorted(obs) == ["robot_0", "robot_1", "robot_2"]
    actions = {a: env.action_space[a].sample() for a in obs}
    obs, rewards, terminated, truncated, _ = env.step(actions)
    assert set(rewards) == set(obs) and "__all__" in terminated and "__all__" in truncated
    env.close()


def test_one_ppo_iteration_on_a_local_cluster() -> None:
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    try:
        algo = ppo_config(SMALL, train_batch_size=120, minibatch_size=60, num_epochs=1).build_algo()
        module = algo.get_module(SHARED)
        before = [p.detach().clone() for p in module.parameters()]
        result = algo.train()
        runners = result["env_runners"]
        assert runners["num_module_steps_sampled"][SHARED] >= 120  # robot-decisions, all one module
        assert runners["num_env_steps_sampled"] * SMALL["n_robots"] >= 120  # agent steps counted
        assert math.isfinite(result["env_runners"]["episode_return_mean"])
        after = list(algo.get_module(SHARED).parameters())
        assert any(not np.array_equal(a.detach().numpy(), b.numpy())
                   for a, b in zip(after, before, strict=True))  # fmt: skip
        algo.stop()
    finally:
        ray.shutdown()


def test_sizes_spread_over_the_env_runners() -> None:
    from ray.rllib.env.env_context import EnvContext

    config = {**SMALL, "sizes": [2, 4, 5]}
    built = [make_rllib_env(EnvContext(config, worker_index=k)) for k in range(4)]
    assert [len(env.possible_agents) for env in built] == [2, 4, 5, 2]
    for env in built:
        env.close()
