"""A trained model as a :class:`~swarm_decision_env.baselines.policy.SwarmPolicy`.

``make("learned", path="runs/ppo/model.zip")`` (or ``LearnedPolicy(path)``)
reads the model's weights and the ``config.toml`` beside it, rebuilds the
network from that config (no code in the model file runs: see
:mod:`swarm_decision_env.training.model_file`), and acts through the
same :class:`~swarm_decision_env.training.modes.Controller` as the training
wrapper: the same features, the same decision period, the same decoding into
the env's action. ``run_episode`` and the study's sweep run it like any
scripted baseline, on the raw env at any swarm size.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from swarm_decision_env.baselines.policy import SwarmPolicy
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.spaces.observation import ObservationLayout
from swarm_decision_env.training.config import TrainConfig
from swarm_decision_env.training.features import FeatureLayout
from swarm_decision_env.training.model_file import ModelFileError, build_network, config_beside
from swarm_decision_env.training.modes import Controller, action_space
from swarm_decision_env.training.train import CONFIG_FILE


class LearnedPolicy(SwarmPolicy):
    """A PPO model acting for every robot with one shared network.

    Args:
        path: The model file (``model.zip``, or a checkpoint in the run folder).
        config: The run's config file (default: ``config.toml`` beside the
            model, or in its parent folder for checkpoints).
        deterministic: Take the most likely action instead of sampling. Off by
            default: every robot runs the same network on the same features at
            the start (all in the nest, nothing sampled yet), so the argmax
            makes them all act alike, and with the opinion head that means all
            declaring the same zone on the first tick (see docs/training.md,
            pitfalls). Sampling, seeded by the episode seed, breaks the
            symmetry as it did in training.

    Attributes:
        network: The rebuilt ``ActorCriticPolicy`` holding the file's weights.
        features_space: The feature space the network reads.

    Raises:
        ModelFileError: If the model file or its config cannot be used (not an
            SB3 zip, weights that are not plain tensors or do not fit the
            config's network, spaces that differ from the config's).

    Process-wide side effects (torch keeps both globally): the constructor
    sets torch's CPU thread count to the run's ``torch_threads``, and
    ``reset(seed=s)`` seeds torch's global generator, the one SB3's
    ``predict`` samples from, which is what makes a seeded episode repeat.
    """

    name = "learned"

    def __init__(
        self, path: str | Path, config: str | Path | None = None, deterministic: bool = False
    ) -> None:
        super().__init__()
        import torch

        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"model file {path} does not exist (path=)")
        if config is None:
            config = config_beside(path)
            if config is None:
                raise FileNotFoundError(f"no {CONFIG_FILE} beside {path}: pass config=")
        try:
            self.config = TrainConfig.load(config)
        except (OSError, ValueError, TypeError) as exc:
            raise ModelFileError(f"training config {config} of model {path}: {exc}") from None
        torch.set_num_threads(self.config.torch_threads)
        w = self.config.wrapper
        self.controller = Controller(w["mode"], w["decision_period"], w["samples"], w["avoidance"])
        keys = self.config.pinned().env["stigmergy_keys"]
        self.features_space = FeatureLayout(keys).space()
        self.network = build_network(
            path, self.features_space, action_space(w["mode"]), list(self.config.ppo["net_arch"])
        )
        self.deterministic = deterministic
        self._started = False

    def reset(
        self, agents: Sequence[str], layout: ObservationLayout, seed: int | None = None
    ) -> None:
        """Start an episode (the network's own sampling is seeded by ``seed``)."""
        super().reset(agents, layout, seed)
        width = FeatureLayout(layout.keys).size
        if width != self.features_space.shape[0]:
            raise ValueError(
                f"the env has stigmergy_keys={layout.keys} ({width} features per robot), but "
                f"the model was trained on {self.features_space.shape[0]} features: run it "
                "with the stigmergy_keys of its training config"
            )
        if seed is not None:
            import torch

            torch.manual_seed(seed)
        self._started = False

    def act(self, observations: np.ndarray) -> SwarmAction:
        """Update every robot's features; decide when due; decode this tick's action."""
        ctrl = self.controller
        if not self._started:
            ctrl.reset(self.layout, observations)
            self._started = True
        else:
            ctrl.observe(observations)
        if ctrl.due():
            actions, _ = self.network.predict(ctrl.features, deterministic=self.deterministic)
            ctrl.decide(actions)
        return ctrl.act()


def make_learned(path: str, config: str | None = None, deterministic: bool = False) -> SwarmPolicy:
    """Build ``"learned"`` for the policy registry: a trained model file.

    Declared as the entry point ``learned`` of the group
    ``swarm_decision_env.policies`` (``pyproject.toml``), so
    ``make("learned", path=...)`` works without importing ``training`` first.

    Args:
        path: The model file (``model.zip`` of a training run).
        config: Its training config; by default the ``config.toml`` beside it.
        deterministic: Act on the network's most likely action instead of sampling.
    """
    return LearnedPolicy(path, config=config, deterministic=deterministic)
