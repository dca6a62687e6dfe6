"""Virtual stigmergy (docs/environment.md's protocol) on robots standing at known places.

Robots are put in chains spaced under the radio range R but over R / 2, so
each hears only its chain neighbours, or in groups out of each other's range,
with ``placed_env`` (conftest.py) and zero move actions. A robot's replica is
read from its observation (``stig_known``, ``stig_value``,
``stig_timestamp``); conflicts from the env's per-robot counter.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import idle, place
from numba import njit

from swarm_decision_env.world.comms.stigmergy import MSG_NONE


def chain(n: int, spacing: float) -> list[tuple[float, float]]:
    """N robots on the x axis, ``spacing`` apart, centred on the nest."""
    x0 = -spacing * (n - 1) / 2.0
    return [(x0 + i * spacing, 0.0) for i in range(n)]


def replica(env, obs, robot: int | slice = slice(None), key: int = 0):
    """Return (known, value, timestamp) of ``key`` in the replicas of ``robot``."""
    f = env.layout.field
    return (
        f(obs, "stig_known")[robot, key],
        f(obs, "stig_value")[robot, key],
        f(obs, "stig_timestamp")[robot, key],
    )


CHAINS = [
    pytest.param(0.4, 0.3, 11, id="R0.4-spacing0.3"),
    pytest.param(0.8, 0.5, 7, id="R0.8-spacing0.5"),
    pytest.param(1.2, 0.9, 5, id="R1.2-spacing0.9"),
]


@pytest.mark.parametrize(("comm_range", "spacing", "n"), CHAINS)
@pytest.mark.parametrize("source", ["end", "middle"])
def test_put_travels_one_hop_per_tick(
    placed_env, comm_range: float, spacing: float, n: int, source: str
) -> None:
    env = placed_env(chain(n, spacing), comm_range=comm_range)
    writer = 0 if source == "end" else n // 2
    hops = np.abs(np.arange(n) - writer)
    action = idle(env)
    action.put[writer, 0] = True
    action.put_value[writer, 0] = 0.6
    for tick in range(1, int(hops.max()) + 3):
        obs = env.step_batch(action if tick == 1 else idle(env)).observations
        known, value, ts = replica(env, obs)
        # hop k has it after k ticks (hop 1 in the very step of the put), not sooner
        np.testing.assert_array_equal(
            known, (hops <= tick).astype(np.float32), err_msg=f"tick {tick}"
        )
        np.testing.assert_allclose(value[hops <= tick], 0.6, atol=1e-6)
        np.testing.assert_array_equal(ts[hops <= tick], 1.0)
    assert env.world.replicas.writer[:, 0].tolist() == [writer] * n
    assert env.world.replicas.conflicts.sum() == 0


def test_two_groups_out_of_range_never_share(placed_env) -> None:
    left = [(-1.6, -0.3), (-1.3, 0.0), (-1.6, 0.3), (-1.0, 0.3)]
    right = [(1.6, -0.3), (1.3, 0.0), (1.6, 0.3), (1.0, -0.3)]
    env = placed_env(left + right, comm_range=0.8)  # nearest members 2.0 m apart
    g1, g2 = slice(0, 4), slice(4, 8)
    for tick in range(60):
        action = idle(env)
        action.get[:, :] = True  # everyone queries both keys every tick
        if tick % 10 == 0:  # each group's writer keeps putting its own key
            action.put[0, 0] = True
            action.put_value[0, 0] = 0.1 + tick / 100
            action.put[4, 1] = True
            action.put_value[4, 1] = 0.9 - tick / 100
        obs = env.step_batch(action).observations
        known = env.layout.field(obs, "stig_known")
        assert not known[g2, 0].any() and not known[g1, 1].any(), f"tick {tick}"
    assert known[g1, 0].all() and known[g2, 1].all()  # inside each group it spread
    np.testing.assert_array_equal(env.layout.field(obs, "stig_timestamp")[g1, 0], 6.0)


def test_equal_timestamp_puts_conflict_where_they_meet_even_chain(placed_env) -> None:
    """Chain of 6: robot 0 puts 0.3, robot 5 puts 0.8, both with timestamp 1.

    The waves travel one hop per tick and cross between robots 2 and 3 at
    tick 3: each of the two holds one entry and receives the other, a
    conflict; the larger value wins and travels on to robot 0, overwriting
    the smaller one with one conflict per robot on that side.
    """
    n = 6
    env = placed_env(chain(n, 0.3), comm_range=0.4)
    action = idle(env)
    action.put[[0, n - 1], 0] = True
    action.put_value[0, 0] = 0.3
    action.put_value[n - 1, 0] = 0.8
    expected = {1: [0] * 6, 2: [0] * 6, 3: [0, 0, 1, 1, 0, 0], 4: [0, 1, 1, 1, 0, 0]}
    for tick in range(1, 2 * n + 1):
        obs = env.step_batch(action if tick == 1 else idle(env)).observations
        conflicts = env.world.replicas.conflicts.tolist()
        assert conflicts == expected.get(tick, [1, 1, 1, 1, 0, 0]), f"tick {tick}"
    known, value, ts = replica(env, obs)
    assert known.all()
    np.testing.assert_allclose(value, 0.8, atol=1e-6)  # the larger value everywhere
    np.testing.assert_array_equal(ts, 1.0)
    assert env.world.replicas.writer[:, 0].tolist() == [n - 1] * n
    # the network falls quiet once every replica agrees
    assert env.world.radio.outbox.bytes.sum() == 0
    assert (env.world.replicas.q_type == MSG_NONE).all()


def test_a_conflict_winner_waits_behind_a_queued_entry_of_its_timestamp(placed_env) -> None:
    """Chain of 7: the waves of 0.3 (robot 0) and 0.8 (robot 6) meet at robot 3.

    Robot 3 hears 0.3 first (senders are taken in increasing id) and queues
    it; the 0.8 it hears next wins the conflict and is stored, but Buzz's
    out-queue keeps a queued message of the same timestamp, so robot 3 sends
    0.3: robot 4 counts a conflict and keeps 0.8, and robots 0-2 keep 0.3,
    the replicas quiet but split. A get heals it: robot 2's QUERY carries
    its 0.3 to robot 3, which counts a conflict and answers with 0.8.
    """
    n = 7
    env = placed_env(chain(n, 0.3), comm_range=0.4)
    action = idle(env)
    action.put[[0, n - 1], 0] = True
    action.put_value[0, 0] = 0.3
    action.put_value[n - 1, 0] = 0.8
    for tick in range(1, 2 * n + 1):
        obs = env.step_batch(action if tick == 1 else idle(env)).observations
    assert env.world.replicas.conflicts.tolist() == [0, 0, 0, 1, 1, 0, 0]
    np.testing.assert_allclose(replica(env, obs)[1], [0.3] * 3 + [0.8] * 4, atol=1e-6)
    assert (env.world.replicas.q_type == MSG_NONE).all()  # quiet, though split
    ask = idle(env)
    ask.get[2, 0] = True
    env.step_batch(ask)
    for _ in range(n):
        obs = env.step_batch(idle(env)).observations
    np.testing.assert_allclose(replica(env, obs)[1], 0.8, atol=1e-6)
    assert env.world.replicas.conflicts.tolist() == [1, 1, 1, 2, 1, 0, 0]
    assert (env.world.replicas.q_type == MSG_NONE).all()


@njit
def keep_larger_writer(local_value, local_writer, value, writer):
    """A custom handler: the entry written by the larger robot id wins."""
    return writer > local_writer


@pytest.mark.parametrize(
    ("handler", "settled"),
    [
        pytest.param("max_value", 0.8, id="max_value"),
        pytest.param("min_value", 0.2, id="min_value"),
        pytest.param(keep_larger_writer, 0.2, id="custom-njit-larger-writer"),
    ],
)
def test_conflict_handler_decides_the_entry_kept(placed_env, handler, settled: float) -> None:
    n = 5
    env = placed_env(chain(n, 0.3), comm_range=0.4, conflict_handler=handler)
    action = idle(env)
    action.put[[0, n - 1], 0] = True
    action.put_value[0, 0] = 0.8  # robot 0 writes the larger value
    action.put_value[n - 1, 0] = 0.2  # robot 4, the larger id, the smaller one
    env.step_batch(action)
    for _ in range(2 * n):
        env.step_batch(idle(env))
    # The waves meet at robot 2, which sends the entry it queued first (Buzz's queue
    # keeps a queued message of the same timestamp): one get by everyone heals the split.
    ask = idle(env)
    ask.get[:, 0] = True
    env.step_batch(ask)
    for _ in range(2 * n):
        obs = env.step_batch(idle(env)).observations
    _, value, _ = replica(env, obs)
    np.testing.assert_allclose(value, settled, atol=1e-6)
    assert env.world.replicas.conflicts.sum() > 0
    assert (env.world.replicas.q_type == MSG_NONE).all()


@pytest.mark.parametrize("handler", ["max_value", "min_value"])
def test_equal_values_by_different_writers_settle(placed_env, handler: str) -> None:
    """A tie in value is broken the same way on both sides: one conflict, then quiet."""
    env = placed_env(chain(3, 0.3), comm_range=0.4, conflict_handler=handler)
    action = idle(env)
    action.put[[0, 2], 0] = True
    action.put_value[[0, 2], 0] = 0.5  # the same value, the same timestamp
    env.step_batch(action)
    for _ in range(8):
        env.step_batch(idle(env))
    # Robot 1 hears robot 0's entry first and queues it; robot 2's wins the conflict
    # but waits behind it (same timestamp), so robot 0 keeps its own until a get.
    assert env.world.replicas.writer[:, 0].tolist() == [0, 2, 2]
    ask = idle(env)
    ask.get[0, 0] = True
    env.step_batch(ask)
    for _ in range(8):
        batch = env.step_batch(idle(env))
    assert env.world.replicas.writer[:, 0].tolist() == [2, 2, 2]  # the larger writer id
    assert batch.conflicts.tolist() == [1, 2, 1]
    assert env.world.radio.outbox.bytes.sum() == 0
    assert (env.world.replicas.q_type == MSG_NONE).all()


def test_newer_timestamp_wins_without_conflict(placed_env) -> None:
    env = placed_env(chain(5, 0.3), comm_range=0.4)
    first = idle(env)
    first.put[0, 0] = True
    first.put_value[0, 0] = 0.9
    env.step_batch(first)
    for _ in range(6):
        env.step_batch(idle(env))
    second = idle(env)
    second.put[4, 0] = True  # robot 4 knows the key: its put gets timestamp 2
    second.put_value[4, 0] = 0.1
    env.step_batch(second)
    for _ in range(6):
        obs = env.step_batch(idle(env)).observations
    known, value, ts = replica(env, obs)
    np.testing.assert_allclose(value, 0.1, atol=1e-6)  # newer, though smaller
    np.testing.assert_array_equal(ts, 2.0)
    assert env.world.replicas.conflicts.sum() == 0


def test_late_arrival_learns_a_key_by_get(placed_env) -> None:
    env = placed_env([(-1.5, 0.0), (1.5, 0.0)], comm_range=0.8)
    action = idle(env)
    action.put[0, 0] = True
    action.put_value[0, 0] = 0.7
    env.step_batch(action)
    for _ in range(3):  # the PUT went out and reached no one
        env.step_batch(idle(env))
    place(env, [(-1.5, 0.0), (-1.0, 0.0)])  # robot 1 comes into range
    for _ in range(3):  # nobody re-sends an old entry unasked
        obs = env.step_batch(idle(env)).observations
        assert replica(env, obs, robot=1)[0] == 0.0
    ask = idle(env)
    ask.get[1, 0] = True  # QUERY with an unknown key: robot 0 replies with a PUT
    obs = env.step_batch(ask).observations
    assert replica(env, obs, robot=1)[0] == 0.0  # the reply leaves with the next packet
    obs = env.step_batch(idle(env)).observations
    known, value, ts = replica(env, obs, robot=1)
    assert (known, ts) == (1.0, 1.0)
    assert value == pytest.approx(0.7)


def test_query_carrying_a_newer_entry_updates_the_receiver(placed_env) -> None:
    env = placed_env([(-1.5, 0.0), (1.5, 0.0)], comm_range=0.8)
    for value in (0.2, 0.4, 0.6):  # robot 1 alone puts three times: timestamp 3
        action = idle(env)
        action.put[1, 0] = True
        action.put_value[1, 0] = value
        env.step_batch(action)
    action = idle(env)
    action.put[0, 0] = True  # robot 0 alone: timestamp 1
    action.put_value[0, 0] = 0.9
    env.step_batch(action)
    env.step_batch(idle(env))
    place(env, [(-1.5, 0.0), (-1.0, 0.0)])
    ask = idle(env)
    ask.get[1, 0] = True
    obs = env.step_batch(ask).observations
    known, value, ts = replica(env, obs, robot=0)
    assert (known, ts) == (1.0, 3.0)
    assert value == pytest.approx(0.6)
    assert env.world.replicas.conflicts.sum() == 0
