"""Env ticks in one compiled call: a vector env group's copies, or one env.

:class:`GroupTick`
steps a whole group of copies with one compiled call per step instead,
reading each copy's actions from, and writing its observations, rewards,
flags and per-robot infos to, the rows of the vector env's shared arrays;
the per-copy arrays travel as typed lists, built at each copy's reset.

Each copy's tick is the one ``step_validated`` makes, kernel for kernel and
in the same order, so every result is bit for bit the same (tested): the
world's tick (``begin_world_tick``, the physics, ``finish_world_tick`` of
:mod:`swarm_decision_env.world.tick_kernels`), the study's task (avoidance
and byte tally, consensus, :func:`~swarm_decision_env.tasks.decision.tick_verdict`)
and the observation packing; its parameters are one named record
(:data:`TICK_PARAMS`). The floor's draws come from each copy's own
generator, drawn before the call in the order the tick draws them. Copies
that need anything else (the pymunk backend, packet loss, another task,
a custom conflict handler, privileged observations) go through
``step_validated``: :func:`supports` tells which.

During an episode the group call keeps a copy's world and task arrays (the
replicas, queues, physics state, the tracker's tallies) up to date, and its
counters (world and task ticks, the consensus) in arrays of its own; they
and the physics' ``positions`` / ``headings`` copies are written back to the
copy when its episode ends (:meth:`GroupTick.sync`), before the vector env
reads its summary. ``world.readings`` and the env's last ``BatchStep`` are
not refreshed. So a copy's ``state()``, ``tracker`` or ``world.ticks`` are
only current at an episode's end: the copies are the vector env's own, and
it reads nothing else of them.

:class:`EnvTick` is the same tick for one env, a group of one: the env's
``step_validated`` runs it where :func:`supports_world` allows (any task:
a scenario's or a custom task begins and ends the tick in Python around the
call), and writes the counters, poses and ``world.readings`` back after
every tick, so that everything a caller reads stays current.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Protocol

import numpy as np
from numba import njit, typed

from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.core.constants import OPINION_UNDECIDED, WHEEL_DISTANCE
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.spaces.observation import ObservationLayout, fill_observations
from swarm_decision_env.tasks.decision import DecisionTask, tick_verdict
from swarm_decision_env.tasks.metrics import consensus_code, tally_tick
from swarm_decision_env.world.comms.radio import SWARM_LIST_PERIOD
from swarm_decision_env.world.comms.stigmergy import builtin_index
from swarm_decision_env.world.physics.fast import FastSwarmPhysics, grown_state, step_state
from swarm_decision_env.world.physics.fast_layout import DONE
from swarm_decision_env.world.simulator import Readings, World
from swarm_decision_env.world.tick_kernels import begin_world_tick, finish_world_tick

_NO_MASK = np.zeros(0, np.bool_)  # no silent or deaf radio nodes
_NO_NODES = np.zeros((0, 2))  # no radio nodes beside the robots: the tick uses their positions

# Per-copy arrays the group call reads and writes (a tuple per copy, in this order).
_WORLD_ARRAYS = (
    "known", "value", "ts", "writer", "conflicts", "q_type", "q_value", "q_ts", "q_writer",
    "bc_pending", "bc_tag", "bc_value", "budgets", "heard", "o_tag", "o_value", "o_type",
    "o_svalue", "o_ts", "o_writer", "o_bytes", "turning", "ranges", "nodes", "rho", "tiles",
    "avoid_ticks", "bytes_sent",
)  # fmt: skip


class CopyEnv(Protocol):
    """What the one-call ticks read of an env (a ``SwarmDecisionEnv``, which imports this)."""

    config: EnvConfig
    world: World | None
    task: DecisionTask
    layout: ObservationLayout

    @property
    def np_random(self) -> np.random.Generator:
        """The env's only random generator."""
        ...


def supports_world(env: CopyEnv) -> bool:
    """Whether :class:`EnvTick` can run this env's world tick in one call (else ``World.step``).

    The fast physics backend, no packet loss (its draws depend on the tick's
    links), one of the built-in conflict handlers and no rendering; any task
    (scenarios and custom tasks begin and end the tick in Python around the call).
    """
    cfg = env.config
    if cfg.physics != "fast" or cfg.packet_loss > 0.0 or cfg.render_mode is not None:
        return False
    world = env.world
    return world is None or builtin_index(world.stigmergy.delivery) is not None


def supports(env: CopyEnv) -> bool:
    """Whether :class:`GroupTick` can step this env's episodes (else ``step_validated``).

    What :func:`supports_world` needs, the study's task (:class:`DecisionTask`
    itself, which the call ends the tick with) and no privileged observations
    (the call packs the on-board fields only).
    """
    cfg = env.config
    if cfg.privileged_observations or type(env.task) is not DecisionTask:
        return False
    return supports_world(env)


# The tick's parameters, one named record per group (a structured array of one
# row): the world's (drive, physics, sensing), then the task's.
TICK_PARAMS = np.dtype([
    ("max_speed", np.float64), ("dt", np.float64), ("bias", np.float64), ("face", np.float64),
    ("length", np.float64), ("cell", np.float64), ("half", np.float64), ("wall", np.float64),
    ("reach", np.float64), ("edge", np.float64), ("tile_size", np.float64),
    ("beacon_range", np.float64), ("substeps", np.int64), ("cells_x", np.int64),
    ("handler", np.int64), ("inside_miss", np.bool_), ("light_quirk", np.bool_),
    # The task: the study's end of tick runs in the call only where study_task is set.
    ("study_task", np.bool_), ("reward_time", np.float64), ("reward_avoidance", np.float64),
    ("reward_conflict", np.float64), ("reward_byte", np.float64),
    ("reward_correct", np.float64), ("reward_wrong", np.float64), ("better", np.int64),
    ("max_cycles", np.int64),
])  # fmt: skip


def tick_params(env: CopyEnv, study_task: bool) -> np.ndarray:
    """The tick's parameter record of a reset env, shape (1,) of :data:`TICK_PARAMS`.

    Args:
        env: The env (fast physics, a built-in conflict handler: :func:`supports`).
        study_task: Whether the call ends the tick with the study's task
            (:class:`DecisionTask` itself); else the env's task ends it in Python.
    """
    world = env.world
    assert world is not None
    cfg, arena, ph = env.config, world.arena, world.physics
    assert isinstance(ph, FastSwarmPhysics)
    handler = builtin_index(world.stigmergy.delivery)
    assert handler is not None  # supports() took only built-in handlers
    params = np.zeros(1, TICK_PARAMS)
    row = params[0]
    row["max_speed"], row["dt"], row["bias"] = cfg.max_speed, ph.dt, ph.bias_coef
    row["face"], row["length"], row["cell"] = ph.face, ph.length, ph.cell
    row["half"], row["wall"], row["reach"] = arena.half, arena.wall_face, world.sensing_reach
    row["edge"], row["tile_size"], row["beacon_range"] = (
        arena.zone_edge, cfg.tile_size, arena.beacon_range
    )
    row["substeps"], row["cells_x"], row["handler"] = ph.substeps, ph.cells_x, handler
    row["inside_miss"], row["light_quirk"] = world.inside_miss, world.light_quirk
    row["study_task"] = study_task
    row["reward_time"], row["reward_avoidance"] = cfg.reward_time, cfg.reward_avoidance
    row["reward_conflict"], row["reward_byte"] = cfg.reward_conflict, cfg.reward_radio_byte
    row["reward_correct"], row["reward_wrong"] = cfg.reward_correct, cfg.reward_wrong
    row["better"], row["max_cycles"] = env.task.tracker.better, cfg.max_cycles
    return params


def _copy_arrays(env: CopyEnv) -> tuple[np.ndarray, ...]:
    """The copy's world and tracker arrays, in the order of :data:`_WORLD_ARRAYS`."""
    world = env.world
    assert world is not None
    q, radio, o = world.stigmergy, world.radio, world.radio.outbox
    tracker = env.task.tracker
    tiles = world.floor.tiles
    return (
        q.known, q.value, q.ts, q.writer, q.conflicts, q.q_type, q.q_value, q.q_ts, q.q_writer,
        radio.bc_pending, radio.bc_tag, radio.bc_value, radio.budgets, radio.heard,
        o.bc_tag, o.bc_value, o.st_type, o.st_value, o.st_ts, o.st_writer, o.bytes,
        world.turning, world.node_ranges,
        _NO_NODES if world.node_buffer is None else world.node_buffer,
        world.floor.rho, world.no_tiles if tiles is None else tiles,
        tracker.avoid_ticks, tracker.bytes_sent,
    )  # fmt: skip


@njit(cache=True)
def _copy_tick(
    j: int, resume_substep: int, k: int, rows: np.ndarray,
    a_move: np.ndarray, a_broadcast: np.ndarray, a_belief: np.ndarray, a_put: np.ndarray,
    a_put_value: np.ndarray, a_get: np.ndarray, a_opinion: np.ndarray, u: np.ndarray,
    u_rows: np.ndarray, arrays: typed.List, states: typed.List,
    world_ticks: np.ndarray, task_ticks: np.ndarray, consensus: np.ndarray,
    conflicts_before: np.ndarray, relay_budgets: np.ndarray, params: np.ndarray,
    silent: np.ndarray, deaf: np.ndarray, light: np.ndarray, beacons: np.ndarray,
    beacon_zone: np.ndarray, offsets: np.ndarray, obs: np.ndarray,
    i_avoiding: np.ndarray, i_contact: np.ndarray, i_conflicts: np.ndarray,
    i_opinion: np.ndarray, i_zone: np.ndarray, reward: np.ndarray, terminated: np.ndarray,
    truncated: np.ndarray,
) -> tuple[int, int, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip # noqa: E501
    """One copy's whole tick: group index ``j``, vector env copy ``k`` (its rows and flags).

    ``resume_substep`` >= 0 resumes the physics step there (after a buffer
    grew), else the tick starts. ``params`` is the group's :data:`TICK_PARAMS`
    record; ``silent`` and ``deaf`` mask radio nodes (empty: none). With
    ``study_task`` the call ends the tick with the study's task (tally,
    consensus, :func:`~swarm_decision_env.tasks.decision.tick_verdict`) into
    the copy's counters, reward and flags; without it the caller's task ends
    it. Returns the physics status and substep, then the tick's readings
    (proximity, contact, light, ground, beacon zone, zone, avoidance: empty
    unless the status is done).
    """
    p = params[0]
    max_speed, dt, bias, face, length, cell = (
        p.max_speed, p.dt, p.bias, p.face, p.length, p.cell
    )  # fmt: skip
    half, wall, reach, edge, tile_size, beacon_range = (
        p.half, p.wall, p.reach, p.edge, p.tile_size, p.beacon_range
    )  # fmt: skip
    substeps, cells_x, handler, inside_miss, light_quirk = (
        p.substeps, p.cells_x, p.handler, p.inside_miss, p.light_quirk
    )  # fmt: skip
    a, b = rows[k], rows[k + 1]
    n = b - a
    st = states[j]
    (known, value, ts, writer, conflicts, q_type, q_value, q_ts, q_writer, bc_pending,
     bc_tag, bc_value, budgets, heard, o_tag, o_value, o_type, o_svalue, o_ts, o_writer,
     o_bytes, turning, ranges, node_pos, rho, tiles, avoid_ticks, bytes_sent, fw,
     tn) = arrays[j]  # fmt: skip
    if resume_substep >= 0:
        status, s = step_state(st, fw, tn, resume_substep, True, substeps, dt, bias, face,
                          length, cell, cells_x)  # fmt: skip
    else:
        cb = 0
        for i in range(n):
            cb += conflicts[i]
        conflicts_before[j] = cb  # kept across a resume
        forward, turn = begin_world_tick(
            a_put[a:b], a_put_value[a:b], a_get[a:b], a_broadcast[a:b], a_belief[a:b],
            a_move[a:b], known, value, ts, writer, q_type, q_value, q_ts, q_writer,
            bc_pending, bc_tag, bc_value, turning, max_speed, WHEEL_DISTANCE,
        )  # fmt: skip
        fw[:] = forward
        tn[:] = turn
        status, s = step_state(st, fw, tn, 0, False, substeps, dt, bias, face, length, cell,
                          cells_x)  # fmt: skip
    if status != DONE:
        e8 = np.empty((0, 8), np.float32)
        e = np.empty(0, np.bool_)
        z = np.empty(0, np.int8)
        return status, s, e8, e, e8, np.empty((0, 4), np.float32), z, z, e
    _, _, proximity, contact, lights, ground, beacon, zone, avoiding = finish_world_tick(
        st.pos, st.ang, world_ticks[j], node_pos, ranges, budgets, relay_budgets, bc_pending,
        bc_tag, bc_value, known, value, ts, writer, conflicts, q_type, q_value, q_ts, q_writer,
        o_tag, o_value, o_type, o_svalue, o_ts, o_writer, o_bytes, heard, silent, deaf,
        handler, half, wall, inside_miss, reach, light, light_quirk,
        u[u_rows[j]:u_rows[j + 1]], rho, tiles, edge, tile_size, beacons, beacon_zone,
        beacon_range,
    )  # fmt: skip
    world_ticks[j] += 1
    if p.study_task:  # DecisionTask.end_tick with MetricsTracker.update
        task_ticks[j] += 1
        cons = consensus_code(a_opinion[a:b])
        consensus[j] = cons
        avoiders, sent = tally_tick(avoiding, o_bytes, avoid_ticks, bytes_sent)
        ca = 0
        for i in range(n):
            ca += conflicts[i]
        reward[k], terminated[k], truncated[k] = tick_verdict(
            p.reward_time, p.reward_avoidance, p.reward_conflict, p.reward_byte,
            p.reward_correct, p.reward_wrong, n, avoiders, ca - conflicts_before[j], sent,
            cons != OPINION_UNDECIDED, cons, p.better, task_ticks[j], p.max_cycles,
        )  # fmt: skip
    if p.study_task:  # another task packs after its end_tick (it may write what robots see)
        fill_observations(obs[a:b], offsets, proximity, lights, ground, beacon, heard,
                          known[:n], value[:n], ts[:n])  # fmt: skip
    for i in range(n):
        i_avoiding[a + i] = avoiding[i]
        i_contact[a + i] = contact[i]
        i_conflicts[a + i] = conflicts[i]
        i_opinion[a + i] = a_opinion[a + i]
        i_zone[a + i] = zone[i]
    return status, s, proximity, contact, lights, ground, beacon, zone, avoiding


@njit(cache=True)
def _group_step(
    first: int, resume_substep: int, rows: np.ndarray, copies: np.ndarray, live: np.ndarray,
    a_move: np.ndarray, a_broadcast: np.ndarray, a_belief: np.ndarray, a_put: np.ndarray,
    a_put_value: np.ndarray, a_get: np.ndarray, a_opinion: np.ndarray, u: np.ndarray,
    u_rows: np.ndarray, arrays: typed.List, states: typed.List,
    world_ticks: np.ndarray, task_ticks: np.ndarray, consensus: np.ndarray,
    conflicts_before: np.ndarray, relay_budgets: np.ndarray, params: np.ndarray,
    silent: np.ndarray, deaf: np.ndarray, light: np.ndarray, beacons: np.ndarray,
    beacon_zone: np.ndarray, offsets: np.ndarray, obs: np.ndarray,
    i_avoiding: np.ndarray, i_contact: np.ndarray, i_conflicts: np.ndarray,
    i_opinion: np.ndarray, i_zone: np.ndarray, reward: np.ndarray, terminated: np.ndarray,
    truncated: np.ndarray,
) -> tuple[int, int, int]:  # fmt: skip
    """Step the live copies of the group from group index ``first`` on (:func:`_copy_tick`).

    Returns (group index, physics status, substep): (len, 0, 0) when every
    copy stepped, else the copy whose physics buffer ran out, mid-tick (the
    caller grows it and calls again from it with ``resume_substep``).
    """
    for j in range(first, copies.shape[0]):
        if not live[j]:
            continue
        resume = resume_substep if j == first else -1
        status, s, _, _, _, _, _, _, _ = _copy_tick(
            j, resume, copies[j], rows, a_move, a_broadcast,
            a_belief, a_put, a_put_value, a_get, a_opinion, u, u_rows, arrays, states,
            world_ticks, task_ticks, consensus, conflicts_before, relay_budgets, params, silent,
            deaf, light, beacons, beacon_zone, offsets, obs, i_avoiding, i_contact, i_conflicts,
            i_opinion, i_zone, reward, terminated, truncated,
        )  # fmt: skip
        if status != DONE:
            return j, status, s
    return copies.shape[0], DONE, 0


class GroupTick:
    """Steps a group of env copies, all of whose episodes :func:`supports`, in one call.

    Between an episode's reset and its end the group's own counters (world
    and task ticks, the consensus) are the truth; :meth:`sync` writes them to
    a copy's world and tracker, which :meth:`step` does for every copy whose
    episode ended, before the caller reads its summary.

    Args:
        envs: The group's copies (reset before each :meth:`refresh`).
        copies: Each env's copy index in the vector env (its rows and flags).
        rows: Row offsets of every copy of the vector env, shape (K + 1,).
        study_task: Whether the call ends each tick with the study's task
            (:class:`DecisionTask`); :class:`EnvTick` clears it for other tasks.
    """

    def __init__(
        self, envs: Sequence[CopyEnv], copies: Sequence[int], rows: np.ndarray,
        study_task: bool = True,
    ) -> None:  # fmt: skip
        """Keep the envs; their arrays are gathered at each :meth:`refresh`."""
        self.study_task = study_task
        self.envs = list(envs)
        self.copies = np.asarray(copies, np.int64)
        self.rows = np.asarray(rows, np.int64)
        sizes = [env.config.n_robots for env in self.envs]
        self._drive = [(np.zeros(n), np.zeros(n)) for n in sizes]
        self.world_ticks = np.zeros(len(sizes), np.int64)
        self.task_ticks = np.zeros(len(sizes), np.int64)
        self.consensus = np.zeros(len(sizes), np.int64)
        self.conflicts_before = np.zeros(len(sizes), np.int64)
        self.arrays: typed.List | None = None
        self.states: typed.List | None = None
        self.rngs: list[np.random.Generator] = []

    def refresh(self, j: int | None = None) -> None:
        """Gather copy ``j``'s arrays after its reset (None: every copy's, after all reset)."""
        if j is None or self.arrays is None:
            self.rngs = [env.np_random for env in self.envs]
            self.arrays = typed.List([self.arrays_of(i) for i in range(len(self.envs))])
            self.states = typed.List([self.physics_of(env).state for env in self.envs])
            self._constants(self.envs[0])
            for i in range(len(self.envs)):
                self._counters_of(i)
            return
        assert self.states is not None
        self.arrays[j] = self.arrays_of(j)
        self.states[j] = self.physics_of(self.envs[j]).state
        self._counters_of(j)

    def arrays_of(self, j: int) -> tuple[np.ndarray, ...]:
        """Copy ``j``'s per-copy arrays, in the order the group call reads them."""
        return (*_copy_arrays(self.envs[j]), *self._drive[j])

    @staticmethod
    def physics_of(env: CopyEnv) -> FastSwarmPhysics:
        """The env's compiled physics (the group steps only fast-physics copies)."""
        assert env.world is not None and isinstance(env.world.physics, FastSwarmPhysics)
        return env.world.physics

    def _counters_of(self, j: int) -> None:
        env = self.envs[j]
        assert env.world is not None
        self.rngs[j] = env.world.rng  # a reset with a seed makes a new generator
        assert self.rngs[j] is env.np_random
        self.world_ticks[j] = env.world.ticks
        self.task_ticks[j] = env.task.tracker.ticks
        self.consensus[j] = env.task.tracker.consensus

    def sync(self, j: int) -> None:
        """Write the group's counters of copy ``j`` to its world and tracker."""
        env = self.envs[j]
        assert env.world is not None
        env.world.ticks = int(self.world_ticks[j])
        if self.study_task:  # else the env's task keeps its own tracker's counters
            tracker = env.task.tracker
            tracker.ticks = int(self.task_ticks[j])
            tracker.consensus = int(self.consensus[j])
        physics = self.physics_of(env)
        physics.positions = physics.state.pos.copy()
        physics.headings = physics.state.ang.copy()

    def _constants(self, env: CopyEnv) -> None:
        world = env.world
        assert world is not None
        arena = world.arena
        self.params = tick_params(env, self.study_task)
        self.relay_budgets = np.array(world.relay_budgets, np.int64)
        assert len(world.relay_budgets) == SWARM_LIST_PERIOD
        self.light, self.beacons, self.beacon_zone = arena.light, arena.beacons, arena.beacon_zone
        self.offsets = env.layout.kernel_offsets()
        self.draws = world.floor.tiles is None  # the Bernoulli floor draws each tick
        draws = [4 * e.config.n_robots if self.draws else 0 for e in self.envs]
        self.u_rows = np.concatenate([[0], np.cumsum(draws)]).astype(np.int64)
        self.u = np.empty(int(self.u_rows[-1]))
        rows = self.u_rows
        self.draw_views = [self.u[rows[i] : rows[i + 1]] for i in range(len(self.envs))]

    def step(self, live: np.ndarray, shared: Mapping[str, np.ndarray]) -> list[int]:
        """Step the copies where ``live`` is set with their rows of the shared actions.

        Writes their observations, per-robot infos, rewards and flags into
        ``shared``; an ended episode's summary and reset are the caller's.

        Returns:
            The group indices of the copies whose episode ended (synced).
        """
        u, u_rows = self.u, self.u_rows
        if self.draws:  # the floor's draws (Floor.uniform_draws), each from its copy's generator
            flags = live.tolist()
            for rng, out, flag in zip(self.rngs, self.draw_views, flags, strict=True):
                if flag:
                    rng.random(out=out)
        first, resume = 0, -1
        while True:
            j, status, s = _group_step(
                first, resume, self.rows, self.copies, live, shared["action_move"],
                shared["action_broadcast"], shared["action_belief"], shared["action_put"],
                shared["action_put_value"], shared["action_get"], shared["action_opinion"],
                u, u_rows, self.arrays, self.states, self.world_ticks, self.task_ticks,
                self.consensus, self.conflicts_before, self.relay_budgets, self.params,
                _NO_MASK, _NO_MASK, self.light, self.beacons, self.beacon_zone, self.offsets,
                shared["obs"], shared["avoiding"], shared["contact"], shared["conflicts"],
                shared["opinion"], shared["zone"], shared["reward"], shared["terminated"],
                shared["truncated"],
            )  # fmt: skip
            if status == DONE:
                break
            physics = self.physics_of(self.envs[j])  # a buffer ran out mid-tick: grow, resume
            physics.state = grown_state(physics.state, status)
            assert self.states is not None
            self.states[j] = physics.state
            first, resume = j, s
        ended = live & (shared["terminated"][self.copies] | shared["truncated"][self.copies])
        done = [int(i) for i in np.flatnonzero(ended)]
        for i in done:
            self.sync(i)
        return done


class EnvTick:
    """One env's world tick in one compiled call: ``step_validated``'s fast path.

    A group of one (:func:`_copy_tick`, the vector env's per-copy tick), for
    the single env of :func:`supports_world`, with everything a caller can
    read kept current after every tick: the world's counters, the physics'
    ``positions`` and ``headings`` (:meth:`GroupTick.sync`) and
    ``world.readings``. With the study's task (:class:`DecisionTask` itself)
    the call also ends the tick (tally, consensus, reward and flags, and the
    tracker's counters); with any other task the env's task begins and ends
    the tick in Python around the call, reading ``world.silent`` /
    ``world.deaf`` here and refreshing the floor after a site change. Build
    it after the env's reset; a physics rebuilt mid-episode
    (``World.move_robots``) is picked up at the next tick.

    Args:
        env: The env, reset.
    """

    def __init__(self, env: CopyEnv) -> None:
        """Gather the env's arrays and allocate the tick's outputs."""
        world = env.world
        assert world is not None
        n = env.config.n_robots
        self.world = world
        self.physics = world.physics
        self.study_task = type(env.task) is DecisionTask
        self.group = GroupTick([env], [0], np.array([0, n], np.int64), self.study_task)
        self.group.refresh()
        # What the call reads of the world, as gathered: a task that replaces an
        # array (a site change redraws the floor) has it gathered again.
        self._gathered = self.group.arrays_of(0)
        self.obs = np.empty((n, env.layout.size), np.float32)
        # The group's per-robot info rows: the tick's readings give them here.
        self._info = (np.empty(n, np.bool_), np.empty(n, np.bool_), np.empty(n, np.int64),
                      np.empty(n, np.int8), np.empty(n, np.int8))  # fmt: skip
        self._flags = (np.zeros(1), np.zeros(1, np.bool_), np.zeros(1, np.bool_))
        self._relays = world.relays
        # Buffers over the radio nodes for the task's silent and deaf robots.
        self._node_masks = {"silent": np.zeros(n + world.relays, np.bool_),
                            "deaf": np.zeros(n + world.relays, np.bool_)}  # fmt: skip

    def _mask(self, name: str, mask: np.ndarray | None) -> np.ndarray:
        """A task's robot mask over the radio nodes (relaying beacons never silent or deaf)."""
        if mask is None:
            return _NO_MASK
        if not self._relays:
            return np.ascontiguousarray(mask, np.bool_)
        nodes = self._node_masks[name]
        nodes[: mask.shape[0]] = mask  # read every tick: a task may change its mask in place
        return nodes

    def step(self, action: SwarmAction) -> tuple[float, bool, bool]:
        """Run one tick with a validated action; observations go to :attr:`obs`.

        Returns:
            The team reward, terminated and truncated: the study's task's
            verdict (without it: 0.0, False, False, the task's to give).
        """
        world, group = self.world, self.group
        stale = world.physics is not self.physics  # rebuilt mid-episode (World.move_robots)
        if not self.study_task and not stale:  # the task's begin_tick may replace arrays
            now = group.arrays_of(0)
            stale = any(a is not b for a, b in zip(now, self._gathered, strict=True))
        if stale:  # gather it again
            self.physics = world.physics
            group.refresh(0)
            self._gathered = group.arrays_of(0)
        if group.draws:  # the floor's draws, from the env's generator
            group.rngs[0].random(out=group.draw_views[0])
        reward, terminated, truncated = self._flags
        silent, deaf = self._mask("silent", world.silent), self._mask("deaf", world.deaf)
        resume = -1
        while True:
            status, substep, proximity, contact, light, ground, beacon, zone, avoiding = (
                _copy_tick(
                    0, resume, 0, group.rows, action.move, action.broadcast, action.belief,
                    action.put, action.put_value, action.get, action.opinion, group.u,
                    group.u_rows, group.arrays, group.states, group.world_ticks,
                    group.task_ticks, group.consensus, group.conflicts_before,
                    group.relay_budgets, group.params, silent, deaf, group.light,
                    group.beacons, group.beacon_zone, group.offsets, self.obs, *self._info,
                    reward, terminated, truncated,
                )
            )  # fmt: skip
            if status == DONE:
                break
            physics = group.physics_of(group.envs[0])  # a buffer ran out mid-tick: grow, resume
            physics.state = grown_state(physics.state, status)
            assert group.states is not None
            group.states[0] = physics.state
            resume = substep
        group.sync(0)
        world.readings = Readings(proximity, light, ground, beacon, contact, avoiding, zone)
        if not self.study_task:
            return 0.0, False, False
        return float(reward[0]), bool(terminated[0]), bool(truncated[0])
