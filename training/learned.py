"""A trained model as a :class:`~swarm_decision_env.baselines.policy.SwarmPolicy`.

``make("learned", path="runs/ppo/model.zip")`` (or ``LearnedPolicy(path)``)
loads the PPO model and the ``config.toml`` beside it, and acts through the
same :class:`~swarm_decision_env.training.modes.Controller` as the training
wrapper: the same features, the same decision period, the same decoding into
the env's action. ``run_episode`` and the study's sweep run it like any
scripted baseline, on the raw env at any swarm size.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from swarm_decision_env.actions import SwarmAction
from swarm_decision_env.baselines.policy import SwarmPolicy
from swarm_decision_env.observation import ObservationLayout
from swarm_decision_env.training.config import TrainConfig
from swarm_decision_env.training.modes import Controller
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
        from stable_baselines3 import PPO

        path = Path(path)
        if config is None:
            candidates = [path.parent / CONFIG_FILE, path.parent.parent / CONFIG_FILE]
            found = [c for c in candidates if c.exists()]
            if not found:
                raise FileNotFoundError(f"no {CONFIG_FILE} beside {path}: pass config=")
            config = found[0]
        self.config = TrainConfig.load(config)
        torch.set_num_threads(self.config.torch_threads)
        self.model = PPO.load(path, device="cpu")
        w = self.config.wrapper
        self.controller = Controller(w["mode"], w["decision_period"], w["samples"], w["avoidance"])
        self.deterministic = deterministic
        self._started = False

    def reset(
        self, agents: Sequence[str], layout: ObservationLayout, seed: int | None = None
    ) -> None:
        """Start an episode (the network's own sampling is seeded by ``seed``)."""
        super().reset(agents, layout, seed)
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
            actions, _ = self.model.predict(ctrl.features, deterministic=self.deterministic)
            ctrl.decide(actions)
        return ctrl.act()
