"""Every tick of the package equals the world's parts called one by one, bit for bit.

Three paths: the env's default (the one-call tick where it is supported, else
``World.step``), ``World.step`` itself (the one-call tick turned off), and
``tests/reference_tick.py`` (each part's own method).
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
import pytest
from reference_tick import tick_by_parts

from swarm_decision_env.batched.group_tick import supports_world
from swarm_decision_env.env.parallel_env import BatchStep, SwarmDecisionEnv
from swarm_decision_env.spaces.actions import SwarmAction

FIELDS = ("observations", "rewards", "terminated", "truncated", "avoiding", "contact",
          "conflicts", "opinion", "zone", "position", "heading")  # fmt: skip


def _actions(n: int, keys: int, ticks: int) -> list[SwarmAction]:
    rng = np.random.default_rng(11)
    return [
        SwarmAction(
            move=rng.uniform(-1.0, 1.0, (n, 2)), broadcast=rng.integers(0, 3, n),
            belief=rng.random(n), put=rng.random((n, keys)) < 0.3,
            put_value=rng.random((n, keys)), get=rng.random((n, keys)) < 0.3,
            opinion=np.zeros(n, np.int8),
        )  # fmt: skip
        for _ in range(ticks)
    ]


def _custom_handler() -> Any:
    from numba import njit

    @njit
    def keep_writer_order(local_value: float, local_writer: int, value: float,
                          writer: int) -> bool:  # fmt: skip
        return writer > local_writer  # keep the entry of the larger writer id

    return keep_writer_order


def _rollout(kwargs: dict[str, Any], path: str, ticks: int = 120) -> list[BatchStep]:
    """One episode's steps through ``path``: "default", "world_step" or "parts"."""
    env = SwarmDecisionEnv(max_cycles=10**6, **kwargs)
    env.reset_batch(seed=4)
    world = env.world
    assert world is not None
    if path != "default":
        env._fused = False  # this episode: no one-call tick
    if path == "parts":
        world.step = functools.partial(tick_by_parts, world)  # type: ignore[method-assign]
    actions = _actions(env.config.n_robots, env.config.stigmergy_keys, ticks)
    steps = [env.step_batch(action) for action in actions]
    assert (env._fused is not False) == (path == "default" and supports_world(env))
    return steps


def _assert_same(a_steps: list[BatchStep], b_steps: list[BatchStep]) -> None:
    for tick, (a, b) in enumerate(zip(a_steps, b_steps, strict=True)):
        for field in FIELDS:
            np.testing.assert_array_equal(
                getattr(a, field), getattr(b, field), err_msg=f"{field} at tick {tick}"
            )


@pytest.mark.parametrize(
    "kwargs",
    [
        {"n_robots": 20, "physics": "fast", "comm_range": 1.2},
        {"n_robots": 12, "physics": "pymunk", "packet_loss": 0.3, "floor": "tiles"},
        {"n_robots": 16, "physics": "fast", "profile": "study", "failures": "mute:3@1+crash:2@2",
         "conflict_handler": "min_value"},  # fmt: skip
        # pymunk without loss: World.step ends the tick in finish_world_tick, with the
        # relaying beacons' rows and budgets and a scenario's silent and deaf robots.
        {"n_robots": 14, "physics": "pymunk", "comm_range": 0.4, "beacon_relay": True,
         "failures": "crash:2@1+mute:2@1.5"},  # fmt: skip
        # A custom conflict handler: its own delivery kernel, the calls one by one.
        {"n_robots": 12, "physics": "fast", "conflict_handler": _custom_handler()},
    ],
    ids=["fast", "pymunk-loss-tiles", "study-failures-min", "pymunk-relay-failures",
         "fast-custom-handler"],
)
def test_every_tick_path_equals_the_parts(kwargs: dict[str, Any]) -> None:
    parts = _rollout(kwargs, "parts")
    assert any(s.conflicts.any() for s in parts)  # the stigmergy path was exercised
    _assert_same(_rollout(kwargs, "default"), parts)
    _assert_same(_rollout(kwargs, "world_step"), parts)


def test_every_tick_path_equals_the_parts_with_relaying_beacons() -> None:
    kwargs = {"n_robots": 20, "physics": "fast", "comm_range": 0.4, "beacon_relay": True}
    parts = _rollout(kwargs, "parts", ticks=200)
    _assert_same(_rollout(kwargs, "default", ticks=200), parts)
    _assert_same(_rollout(kwargs, "world_step", ticks=200), parts)


def _far_apart_in_zone_a(relay: bool, ticks: int) -> tuple[SwarmDecisionEnv, np.ndarray]:
    """Two robots at the two ends of zone A, out of each other's 0.4 m range; robot 0 puts."""
    env = SwarmDecisionEnv(n_robots=2, physics="fast", comm_range=0.4, beacon_relay=relay)
    positions = np.array([[-1.8, 1.85], [1.8, 1.85]])
    env.reset_batch(seed=0, options={"positions": positions, "headings": np.zeros(2)})
    keys = env.config.stigmergy_keys
    still = {"move": np.zeros((2, 2)), "broadcast": np.zeros(2), "belief": np.zeros(2),
             "put_value": np.full((2, keys), 0.7), "get": np.zeros((2, keys)),
             "opinion": np.zeros(2)}  # fmt: skip
    put = np.zeros((2, keys))
    put[0, 0] = 1.0
    env.step_batch(SwarmAction(put=put, **still))
    for _ in range(ticks):
        step = env.step_batch(SwarmAction(put=np.zeros((2, keys)), **still))
    assert env.world is not None
    return env, step.observations


def test_relaying_beacons_carry_a_put_along_the_zone() -> None:
    env, obs = _far_apart_in_zone_a(relay=True, ticks=30)
    layout = env.layout
    assert layout.field(obs, "stig_known")[1, 0] == 1.0  # through the five zone A beacons
    assert layout.field(obs, "stig_value")[1, 0] == pytest.approx(0.7)
    assert env.world is not None and env.world.stigmergy.known[2:7, 0].all()
    assert not env.world.stigmergy.known[7:, 0].any()  # zone B's beacons are 4.4 m away
    assert env.world.replicas.conflicts.shape == (2,)  # metrics count robots only
    _, alone = _far_apart_in_zone_a(relay=False, ticks=30)
    assert layout.field(alone, "stig_known")[1, 0] == 0.0


def test_a_beacon_relays_one_message_a_tick_and_none_with_the_swarm_list() -> None:
    from swarm_decision_env.world.comms.radio import STIGMERGY_BYTES, beacon_budget

    assert beacon_budget(0, 75) == 0  # the swarm list's tick: 75 - 40 - 7 < 33
    assert beacon_budget(1, 75) == STIGMERGY_BYTES  # 75 - 40 = 35: one message
    assert beacon_budget(13, 150) == 3 * STIGMERGY_BYTES
    assert beacon_budget(10, 40) == 0


@pytest.mark.parametrize("comm_range", [0.0, 0.4, 1.2, 1.5])
def test_radio_links_are_the_filtered_neighbour_lists(comm_range: float) -> None:
    """The robots' grid at their own range plus the relays' links: the links at the
    largest range filtered by the sender's range, row for row."""
    from reference_tick import within_sender_range

    from swarm_decision_env.world.comms.links import radio_links
    from swarm_decision_env.world.neighbors import neighbour_lists

    beacons = np.array([[-1.8 + 0.9 * i, 2.2 * side] for side in (1, -1) for i in range(5)])
    rng = np.random.default_rng(7)
    for n in (1, 2, 20, 150):
        robots = rng.uniform(-1.9, 1.9, size=(n, 2))
        robots[: n // 4] = robots[0]  # coincident robots
        pos = np.concatenate([robots, beacons])
        ranges = np.full(pos.shape[0], comm_range)
        ranges[n:] = 1.2
        indptr, indices = neighbour_lists(pos, ranges.max(), 2.0)
        want = within_sender_range(pos, ranges, indptr, indices)
        got = radio_links(pos, ranges, n, 2.0)
        np.testing.assert_array_equal(got[0], want[0])
        np.testing.assert_array_equal(got[1], want[1])
        alone = radio_links(robots, ranges[:n], n, 2.0)  # no relays: the grid alone
        np.testing.assert_array_equal(alone[1], neighbour_lists(robots, comm_range, 2.0)[1])


def test_points_exactly_the_radius_apart_are_neighbours() -> None:
    """Two robots exactly R = 0.4 m apart, where 4 m / R cells are R wide: rounding
    put them two cells apart and the pair was lost (with enough robots for 10 cells)."""
    from swarm_decision_env.world.neighbors import neighbour_lists

    rng = np.random.default_rng(3)
    for radius, pair in ((0.4, [[0.3, -0.8], [0.3, -0.4]]), (0.8, [[-0.8, 0.3], [0.0, 0.3]])):
        points = np.concatenate([pair, rng.uniform(-1.9, 1.9, size=(148, 2))])
        d2 = ((points[:, None, :] - points[None, :, :]) ** 2).sum(-1)
        assert d2[0, 1] == radius * radius
        want = (d2 <= radius * radius) & ~np.eye(len(points), dtype=bool)
        indptr, indices = neighbour_lists(points, radius, 2.0)
        got = np.zeros_like(want)
        for r in range(len(points)):
            got[r, indices[indptr[r] : indptr[r + 1]]] = True
        np.testing.assert_array_equal(got, want)
