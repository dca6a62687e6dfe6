"""The radio: range-limited broadcast, the 75-byte packet budget, priorities, packet loss.

Robots stand where ``placed_env`` (conftest.py) puts them and move not at
all (zero move actions), so who is within range R of whom is known exactly.
What a robot heard is read from its observation (``radio_count``,
``radio_mean``, ``stig_known``); the bytes each robot sent in a tick are the
radio's outbox snapshot.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import idle, place

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.world.comms.radio import BROADCAST_BYTES, STIGMERGY_BYTES, TAG_A, TAG_B
from swarm_decision_env.world.comms.stigmergy import MSG_NONE, MSG_PUT, MSG_QUERY

RANGES = [pytest.param(r, id=f"R{r}") for r in (0.4, 0.8, 1.2)]


@pytest.mark.parametrize("comm_range", RANGES)
def test_broadcast_reaches_exactly_the_robots_within_range(placed_env, comm_range: float) -> None:
    # Robot 0 at the centre; the others at known distances, in different directions.
    distances = [0.2, comm_range - 0.01, comm_range + 0.01, 1.6]
    angles = [0.0, math.pi / 2, math.pi, 3 * math.pi / 2]
    positions = [(0.0, 0.0)] + [
        (d * math.cos(a), d * math.sin(a)) for d, a in zip(distances, angles, strict=True)
    ]
    env = placed_env(positions, comm_range=comm_range)
    action = idle(env)
    action.broadcast[0] = TAG_A
    action.belief[0] = 0.7
    obs = env.step_batch(action).observations
    count = env.layout.field(obs, "radio_count")
    mean = env.layout.field(obs, "radio_mean")
    hears = np.array([False, True, True, False, False])  # the sender does not hear itself
    np.testing.assert_array_equal(count[:, 0], hears.astype(np.float32))
    np.testing.assert_array_equal(count[:, 1], 0.0)  # nothing tagged B
    np.testing.assert_allclose(mean[:, 0], np.where(hears, 0.7, 0.0), atol=1e-6)
    # The summary covers this tick only: the next silent tick hears nothing.
    obs = env.step_batch(idle(env)).observations
    np.testing.assert_array_equal(env.layout.field(obs, "radio_count"), 0.0)


@pytest.mark.parametrize("comm_range", RANGES)
def test_swarm_broadcast_counts_every_neighbour_once(comm_range: float) -> None:
    n = 60
    env = swarm_decision_v0.parallel_env(n_robots=n, comm_range=comm_range)
    env.reset(seed=4)
    action = idle(env)
    tags = np.where(np.arange(n) % 3 == 0, TAG_A, TAG_B)
    beliefs = np.linspace(0.0, 1.0, n)
    action.broadcast[:] = tags
    action.belief[:] = beliefs
    obs = env.step_batch(action).observations
    pos = env.world.positions
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    within = (d <= comm_range) & ~np.eye(n, dtype=bool)
    count = env.layout.field(obs, "radio_count")
    mean = env.layout.field(obs, "radio_mean")
    for col, tag in ((0, TAG_A), (1, TAG_B)):
        senders = within & (tags == tag)[None, :]
        expected_count = senders.sum(axis=1)
        np.testing.assert_array_equal(count[:, col], expected_count)
        sums = senders @ beliefs
        expected_mean = np.divide(sums, expected_count, out=np.zeros(n), where=expected_count > 0)
        np.testing.assert_allclose(mean[:, col], expected_mean, atol=1e-6)
    assert within.sum() > 0  # the check saw some links


def _pair(placed_env, **kwargs):
    """Two robots 0.3 m apart, well within the default 0.8 m range."""
    return placed_env([(0.0, 0.0), (0.3, 0.0)], **kwargs)


@pytest.mark.parametrize(
    ("packet_bytes", "per_tick"),
    [
        pytest.param(68, [2, 1], id="68B-two-then-one"),
        pytest.param(75, [2, 1], id="75B-two-then-one"),
        pytest.param(93, [3], id="93B-all-three"),
    ],
)
def test_three_stigmergy_messages_share_the_packet_budget(
    placed_env, packet_bytes: int, per_tick: list[int]
) -> None:
    env = _pair(placed_env, stigmergy_keys=3, packet_bytes=packet_bytes)
    action = idle(env)
    action.put[0, :] = True
    action.put_value[0, :] = [0.1, 0.2, 0.3]
    known_total = 0
    for tick, sent in enumerate(per_tick):
        obs = env.step_batch(action if tick == 0 else idle(env)).observations
        assert env.world.radio.outbox.bytes[0] == sent * STIGMERGY_BYTES
        known = env.layout.field(obs, "stig_known")[1]
        known_total += sent
        # Buzz order: messages leave key by key.
        np.testing.assert_array_equal(known, [1.0] * known_total + [0.0] * (3 - known_total))
    np.testing.assert_allclose(env.layout.field(obs, "stig_value")[1], [0.1, 0.2, 0.3], atol=1e-6)


def test_broadcast_goes_before_a_stigmergy_put(placed_env) -> None:
    env = _pair(placed_env)  # 75 B: 68 + 31 do not fit together
    action = idle(env)
    action.broadcast[0] = TAG_B
    action.belief[0] = 0.4
    action.put[0, 0] = True
    action.put_value[0, 0] = 0.9
    obs = env.step_batch(action).observations
    assert env.world.radio.outbox.bytes[0] == BROADCAST_BYTES
    assert env.layout.field(obs, "radio_count")[1].tolist() == [0.0, 1.0]
    assert env.layout.field(obs, "stig_known")[1, 0] == 0.0
    obs = env.step_batch(idle(env)).observations
    assert env.world.radio.outbox.bytes[0] == STIGMERGY_BYTES
    assert env.layout.field(obs, "stig_known")[1, 0] == 1.0


def test_broadcast_and_put_fit_a_larger_packet(placed_env) -> None:
    env = _pair(placed_env, packet_bytes=BROADCAST_BYTES + STIGMERGY_BYTES)
    action = idle(env)
    action.broadcast[0] = TAG_A
    action.put[0, 0] = True
    obs = env.step_batch(action).observations
    assert env.layout.field(obs, "radio_count")[1, 0] == 1.0
    assert env.layout.field(obs, "stig_known")[1, 0] == 1.0


def test_put_goes_before_queries(placed_env) -> None:
    env = _pair(placed_env, stigmergy_keys=3)
    action = idle(env)
    action.get[0, 0:2] = True  # two QUERYs, keys 0 and 1
    action.put[0, 2] = True  # one PUT, key 2
    env.step_batch(action)
    sent = env.world.radio.outbox.st_type[0].tolist()
    assert sent == [MSG_QUERY, MSG_NONE, MSG_PUT]  # the PUT and the first QUERY fit
    env.step_batch(idle(env))
    assert env.world.radio.outbox.st_type[0].tolist() == [MSG_NONE, MSG_QUERY, MSG_NONE]


def test_a_broadcast_waits_in_the_queue_until_it_is_sent(placed_env) -> None:
    env = _pair(placed_env, stigmergy_keys=3)
    env.step_batch(idle(env))
    # The broadcast always fits an empty packet: it leaves the same tick, once.
    action = idle(env)
    action.broadcast[1] = TAG_A
    obs = env.step_batch(action).observations
    assert env.layout.field(obs, "radio_count")[0, 0] == 1.0
    obs = env.step_batch(idle(env)).observations
    assert env.layout.field(obs, "radio_count")[0, 0] == 0.0


def _loss_run(seed: int, loss: float, ticks: int = 60):
    n = 30
    env = swarm_decision_v0.parallel_env(n_robots=n, comm_range=1.2, packet_loss=loss)
    env.reset(seed=seed)
    action = idle(env)
    action.broadcast[:] = TAG_A
    heard = np.array(
        [
            env.layout.field(env.step_batch(action).observations, "radio_count")[:, 0]
            for _ in range(ticks)
        ]
    )
    pos = env.world.positions
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    links = int(((d <= 1.2) & ~np.eye(n, dtype=bool)).sum())
    return heard, links * ticks


@pytest.mark.parametrize("loss", [pytest.param(p, id=f"loss{p}") for p in (0.05, 0.3, 0.7)])
def test_packet_loss_drops_the_expected_fraction(loss: float) -> None:
    heard, packets = _loss_run(seed=8, loss=loss)
    lost = packets - int(heard.sum())
    sigma = math.sqrt(packets * loss * (1 - loss))
    assert abs(lost - packets * loss) <= 5 * sigma, (
        f"lost {lost} of {packets}, expected {packets * loss:.0f} +- {5 * sigma:.0f} (5 sigma)"
    )


def test_no_packet_loss_by_default() -> None:
    heard, packets = _loss_run(seed=8, loss=0.0, ticks=5)
    assert int(heard.sum()) == packets


def test_packet_loss_is_seeded() -> None:
    a, _ = _loss_run(seed=21, loss=0.3, ticks=20)
    b, _ = _loss_run(seed=21, loss=0.3, ticks=20)
    c, _ = _loss_run(seed=22, loss=0.3, ticks=20)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_moving_out_of_range_stops_reception(placed_env) -> None:
    env = _pair(placed_env)
    action = idle(env)
    action.broadcast[0] = TAG_A
    assert env.layout.field(env.step_batch(action).observations, "radio_count")[1, 0] == 1.0
    place(env, [(0.0, 0.0), (0.0, 0.81)])
    assert env.layout.field(env.step_batch(action).observations, "radio_count")[1, 0] == 0.0
