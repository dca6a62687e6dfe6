"""The congestion-map figures of a results folder (the paper's Figs. 4-6).

- ``stagnation_<label>_R<r>`` (Figs. 4-5): the stagnation heatmap, mean over
  seeds, a row per interval, a column per N. One logarithmic colour scale
  per figure (so N = 4 and N = 120 share it and both show), with its
  colourbar; cells with no stagnation are drawn in the scale's lowest colour.
- ``movement_<label>_R<r>`` (Fig. 6): the movement-change gridmap as
  quivers, a row per robot subset, a column per N, over the ``end`` interval
  (or the last one recorded). An arrow is the mean displacement per tick in
  its cell, drawn at a scale per panel that its key (a reference arrow
  labelled in m/s, above the panel) states; an arrow longer than
  :data:`CAP_CELLS` cells (a few fast, rarely visited cells) is drawn at that
  length so that it does not cover its neighbours. The colour is the
  robot-ticks seen in the cell, on one logarithmic scale per figure with its
  colourbar.

Both draw the arena in metres (ticks on the outer panels) with the zone
borders dashed and the zones named in the first column (A above the nest,
B below). All panels of a figure are drawn on one matplotlib Axes
(:class:`Mosaic`): a figure of twelve Axes spends most of its time building
and laying out their ticks.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.collections import LineCollection
from matplotlib.colors import LogNorm
from matplotlib.patches import Rectangle
from matplotlib.ticker import FuncFormatter, NullFormatter

from swarm_decision_env.core.constants import TICKS_PER_SECOND
from swarm_decision_env.core.names import display_name
from swarm_decision_env.study.maps import MapsError, aggregate, load_maps
from swarm_decision_env.study.plotting import FORMATS, save
from swarm_decision_env.study.results import ResultsDir

LOG_DECADES = 3.0  # the colour scales span at most this many decades below their maximum
PANEL_IN = 2.1  # panel side in inches
CAP_CELLS = 1.5  # quiver arrows longer than this many cells are drawn at this length
_ZONE_NAMES = {"a": "zone A", "b": "zone B", "nest": "the nest"}


def map_groups(df: pd.DataFrame, results: ResultsDir) -> dict[tuple[str, float], dict[int, Any]]:
    """Aggregate the maps of every (label, R), keyed by N (:func:`.maps.aggregate`).

    A maps file that cannot be read is left out with a warning naming it (a
    ``--maps`` resume re-runs its episode), and so is a group whose seeds'
    maps disagree: one bad file does not cost the whole report.
    """
    groups: dict[tuple[str, float], dict[int, Any]] = {}
    for (label, r, n), rows in df.groupby(["label", "comm_range", "n_robots"]):
        episodes = []
        for key in rows["config_hash"]:
            path = results.map_path(key)
            if not path.is_file():
                continue
            try:
                episodes.append(load_maps(path))
            except MapsError as exc:
                warnings.warn(f"left out of the maps: {exc}", stacklevel=2)
        if not episodes:
            continue
        try:
            pooled = aggregate(episodes)
        except MapsError as exc:
            warnings.warn(f"maps of {label}, R = {r:g}, N = {n} left out: {exc}", stacklevel=2)
            continue
        groups.setdefault((str(label), float(r)), {})[int(n)] = pooled
    return groups


def log_norm(arrays: Sequence[np.ndarray]) -> LogNorm:
    """A log colour scale from the largest value down to LOG_DECADES below it.

    The lower end is the smallest positive value when that is higher.
    """
    pos = np.concatenate([a[a > 0].ravel() for a in arrays] or [np.zeros(0)])
    if pos.size == 0:
        return LogNorm(vmin=0.1, vmax=1.0)
    vmax = float(pos.max())
    vmin = max(float(pos.min()), vmax / 10**LOG_DECADES)
    return LogNorm(vmin=min(vmin, vmax / 10), vmax=vmax)


def subset_name(subset: str) -> str:
    """Return a robot subset's name for a figure ("entered zone A from the nest")."""
    if subset == "all":
        return "all robots"
    if subset.startswith("opinion_"):
        return f"opinion {subset.split('_', 1)[1].upper()}"
    if subset.startswith("entered_") and "_from_" in subset:
        to, frm = subset[len("entered_") :].split("_from_")
        return f"entered {_ZONE_NAMES.get(to, to)}\nfrom {_ZONE_NAMES.get(frm, frm)}"
    return subset.replace("_", " ")


def nice_length(x: float) -> float:
    """Round ``x`` > 0 down to 1, 2 or 5 times a power of ten."""
    if not x > 0:
        return 1.0
    exp = math.floor(math.log10(x))
    for m in (5.0, 2.0, 1.0):
        if m * 10**exp <= x:
            return m * 10**exp
    return 10**exp


class Mosaic:
    """rows x cols panels of the square arena on one Axes, in arena metres.

    Panel (i, j) (row i from the top) maps arena point (x, y) to Axes point
    :meth:`at`; metric ticks sit on the bottom row and the left column.

    Args:
        rows: Panel rows.
        cols: Panel columns.
        extent: The arena's (x0, x1, y0, y1) in metres.
        title: The figure's title.
        row_labels: A label left of each row.
        col_titles: A title above each column.
    """

    def __init__(
        self, rows: int, cols: int, extent: Sequence[float], title: str,
        row_labels: Sequence[str], col_titles: Sequence[str],
    ) -> None:  # fmt: skip
        self.rows, self.cols = rows, cols
        self.x0, self.x1, self.y0, self.y1 = (float(v) for v in extent)
        self.w, self.h = self.x1 - self.x0, self.y1 - self.y0
        self.gx, self.gy = 0.1 * self.w, 0.2 * self.h  # gaps between panels, metres
        inch = PANEL_IN / self.w  # inches per metre
        width_m = cols * self.w + (cols - 1) * self.gx
        height_m = rows * self.h + (rows - 1) * self.gy
        left, right, bottom, top = 1.05, 1.2, 0.55, 0.75
        fig_w, fig_h = left + right + width_m * inch, bottom + top + height_m * inch
        self.fig = plt.figure(figsize=(fig_w, fig_h))
        self.ax = self.fig.add_axes(
            (left / fig_w, bottom / fig_h, width_m * inch / fig_w, height_m * inch / fig_h)
        )
        ax = self.ax
        ax.set_xlim(0.0, width_m)
        ax.set_ylim(0.0, height_m)
        ax.set_aspect("equal")
        ax.set_frame_on(False)
        ticks = np.array([self.x0, 0.5 * (self.x0 + self.x1), self.x1])
        xt = [self.at(0, j, t, self.y0)[0] for j in range(cols) for t in ticks]
        yt = [self.at(i, 0, self.x0, t)[1] for i in range(rows) for t in ticks]
        ax.set_xticks(xt, [f"{t:g}" for _ in range(cols) for t in ticks])
        ax.set_yticks(yt, [f"{t:g}" for _ in range(rows) for t in ticks])
        ax.tick_params(labelsize=7, length=2)
        frames = [Rectangle(self.at(i, j, self.x0, self.y0), self.w, self.h)
                  for i in range(rows) for j in range(cols)]  # fmt: skip
        for frame in frames:
            frame.set(fill=False, lw=0.8, ec="black", zorder=3)
            ax.add_patch(frame)
        for i, text in enumerate(row_labels):
            ax.annotate(f"{text}\ny (m)", self.at(i, 0, self.x0, 0.0), xytext=(-22, 0),
                        textcoords="offset points", rotation=90, ha="right", va="center",
                        fontsize=8, multialignment="center")  # fmt: skip
        for j, text in enumerate(col_titles):
            ax.text(*self.at(0, j, self.x0, self.y1 + 0.03 * self.h), text, fontsize=9,
                    ha="left", va="bottom")  # fmt: skip
            ax.annotate("x (m)", self.at(rows - 1, j, 0.0, self.y0), xytext=(0, -16),
                        textcoords="offset points", ha="center", va="top", fontsize=8)  # fmt: skip
        self.fig.suptitle(title, fontsize=11)

    def at(self, i: int, j: int, x: Any, y: Any) -> tuple[Any, Any]:
        """Axes coordinates of arena point (x, y) in panel (i, j)."""
        ox = j * (self.w + self.gx)
        oy = (self.rows - 1 - i) * (self.h + self.gy)
        return ox + (np.asarray(x) - self.x0), oy + (np.asarray(y) - self.y0)

    def panel_extent(self, i: int, j: int) -> tuple[float, float, float, float]:
        """The (left, right, bottom, top) of panel (i, j) in Axes coordinates."""
        (left, bottom), (right, top) = (
            self.at(i, j, self.x0, self.y0), self.at(i, j, self.x1, self.y1)
        )  # fmt: skip
        return float(left), float(right), float(bottom), float(top)

    def zones(self, colour: str) -> None:
        """Dash the zone borders of every panel; name the zones in the first column."""
        quarter = self.h / 4.0
        segments = [
            [self.at(i, j, self.x0, edge), self.at(i, j, self.x1, edge)]
            for i in range(self.rows) for j in range(self.cols) for edge in (-quarter, quarter)
        ]  # fmt: skip
        self.ax.add_collection(LineCollection(segments, colors=colour, lw=0.6, ls="--"))
        for i in range(self.rows):
            for y, name in ((1.5 * quarter, "zone A"), (0.0, "nest"), (-1.5 * quarter, "zone B")):
                self.ax.text(*self.at(i, 0, self.x0 + 0.04 * self.w, y), name, color=colour,
                             fontsize=7, ha="left", va="center")  # fmt: skip

    def colorbar(self, mappable: Any, label: str, **kwargs: Any) -> None:
        """A colourbar in the right margin, as tall as the panels."""
        box = self.ax.get_position()
        fig_w = self.fig.get_figwidth()
        cax = self.fig.add_axes((box.x1 + 0.2 / fig_w, box.y0, 0.15 / fig_w, box.height))
        bar = self.fig.colorbar(mappable, cax=cax, label=label, **kwargs)
        # Decades as plain numbers (0.1, 1, 10, 100), no minor labels: cheaper than
        # mathtext and as readable.
        bar.ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        bar.ax.yaxis.set_minor_formatter(NullFormatter())


def stagnation_figure(
    label: str, r: float, by_n: dict[int, Any], folder: Path, formats: Sequence[str] = FORMATS
) -> list[Path]:
    """Draw the stagnation heatmaps of one strategy and range (Figs. 4-5)."""
    ns = sorted(by_n)
    intervals = list(by_n[ns[0]]["stagnation"])
    norm = log_norm([by_n[n]["stagnation"][iv] for n in ns for iv in intervals])
    cmap = plt.get_cmap("inferno").with_extremes(bad="black", under="black")
    mosaic = Mosaic(
        len(intervals), len(ns), by_n[ns[0]]["extent"],
        f"Stagnation: {display_name(label)}, R = {r} m (mean over seeds)",
        row_labels=intervals, col_titles=[f"N = {n} ({by_n[n]['seeds']} seeds)" for n in ns],
    )  # fmt: skip
    im = None
    for i, iv in enumerate(intervals):
        for j, n in enumerate(ns):
            data = np.ma.masked_less_equal(by_n[n]["stagnation"][iv], 0.0)
            im = mosaic.ax.imshow(data, origin="lower", extent=mosaic.panel_extent(i, j),
                                  cmap=cmap, norm=norm, interpolation="nearest")  # fmt: skip
    assert im is not None
    _reset_limits(mosaic)  # imshow set the limits to its last image
    mosaic.zones("white")
    mosaic.colorbar(im, "stagnating robot-ticks per cell (log)", extend="min")
    return save(mosaic.fig, folder, f"stagnation_{label}_R{r}", formats)


def _reset_limits(mosaic: Mosaic) -> None:
    """Limits back to the whole mosaic (imshow and quiver autoscale to what they drew)."""
    right = mosaic.panel_extent(0, mosaic.cols - 1)[1]
    top = mosaic.panel_extent(0, 0)[3]
    mosaic.ax.set_xlim(0.0, right)
    mosaic.ax.set_ylim(0.0, top)


def movement_figure(
    label: str, r: float, by_n: dict[int, Any], folder: Path, formats: Sequence[str] = FORMATS
) -> list[Path]:
    """Draw the movement-change quivers of one strategy and range (Fig. 6)."""
    ns = sorted(by_n)
    keys = list(by_n[ns[0]]["movement"])
    intervals = list(dict.fromkeys(iv for _, iv in keys))
    interval = "end" if "end" in intervals else intervals[-1]
    subsets = list(dict.fromkeys(s for s, iv in keys if iv == interval))
    norm = log_norm([by_n[n]["movement"][(s, interval)][2] for n in ns for s in subsets])
    mosaic = Mosaic(
        len(subsets), len(ns), by_n[ns[0]]["extent"],
        f"Movement change ({interval} of the episode): {display_name(label)}, R = {r} m",
        row_labels=[subset_name(s) for s in subsets], col_titles=[f"N = {n}" for n in ns],
    )  # fmt: skip
    ax = mosaic.ax
    arrows = None
    for i, s in enumerate(subsets):
        for j, n in enumerate(ns):
            u, v, count = by_n[n]["movement"][(s, interval)]
            side = u.shape[0]
            step = mosaic.w / side
            centres = mosaic.x0 + (np.arange(side) + 0.5) * step
            xx, yy = np.meshgrid(centres, centres)  # a square arena
            seen = count > 0
            if not seen.any():
                continue
            # This panel's scale: its 90th-percentile displacement spans 0.9 cell;
            # longer ones (a few fast, rarely visited cells) are drawn at CAP_CELLS.
            length = np.hypot(u, v)[seen]
            typical = float(np.percentile(length, 90)) or 1e-6
            shrink = np.minimum(1.0, CAP_CELLS * typical / 0.9 / np.maximum(length, 1e-12))
            px, py = mosaic.at(i, j, xx[seen], yy[seen])
            arrows = ax.quiver(
                px, py, u[seen] * shrink, v[seen] * shrink, count[seen], cmap="viridis",
                norm=norm,
                angles="xy", pivot="mid", scale_units="xy", scale=typical / (0.9 * step),
                units="inches", width=0.014,
            )  # fmt: skip
            key = nice_length(2.5 * typical)  # a key arrow of about 2 to 4 cells
            kx, ky = mosaic.at(i, j, mosaic.x1 - 0.22 * mosaic.w, mosaic.y1 + 0.08 * mosaic.h)
            ax.quiverkey(arrows, float(kx), float(ky), key,
                         f"{key * TICKS_PER_SECOND:.2g} m/s", labelpos="W", coordinates="data",
                         fontproperties={"size": 7})  # fmt: skip
    _reset_limits(mosaic)
    mosaic.zones("0.35")
    if arrows is not None:
        mosaic.colorbar(arrows, "robot-ticks in the cell (log)")
    return save(mosaic.fig, folder, f"movement_{label}_R{r}", formats)
