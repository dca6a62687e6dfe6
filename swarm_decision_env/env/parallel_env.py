"""The PettingZoo ParallelEnv of the study's collective decision task."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle, seeding
from pettingzoo import ParallelEnv

from swarm_decision_env.batched.group_tick import EnvTick, supports_world
from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.core.constants import OPINION_NAMES, ZONE_NAMES
from swarm_decision_env.spaces.actions import SwarmAction, action_space
from swarm_decision_env.spaces.observation import ObservationLayout, fill_observations
from swarm_decision_env.spaces.state import StateLayout
from swarm_decision_env.tasks.decision import DecisionTask
from swarm_decision_env.tasks.metrics import MetricsTracker, total
from swarm_decision_env.tasks.scenarios import task_for
from swarm_decision_env.world.placement import start_poses
from swarm_decision_env.world.simulator import World


@dataclass
class BatchStep:
    """The outcome of one tick for all robots, as arrays (see ``step_batch``).

    Attributes:
        observations: float32, shape (N, D); rows follow ``possible_agents``.
        rewards: Team reward, the same for every robot.
        terminated: True when every robot declares the same zone.
        truncated: True when ``max_cycles`` ticks have passed without that.
        avoiding: The avoidance predicate of each robot this tick, shape (N,).
        contact: Physical contact of each robot this tick, shape (N,).
        conflicts: Cumulative stigmergy conflicts of each robot, shape (N,).
        opinion: Declared opinions (0 undecided, 1 A, 2 B), shape (N,).
        zone: Ground-truth zone (0 nest, 1 A, 2 B), shape (N,).
        position: Ground-truth positions, shape (N, 2).
        heading: Ground-truth headings in radians, shape (N,).
        episode: The episode metrics on the last tick, else None.
    """

    observations: np.ndarray
    rewards: float
    terminated: bool
    truncated: bool
    avoiding: np.ndarray
    contact: np.ndarray
    conflicts: np.ndarray
    opinion: np.ndarray
    zone: np.ndarray
    position: np.ndarray
    heading: np.ndarray
    episode: dict[str, Any] | None


class SwarmDecisionEnv(ParallelEnv, EzPickle):
    """The study's collective decision task as a PettingZoo ParallelEnv.

    ## Description

    N Khepera IV robots start in the nest of a 4 m x 4 m arena (zone B, y < -1 |
    nest | zone A, y > 1) and must agree on the zone whose floor has the larger
    fill ratio of white tiles, as in Soma et al., "Congestion and Scalability
    in Robot Swarms: a Study on Collective Decision Making". Robots sense with
    8 proximity, 8 light and 4 ground sensors, hear the zone beacons, talk over
    a range-limited radio with a 75-byte packet per tick and share a virtual
    stigmergy table. The env measures movement congestion (time avoiding
    collisions, contacts) and communication congestion (stigmergy conflicts,
    radio bytes sent). One step is one 0.1 s control tick.

    ## Action Space

    Per robot a ``Dict`` (see :mod:`swarm_decision_env.spaces.actions`): ``move``
    Box(-1, 1, (2,)) goal vector in the robot frame times max speed, driven
    as Buzz ``goto``; ``broadcast`` Discrete(3) (none / tag A / tag B) with
    ``belief`` Box(0, 1, (1,)); ``put`` MultiBinary(K) with ``put_value``
    Box(0, 1, (K,)); ``get`` MultiBinary(K); ``opinion`` Discrete(3)
    (undecided / A / B). Out-of-range values are clipped; NaN or inf raises
    ``ValueError`` naming the robot. Nothing else is guessed: non-numbers
    (``TypeError``), other shapes (``ValueError``), unknown agents or keys
    (``KeyError``) are refused by name, and ``step`` before ``reset`` or after
    the episode ended raises ``RuntimeError`` (see :mod:`swarm_decision_env.spaces.actions`).

    ## Observation Space

    Per robot a float32 Box of size 27 + 3 K (33 with the default K = 2):

    | index | field | meaning | min | max |
    | --- | --- | --- | --- | --- |
    | 0-7 | proximity | infrared readings, sensor i at i * 45 deg | 0 | 1 |
    | 8-15 | light | light sensor readings | 0 | 1 |
    | 16-19 | ground | ground readings, 1 white, 0 black, 0.5 nest | 0 | 1 |
    | 20-22 | beacon | one-hot: none (nest), zone A, zone B | 0 | 1 |
    | 23-24 | radio_count | broadcasts heard this tick tagged A, B | 0 | N - 1 |
    | 25-26 | radio_mean | mean value of those broadcasts | 0 | 1 |
    | 27-28 | stig_known | replica holds key k | 0 | 1 |
    | 29-30 | stig_value | replica value of key k | 0 | 1 |
    | 31-32 | stig_timestamp | replica Lamport timestamp of key k | 0 | 2^31 |

    Use :class:`swarm_decision_env.spaces.observation.ObservationLayout` (the env's
    ``layout`` attribute) to read fields by name. With
    ``privileged_observations=True`` four more fields follow: x, y, cos, sin.

    ## Global State

    ``state()`` returns a float32 vector in ``state_space`` for centralised
    critics: per robot position, heading, velocity, turn rate, declared
    opinion, zone and stigmergy replica, then the floor qualities, the time
    and a summary of the replicas (see :mod:`swarm_decision_env.spaces.state`; the
    env's ``state_layout`` names the fields). No robot observes it.

    ## Rewards

    A team reward, the same for every robot, each tick: ``reward_time``
    (-0.01) + ``reward_avoidance`` * (robots avoiding) / N +
    ``reward_conflict`` * (new conflicts) / N + ``reward_radio_byte`` *
    (bytes sent) / N, plus ``reward_correct`` (+10) on the tick of a correct
    consensus or ``reward_wrong`` (-10) on a wrong one (neither when
    ``rho_a == rho_b``: no zone is better, the episode info's ``correct`` is
    None). The congestion terms default to 0.

    ## Starting State

    Robots are placed without overlap, uniformly in x in [-1.9, 1.9],
    y in [-0.9, 0.9] (or normally around the nest centre), headings uniform;
    every opinion undecided, every stigmergy key unknown. ``reset(options=
    {"positions": (N, 2), "headings": (N,)})`` starts them at given poses.

    ## Episode End

    - Termination: every robot declares the same zone (A or B); with a
      scenario (``docs/scenarios.md``) every voter, and with site changes
      only on the better site after the last change.
    - Truncation: ``max_cycles`` ticks (60 000 = 6 000 s) pass first.

    ## Arguments

    All keywords of :class:`swarm_decision_env.config.env_config.EnvConfig` (name, type,
    default and meaning are documented there and in ``docs/environment.md``),
    e.g. ``n_robots`` (int, 20), ``comm_range`` (float, 0.8), ``rho_a``
    (0.9), ``rho_b`` (0.1), ``floor`` ("bernoulli"), ``tile_size`` (0.1),
    ``placement`` ("uniform"), ``packet_bytes`` (75), ``packet_loss`` (0.0),
    ``max_cycles`` (60 000), ``physics_substeps`` (10), ``render_mode`` (None).
    An unknown keyword is a ``TypeError``, a bad value a ``ValueError`` naming it.

    ## Version History

    - v0: initial release.
    """

    metadata = {
        "render_modes": ["human", "rgb_array"],
        "render_fps": 10,
        "name": "swarm_decision_v0",
    }

    def __init__(self, task: type[DecisionTask] | None = None, **kwargs: Any) -> None:
        """Build the env; see :class:`EnvConfig` for every keyword.

        Args:
            task: The decision task's class (a :class:`DecisionTask`
                subclass, built with the config); None picks the study's task,
                or the scenario task when a scenario keyword is set
                (:func:`swarm_decision_env.tasks.scenarios.task_for`).
            **kwargs: The env keywords of :class:`EnvConfig`.
        """
        EzPickle.__init__(self, task=task, **kwargs)
        self.config = EnvConfig.from_kwargs(**kwargs)
        cfg = self.config
        task_class = task_for(cfg) if task is None else task
        if not (isinstance(task_class, type) and issubclass(task_class, DecisionTask)):
            raise TypeError(f"task must be a DecisionTask subclass, got {task_class!r}")
        self.task: DecisionTask = task_class(cfg)
        self.render_mode = cfg.render_mode
        self.possible_agents = [f"robot_{i}" for i in range(cfg.n_robots)]
        self._agent_names = frozenset(self.possible_agents)
        self.agents: list[str] = []
        self.layout = ObservationLayout(
            keys=cfg.stigmergy_keys,
            n_robots=cfg.n_robots,
            privileged=cfg.privileged_observations,
            arena_half=cfg.arena_size / 2.0,
        )
        self.state_layout = StateLayout(
            n_robots=cfg.n_robots,
            keys=cfg.stigmergy_keys,
            arena_half=cfg.arena_size / 2.0,
            max_speed=cfg.max_speed,
            ticks_per_second=cfg.ticks_per_second,
        )
        self._obs_offsets = self.layout.kernel_offsets()
        self.state_space = self.state_layout.space()
        self._np_random, _ = seeding.np_random(None)
        self.world: World | None = None
        self._renderer: Any = None
        self._last: BatchStep | None = None
        self._displacement = np.zeros((cfg.n_robots, 2))
        self._heading_change = np.zeros(cfg.n_robots)
        self._observation_spaces: dict[str, spaces.Box] = {}
        self._action_spaces: dict[str, spaces.Dict] = {}
        # step_validated's one-call tick (group_tick.EnvTick), built at the first
        # step of an episode where group_tick.supports_world the env; False: not this episode.
        self._fused: EnvTick | Literal[False] | None = None

    # One space object per agent, as PettingZoo asks, cached on the instance:
    # functools.cache on a method would keep every env (and its world) alive.
    def observation_space(self, agent: str) -> spaces.Box:
        """Return the observation space of ``agent``.

        Raises:
            KeyError: If ``agent`` is not one of ``possible_agents``.
        """
        self._check_agent(agent)
        space = self._observation_spaces.get(agent)
        if space is None:
            space = self._observation_spaces[agent] = self.layout.space()
        return space

    def action_space(self, agent: str) -> spaces.Dict:
        """Return the action space of ``agent``.

        Raises:
            KeyError: If ``agent`` is not one of ``possible_agents``.
        """
        self._check_agent(agent)
        space = self._action_spaces.get(agent)
        if space is None:
            space = self._action_spaces[agent] = action_space(self.config.stigmergy_keys)
        return space

    def _check_agent(self, agent: str) -> None:
        if agent not in self._agent_names:
            n = self.config.n_robots
            raise KeyError(f"unknown agent {agent!r}: agents are robot_0 ... robot_{n - 1}")

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """Start an episode; ``seed`` fixes placement, floor and packet loss."""
        batch = self.reset_batch(seed=seed, options=options)
        return self._obs_dict(batch), self._info_dicts(batch)

    @property
    def tracker(self) -> MetricsTracker | None:
        """The episode's metrics so far (the task's tracker); None before ``reset()``."""
        return self.task.tracker if self.world is not None else None

    def reset_batch(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> BatchStep:
        """Start an episode and return the first observations as arrays.

        Args:
            seed: Seeds the env's generator (placement, floor, packet loss).
            options: ``{"positions": (N, 2), "headings": (N,)}`` starts the
                robots at these poses instead of a random placement (headings
                default to 0); see :func:`swarm_decision_env.world.placement.start_poses`.
        """
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
                raise TypeError(f"seed must be an int >= 0 or None, got {type(seed).__name__} "
                                f"{seed!r}")  # fmt: skip
            if seed < 0:
                raise ValueError(f"seed={seed} is out of range: allowed an int >= 0 or None")
            self._np_random, _ = seeding.np_random(int(seed))
        poses = start_poses(self.config.n_robots, self.config.arena_size, options)
        self.world = World(self.config, self._np_random, poses)
        self.task.reset(self.world, self._np_random)
        self._fused = None  # decided at the episode's first step
        self.agents = list(self.possible_agents)
        n = self.config.n_robots
        self._displacement = np.zeros((n, 2))
        self._heading_change = np.zeros(n)
        batch = self._batch(
            opinions=np.zeros(n, np.int8), rewards=0.0, terminated=False, truncated=False,
            avoid=self.world.readings.avoiding, episode=None,
        )  # fmt: skip
        self._last = batch
        if self.render_mode == "human":
            self.render()
        return batch

    def step(
        self, actions: dict[str, Any]
    ) -> tuple[
        dict[str, np.ndarray],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """Advance one tick with every live robot's action dict.

        Raises:
            RuntimeError: Before ``reset()`` or after the episode ended.
            TypeError, KeyError, ValueError: For a malformed action (see
                :mod:`swarm_decision_env.spaces.actions`), naming the agent and field.
        """
        self._check_live()
        agents = self.agents
        batch = self.step_batch(SwarmAction.from_dicts(actions, agents))
        obs = self._obs_dict(batch)
        infos = self._info_dicts(batch)
        rewards = dict.fromkeys(agents, batch.rewards)
        terminations = dict.fromkeys(agents, batch.terminated)
        truncations = dict.fromkeys(agents, batch.truncated)
        if batch.terminated or batch.truncated:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def step_batch(self, action: SwarmAction) -> BatchStep:
        """Advance one tick with all robots' actions as arrays (no dicts).

        The fast path for vectorised policies: the same tick as :meth:`step`.

        Args:
            action: One row per robot, in ``possible_agents`` order.

        Returns:
            The tick's outcome as arrays.
        """
        self._check_live()
        assert self.world is not None
        if not isinstance(action, SwarmAction):
            raise TypeError(
                f"step_batch() takes a SwarmAction, got {type(action).__name__}: use step() "
                "for a dict of per-agent actions"
            )
        keys = self.config.stigmergy_keys
        return self.step_validated(action.validated(self.possible_agents, keys))

    def step_validated(self, action: SwarmAction) -> BatchStep:
        """:meth:`step_batch` for an action that :meth:`SwarmAction.validated` returned.

        The vector env validates all its copies' actions at once and steps
        each copy with its rows through this method; anything else should
        call :meth:`step_batch`, which checks and clips first.

        Raises:
            RuntimeError: Before ``reset()`` or after the episode ended.
        """
        self._check_live()
        world = self.world
        assert world is not None
        if action.move.shape != (self.config.n_robots, 2):  # the kernels do not check bounds
            raise ValueError(
                f"step_validated() takes one row per robot: move has shape {action.move.shape}, "
                f"expected ({self.config.n_robots}, 2)"
            )
        if self._fused is None:  # the episode's first step: can its tick be one call?
            self._fused = EnvTick(self) if supports_world(self) else False
        fused = self._fused
        if fused is not False and fused.study_task:
            return self._step_study_fused(fused, action)
        # Any other task (or no one-call tick) begins and ends the tick here, around
        # the world's tick: one compiled call where it can be, else World.step.
        action = self.task.begin_tick(world, action)
        conflicts_before = total(world.replicas.conflicts)
        position_before = world.positions.copy()
        heading_before = world.headings.copy()
        if fused is False:
            world.step(action)
        else:
            fused.step(action)
        self._displacement = world.positions - position_before
        self._heading_change = world.headings - heading_before
        avoid = world.readings.avoiding
        verdict = self.task.end_tick(world, action, avoid, conflicts_before)
        if verdict.episode is not None:
            self.agents = []
        batch = self._batch(
            action.opinion, verdict.reward, verdict.terminated, verdict.truncated, avoid,
            verdict.episode,
        )  # fmt: skip
        self._last = batch
        if self.render_mode == "human":
            self.render()
        return batch

    def _step_study_fused(self, fused: EnvTick, action: SwarmAction) -> BatchStep:
        # The study's task ends the tick inside the one compiled call (it has no
        # begin_tick events and records nothing of its own), which also packs the
        # observations: the same kernels, task and packing in the same order as the
        # path above (bit for bit, tested). Privileged fields are packed here.
        world = self.world
        assert world is not None
        position_before, heading_before = world.positions, world.headings  # replaced, not written
        reward, terminated, truncated = fused.step(action)
        self._displacement = world.positions - position_before
        self._heading_change = world.headings - heading_before
        episode = None
        if terminated or truncated:
            episode = self.task.summary(world)
            self.agents = []
        packed = not self.config.privileged_observations
        batch = self._batch(
            action.opinion, reward, terminated, truncated, world.readings.avoiding, episode,
            observations=fused.obs.copy() if packed else None,
        )  # fmt: skip
        self._last = batch
        if self.render_mode == "human":
            self.render()
        return batch

    def _check_live(self) -> None:
        if self.world is None:
            raise RuntimeError("call reset() before step()")
        if not self.agents:
            raise RuntimeError("the episode has ended: call reset() to start a new one")

    def _batch(
        self, opinions: np.ndarray, rewards: float, terminated: bool, truncated: bool,
        avoid: np.ndarray, episode: dict[str, Any] | None,
        observations: np.ndarray | None = None,
    ) -> BatchStep:  # fmt: skip
        # observations: already packed (the one-call tick), else packed here.
        assert self.world is not None
        world = self.world
        return BatchStep(
            observations=self._observe() if observations is None else observations,
            rewards=float(rewards),
            terminated=terminated,
            truncated=truncated,
            avoiding=avoid,
            contact=world.readings.contact,
            conflicts=world.replicas.conflicts.copy(),
            opinion=np.asarray(opinions, np.int8).copy(),
            zone=world.zones(),
            position=world.positions.copy(),
            heading=world.headings.copy(),
            episode=episode,
        )

    def _observe(self) -> np.ndarray:
        assert self.world is not None
        world = self.world
        r = world.readings
        rep = world.replicas
        obs = np.empty((self.config.n_robots, self.layout.size), np.float32)
        fill_observations(obs, self._obs_offsets, r.proximity, r.light, r.ground, r.beacon,
                          world.radio.heard, rep.known, rep.value, rep.ts)  # fmt: skip
        if self.config.privileged_observations:
            pos = world.positions
            obs[:, self.layout.slices["privileged"]] = np.column_stack(
                [pos, np.cos(world.headings), np.sin(world.headings)]
            )
        return obs

    def _obs_dict(self, batch: BatchStep) -> dict[str, np.ndarray]:
        return dict(zip(self.possible_agents, batch.observations, strict=True))

    def _info_dicts(self, batch: BatchStep) -> dict[str, dict[str, Any]]:
        opinion_names = OPINION_NAMES
        zone_names = ZONE_NAMES
        infos = {
            agent: {
                "avoiding": a,
                "contact": c,
                "conflicts": k,
                "opinion": opinion_names[o],
                "zone": zone_names[z],
                "position": p,
                "heading": h,
            }
            for agent, a, c, k, o, z, p, h in zip(
                self.possible_agents,
                batch.avoiding.tolist(),
                batch.contact.tolist(),
                batch.conflicts.tolist(),
                batch.opinion.tolist(),
                batch.zone.tolist(),
                batch.position,
                batch.heading.tolist(),
                strict=True,
            )
        }
        roles = self.task.roles()
        if roles is not None:
            for info, role in zip(infos.values(), roles, strict=True):
                info["role"] = role
        extra = self.task.info()
        if extra:
            for info in infos.values():
                info.update(extra)
        if batch.episode is not None:
            for info in infos.values():
                info["episode"] = dict(batch.episode)
        return infos

    def state(self) -> np.ndarray:
        """Return the global state, a float32 vector in ``state_space``.

        For centralised critics; the layout is :attr:`state_layout`
        (:mod:`swarm_decision_env.spaces.state`).

        Raises:
            RuntimeError: Before the first ``reset()``.
        """
        world, tracker, last = self.world, self.tracker, self._last
        if world is None or tracker is None or last is None:
            raise RuntimeError("call reset() before state()")
        cfg = self.config
        return self.state_layout.build(
            position=last.position,
            heading=last.heading,
            displacement=self._displacement,
            heading_change=self._heading_change,
            opinion=last.opinion,
            zone=last.zone,
            known=world.replicas.known,
            value=world.replicas.value,
            rho=self.task.fill_ratios(),
            time_fraction=tracker.ticks / cfg.max_cycles,
        )

    def render(self) -> np.ndarray | None:
        """Draw the arena: ``rgb_array`` returns an image, ``human`` shows a window."""
        if self.render_mode is None:
            return None
        if self.world is None:
            raise RuntimeError("call reset() before render()")
        from swarm_decision_env.env.rendering import Renderer

        if self._renderer is None:
            self._renderer = Renderer(self.config, self.render_mode)
        last = self._last
        opinions = last.opinion if last is not None else np.zeros(self.config.n_robots, np.int8)
        return self._renderer.draw(self.world, opinions, self.task.roles())

    def close(self) -> None:
        """Close the render window, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    @property
    def np_random(self) -> np.random.Generator:
        """The env's only random generator."""
        return self._np_random
