"""The study's figures from a results folder (matplotlib, Agg, PNG and PDF).

- ``fig3_metrics``: convergence time, collision-avoidance time per robot and
  stigmergy conflicts per robot against N, a column per strategy, one line
  per radio range R (median over seeds, band from the 25th to the 75th
  percentile). Runs that did not converge are left out of the time line and
  drawn as crosses at the time limit, labelled with how many of the seeds
  failed.
- ``stagnation_<label>_R<r>`` (Figs. 4-5): the stagnation heatmap, mean over
  seeds, a row per interval, a column per N, one colour scale per figure.
- ``movement_<label>_R<r>`` (Fig. 6): the movement-change gridmap as quivers,
  a row per robot subset, a column per N, over the ``end`` interval (or the
  last one recorded).
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - the backend must be chosen first
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from swarm_decision_env.study.maps import aggregate, load_maps  # noqa: E402
from swarm_decision_env.study.results import ResultsDir  # noqa: E402

FIGURES = "figures"
METRICS = (
    ("convergence_time_s", "convergence time (s)"),
    ("collision_time_per_robot_s", "avoidance time per robot (s)"),
    ("conflicts_per_robot", "conflicts per robot"),
)
STRATEGY_ORDER = ("honey_bee", "stigmergy", "division_of_labor")


def ok_rows(df: pd.DataFrame) -> pd.DataFrame:
    """Return the rows of episodes that finished without an error."""
    return df[df["error"].isna()].copy()


def labels_in_order(df: pd.DataFrame) -> list[str]:
    """Return the policy labels, the study's strategies first."""
    labels = list(dict.fromkeys(df["label"]))
    known = [s for s in STRATEGY_ORDER if s in labels]
    return known + sorted(s for s in labels if s not in known)


def _save(fig: Any, folder: Path, name: str) -> list[Path]:
    paths = []
    for ext in ("png", "pdf"):
        p = folder / f"{name}.{ext}"
        fig.savefig(p, dpi=120, bbox_inches="tight")
        paths.append(p)
    plt.close(fig)
    return paths


def fig3(df: pd.DataFrame, folder: Path) -> list[Path]:
    """Draw the metrics against N (the paper's Fig. 3)."""
    labels = labels_in_order(df)
    ranges = sorted(df["comm_range"].unique())
    colors = plt.get_cmap("viridis")(np.linspace(0.1, 0.85, max(len(ranges), 1)))
    fig, axes = plt.subplots(
        len(METRICS), len(labels), figsize=(4.2 * len(labels), 9), squeeze=False, sharex="col"
    )
    for j, label in enumerate(labels):
        sub = df[df["label"] == label]
        for i, (col, title) in enumerate(METRICS):
            ax = axes[i][j]
            for r, color in zip(ranges, colors, strict=True):
                cur = sub[sub["comm_range"] == r]
                if cur.empty:
                    continue
                vals = cur[cur["converged"]] if col == "convergence_time_s" else cur
                g = vals.groupby("n_robots")[col]
                if len(vals):
                    q = g.quantile([0.25, 0.5, 0.75]).unstack()
                    ax.plot(q.index, q[0.5], "o-", color=color, ms=3, label=f"R = {r} m")
                    ax.fill_between(q.index, q[0.25], q[0.75], color=color, alpha=0.2)
                if col == "convergence_time_s":
                    fails = cur.groupby("n_robots")["converged"].agg(["size", "sum"])
                    fails = fails[fails["sum"] < fails["size"]]
                    limit = cur.groupby("n_robots")["max_cycles"].max() / 10.0
                    for n, f in fails.iterrows():
                        ax.plot(n, limit[n], "x", color=color, ms=7, mew=2)
                        ax.annotate(
                            f"{int(f['size'] - f['sum'])}/{int(f['size'])}",
                            (n, limit[n]), fontsize=7, color=color,
                            xytext=(2, 3), textcoords="offset points",
                        )
            if i == 0:
                ax.set_title(label)
            if j == 0:
                ax.set_ylabel(title)
            if i == len(METRICS) - 1:
                ax.set_xlabel("N (robots)")
            ax.grid(alpha=0.3)
    if axes[0][0].get_legend_handles_labels()[0]:
        axes[0][0].legend(fontsize=8, title="x: not converged (at limit)", title_fontsize=7)
    fig.suptitle("Scalability metrics (median over seeds, IQR band)")
    return _save(fig, folder, "fig3_metrics")


def _map_groups(df: pd.DataFrame, results: ResultsDir) -> dict[tuple[str, float], dict[int, Any]]:
    groups: dict[tuple[str, float], dict[int, Any]] = {}
    for (label, r, n), rows in df.groupby(["label", "comm_range", "n_robots"]):
        paths = [results.map_path(k) for k in rows["config_hash"] if results.has_maps(k)]
        if paths:
            groups.setdefault((str(label), float(r)), {})[int(n)] = aggregate(
                load_maps(p) for p in paths
            )
    return groups


def stagnation_figure(label: str, r: float, by_n: dict[int, Any], folder: Path) -> list[Path]:
    """Draw the stagnation heatmaps of one strategy and range (Figs. 4-5)."""
    ns = sorted(by_n)
    intervals = list(by_n[ns[0]]["stagnation"])
    vmax = max(float(np.max(by_n[n]["stagnation"][iv])) for n in ns for iv in intervals) or 1.0
    fig, axes = plt.subplots(
        len(intervals), len(ns), figsize=(2.6 * len(ns) + 1, 2.6 * len(intervals)), squeeze=False
    )
    im = None
    for i, iv in enumerate(intervals):
        for j, n in enumerate(ns):
            ax = axes[i][j]
            agg = by_n[n]
            im = ax.imshow(agg["stagnation"][iv], origin="lower", extent=tuple(agg["extent"]),
                           cmap="inferno", vmin=0.0, vmax=vmax)
            x0, x1, y0, y1 = agg["extent"]
            for edge in (-1.0, 1.0):  # the nest's borders with zones B and A
                ax.axhline(edge * (y1 - y0) / 4.0, color="white", lw=0.5, ls="--", alpha=0.6)
            ax.set_xticks([])
            ax.set_yticks([])
            if i == 0:
                ax.set_title(f"N = {n} ({agg['seeds']} seeds)", fontsize=9)
            if j == 0:
                ax.set_ylabel(iv)
    assert im is not None
    fig.colorbar(im, ax=axes, shrink=0.8, label="stagnating robot-ticks per cell")
    fig.suptitle(f"Stagnation heatmap: {label}, R = {r} m")
    return _save(fig, folder, f"stagnation_{label}_R{r}")


def movement_figure(label: str, r: float, by_n: dict[int, Any], folder: Path) -> list[Path]:
    """Draw the movement-change quivers of one strategy and range (Fig. 6)."""
    ns = sorted(by_n)
    keys = list(by_n[ns[0]]["movement"])
    intervals = list(dict.fromkeys(iv for _, iv in keys))
    interval = "end" if "end" in intervals else intervals[-1]
    subsets = list(dict.fromkeys(s for s, iv in keys if iv == interval))
    fig, axes = plt.subplots(
        len(subsets), len(ns), figsize=(2.8 * len(ns), 2.8 * len(subsets)), squeeze=False
    )
    # One arrow scale per figure: the 90th percentile of the cells' mean
    # displacements spans 0.9 cell (a few sparse cells would dwarf the rest).
    lengths = [np.hypot(u, v)[c > 0] for n in ns for s in subsets
               for u, v, c in [by_n[n]["movement"][(s, interval)]]]
    pooled = np.concatenate(lengths) if lengths else np.zeros(0)
    typical = float(np.percentile(pooled, 90)) if pooled.size else 1.0
    for i, s in enumerate(subsets):
        for j, n in enumerate(ns):
            ax = axes[i][j]
            agg = by_n[n]
            u, v, count = agg["movement"][(s, interval)]
            x0, x1, y0, y1 = agg["extent"]
            side = u.shape[0]
            centres = x0 + (np.arange(side) + 0.5) * (x1 - x0) / side
            xx, yy = np.meshgrid(centres, centres)  # a square arena
            seen = count > 0
            step = (x1 - x0) / side
            if seen.any():
                ax.quiver(xx[seen], yy[seen], u[seen], v[seen], np.log1p(count[seen]),
                          cmap="viridis", angles="xy", pivot="mid", scale_units="xy",
                          scale=(typical or 1.0) / (0.9 * step), width=0.006)
            for edge in (-1.0, 1.0):
                ax.axhline(edge * (y1 - y0) / 4.0, color="grey", lw=0.6, ls="--")
            ax.set_xlim(x0, x1)
            ax.set_ylim(y0, y1)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            if i == 0:
                ax.set_title(f"N = {n}", fontsize=9)
            if j == 0:
                ax.set_ylabel(s, fontsize=8)
    fig.suptitle(f"Movement change ({interval}): {label}, R = {r} m")
    return _save(fig, folder, f"movement_{label}_R{r}")


def plot(root: str | Path, labels: Iterable[str] | None = None) -> list[Path]:
    """Write every figure of a results folder into ``<root>/figures``.

    Args:
        root: A results folder written by a sweep.
        labels: Only these policy labels (default: all).

    Returns:
        The paths written (PNG and PDF of each figure).
    """
    results = ResultsDir(root)
    df = ok_rows(results.read())
    if labels is not None:
        df = df[df["label"].isin(list(labels))]
    folder = Path(root) / FIGURES
    folder.mkdir(exist_ok=True)
    if df.empty:
        return []
    paths = fig3(df, folder)
    for (label, r), by_n in sorted(_map_groups(df, results).items()):
        paths += stagnation_figure(label, r, by_n, folder)
        if by_n[min(by_n)]["movement"]:
            paths += movement_figure(label, r, by_n, folder)
    return paths
