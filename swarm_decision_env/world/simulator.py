"""The simulator core: physics, sensors, radio and stigmergy, with no task logic.

:class:`World` advances the robots' world by one 0.1 s tick given all robots'
actions, and reads every robot's sensors. It knows nothing of rewards,
termination or agent names; :mod:`swarm_decision_env.env.parallel_env` adds those.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.core.constants import WHEEL_DISTANCE
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.world.arena import Arena, Floor
from swarm_decision_env.world.comms.radio import SWARM_LIST_PERIOD, Radio, beacon_budget
from swarm_decision_env.world.comms.stigmergy import (
    CONFLICT_HANDLERS,
    KEEP_LOCAL_SUFFIX,
    Replicas,
    builtin_index,
)
from swarm_decision_env.world.physics.backends import make_physics
from swarm_decision_env.world.placement import place_robots
from swarm_decision_env.world.sensing.avoidance import avoiding_rows
from swarm_decision_env.world.sensing.sensors import SENSING_REACH, occluder_reach, sense_kernel
from swarm_decision_env.world.tick_kernels import (
    begin_world_tick,
    finish_world_tick,
    hear_and_sense,
    links_and_packets,
)

_NO_MASK = np.zeros(0, np.bool_)  # no silent or deaf radio nodes


@dataclass
class Readings:
    """Every robot's sensor readings after a tick.

    Attributes:
        proximity: Infrared readings, shape (N, 8).
        light: Light readings, shape (N, 8).
        ground: Ground readings, shape (N, 4).
        beacon: Zone of the beacon heard (0 none, 1 A, 2 B), shape (N,).
        contact: Physical contact with a robot or a wall, shape (N,).
        avoiding: The study's avoidance predicate on ``proximity``, shape (N,)
            (:func:`swarm_decision_env.world.sensing.avoidance.avoiding`).
        zone: Ground-truth zone of each robot (0 nest, 1 A, 2 B), shape (N,).
    """

    proximity: np.ndarray
    light: np.ndarray
    ground: np.ndarray
    beacon: np.ndarray
    contact: np.ndarray
    avoiding: np.ndarray
    zone: np.ndarray


class World:
    """One episode's world.

    Args:
        config: The validated env config.
        rng: The env's generator: placement, floor, packet loss all draw from it.
        poses: Start ``(positions (N, 2), headings (N,))``, already validated
            (:func:`swarm_decision_env.world.placement.start_poses`); None draws a
            random placement in the nest.
    """

    def __init__(
        self,
        config: EnvConfig,
        rng: np.random.Generator,
        poses: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """Place the robots and build the physics, radio and replicas."""
        self.config = config
        self.rng = rng
        self.arena = Arena.from_config(config)
        self.floor = Floor(config, self.arena)
        self.floor.reset(rng)
        n = config.n_robots
        if poses is None:
            poses = place_robots(n, config.arena_size, config.placement, config.placement_std, rng)
        positions, headings = poses
        self.physics = make_physics(
            config.physics, positions, headings, self.arena.half, config.physics_substeps
        )
        quirks = config.active_quirks
        self.light_quirk = "light_index" in quirks
        self.inside_miss = "proximity_inside_miss" in quirks
        self.sensing_reach = max(SENSING_REACH, occluder_reach(self.arena.half))
        self.no_tiles = np.zeros((0, 0))
        handler = config.conflict_handler
        if isinstance(handler, str):
            if "keep_local_on_equal" in quirks:
                handler += KEEP_LOCAL_SUFFIX
            handler = CONFLICT_HANDLERS[handler]
        # Radio nodes: the robots, then (beacon_relay) the beacons, which relay
        # the stigmergy at their own range in the room their zone broadcast leaves.
        self.relays = self.arena.beacons.shape[0] if config.beacon_relay else 0
        nodes = n + self.relays
        self.stigmergy = Replicas(nodes, config.stigmergy_keys, handler)
        self.replicas = self.stigmergy.head(n) if self.relays else self.stigmergy
        self.radio = Radio(nodes, config.stigmergy_keys, config.packet_bytes, config.packet_loss)
        # The built-in conflict handler's row (finish_world_tick's delivery), None: custom.
        self.handler_index = builtin_index(self.stigmergy.delivery)
        self.node_ranges = np.full(nodes, float(config.comm_range))
        self.node_ranges[n:] = self.arena.beacon_range
        # step's radio node positions: the robots' rows are rewritten each tick,
        # the beacons' stay (node_positions returns a fresh array instead).
        self.node_buffer = np.concatenate([positions, self.arena.beacons]) if self.relays else None
        self.relay_budgets = np.array(  # the beacons' byte budget, by tick modulo its period
            [beacon_budget(t, config.packet_bytes) for t in range(SWARM_LIST_PERIOD)], np.int64
        )
        self.ticks = 0
        self.turning = np.zeros(n, np.int8)
        self.silent: np.ndarray | None = None  # robots whose radio sends nothing (a task sets it)
        self.deaf: np.ndarray | None = None  # robots whose radio hears nothing
        self.readings = self.sense()

    def move_robots(self, positions: np.ndarray, headings: np.ndarray) -> None:
        """Put every robot at new poses mid-episode and read the sensors there.

        The physics is rebuilt with bodies at rest at these poses; the radio
        queues, stigmergy replicas and floor are kept (how a test brings a
        robot into range). Start poses belong in ``reset(options=...)``.

        Args:
            positions: Robot centres, shape (N, 2).
            headings: Headings in radians, shape (N,).
        """
        cfg = self.config
        self.physics = make_physics(
            cfg.physics, positions, headings, self.arena.half, cfg.physics_substeps
        )
        self.readings = self.sense()

    @property
    def positions(self) -> np.ndarray:
        """Ground-truth robot centres, shape (N, 2)."""
        return self.physics.positions

    @property
    def headings(self) -> np.ndarray:
        """Ground-truth robot headings in radians, shape (N,)."""
        return self.physics.headings

    def node_positions(self) -> np.ndarray:
        """Positions of the radio nodes: the robots, then the relaying beacons (if any)."""
        pos = self.physics.positions
        return np.concatenate([pos, self.arena.beacons]) if self.relays else pos

    def _radio_masks(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """The task's silent and deaf robots as masks over the radio nodes."""
        if not self.relays or (self.silent is None and self.deaf is None):
            return self.silent, self.deaf
        pad = np.zeros(self.relays, np.bool_)
        return tuple(  # type: ignore[return-value]
            None if m is None else np.concatenate([m, pad]) for m in (self.silent, self.deaf)
        )

    def _tick_budgets(self) -> None:
        """Set the beacons' byte budget for this tick (robots keep the packet size)."""
        if self.relays:
            budget = self.relay_budgets[self.ticks % SWARM_LIST_PERIOD]
            self.radio.budgets[self.config.n_robots :] = budget

    def zones(self) -> np.ndarray:
        """Ground-truth zone of each robot (0 nest, 1 A, 2 B), a copy."""
        return self.readings.zone.copy()

    def step(self, action: SwarmAction) -> Readings:
        """Advance one tick: local stigmergy ops, motion, radio, then sensing.

        Args:
            action: Validated actions of all robots.

        Returns:
            The sensor readings after the tick.
        """
        # Each part's kernels grouped into four compiled calls
        # (swarm_decision_env.world.tick_kernels), in the order of the parts'
        # own methods (tests/reference_tick.py calls those, and a test holds
        # the two equal bit for bit).
        cfg = self.config
        q, radio, o = self.stigmergy, self.radio, self.radio.outbox
        forward, turn = begin_world_tick(
            action.put, action.put_value, action.get, action.broadcast, action.belief,
            action.move, q.known, q.value, q.ts, q.writer, q.q_type, q.q_value, q.q_ts,
            q.q_writer, radio.bc_pending, radio.bc_tag, radio.bc_value, self.turning,
            cfg.max_speed, WHEEL_DISTANCE,
        )  # fmt: skip
        physics = self.physics
        physics.step(forward, turn)
        pos, heading = physics.positions, physics.headings
        arena, floor = self.arena, self.floor
        if radio.packet_loss == 0.0 and self.handler_index is not None:
            return self._finish(pos, heading)
        # Packet loss draws one number per link, and a custom conflict handler has
        # its own delivery kernel: the calls of finish_world_tick one by one.
        self._tick_budgets()
        nodes = self.node_buffer
        if nodes is None:
            nodes = pos
        else:
            nodes[: cfg.n_robots] = pos
        indptr, indices = links_and_packets(
            nodes, self.node_ranges, cfg.n_robots, arena.half, radio.budgets,
            radio.bc_pending, radio.bc_tag, radio.bc_value, q.q_type, q.q_value, q.q_ts,
            q.q_writer, o.bc_tag, o.bc_value, o.st_type, o.st_value, o.st_ts, o.st_writer,
            o.bytes,
        )  # fmt: skip
        lost = radio.losses(indptr, indices, self.rng, *self._radio_masks())
        q.deliver(indptr, indices, lost, o.st_type, o.st_value, o.st_ts, o.st_writer)
        tiles = floor.tiles
        robot_rows = indptr[: cfg.n_robots + 1]  # beacons hear no belief broadcasts
        proximity, contact, light, ground, beacon, zone, avoiding = hear_and_sense(
            robot_rows, indices, lost, o.bc_tag, o.bc_value, radio.heard, pos, heading,
            arena.wall_face, self.inside_miss, self.sensing_reach, arena.half, arena.light,
            self.light_quirk, floor.uniform_draws(4 * pos.shape[0], self.rng), floor.rho,
            self.no_tiles if tiles is None else tiles, arena.zone_edge, cfg.tile_size,
            arena.beacons, arena.beacon_zone, arena.beacon_range,
        )  # fmt: skip
        self.readings = Readings(proximity, light, ground, beacon, contact, avoiding, zone)
        self.ticks += 1
        return self.readings

    def _finish(self, pos: np.ndarray, heading: np.ndarray) -> Readings:
        """The tick after the physics step in one compiled call (``finish_world_tick``)."""
        cfg, arena, floor = self.config, self.arena, self.floor
        q, radio, o = self.stigmergy, self.radio, self.radio.outbox
        silent, deaf = self._radio_masks()
        tiles = floor.tiles
        nodes = pos if self.node_buffer is None else self.node_buffer
        u = floor.uniform_draws(4 * pos.shape[0], self.rng)
        indptr, indices, proximity, contact, light, ground, beacon, zone, avoiding = (
            finish_world_tick(
                pos, heading, self.ticks, nodes, self.node_ranges, radio.budgets,
                self.relay_budgets, radio.bc_pending, radio.bc_tag, radio.bc_value, q.known,
                q.value, q.ts, q.writer, q.conflicts, q.q_type, q.q_value, q.q_ts, q.q_writer,
                o.bc_tag, o.bc_value, o.st_type, o.st_value, o.st_ts, o.st_writer, o.bytes,
                radio.heard, _NO_MASK if silent is None else silent,
                _NO_MASK if deaf is None else deaf, self.handler_index, arena.half,
                arena.wall_face, self.inside_miss, self.sensing_reach, arena.light,
                self.light_quirk, u, floor.rho, self.no_tiles if tiles is None else tiles,
                arena.zone_edge, cfg.tile_size, arena.beacons, arena.beacon_zone,
                arena.beacon_range,
            )
        )  # fmt: skip
        radio.links = (indptr, indices)
        self.readings = Readings(proximity, light, ground, beacon, contact, avoiding, zone)
        self.ticks += 1
        return self.readings

    def sense(self) -> Readings:
        """Read every robot's sensors at the current state."""
        pos = self.physics.positions
        heading = self.physics.headings
        arena, floor = self.arena, self.floor
        tiles = floor.tiles
        proximity, contact, light, ground, beacon, zone = sense_kernel(
            pos, heading, arena.wall_face, self.inside_miss, self.sensing_reach, arena.half,
            arena.light, self.light_quirk, floor.uniform_draws(4 * pos.shape[0], self.rng),
            floor.rho, self.no_tiles if tiles is None else tiles, arena.zone_edge,
            self.config.tile_size, arena.beacons, arena.beacon_zone, arena.beacon_range,
        )  # fmt: skip
        return Readings(
            proximity=proximity,
            light=light,
            ground=ground,
            beacon=beacon,
            contact=contact,
            avoiding=avoiding_rows(proximity),
            zone=zone,
        )

