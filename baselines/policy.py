"""One policy interface for everything that acts: scripted and learned alike.

A :class:`SwarmPolicy` acts for every robot of one swarm. It is reset at the
start of an episode with the agent names and the observation layout (never
the env, its config or its infos), then maps the observations of all robots
to their actions. Two equivalent entry points:

- :meth:`SwarmPolicy.act`: observations as one (N, D) array, rows in agent
  order, to a :class:`~swarm_decision_env.spaces.actions.SwarmAction` (the fast path,
  used with ``env.unwrapped.step_batch``);
- :meth:`SwarmPolicy.predict`: Stable-Baselines3's signature on PettingZoo
  dicts, ``predict(observation, state=None, episode_start=None,
  deterministic=True) -> (actions, state)``.

Each robot's memory lives in the policy as arrays over robots; a robot's
action must depend only on its own observation history.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.spaces.observation import ObservationLayout


def robot_ids(agents: Sequence[str]) -> np.ndarray:
    """Return the integer id of each agent name ``robot_<id>``."""
    return np.array([int(a.rsplit("_", 1)[1]) for a in agents], np.int64)


class SwarmPolicy(ABC):
    """Base class of swarm policies.

    Attributes:
        name: Registry name of the policy (``baselines.make`` key).
        agents: Agent names of the current episode, set by :meth:`reset`.
        layout: Observation layout of the current episode.
    """

    name: str = "policy"

    def __init__(self) -> None:
        self.agents: list[str] = []
        self.ids = np.zeros(0, np.int64)
        self.layout = ObservationLayout(keys=2, n_robots=1)
        self.rng = np.random.default_rng(0)

    def reset(
        self, agents: Sequence[str], layout: ObservationLayout, seed: int | None = None
    ) -> None:
        """Start an episode.

        Args:
            agents: Agent names (``robot_<id>``), in observation row order.
            layout: The env's observation layout (field names and sizes).
            seed: Seed of the policy's own generator (stochastic policies).
        """
        self.agents = list(agents)
        self.ids = robot_ids(self.agents)
        self.layout = layout
        self.rng = np.random.default_rng(seed)

    @property
    def n(self) -> int:
        """Number of robots."""
        return len(self.agents)

    @abstractmethod
    def act(self, observations: np.ndarray) -> SwarmAction:
        """Return every robot's action from every robot's own observation.

        Args:
            observations: float32 array (N, D), one row per robot in agent order.
        """

    def predict(
        self,
        observation: Mapping[str, np.ndarray],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[dict[str, dict[str, Any]], Any]:
        """SB3-style entry point on PettingZoo dicts (memory is kept inside).

        Raises:
            RuntimeError: If :meth:`reset` has not started an episode.
        """
        if not self.agents:
            raise RuntimeError(
                "call reset(agents, layout) before predict(): the policy does not know "
                "the agents yet"
            )
        obs = np.asarray([observation[a] for a in self.agents], np.float32)
        return self.act(obs).to_dicts(self.agents), state


class RandomPolicy(SwarmPolicy):
    """Uniformly random actions: the floor any strategy should beat."""

    name = "random"

    def act(self, observations: np.ndarray) -> SwarmAction:
        """Draw every robot's action from the policy's own generator."""
        n, k = self.n, self.layout.keys
        rng = self.rng
        return SwarmAction(
            move=rng.uniform(-1.0, 1.0, (n, 2)),
            broadcast=rng.integers(0, 3, n),
            belief=rng.random(n),
            put=rng.random((n, k)) < 0.5,
            put_value=rng.random((n, k)),
            get=rng.random((n, k)) < 0.5,
            opinion=rng.integers(0, 3, n),
        )
