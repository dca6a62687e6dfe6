"""The world's tick in four compiled calls around the physics step.

:meth:`swarm_decision_env.world.simulator.World.step` used to make a dozen calls from
Python per tick (the local stigmergy operations, the broadcast queue, the
drive, the neighbour lists, the packets, the broadcasts heard, the stigmergy
delivery, the sensors, the avoidance predicate), each paying numba's
dispatch and its arguments' unboxing: at N = 20 those calls cost more than the
work inside them. Here most of them are grouped, in the same order and with the same
kernels (so every result is bit for bit what the separate calls give):

- :func:`begin_world_tick`: local puts and gets, the broadcast queue, the drive;
- (the physics step, its own call: its buffers may grow mid-tick);
- :func:`links_and_packets`: who is in radio range of whom (:func:`radio_links`), and
  each node's packet;
- (packet loss and the scenario's silent and deaf robots, drawn in Python from
  the env's generator, in the order they always were);
- the stigmergy messages delivered (``Replicas.deliver``: its kernel binds the
  conflict handler);
- :func:`hear_and_sense`: the broadcasts heard, then every sensor and the
  avoidance predicate.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from swarm_decision_env.world.comms.links import radio_links
from swarm_decision_env.world.comms.radio import (
    fill_packets,
    hear_broadcasts_kernel,
    mask_links,
    queue_broadcasts_kernel,
)
from swarm_decision_env.world.comms.stigmergy import deliver_builtin, local_gets, local_puts
from swarm_decision_env.world.drive import drive_command
from swarm_decision_env.world.sensing.avoidance import avoiding_rows
from swarm_decision_env.world.sensing.sensors import sense_kernel


@njit(cache=True)
def begin_world_tick(
    put: np.ndarray, put_value: np.ndarray, get: np.ndarray, broadcast: np.ndarray,
    belief: np.ndarray, move: np.ndarray, known: np.ndarray, value: np.ndarray, ts: np.ndarray,
    writer: np.ndarray, q_type: np.ndarray, q_value: np.ndarray, q_ts: np.ndarray,
    q_writer: np.ndarray, bc_pending: np.ndarray, bc_tag: np.ndarray, bc_value: np.ndarray,
    turning: np.ndarray, max_speed: float, wheel_distance: float,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Apply the tick's local stigmergy puts and gets, queue the broadcasts, drive.

    ``Replicas.put``, ``Replicas.get``, ``Radio.queue_broadcasts`` and
    :func:`~swarm_decision_env.world.drive.drive_command`, in that order (see those
    for the arguments; the replica, queue and turning arrays change in place).

    Returns:
        Forward speed (m/s) and turn rate (rad/s) of each robot, shape (N,).
    """
    local_puts(put, put_value, known, value, ts, writer, q_type, q_value, q_ts, q_writer)
    local_gets(get, known, value, ts, writer, q_type, q_value, q_ts, q_writer)
    queue_broadcasts_kernel(broadcast, belief, bc_pending, bc_tag, bc_value)
    return drive_command(move, turning, max_speed, wheel_distance)


@njit(cache=True)
def links_and_packets(
    pos: np.ndarray, ranges: np.ndarray, robots: int, half: float, budgets: np.ndarray,
    bc_pending: np.ndarray,
    bc_tag: np.ndarray, bc_value: np.ndarray, q_type: np.ndarray, q_value: np.ndarray,
    q_ts: np.ndarray, q_writer: np.ndarray, o_tag: np.ndarray, o_value: np.ndarray,
    o_type: np.ndarray, o_svalue: np.ndarray, o_ts: np.ndarray, o_writer: np.ndarray,
    o_bytes: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The radio links after the move, and every node's packet of the tick.

    The links are :func:`radio_links` (the robots' neighbour lists, plus the
    relaying beacons' links if there are nodes after the ``robots``). Then
    the radio's packet filling, each node within its byte ``budgets`` (the
    out-queues and the outbox change in place).

    Returns:
        CSR ``indptr`` (nodes + 1,) and ``indices`` of who hears whom (row: receiver).
    """
    indptr, indices = radio_links(pos, ranges, robots, half)
    fill_packets(
        budgets, bc_pending, bc_tag, bc_value, q_type, q_value, q_ts, q_writer,
        o_tag, o_value, o_type, o_svalue, o_ts, o_writer, o_bytes,
    )  # fmt: skip
    return indptr, indices


@njit(cache=True)
def hear_and_sense(
    indptr: np.ndarray, indices: np.ndarray, lost: np.ndarray, o_tag: np.ndarray,
    o_value: np.ndarray, heard: np.ndarray, pos: np.ndarray, heading: np.ndarray, wall: float,
    inside_miss: bool, reach: float, half: float, light: np.ndarray, light_quirk: bool,
    u: np.ndarray, rho: np.ndarray, tiles: np.ndarray, edge: float, tile_size: float,
    beacons: np.ndarray, beacon_zone: np.ndarray, beacon_reach: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip # noqa: E501
    """The broadcasts heard this tick, then every sensor and the avoidance predicate.

    The radio's summary of the broadcasts heard (into ``heard``, from the
    outbox's tags and values over the links not ``lost``), then
    :func:`~swarm_decision_env.world.sensing.sensors.sense_kernel` (see it for the other
    arguments) and :func:`~swarm_decision_env.world.sensing.avoidance.avoiding_rows`.

    Returns:
        Proximity, contact, light, ground, beacon zone and zone (as
        ``sense_kernel`` returns them), then the avoidance predicate (N,).
    """
    hear_broadcasts_kernel(indptr, indices, lost, o_tag, o_value, heard)
    proximity, contact, lights, ground, beacon, zone = sense_kernel(
        pos, heading, wall, inside_miss, reach, half, light, light_quirk, u, rho, tiles, edge,
        tile_size, beacons, beacon_zone, beacon_reach,
    )  # fmt: skip
    return proximity, contact, lights, ground, beacon, zone, avoiding_rows(proximity)


@njit(cache=True)
def finish_world_tick(
    pos: np.ndarray, heading: np.ndarray, tick: int, node_pos: np.ndarray, ranges: np.ndarray,
    budgets: np.ndarray, relay_budgets: np.ndarray, bc_pending: np.ndarray, bc_tag: np.ndarray,
    bc_value: np.ndarray, known: np.ndarray, value: np.ndarray, ts: np.ndarray,
    writer: np.ndarray, conflicts: np.ndarray, q_type: np.ndarray, q_value: np.ndarray,
    q_ts: np.ndarray, q_writer: np.ndarray, o_tag: np.ndarray, o_value: np.ndarray,
    o_type: np.ndarray, o_svalue: np.ndarray, o_ts: np.ndarray, o_writer: np.ndarray,
    o_bytes: np.ndarray, heard: np.ndarray, silent: np.ndarray, deaf: np.ndarray,
    handler: int, half: float, wall: float, inside_miss: bool, reach: float,
    light: np.ndarray, light_quirk: bool, u: np.ndarray, rho: np.ndarray, tiles: np.ndarray,
    edge: float, tile_size: float, beacons: np.ndarray, beacon_zone: np.ndarray,
    beacon_range: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip # noqa: E501
    """The world's tick after the physics step, in one call: radio, stigmergy, sensing.

    With relaying beacons (``node_pos`` longer than ``pos``) their rows stay and
    their byte budgets follow ``tick`` through ``relay_budgets``; then
    :func:`links_and_packets`, the silent senders' and deaf receivers' links
    (:func:`~swarm_decision_env.world.comms.radio.mask_links`; empty masks:
    none), the stigmergy delivery of built-in conflict handler ``handler``
    (:func:`~swarm_decision_env.world.comms.stigmergy.deliver_builtin`) and
    :func:`hear_and_sense` with the floor's draws ``u``. Every path of the
    package ends its world tick here but the ones with packet loss or a
    custom conflict handler, which make the same calls one by one
    (``World.step``).

    Returns:
        The links (CSR ``indptr``, ``indices``), then :func:`hear_and_sense`'s
        readings: proximity, contact, light, ground, beacon zone, zone, avoidance.
    """
    n = pos.shape[0]
    if node_pos.shape[0] > n:  # relaying beacons: their rows stay, budgets by tick
        node_pos[:n] = pos
        budgets[n:] = relay_budgets[tick % relay_budgets.shape[0]]
    else:
        node_pos = pos
    indptr, indices = links_and_packets(
        node_pos, ranges, n, half, budgets, bc_pending, bc_tag, bc_value, q_type, q_value,
        q_ts, q_writer, o_tag, o_value, o_type, o_svalue, o_ts, o_writer, o_bytes,
    )  # fmt: skip
    lost = mask_links(indptr, indices, silent, deaf, o_tag, o_type, o_bytes)
    deliver_builtin(handler, indptr, indices, lost, o_type, o_svalue, o_ts, o_writer, known,
                    value, ts, writer, conflicts, q_type, q_value, q_ts, q_writer)  # fmt: skip
    proximity, contact, lights, ground, beacon, zone, avoiding = hear_and_sense(
        indptr[: n + 1], indices, lost, o_tag, o_value, heard, pos, heading, wall,
        inside_miss, reach, half, light, light_quirk, u, rho, tiles, edge, tile_size, beacons,
        beacon_zone, beacon_range,
    )  # fmt: skip
    return indptr, indices, proximity, contact, lights, ground, beacon, zone, avoiding
