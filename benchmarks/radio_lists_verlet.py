"""A design tried and not shipped: the radio's neighbour lists from a Verlet list.

The radio's links at range R are the robots' neighbour lists, built every
tick on a cell grid (:func:`swarm_decision_env.neighbors.neighbour_lists`).
A Verlet list keeps the candidate pairs within R plus a margin and rebuilds
them only once some robot has moved half the margin since the last build;
each tick filters the candidates by distance, which gives the same lists
bit for bit (checked here on every tick before timing). This records a real
trajectory (the strategy in the loop on the fast backend), then times both
over it in compiled loops.

It lost where it was tried (N = 150, R = 0.8, Division of Labor and Honey
Bee): the robots move up to 5 cm a tick, so a 0.1 m margin rebuilds every
tick and a 0.2 m margin every second tick, and each rebuild is a grid
query at the larger radius.

    python benchmarks/radio_lists_verlet.py [--n 150] [--range 0.8]
        [--margins 0.1 0.2] [--strategies division_of_labor honey_bee] [--ticks 2000]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from numba import njit

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.baselines import make
from swarm_decision_env.neighbors import neighbour_lists
from swarm_decision_env.tick_kernels import within_sender_range

# The kernels here are not cached: the script is loaded under two module names
# (by its test and from the command line), and numba's cache cannot serve both.


def trajectory(n: int, comm_range: float, strategy: str, ticks: int) -> tuple[np.ndarray, float]:
    """Robot positions over ``ticks`` ticks after 200 of warm-up, shape (ticks, n, 2), and half."""
    env = swarm_decision_v0.parallel_env(
        n_robots=n, physics="fast", comm_range=comm_range, max_cycles=10**7
    ).unwrapped
    policy = make(strategy)
    policy.reset(env.possible_agents, env.layout, seed=0)
    batch = env.reset_batch(seed=0)
    out = []
    for t in range(200 + ticks):
        action = policy.act(batch.observations)
        action.opinion[:] = 0  # undecided: the episode goes on
        batch = env.step_batch(action)
        if t >= 200:
            out.append(env.world.positions.copy())
    return np.array(out), env.world.arena.half


@njit
def _max_move2(pos: np.ndarray, ref: np.ndarray) -> float:
    m = 0.0
    for i in range(pos.shape[0]):
        dx = pos[i, 0] - ref[i, 0]
        dy = pos[i, 1] - ref[i, 1]
        m = max(m, dx * dx + dy * dy)
    return m


@njit
def _grid_loop(traj: np.ndarray, radius: float, half: float) -> int:
    total = 0
    for t in range(traj.shape[0]):
        _, indices = neighbour_lists(traj[t], radius, half)
        total += indices.shape[0]
    return total


@njit
def _filter_rows(
    pos: np.ndarray, radius: float, cand_ptr: np.ndarray, cand: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    # The candidates within radius, rows kept in order (the radio's own filter).
    return within_sender_range(pos, np.full(pos.shape[0], radius), cand_ptr, cand)


@njit
def _verlet_loop(traj: np.ndarray, radius: float, margin: float, half: float) -> tuple[int, int]:
    # Rebuild once a robot moved half the margin (a hair less, for rounding).
    limit = (0.5 * margin) ** 2 * 0.999
    ref = traj[0].copy()
    cand_ptr, cand = neighbour_lists(ref, radius + margin, half)
    total, builds = 0, 1
    for t in range(traj.shape[0]):
        pos = traj[t]
        if _max_move2(pos, ref) >= limit:
            ref = pos.copy()
            cand_ptr, cand = neighbour_lists(ref, radius + margin, half)
            builds += 1
        _, indices = _filter_rows(pos, radius, cand_ptr, cand)
        total += indices.shape[0]
    return total, builds


def check_equal(traj: np.ndarray, radius: float, margin: float, half: float) -> None:
    """Raise AssertionError unless the Verlet lists equal the grid's on every tick."""
    limit = (0.5 * margin) ** 2 * 0.999
    ref = traj[0].copy()
    cand_ptr, cand = neighbour_lists(ref, radius + margin, half)
    for pos in traj:
        if _max_move2(pos, ref) >= limit:
            ref = pos.copy()
            cand_ptr, cand = neighbour_lists(ref, radius + margin, half)
        grid = neighbour_lists(pos, radius, half)
        verlet = _filter_rows(pos, radius, cand_ptr, cand)
        assert np.array_equal(grid[0], verlet[0]) and np.array_equal(grid[1], verlet[1])


def measure(traj: np.ndarray, radius: float, margin: float, half: float) -> dict[str, float]:
    """Best of 3: us per tick of the grid and of the Verlet list, and the rebuilds."""
    check_equal(traj, radius, margin, half)
    _grid_loop(traj[:2], radius, half)
    _verlet_loop(traj[:2], radius, margin, half)
    grid, verlet, builds = np.inf, np.inf, 0
    for _ in range(3):
        start = time.perf_counter()
        _grid_loop(traj, radius, half)
        grid = min(grid, time.perf_counter() - start)
        start = time.perf_counter()
        _, builds = _verlet_loop(traj, radius, margin, half)
        verlet = min(verlet, time.perf_counter() - start)
    ticks = traj.shape[0]
    return {"grid_us": grid / ticks * 1e6, "verlet_us": verlet / ticks * 1e6,
            "builds": float(builds), "ticks": float(ticks)}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=150)
    parser.add_argument("--range", type=float, default=0.8, dest="comm_range")
    parser.add_argument("--margins", type=float, nargs="+", default=[0.1, 0.2])
    parser.add_argument(
        "--strategies", nargs="+", default=["division_of_labor", "honey_bee"]
    )
    parser.add_argument("--ticks", type=int, default=2000)
    args = parser.parse_args()
    print(f"N = {args.n}, R = {args.comm_range} m, load average {os.getloadavg()[0]:.2f}")
    print("| strategy | margin m | grid us/tick | Verlet us/tick | grid / Verlet | rebuilds |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for strategy in args.strategies:
        traj, half = trajectory(args.n, args.comm_range, strategy, args.ticks)
        for margin in args.margins:
            m = measure(traj, args.comm_range, margin, half)
            print(
                f"| {strategy} | {margin} | {m['grid_us']:.1f} | {m['verlet_us']:.1f} "
                f"| {m['grid_us'] / m['verlet_us']:.2f} | {m['builds']:.0f} of {m['ticks']:.0f} |"
            )


if __name__ == "__main__":
    main()
