"""Training learned policies: the learnable wrapper, PPO with parameter sharing, the loader.

Installed as ``swarm_decision_env.training`` (see ``docs/training.md``)::

    from swarm_decision_env.training import LearnableSwarmEnv, TrainConfig
    from swarm_decision_env.training.train import train

    env = LearnableSwarmEnv(n_robots=12)          # or LearnableSwarmEnv(an_env)
    model_path = train(TrainConfig.load("training/configs/small.toml"))

The names are imported on first use: the wrapper, the features and the
config need only the core package; :func:`make_vec_env`, :func:`build_model`
and :class:`LearnedPolicy` need the ``train`` extra (stable-baselines3,
torch). The module :mod:`.train` holds ``train`` itself.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "LearnableSwarmEnv": "wrappers",
    "TrainConfig": "config",
    "FeatureLayout": "features",
    "FeatureTracker": "features",
    "Controller": "modes",
    "action_space": "modes",
    "make_vec_env": "vec",
    "SwarmVecEnv": "swarm_vec",
    "build_model": "train",
    "LearnedPolicy": "learned",
    "evaluate": "compare",
    "table": "compare",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{module}"), name)


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])
