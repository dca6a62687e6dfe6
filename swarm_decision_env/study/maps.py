"""Congestion maps recorded from the per-tick infos of an episode.

Two maps of the study, each on a grid of 0.2 m cells over an interval
[T_s, T_f] given as fractions of the episode:

- **Stagnation heatmap.** Every robot-tick at which a robot has been in the
  same cell for more than St_T (1 s = 10 ticks) adds one to that cell: the
  map counts stagnating robot-ticks.
- **Movement-change gridmap.** For a subset of robots, the displacement
  x(t+1) - x(t) of each robot is added to the cell it was in at t; the map is
  the mean displacement per cell (sum / count).

The recorder only reads what :class:`~swarm_decision_env.env.parallel_env.BatchStep`
(the infos) holds, so it works for any policy. Because the episode length is
known only at its end, each map is accumulated in time blocks whose length
doubles when they run out (at most :data:`MAX_BLOCKS` blocks), so an interval
is resolved to within 2 / MAX_BLOCKS of the episode at a fixed memory cost.
Everything is vectorised over robots (``np.bincount`` on cell indices).

Robot subsets of the movement map (ground truth from the ``zone`` info):
``all``, ``opinion_a`` / ``opinion_b`` (declared opinion), and
``entered_<to>_from_<from>``: robots now in zone ``to`` whose previous zone
(the one they were in before their last zone change) is ``from``, for
``to``, ``from`` in {a, b, nest}. The paper's Fig. 6 shows
``entered_a_from_nest`` (robots that went from the nest into zone A) and
``entered_nest_from_a`` (robots back in the nest from zone A).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from swarm_decision_env.core.constants import OPINION_A, OPINION_B, ZONE_A, ZONE_B, ZONE_NEST
from swarm_decision_env.env.parallel_env import BatchStep

MAX_BLOCKS = 512

SubsetFn = Callable[[BatchStep, np.ndarray], np.ndarray]
_ZONES = {"a": ZONE_A, "b": ZONE_B, "nest": ZONE_NEST}


def _entered(to: int, frm: int) -> SubsetFn:
    return lambda step, previous: (step.zone == to) & (previous == frm)


SUBSETS: dict[str, SubsetFn] = {
    "all": lambda step, previous: np.ones(step.zone.shape, bool),
    "opinion_a": lambda step, previous: step.opinion == OPINION_A,
    "opinion_b": lambda step, previous: step.opinion == OPINION_B,
}
for _to, _zt in _ZONES.items():
    for _frm, _zf in _ZONES.items():
        if _to != _frm:
            SUBSETS[f"entered_{_to}_from_{_frm}"] = _entered(_zt, _zf)


class _Blocks:
    """Per-cell sums over time blocks of doubling length."""

    def __init__(self, channels: int, cells: int) -> None:
        self.data = np.zeros((MAX_BLOCKS, channels, cells), np.float64)
        self.length = 1

    def block(self, tick: int) -> int:
        b = tick // self.length
        while b >= MAX_BLOCKS:
            half = MAX_BLOCKS // 2
            self.data[:half] = self.data[0::2] + self.data[1::2]
            self.data[half:] = 0.0
            self.length *= 2
            b = tick // self.length
        return b

    def interval(self, ticks: int, ts: float, tf: float) -> np.ndarray:
        """Sum the blocks whose first tick lies in [ts * ticks, tf * ticks)."""
        lo, hi = ts * ticks, tf * ticks
        starts = np.arange(MAX_BLOCKS) * self.length
        sel = (starts >= lo) & (starts < hi) if tf < 1.0 else starts >= lo
        return self.data[sel].sum(axis=0)


class MapRecorder:
    """Records the stagnation heatmap and movement gridmaps of one episode.

    Pass :meth:`on_step` as ``run_episode(..., on_step=recorder.on_step)``,
    then call :meth:`result`.

    Args:
        arena_size: Side of the square arena in metres (the env keyword).
        intervals: Named [T_s, T_f] fractions of the episode.
        subsets: Names of robot subsets (keys of :data:`SUBSETS`) for the
            movement map.
        cell: Cell edge in metres.
        stagnation_ticks: St_T in ticks; a robot counts once it has stayed in a
            cell for more ticks than this.
    """

    def __init__(
        self,
        arena_size: float,
        intervals: Mapping[str, tuple[float, float]],
        subsets: Iterable[str] = ("entered_a_from_nest", "entered_nest_from_a"),
        cell: float = 0.2,
        stagnation_ticks: int = 10,
    ) -> None:
        self.half = arena_size / 2.0
        self.cell = cell
        self.side = int(np.ceil(arena_size / cell - 1e-9))
        self.cells = self.side * self.side
        self.intervals = dict(intervals)
        self.subsets = list(subsets)
        self._fns = [SUBSETS[s] for s in self.subsets]
        self.stagnation_ticks = stagnation_ticks
        # channel 0: stagnation; then per subset: sum dx, sum dy, count.
        self._blocks = _Blocks(1 + 3 * len(self.subsets), self.cells)
        self.tick = 0
        self._cell = np.zeros(0, np.int64)
        self._dwell = np.zeros(0, np.int64)
        self._pos = np.zeros((0, 2))
        self._zone = np.zeros(0, np.int64)
        self._previous = np.zeros(0, np.int64)
        self._masks = np.zeros((0, 0), bool)

    def _cells_of(self, position: np.ndarray) -> np.ndarray:
        ij = np.floor((np.asarray(position, np.float64) + self.half) / self.cell).astype(np.int64)
        np.clip(ij, 0, self.side - 1, out=ij)
        return ij[:, 1] * self.side + ij[:, 0]  # row = y, column = x

    def on_step(self, step: BatchStep) -> None:
        """Record one tick (the reset step included) from its infos."""
        cell = self._cells_of(step.position)
        zone = np.asarray(step.zone, np.int64)
        if self.tick == 0 and self._cell.size == 0:
            self._cell = cell
            self._dwell = np.ones_like(cell)  # int64, as the cells
            self._pos = np.array(step.position, np.float64)
            self._zone = zone
            self._previous = np.full_like(zone, -1)  # int64, as the zones
            self._masks = self._subset_masks(step)
            return
        self.tick += 1
        b = self._blocks.block(self.tick)
        same = cell == self._cell
        self._dwell = np.where(same, self._dwell + 1, 1)
        stuck = cell[self._dwell > self.stagnation_ticks]
        # Movement of the last tick, binned at the cell the robot left from; all
        # channels in one bincount over (channel, cell) indices.
        k, i = np.nonzero(self._masks)
        move = np.asarray(step.position, np.float64) - self._pos
        src = (1 + 3 * k) * self.cells + self._cell[i]
        idx = np.concatenate([stuck, src, src + self.cells, src + 2 * self.cells])
        weights = np.concatenate([np.ones(stuck.size), move[i, 0], move[i, 1], np.ones(i.size)])
        if idx.size:
            flat = self._blocks.data[b].reshape(-1)  # a view of the block
            flat += np.bincount(idx, weights, flat.size)
        changed = zone != self._zone
        self._previous = np.where(changed, self._zone, self._previous)
        self._zone = zone
        self._cell = cell
        self._pos = np.array(step.position, np.float64)
        self._masks = self._subset_masks(step)

    def _subset_masks(self, step: BatchStep) -> np.ndarray:
        n = len(step.zone)
        if not self._fns:
            return np.zeros((0, n), bool)
        return np.stack([fn(step, self._previous) for fn in self._fns])

    def result(self) -> dict[str, np.ndarray]:
        """Return the maps of each interval as arrays of shape (side, side), rows = y.

        Keys: ``stagnation/<interval>``, ``movement/<subset>/<interval>/dx``,
        ``.../dy`` and ``.../count`` (sums, so that seeds pool), plus ``ticks``,
        ``cell`` and ``extent``.
        """
        out: dict[str, np.ndarray] = {
            "ticks": np.array(self.tick),
            "cell": np.array(self.cell),
            "extent": np.array([-self.half, self.half, -self.half, self.half]),
        }
        shape = (self.side, self.side)
        for name, (ts, tf) in self.intervals.items():
            sums = self._blocks.interval(self.tick, ts, tf)
            out[f"stagnation/{name}"] = sums[0].reshape(shape)
            for k, s in enumerate(self.subsets):
                for j, part in enumerate(("dx", "dy", "count")):
                    out[f"movement/{s}/{name}/{part}"] = sums[1 + 3 * k + j].reshape(shape)
        return out


def save_maps(path: str | Path, maps: Mapping[str, np.ndarray]) -> None:
    """Write one episode's maps to ``path`` (.npz), atomically."""
    p = Path(path)
    tmp = p.with_name(p.name + ".tmp.npz")
    arrays: dict[str, Any] = {k: np.asarray(v) for k, v in maps.items()}
    np.savez_compressed(tmp, **arrays)
    tmp.replace(p)


class MapsError(ValueError):
    """A maps file that cannot be read as an episode's maps (damaged or foreign)."""


_REQUIRED = ("ticks", "cell", "extent")  # every maps file holds these, then its maps


def load_maps(path: str | Path) -> dict[str, np.ndarray]:
    """Read one episode's maps written by :func:`save_maps`.

    Raises:
        MapsError: If the file is not a readable ``.npz`` of maps (truncated,
            damaged, or without the arrays every maps file holds), naming it.
    """
    try:
        with np.load(path, allow_pickle=False) as z:
            maps = {k: z[k] for k in z.files}
    except Exception as exc:  # noqa: BLE001 - zip, zlib, npy header: any damage is one answer
        raise MapsError(f"{path}: not a readable maps file ({type(exc).__name__}: {exc})") from None
    missing = [k for k in _REQUIRED if k not in maps]
    if missing or not any(k.startswith("stagnation/") for k in maps):
        raise MapsError(f"{path}: not a maps file (missing {missing or ['stagnation/...']})")
    return maps


def readable_maps(path: str | Path) -> bool:
    """Whether ``path`` holds an episode's maps that :func:`load_maps` reads."""
    try:
        load_maps(path)
    except MapsError:
        return False
    return True


def aggregate(episodes: Iterable[Mapping[str, np.ndarray]]) -> dict[str, Any]:
    """Aggregate the maps of several seeds of one configuration.

    The stagnation map is the mean over seeds (as the study averages over its
    30 repetitions); the movement map pools the sums, so each cell's vector is
    the mean displacement of every robot-tick seen there.

    Returns:
        ``{"seeds": n, "extent": ..., "stagnation": {interval: array},
        "movement": {(subset, interval): (u, v, count)}}``.
    """
    eps = list(episodes)
    if eps and any(
        e.keys() != eps[0].keys()
        or any(np.shape(e[k]) != np.shape(eps[0][k]) for k in e)
        or not np.array_equal(e.get("extent", ()), eps[0].get("extent", ()))
        for e in eps
    ):
        raise MapsError(
            "the seeds' maps hold different arrays (names, shapes or extent): recorded with "
            "other map settings or another arena"
        )
    out: dict[str, Any] = {"seeds": len(eps), "stagnation": {}, "movement": {}}
    if not eps:
        return out
    out["extent"] = eps[0]["extent"]
    for key in eps[0]:
        if key.startswith("stagnation/"):
            out["stagnation"][key.split("/", 1)[1]] = np.mean([e[key] for e in eps], axis=0)
        elif key.startswith("movement/") and key.endswith("/count"):
            _, subset, interval, _ = key.split("/")
            base = key[: -len("count")]
            count = np.sum([e[key] for e in eps], axis=0)
            dx = np.sum([e[base + "dx"] for e in eps], axis=0)
            dy = np.sum([e[base + "dy"] for e in eps], axis=0)
            with np.errstate(invalid="ignore", divide="ignore"):
                u = np.where(count > 0, dx / count, 0.0)
                v = np.where(count > 0, dy / count, 0.0)
            out["movement"][(subset, interval)] = (u, v, count)
    return out
