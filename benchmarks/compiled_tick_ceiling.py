"""How fast a world tick could run with no Python in it: the ceiling of a batched world.

The env's tick is a handful of compiled kernels with Python between them (the
action checks, the task's scoring, the result objects). At N = 20 the Python
is about two thirds of a tick, so a copy-by-copy vector env's robot-steps/s
is bounded by it. The design change that removes it is a batched world:
every copy's whole tick in one compiled call (the vector env's
:class:`~swarm_decision_env.group_tick.GroupTick`). This benchmark measures
the upper bound of that design: the world's own tick kernels (local
stigmergy operations, broadcast queue and drive, the physics, radio links
and packets, stigmergy delivery, broadcasts heard, sensors, avoidance,
observation packing) looped inside one compiled call on one real env's
world (which stays in the cache), with random actions, beside the same
world stepped through ``step_batch``; then the compiled loop in one process
and in two at once (the two cores, as the vector env's two workers use
them).

Left out of the loop, so the figures are an upper bound: the action checks
and clipping, the task's per-tick tally and reward, packet loss (none by
default), and the floor's per-tick draws come from numba's generator rather
than the env's (the same count of draws).

    python benchmarks/compiled_tick_ceiling.py [--sizes 20 150] [--seconds 5] [--repeats 3]

Each figure is the best of ``--repeats`` runs of ``--seconds`` wall seconds,
the three kinds interleaved. Quote the ratios (compiled / step_batch, two
processes / one), measured in one run: the machine is shared.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import time
from typing import Any

import numpy as np
from numba import njit

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.actions import SwarmAction
from swarm_decision_env.constants import WHEEL_DISTANCE
from swarm_decision_env.env import SwarmDecisionEnv
from swarm_decision_env.observation import fill_observations
from swarm_decision_env.physics_fast import FastSwarmPhysics, _grown, _tick
from swarm_decision_env.physics_fast_layout import _DONE
from swarm_decision_env.radio import SWARM_LIST_PERIOD, beacon_budget
from swarm_decision_env.stigmergy import _deliver_max, keep_larger_value
from swarm_decision_env.tick_kernels import begin_world_tick, hear_and_sense, links_and_packets

ACTION_SETS = 64  # random action sets, cycled


@njit(cache=True)
def compiled_ticks(
    first: int, last: int, resume_substep: int, fw: np.ndarray, tn: np.ndarray,
    move: np.ndarray, broadcast: np.ndarray, belief: np.ndarray, put: np.ndarray,
    put_value: np.ndarray, get: np.ndarray, known: np.ndarray, value: np.ndarray,
    ts: np.ndarray, writer: np.ndarray, conflicts: np.ndarray, q_type: np.ndarray,
    q_value: np.ndarray, q_ts: np.ndarray, q_writer: np.ndarray, bc_pending: np.ndarray,
    bc_tag: np.ndarray, bc_value: np.ndarray, turning: np.ndarray, max_speed: float,
    st: Any, substeps: int, dt: float, bias: float, face: float, length: float,
    cell: float, cells_x: int, ranges: np.ndarray, robots: int, half: float,
    budgets: np.ndarray, relay_budget: np.ndarray, o_tag: np.ndarray, o_value: np.ndarray,
    o_type: np.ndarray, o_svalue: np.ndarray, o_ts: np.ndarray, o_writer: np.ndarray,
    o_bytes: np.ndarray, heard: np.ndarray, wall: float, reach: float, light: np.ndarray,
    draws: bool, rho: np.ndarray, tiles: np.ndarray, edge: float, tile_size: float,
    beacons: np.ndarray, beacon_zone: np.ndarray, beacon_range: float, obs: np.ndarray,
    offsets: np.ndarray,
) -> tuple[int, int, int]:  # fmt: skip
    """Run ticks ``first`` .. ``last - 1`` of the world's kernels; return (tick, status, substep).

    Stops early, with the physics' status and substep, when a physics buffer
    runs out: the caller grows it and resumes that tick at ``resume_substep``
    (``fw`` and ``tn`` keep the tick's drive). Returns (last, 0, 0) when done.
    """
    n = robots
    nodes = ranges.shape[0]
    npos = np.empty((nodes, 2))
    npos[n:] = beacons
    for t in range(first, last):
        a = t % move.shape[0]
        if resume_substep < 0 or t > first:
            forward, turn = begin_world_tick(
                put[a], put_value[a], get[a], broadcast[a], belief[a], move[a], known, value,
                ts, writer, q_type, q_value, q_ts, q_writer, bc_pending, bc_tag, bc_value,
                turning, max_speed, WHEEL_DISTANCE,
            )  # fmt: skip
            fw[:] = forward
            tn[:] = turn
            status, s = _tick(st, fw, tn, 0, False, substeps, dt, bias, face, length, cell,
                              cells_x)  # fmt: skip
        else:
            status, s = _tick(st, fw, tn, resume_substep, True, substeps, dt, bias, face, length,
                              cell, cells_x)  # fmt: skip
        if status != _DONE:
            return t, status, s
        npos[:n] = st.pos
        budgets[n:] = relay_budget[t % relay_budget.shape[0]]
        indptr, indices = links_and_packets(
            npos, ranges, n, half, budgets, bc_pending, bc_tag, bc_value, q_type, q_value, q_ts,
            q_writer, o_tag, o_value, o_type, o_svalue, o_ts, o_writer, o_bytes,
        )  # fmt: skip
        lost = np.zeros(indices.shape[0], np.bool_)
        _deliver_max(indptr, indices, lost, o_type, o_svalue, o_ts, o_writer, known, value, ts,
                     writer, conflicts, q_type, q_value, q_ts, q_writer)  # fmt: skip
        u = np.random.random(4 * n) if draws else np.empty(0)
        proximity, _, lights, ground, beacon, _, _ = hear_and_sense(
            indptr[: n + 1], indices, lost, o_tag, o_value, heard, st.pos, st.ang, wall, False,
            reach, half, light, False, u, rho, tiles, edge, tile_size, beacons, beacon_zone,
            beacon_range,
        )  # fmt: skip
        fill_observations(obs, offsets, proximity, lights, ground, beacon, heard, known[:n],
                          value[:n], ts[:n])  # fmt: skip
    return last, _DONE, 0


def random_actions(env: SwarmDecisionEnv, seed: int) -> list[SwarmAction]:
    """``ACTION_SETS`` random actions from the action space (opinions undecided)."""
    space = env.action_space(env.possible_agents[0])
    space.seed(seed)
    out = []
    for _ in range(ACTION_SETS):
        dicts = {a: space.sample() for a in env.possible_agents}
        for act in dicts.values():
            act["opinion"] = 0  # no consensus: the episode must not end inside the timing
        out.append(SwarmAction.from_dicts(dicts, env.possible_agents))
    return out


class CompiledWorld:
    """A reset env's world and the arguments of :func:`compiled_ticks` over its arrays."""

    def __init__(self, n: int, seed: int) -> None:
        """Build and reset the env (fast physics, R = 0.8 m) and stack the random actions."""
        env = swarm_decision_v0.parallel_env(
            n_robots=n, physics="fast", comm_range=0.8, max_cycles=10**8
        ).unwrapped
        env.reset_batch(seed=seed)
        world = env.world
        assert world is not None and isinstance(world.physics, FastSwarmPhysics)
        if world.stigmergy.handler is not keep_larger_value:
            raise ValueError("the loop delivers with the default conflict handler only")
        # What step_batch runs: the actions checked and clipped (once: clipping
        # is not idempotent to the last bit).
        agents, keys = env.possible_agents, env.config.stigmergy_keys
        acts = [a.validated(agents, keys) for a in random_actions(env, seed)]
        self.n = n
        self.physics = world.physics
        q, radio, o, arena, floor = (
            world.stigmergy, world.radio, world.radio.outbox, world.arena, world.floor
        )  # fmt: skip
        phases = [beacon_budget(t, env.config.packet_bytes) for t in range(SWARM_LIST_PERIOD)]
        self.head = (
            np.zeros(n), np.zeros(n),
            *(np.stack([getattr(a, k) for a in acts]) for k in
              ("move", "broadcast", "belief", "put", "put_value", "get")),
            q.known, q.value, q.ts, q.writer, q.conflicts, q.q_type, q.q_value, q.q_ts,
            q.q_writer, radio.bc_pending, radio.bc_tag, radio.bc_value, world.turning,
            env.config.max_speed,
        )  # fmt: skip
        ph = self.physics
        self.tail = (
            ph.substeps, ph.dt, ph._bias_coef, ph._face, ph._length, ph._cell, ph._cells_x,
            world._ranges, n, arena.half, radio.budgets, np.array(phases, np.int64), o.bc_tag,
            o.bc_value, o.st_type, o.st_value, o.st_ts, o.st_writer, o.bytes, radio.heard,
            arena.wall_face, world._sensing_reach, arena.light, floor.tiles is None, floor.rho,
            world._no_tiles if floor.tiles is None else floor.tiles, arena.zone_edge,
            env.config.tile_size,
            arena.beacons, arena.beacon_zone, arena.beacon_range,
            np.zeros((n, env.layout.size), np.float32), env.layout.kernel_offsets(),
        )  # fmt: skip
        self.tick = 0

    def run(self, ticks: int) -> None:
        """Advance ``ticks`` ticks in compiled code (growing a physics buffer if one runs out)."""
        last, resume = self.tick + ticks, -1
        while self.tick < last:
            ph = self.physics
            t, status, s = compiled_ticks(self.tick, last, resume, *self.head, ph._state,
                                          *self.tail)  # fmt: skip
            self.tick = t
            if status != _DONE:
                ph._state = _grown(ph._state, status)
                resume = s


def check_same_motion(n: int, seed: int, ticks: int = 100) -> None:
    """Raise unless the loop moves the robots exactly as ``step_batch`` does for ``ticks`` ticks.

    The motion depends on the drive and the physics only, so positions equal
    bit for bit show that the loop runs the tick's kernels as the env does.
    """
    world = CompiledWorld(n, seed)
    world.run(ticks)
    env = swarm_decision_v0.parallel_env(
        n_robots=n, physics="fast", comm_range=0.8, max_cycles=10**8
    ).unwrapped
    env.reset_batch(seed=seed)
    acts = random_actions(env, seed)
    for t in range(ticks):
        env.step_batch(acts[t % ACTION_SETS])
    assert env.world is not None
    gap = float(np.abs(env.world.positions - world.physics._state.pos).max())
    if gap:
        raise AssertionError(f"N = {n}: the compiled loop's robots are {gap:.3g} m off the env's")


def compiled_rate(n: int, seed: int, seconds: float) -> float:
    """Robot-steps per second of the compiled loop on one world, over ``seconds``."""
    world = CompiledWorld(n, seed)
    world.run(5)  # compiled or loaded from the cache before the timer
    chunk = max(1, 20_000 // n)
    ticks, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        world.run(chunk)
        ticks += chunk
    return n * ticks / (time.perf_counter() - start)


def step_batch_rate(n: int, seed: int, seconds: float) -> float:
    """Robot-steps per second of ``step_batch`` with the same random actions."""
    env = swarm_decision_v0.parallel_env(
        n_robots=n, physics="fast", comm_range=0.8, max_cycles=10**8
    ).unwrapped
    env.reset_batch(seed=seed)
    acts = random_actions(env, seed)
    env.step_batch(acts[0])
    ticks, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        env.step_batch(acts[ticks % ACTION_SETS])
        ticks += 1
    return n * ticks / (time.perf_counter() - start)


def _two_processes(n: int, seconds: float) -> float:
    ctx = mp.get_context("spawn")
    with ctx.Pool(2) as pool:
        pool.starmap(compiled_rate, [(n, 0, 0.2), (n, 1, 0.2)])  # import and load the kernels
        rates = pool.starmap(compiled_rate, [(n, 0, seconds), (n, 1, seconds)])
    return float(sum(rates))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[20, 150])
    parser.add_argument("--seconds", type=float, default=5.0, help="wall seconds per figure")
    parser.add_argument("--repeats", type=int, default=3, help="best of, per figure")
    args = parser.parse_args()
    print("| N | step_batch, 1 process | compiled loop, 1 process | compiled / step_batch "
          "| compiled loop, 2 processes | 2 / 1 |")  # fmt: skip
    print("| --- | --- | --- | --- | --- | --- |")
    for n in args.sizes:
        check_same_motion(n, 0)
        batch = one = two = 0.0
        for _ in range(args.repeats):  # interleaved, so that a noisy spell hits all three
            batch = max(batch, step_batch_rate(n, 0, args.seconds))
            one = max(one, compiled_rate(n, 0, args.seconds))
            two = max(two, _two_processes(n, args.seconds))
        print(f"| {n} | {batch:,.0f} | {one:,.0f} | {one / batch:.2f}x | {two:,.0f} "
              f"| {two / one:.2f}x |")  # fmt: skip
    print(f"\nrobot-steps per second, random actions, R = 0.8 m, fast physics; "
          f"load average {os.getloadavg()[0]:.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
