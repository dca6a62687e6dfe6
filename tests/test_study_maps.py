"""Congestion maps: stagnation counts, movement means, subsets, intervals, seed aggregation."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest

from swarm_decision_env.baselines import run_episode
from swarm_decision_env.env.parallel_env import BatchStep
from swarm_decision_env.study.maps import (
    MAX_BLOCKS,
    MapRecorder,
    MapsError,
    aggregate,
    load_maps,
    readable_maps,
    save_maps,
)
from swarm_decision_env.world.arena import ZONE_A, ZONE_NEST

WHOLE = {"all": (0.0, 1.0)}


def step(position, zone=None, opinion=None) -> BatchStep:
    pos = np.asarray(position, np.float64).reshape(-1, 2)
    n = len(pos)
    return BatchStep(
        observations=np.zeros((n, 1), np.float32),
        rewards=0.0,
        terminated=False,
        truncated=False,
        avoiding=np.zeros(n, bool),
        contact=np.zeros(n, bool),
        conflicts=np.zeros(n, np.int64),
        opinion=np.zeros(n, np.int64) if opinion is None else np.asarray(opinion),
        zone=np.zeros(n, np.int64) if zone is None else np.asarray(zone),
        position=pos,
        heading=np.zeros(n),
        episode=None,
    )


def cell_of(rec: MapRecorder, x: float, y: float) -> tuple[int, int]:
    return int((y + rec.half) // rec.cell), int((x + rec.half) // rec.cell)


def test_a_robot_that_stays_counts_after_st_t() -> None:
    rec = MapRecorder(4.0, WHOLE, subsets=(), stagnation_ticks=10)
    still, walker = (0.05, 0.05), (-1.9, -1.9)
    for t in range(31):  # reset + 30 ticks in the same cell
        walker = (-1.9 + 0.2 * (t % 19), -1.9)  # changes cell every tick
        rec.on_step(step([still, walker]))
    m = rec.result()["stagnation/all"]
    # dwell counts ticks in the cell (reset = 1); counted once dwell > 10: ticks 10..30
    assert m[cell_of(rec, *still)] == 21
    assert m.sum() == 21


def test_stagnation_resets_when_the_cell_changes() -> None:
    rec = MapRecorder(4.0, WHOLE, subsets=(), stagnation_ticks=10)
    for t in range(40):
        x = 0.05 if t < 20 else 0.35  # moves to the next cell at tick 20
        rec.on_step(step([(x, 0.05)]))
    m = rec.result()["stagnation/all"]
    assert m[cell_of(rec, 0.05, 0.05)] == 20 - 10  # ticks 10..19
    assert m[cell_of(rec, 0.35, 0.05)] == 20 - 10  # 20 ticks there, the first 10 do not count


def test_movement_mean_displacement_per_cell() -> None:
    rec = MapRecorder(4.0, WHOLE, subsets=("all",))
    pos = np.array([[0.01, 0.01], [1.01, 1.15]])
    rec.on_step(step(pos))
    for _ in range(5):
        pos = pos + np.array([[0.01, 0.0], [0.0, -0.02]])
        rec.on_step(step(pos))
    r = rec.result()
    agg = aggregate([r])
    u, v, count = agg["movement"][("all", "all")]
    c0, c1 = cell_of(rec, 0.01, 0.01), cell_of(rec, 1.01, 1.15)
    assert count[c0] == 5 and count[c1] == 5 and count.sum() == 10
    assert u[c0] == pytest.approx(0.01) and v[c0] == pytest.approx(0.0)
    assert u[c1] == pytest.approx(0.0) and v[c1] == pytest.approx(-0.02)


def test_entered_subsets_follow_zone_changes() -> None:
    rec = MapRecorder(4.0, WHOLE, subsets=("entered_a_from_nest", "entered_nest_from_a"))
    # robot 0: nest -> A at tick 3; robot 1 stays in the nest throughout.
    zones = [[ZONE_NEST, ZONE_NEST]] * 3 + [[ZONE_A, ZONE_NEST]] * 4 + [[ZONE_NEST, ZONE_NEST]] * 3
    for t, z in enumerate(zones):
        rec.on_step(step([(0.0, 0.9 + 0.01 * t), (-1.0, 0.0)], zone=z))
    r = rec.result()
    into_a = r["movement/entered_a_from_nest/all/count"].sum()
    back = r["movement/entered_nest_from_a/all/count"].sum()
    # displacements recorded from ticks where the robot had entered A (ticks 3..6 -> moves 4..7)
    assert into_a == 4
    # back in the nest from A at tick 7; its moves from ticks 7 and 8 are recorded
    assert back == 2


def test_intervals_after_the_blocks_double() -> None:
    ticks = 3 * MAX_BLOCKS + 17
    intervals = {"start": (0.0, 0.25), "end": (0.75, 1.0), "all": (0.0, 1.0)}
    rec = MapRecorder(4.0, intervals, subsets=(), stagnation_ticks=0)
    for _ in range(ticks + 1):
        rec.on_step(step([(0.05, 0.05)]))  # stagnating every tick
    r = rec.result()
    assert int(r["ticks"]) == ticks
    assert r["stagnation/all"].sum() == ticks
    block = rec._blocks.length
    for name in ("start", "end"):
        assert abs(r[f"stagnation/{name}"].sum() - ticks / 4) <= block


def test_aggregate_means_stagnation_over_seeds(tmp_path: Path) -> None:
    maps = []
    for k, seed in enumerate((0, 1)):
        rec = MapRecorder(4.0, WHOLE, subsets=("all",), stagnation_ticks=0)
        for _ in range(1 + 10 * (k + 1)):
            rec.on_step(step([(0.05, 0.05)]))
        save_maps(tmp_path / f"{seed}.npz", rec.result())
        maps.append(load_maps(tmp_path / f"{seed}.npz"))
    agg = aggregate(maps)
    assert agg["seeds"] == 2
    assert agg["stagnation"]["all"].sum() == pytest.approx(15.0)  # mean of 10 and 20


def test_recorder_through_run_episode() -> None:
    rec = MapRecorder(4.0, {"start": (0.0, 0.5), "end": (0.5, 1.0)}, subsets=("all", "opinion_a"))
    res = run_episode("random", seed=3, n_robots=6, max_cycles=60, on_step=rec.on_step)
    r = rec.result()
    assert int(r["ticks"]) == res.ticks
    moves = r["movement/all/start/count"].sum() + r["movement/all/end/count"].sum()
    assert moves == 6 * res.ticks
    assert r["movement/opinion_a/start/count"].sum() <= r["movement/all/start/count"].sum()


def test_a_damaged_maps_file_is_refused_by_name(tmp_path: Path) -> None:
    rec = MapRecorder(4.0, WHOLE, subsets=("all",), stagnation_ticks=0)
    rec.on_step(step([(0.05, 0.05)]))
    good = tmp_path / "good.npz"
    save_maps(good, rec.result())
    assert readable_maps(good)
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[:100])
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, something=np.zeros(3))
    # Bytes flipped inside a compressed member: zlib's error, or the zip's CRC check.
    big = MapRecorder(4.0, WHOLE, subsets=("all",), stagnation_ticks=0, cell=0.05)
    big.on_step(step([(0.05, 0.05)]))
    save_maps(good, big.result())
    with zipfile.ZipFile(good) as zf:
        info = max(zf.infolist(), key=lambda i: i.compress_size)
    data = bytearray(good.read_bytes())
    start = info.header_offset + 30 + len(info.filename) + len(info.extra) + 8
    for i in range(start, min(start + 24, start + info.compress_size - 1)):
        data[i] ^= 0xFF
    flipped = tmp_path / "flipped.npz"
    flipped.write_bytes(bytes(data))
    for bad in (truncated, foreign, flipped):
        assert not readable_maps(bad)
        with pytest.raises(MapsError, match=bad.name):
            load_maps(bad)
    with pytest.raises(MapsError, match="different arrays"):
        aggregate([load_maps(good), {**load_maps(good), "stagnation/other": np.zeros(1)}])
    small = MapRecorder(4.0, WHOLE, subsets=("all",), stagnation_ticks=0)  # another cell
    small.on_step(step([(0.05, 0.05)]))
    with pytest.raises(MapsError, match="different arrays"):
        aggregate([load_maps(good), small.result()])


def test_a_damaged_map_is_run_again_and_left_out_of_the_figures(tmp_path: Path) -> None:
    from swarm_decision_env.study import ResultsDir, preset, run_sweep
    from swarm_decision_env.study.map_figures import map_groups

    spec = preset("smoke").with_maps(True)
    out = tmp_path / "results"
    run_sweep(spec, out, workers=1, progress=False)
    results = ResultsDir(out)
    damaged = sorted((out / "maps").glob("*.npz"))[0]
    damaged.write_bytes(damaged.read_bytes()[:100])
    assert not results.has_maps(damaged.stem)
    df = results.read()
    with pytest.warns(UserWarning, match=damaged.name):
        groups = map_groups(df, results)
    assert groups  # the other episodes' maps are there
    summary = run_sweep(spec, out, workers=1, progress=False)
    assert summary.ran == 1  # the damaged episode ran again, the others were kept
    assert results.has_maps(damaged.stem)
