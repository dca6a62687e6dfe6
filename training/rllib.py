"""The learnable env on Ray RLlib: multi-agent PPO through RLlib's PettingZoo adapter.

For training on a cluster with an existing engine. Every robot maps to one
shared RLlib module (parameter sharing, as in the SB3 path); the env is
:class:`~swarm_decision_env.training.wrappers.LearnableSwarmEnv` behind
``ray.rllib.env.wrappers.pettingzoo_env.ParallelPettingZooEnv``, so the
robots see the same on-board features and act through the same modes.
Needs the ``rllib`` extra (``ray[rllib]``, which pins its own gymnasium)::

    from swarm_decision_env.training.config import TrainConfig
    from swarm_decision_env.training.rllib import ppo_config

    recipe = TrainConfig.load("training/configs/ppo_scale.toml")
    env_config = {**recipe.env_kwargs(), "n_robots": 60}  # one swarm size per RLlib env
    algo = ppo_config(env_config, env_runners=4).build_algo()
    for _ in range(10):
        print(algo.train()["env_runners"]["episode_return_mean"])

Against a running cluster, ``ray.init(address="auto")`` first; without it
``build_algo`` starts a local one.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

ENV_NAME = "swarm_decision_learnable_v0"
SHARED = "shared"  # the one module every robot maps to


def make_rllib_env(env_config: Mapping[str, Any]) -> Any:
    """Build the RLlib multi-agent env: ``LearnableSwarmEnv(**env_config)`` behind the adapter.

    Args:
        env_config: Keywords of ``LearnableSwarmEnv`` (wrapper options and env
            keywords), plus an optional ``sizes`` list: the env of RLlib's
            env runner k and vector slot v gets ``n_robots = sizes[(k + v) %
            len(sizes)]`` (RLlib's ``EnvContext`` carries k and v), so
            runners train on a mix of swarm sizes.
    """
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv

    from swarm_decision_env.training.wrappers import LearnableSwarmEnv

    kwargs = dict(env_config)
    sizes = kwargs.pop("sizes", None)
    if sizes:
        slot = getattr(env_config, "worker_index", 0) + getattr(env_config, "vector_index", 0)
        kwargs["n_robots"] = int(list(sizes)[slot % len(sizes)])
    return ParallelPettingZooEnv(LearnableSwarmEnv(**kwargs))


def _shared(agent_id: Any, *args: Any, **kwargs: Any) -> str:
    return SHARED


def ppo_config(
    env_config: Mapping[str, Any],
    *,
    env_runners: int = 0,
    train_batch_size: int = 4000,
    minibatch_size: int = 1000,
    num_epochs: int = 4,
    lr: float = 5e-4,
    gamma: float = 0.98,
    net_arch: tuple[int, ...] = (64, 64),
    seed: int = 0,
) -> Any:
    """Return an RLlib ``PPOConfig`` with one module shared by every robot.

    Args:
        env_config: Keywords of ``LearnableSwarmEnv``.
        env_runners: Remote env runners (0: sample in the driver).
        train_batch_size: Robot-decisions per training iteration (RLlib counts
            agent steps: one per robot per wrapper step).
        minibatch_size: SGD mini-batch size.
        num_epochs: Passes over each batch.
        lr: Learning rate.
        gamma: Discount per decision.
        net_arch: Hidden layers of the shared module.
        seed: RLlib's seed (envs and module).
    """
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
    from ray.tune.registry import register_env

    register_env(ENV_NAME, make_rllib_env)
    return (
        PPOConfig()
        .environment(ENV_NAME, env_config=dict(env_config))
        .framework("torch")
        .env_runners(num_env_runners=env_runners)
        .multi_agent(
            policies={SHARED}, policy_mapping_fn=_shared, count_steps_by="agent_steps"
        )  # batches count robot-decisions, as the SB3 path does
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=list(net_arch)))
        .training(
            train_batch_size_per_learner=train_batch_size, minibatch_size=minibatch_size,
            num_epochs=num_epochs, lr=lr, gamma=gamma,
        )  # fmt: skip
        .debugging(seed=seed)
    )
