"""The world's tick through each part's own method, one call each: the tests' slow reference.

``World.step`` groups the parts' kernels into four compiled calls and the
one-call tick (``batched.group_tick``) fuses the whole tick; both must equal
this, bit for bit (``tests/test_world_tick.py``). It lives under ``tests/``:
no path of the package calls it.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from swarm_decision_env.core.constants import WHEEL_DISTANCE
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.world.drive import drive_command
from swarm_decision_env.world.neighbors import neighbour_lists
from swarm_decision_env.world.simulator import Readings, World


def tick_by_parts(world: World, action: SwarmAction) -> Readings:
    """Advance ``world`` one tick as ``World.step`` does, one part's method at a time.

    The local stigmergy operations, the broadcast queue, the drive, the
    physics, the radio's links and exchange, then the sensors.
    """
    cfg = world.config
    world.stigmergy.put(action.put, action.put_value)  # the robots' rows; beacons never put
    world.stigmergy.get(action.get)
    world.radio.queue_broadcasts(action.broadcast, action.belief)
    forward, turn = drive_command(action.move, world.turning, cfg.max_speed, WHEEL_DISTANCE)
    world.physics.step(forward, turn)
    world._tick_budgets()
    nodes = world.node_positions()
    indptr, indices = neighbour_lists(nodes, float(world.node_ranges.max()), world.arena.half)
    if world.relays:  # a receiver hears a sender within the sender's range
        indptr, indices = within_sender_range(nodes, world.node_ranges, indptr, indices)
    world.radio.exchange(indptr, indices, world.stigmergy, world.rng, *world._radio_masks())
    world.readings = world.sense()
    world.ticks += 1
    return world.readings


@njit(cache=True)
def within_sender_range(
    pos: np.ndarray, ranges: np.ndarray, indptr: np.ndarray, indices: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Keep the links (receiver r, sender s) with |r - s| <= ``ranges[s]``; rows stay sorted.

    Args:
        pos: Node positions, shape (nodes, 2).
        ranges: Each node's radio range.
        indptr: CSR row pointers of the candidate links (row: receiver).
        indices: CSR sender ids.
    """
    n = indptr.shape[0] - 1
    out_ptr = np.zeros(n + 1, np.int64)
    out = np.empty(indices.shape[0], np.int64)
    m = 0
    for r in range(n):
        for q in range(indptr[r], indptr[r + 1]):
            s = indices[q]
            dx = pos[s, 0] - pos[r, 0]
            dy = pos[s, 1] - pos[r, 1]
            if dx * dx + dy * dy <= ranges[s] * ranges[s]:
                out[m] = s
                m += 1
        out_ptr[r + 1] = m
    return out_ptr, out[:m].copy()
