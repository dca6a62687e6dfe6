"""Sensor readings from known geometry, read through the observation by field name.

Robots are put at chosen poses with the ``placed_env`` fixture (conftest.py)
and given zero move actions, so they stand still; one idle tick later the
observation holds what the sensors read there. Statistical checks on the
floor use a binomial 5-sigma tolerance: a correct floor fails one of them
with probability below 1e-6, and with fixed seeds they are deterministic.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import idle, place

from swarm_decision_env.config.env_config import ROBOT_RADIUS
from swarm_decision_env.world.arena import GREY, ZONE_A, ZONE_B, ZONE_NEST
from swarm_decision_env.world.sensing.sensors import proximity_and_contact

R = ROBOT_RADIUS
HALF = 2.0
WALL = HALF - 0.025  # the walls' inner faces: boxes 0.05 m thick centred on +-2
LIGHT = (0.0, 1.95)
LIGHT_HEIGHT = 2.0
FAR = [(-1.5, -0.5), (-1.0, -0.5)]  # spectators that see nothing of the robot under test


def curve(d: float) -> float:
    """The Khepera IV plugin's proximity response (docs/environment.md)."""
    if d < 0.04:
        return 1.0
    if d > 0.12:
        return 0.0
    return 4.14 * math.exp(-33.0 * d) - 0.085


def _observe(env):
    batch = env.step_batch(idle(env))
    return batch.observations


DISTANCES = [
    pytest.param(0.02, id="d0.02-saturated"),
    pytest.param(0.05, id="d0.05"),
    pytest.param(0.08, id="d0.08"),
    pytest.param(0.11, id="d0.11"),
    pytest.param(0.125, id="d0.125-out-of-range"),
]


def test_wall_five_centimetres_ahead_of_sensor_0(placed_env) -> None:
    x = WALL - R - 0.05  # sensor 0 sits on the body ring, facing +x
    env = placed_env([(x, 0.0), *FAR], headings=[0.0, 0.0, 0.0])
    obs = _observe(env)
    reading = env.layout.field(obs, "proximity")[0, 0]
    expected = 4.14 * math.exp(-33 * 0.05) - 0.085
    assert reading == pytest.approx(expected, rel=1e-5)
    assert reading == pytest.approx(0.7101, abs=1e-4)


@pytest.mark.parametrize("d", DISTANCES)
@pytest.mark.parametrize("k", [pytest.param(k, id=f"sensor{k}") for k in range(8)])
def test_wall_ahead_of_each_sensor(placed_env, k: int, d: float) -> None:
    heading = -k * math.pi / 4.0  # turn the robot so that sensor k faces the wall x = +2
    env = placed_env([(WALL - R - d, 0.0), *FAR], headings=[heading, 0.0, 0.0])
    prox = env.layout.field(_observe(env), "proximity")[0]
    assert prox[k] == pytest.approx(curve(d), rel=1e-5, abs=1e-6)
    assert prox[(k + 4) % 8] == 0.0  # the sensor facing away sees nothing


@pytest.mark.parametrize("d", DISTANCES)
def test_robot_ahead_of_sensor_0(placed_env, d: float) -> None:
    x0 = -0.5
    env = placed_env([(x0, 0.3), (x0 + 2 * R + d, 0.3), FAR[0]], headings=[0.0, math.pi / 3, 0.0])
    prox = env.layout.field(_observe(env), "proximity")
    assert prox[0, 0] == pytest.approx(curve(d), rel=1e-5, abs=1e-6)
    assert prox[1, 0] == 0.0  # robot 1 faces away (60 deg off the line)


def test_proximity_stays_within_zero_and_one() -> None:
    """The curve exceeds 1 above 0.04 m and dips below 0 near 0.12 m: readings are clamped."""
    d = np.linspace(0.0, 0.15, 601)
    pos = np.stack([WALL - R - d, np.zeros_like(d)], axis=1)
    # one robot per distance, each alone (its own call), heading +x
    readings = np.array(
        [proximity_and_contact(p[None, :], np.zeros(1), WALL)[0][0, 0] for p in pos]
    )
    assert readings.min() >= 0.0 and readings.max() <= 1.0
    assert np.all(np.diff(readings) <= 1e-7)  # non-increasing with distance


@pytest.mark.parametrize(
    ("gap", "touching"),
    [
        pytest.param(0.0, True, id="touching"),
        pytest.param(0.0005, True, id="gap-0.5mm"),
        pytest.param(0.01, False, id="gap-1cm"),
    ],
)
def test_contact_flag_between_robots(gap: float, touching: bool) -> None:
    pos = np.array([[0.0, 0.0], [2 * R + gap, 0.0], [1.0, 1.0]])
    _, contact = proximity_and_contact(pos, np.zeros(3), WALL)
    assert contact.tolist() == [touching, touching, False]


def test_contact_flag_at_the_wall() -> None:
    pos = np.array([[WALL - R, 0.0], [0.0, -WALL + R + 0.01]])
    _, contact = proximity_and_contact(pos, np.zeros(2), WALL)
    assert contact.tolist() == [True, False]


@pytest.mark.parametrize(
    "where",
    [
        pytest.param((0.0, 0.0), id="nest-centre"),
        pytest.param((1.2, -0.6), id="nest-side"),
        pytest.param((-1.0, 1.5), id="zone-A"),
        pytest.param((0.5, -1.5), id="zone-B"),
    ],
)
@pytest.mark.parametrize("k", [pytest.param(k, id=f"sensor{k}") for k in (0, 3, 6)])
def test_sensor_facing_the_light_reads_highest(placed_env, where, k: int) -> None:
    x, y = where
    to_light = math.atan2(LIGHT[1] - y, LIGHT[0] - x)
    env = placed_env([where, *FAR], headings=[to_light - k * math.pi / 4, 0.0, 0.0])
    light = env.layout.field(_observe(env), "light")[0]
    # exp(-2 d / intensity 1000) for the 3D distance to the light, 2 m up.
    strength = math.exp(-2.0 * math.dist((x, y, 0.0), (*LIGHT, LIGHT_HEIGHT)) / 1000.0)
    assert int(np.argmax(light)) == k
    assert light[k] == pytest.approx(strength, rel=1e-5)
    assert light[(k + 1) % 8] == pytest.approx(0.5 * strength, rel=1e-4)  # 45 deg off
    assert light[(k + 2) % 8] == 0.0  # 90 deg off
    assert light[(k + 4) % 8] == 0.0  # facing away
    assert np.all((light >= 0.0) & (light <= 1.0))


def _lit_sensors(bearing_deg: float, index_quirk: bool) -> int:
    from swarm_decision_env.world.sensing.sensors import light_readings

    # The light far east of a lone robot at the origin; the robot turned so that the
    # light is ``bearing_deg`` off its straight ahead (counter-clockwise).
    heading = np.array([-math.radians(bearing_deg)])
    light = light_readings(np.zeros((1, 2)), heading, np.array([100.0, 0.0]), 200.0, index_quirk)
    return int((light[0] > 0).sum())


@pytest.mark.parametrize("bearing", [0.0, 22.5, 45.0, 60.0, 90.0, 125.0, 180.0, -60.0, -100.0])
def test_every_bearing_lights_three_or_four_sensors(bearing: float) -> None:
    assert _lit_sensors(bearing, index_quirk=False) in (3, 4)


@pytest.mark.parametrize(
    ("bearing", "lit"),
    [
        pytest.param(0.0, 3, id="ahead"),
        pytest.param(30.0, 3, id="30deg"),
        pytest.param(55.0, 2, id="55deg-blind"),
        pytest.param(90.0, 0, id="90deg-blind"),
        pytest.param(-120.0, 2, id="-120deg-blind"),
        pytest.param(180.0, 3, id="behind"),
    ],
)
def test_light_index_quirk_blinds_half_the_bearings(bearing: float, lit: int) -> None:
    # The plugin's centre sensor round(bearing / 15 deg) mod 8: from 52.5 to 127.5 deg
    # on either side at most 2 sensors read anything.
    assert _lit_sensors(bearing, index_quirk=True) == lit


def test_a_robot_between_a_robot_and_the_light_occludes_it(placed_env) -> None:
    # The light's segment rises 2 m over about 3.5 m: it clears a 0.0577 m body
    # beyond 0.1 m, so only a robot close on the light's side casts a shadow.
    env = placed_env([(0.0, -1.5), (0.0, -1.5 + 2 * R + 0.002), *FAR], headings=[0.0] * 4)
    light = env.layout.field(_observe(env), "light")
    assert not light[0].any()  # in the shadow of robot 1
    assert light[1].any()
    env = placed_env([(0.0, -1.5), (0.3, -1.5), *FAR], headings=[0.0] * 4)
    assert env.layout.field(_observe(env), "light")[0].any()  # beside: no shadow


def test_light_argmax_follows_heading(placed_env) -> None:
    rng = np.random.default_rng(3)
    headings = rng.uniform(-math.pi, math.pi, 40)
    where = np.column_stack([rng.uniform(-1.8, 1.8, 40), rng.uniform(-1.8, 1.8, 40)])
    for h, p in zip(headings, where, strict=True):
        env = placed_env([p, *FAR], headings=[h, 0.0, 0.0])
        light = env.layout.field(_observe(env), "light")[0]
        to_light = math.atan2(LIGHT[1] - p[1], LIGHT[0] - p[0])
        offsets = [
            abs(math.remainder(to_light - h - i * math.pi / 4, 2 * math.pi)) for i in range(8)
        ]
        assert int(np.argmax(light)) == int(np.argmin(offsets))


def _five_sigma(count: int, trials: int, p: float) -> None:
    sigma = math.sqrt(trials * p * (1 - p))
    assert abs(count - trials * p) <= 5 * sigma + 1e-9, (
        f"{count} white of {trials}, expected {trials * p:.0f} +- {5 * sigma:.0f} (5 sigma)"
    )


ZONE_A_SPOTS = [(-1.0, 1.5), (0.0, 1.5), (1.0, 1.5)]
ZONE_B_SPOTS = [(-1.0, -1.5), (0.0, -1.5), (1.0, -1.5)]
NEST_SPOTS = [(0.0, 0.0), (1.0, 0.5)]


@pytest.mark.parametrize(
    ("rho_a", "rho_b"),
    [
        pytest.param(0.9, 0.1, id="study-0.9-0.1"),
        pytest.param(0.3, 0.75, id="0.3-0.75"),
        pytest.param(1.0, 0.0, id="pure-1-0"),
    ],
)
def test_bernoulli_floor_white_frequency(placed_env, rho_a: float, rho_b: float) -> None:
    ticks = 400
    spots = ZONE_A_SPOTS + ZONE_B_SPOTS + NEST_SPOTS
    env = placed_env(spots, seed=5, rho_a=rho_a, rho_b=rho_b)
    action = idle(env)
    ground = np.array(
        [env.layout.field(env.step_batch(action).observations, "ground") for _ in range(ticks)]
    )  # (ticks, robots, 4)
    zone_a, zone_b, nest = ground[:, 0:3], ground[:, 3:6], ground[:, 6:8]
    assert set(np.unique(zone_a)) <= {0.0, 1.0}
    assert set(np.unique(zone_b)) <= {0.0, 1.0}
    assert np.all(nest == GREY)
    _five_sigma(int(zone_a.sum()), zone_a.size, rho_a)
    _five_sigma(int(zone_b.sum()), zone_b.size, rho_b)
    if 0.0 < rho_a < 1.0:  # fresh draws: a standing robot's readings vary
        assert zone_a.std(axis=0).min() > 0.0


@pytest.mark.parametrize(
    "tile_size", [pytest.param(0.1, id="tile0.1"), pytest.param(0.25, id="tile0.25")]
)
def test_tile_floor_is_fixed_by_position(placed_env, tile_size: float) -> None:
    spots = ZONE_A_SPOTS + ZONE_B_SPOTS + NEST_SPOTS
    env = placed_env(spots, seed=11, floor="tiles", tile_size=tile_size)
    action = idle(env)
    first = env.layout.field(env.step_batch(action).observations, "ground").copy()
    for _ in range(30):
        again = env.layout.field(env.step_batch(action).observations, "ground")
        np.testing.assert_array_equal(again, first)
    # move the robots away and back: the same tiles, the same readings
    rng = np.random.default_rng(0)
    place(env, np.column_stack([rng.uniform(-1.5, 1.5, 8), np.linspace(-1.8, 1.8, 8)]))
    env.step_batch(action)
    place(env, spots)
    back = env.layout.field(env.step_batch(action).observations, "ground")
    np.testing.assert_array_equal(back, first)
    assert np.all(first[6:8] == GREY)
    assert set(np.unique(first[:6])) <= {0.0, 1.0}


@pytest.mark.parametrize(
    "tile_size", [pytest.param(0.1, id="tile0.1"), pytest.param(0.25, id="tile0.25")]
)
def test_tile_floor_white_frequency(tile_size: float) -> None:
    from swarm_decision_env import swarm_decision_v0

    env = swarm_decision_v0.parallel_env(n_robots=2, floor="tiles", tile_size=tile_size)
    counts = {ZONE_A: [0, 0], ZONE_B: [0, 0]}
    for seed in range(5):
        env.reset(seed=seed)
        tiles = env.world.floor.tiles
        assert tiles is not None
        n = tiles.shape[0]
        centres = (np.arange(n) + 0.5) * tile_size - HALF
        row_zone = env.world.arena.zone_of(np.column_stack([np.zeros(n), centres]))
        assert np.all(tiles[row_zone == ZONE_NEST] == GREY)
        for zone in (ZONE_A, ZONE_B):
            rows = tiles[row_zone == zone]
            assert set(np.unique(rows)) <= {0.0, 1.0}
            counts[zone][0] += int(rows.sum())
            counts[zone][1] += rows.size
    _five_sigma(*counts[ZONE_A], 0.9)
    _five_sigma(*counts[ZONE_B], 0.1)


def test_tile_floor_is_drawn_per_episode_from_the_seed() -> None:
    from swarm_decision_env import swarm_decision_v0

    env = swarm_decision_v0.parallel_env(n_robots=2, floor="tiles")
    env.reset(seed=1)
    one = env.world.floor.tiles.copy()
    env.reset(seed=1)
    np.testing.assert_array_equal(env.world.floor.tiles, one)
    env.reset(seed=2)
    assert not np.array_equal(env.world.floor.tiles, one)


@pytest.mark.parametrize(
    ("where", "heard"),
    [
        pytest.param((0.0, 0.0), ZONE_NEST, id="nest-centre-none"),
        pytest.param((1.5, -0.5), ZONE_NEST, id="nest-side-none"),
        pytest.param((0.0, 0.9), ZONE_NEST, id="nest-top-edge-none"),
        pytest.param((0.0, 1.5), ZONE_A, id="zone-A-centre"),
        pytest.param((0.0, -1.5), ZONE_B, id="zone-B-centre"),
        pytest.param((1.85, 1.85), ZONE_A, id="zone-A-corner"),
        pytest.param((-1.85, -1.85), ZONE_B, id="zone-B-corner"),
    ],
)
def test_beacon_heard(placed_env, where, heard: int) -> None:
    env = placed_env([where, (-1.5, 0.3), (1.2, 0.3)])
    beacon = env.layout.field(_observe(env), "beacon")
    expected = np.zeros(3, np.float32)
    expected[heard] = 1.0
    np.testing.assert_array_equal(beacon[0], expected)
    np.testing.assert_array_equal(beacon[1:], [[1.0, 0.0, 0.0]] * 2)  # nest spectators


@pytest.mark.parametrize(
    "tile_size", [pytest.param(t, id=f"tile{t}") for t in (0.1, 0.25, 0.3, 0.35, 0.7, 1.0)]
)
def test_tile_floor_reads_grey_exactly_in_the_nest(tile_size: float) -> None:
    """Tiles that straddle a zone edge read grey on the nest side, black or white beyond."""
    from swarm_decision_env import swarm_decision_v0

    env = swarm_decision_v0.parallel_env(n_robots=2, floor="tiles", tile_size=tile_size)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    points = rng.uniform(-HALF, HALF, (20_000, 2))
    readings = env.world.floor.read(points, rng)
    zone = env.world.arena.zone_of(points)
    assert np.all(readings[zone == ZONE_NEST] == GREY)
    assert set(np.unique(readings[zone != ZONE_NEST])) <= {0.0, 1.0}


def test_beacons_scale_with_the_arena() -> None:
    from swarm_decision_env.config.env_config import EnvConfig
    from swarm_decision_env.world.arena import Arena

    study = Arena.from_config(EnvConfig())
    big = Arena.from_config(EnvConfig(arena_size=8.0))
    np.testing.assert_allclose(big.beacons, 2.0 * study.beacons)
    assert big.beacon_range == pytest.approx(2.0 * study.beacon_range)
    np.testing.assert_allclose(study.beacons[:5, 1], 2.2)
    np.testing.assert_allclose(study.beacons[:5, 0], -1.8 + 0.9 * np.arange(5))


@pytest.mark.parametrize("floor", ["bernoulli", "tiles"])
def test_fused_ground_beacon_zone_kernel_equals_the_separate_reads(floor: str) -> None:
    """The world's one-pass kernel gives what Floor.read, beacon_heard and zone_of give."""
    from swarm_decision_env import swarm_decision_v0
    from swarm_decision_env.world.sensing.sensors import (
        beacon_heard,
        ground_beacon_zone_kernel,
        ground_points,
    )

    env = swarm_decision_v0.parallel_env(n_robots=2, floor=floor, rho_a=0.7, rho_b=0.3)
    env.reset(seed=1)
    world = env.unwrapped.world
    arena, floor_model = world.arena, world.floor
    rng = np.random.default_rng(5)
    pos = rng.uniform(-HALF + 0.08, HALF - 0.08, (500, 2))
    heading = rng.uniform(-math.pi, math.pi, 500)
    tiles = floor_model.tiles if floor_model.tiles is not None else np.zeros((0, 0))
    ground, beacon, zone = ground_beacon_zone_kernel(
        pos, heading, floor_model.uniform_draws(4 * 500, np.random.default_rng(9)),
        floor_model.rho, tiles, arena.half, arena.zone_edge, 0.1, arena.beacons,
        arena.beacon_zone, arena.beacon_range,
    )  # fmt: skip
    expected = floor_model.read(ground_points(pos, heading), np.random.default_rng(9))
    np.testing.assert_array_equal(ground, expected)
    np.testing.assert_array_equal(beacon, beacon_heard(pos, arena))
    np.testing.assert_array_equal(zone, arena.zone_of(pos))
    assert ground.dtype == np.float32 and beacon.dtype == zone.dtype == np.int8
