"""The study's figures from a results folder (matplotlib, Agg, PNG and PDF).

- ``fig3_metrics``: convergence time, collision-avoidance time per robot and
  stigmergy conflicts per robot against N, a column per strategy, one line
  per radio range R (median over seeds, band from the 25th to the 75th
  percentile). Each row shares its y-axis, so strategies compare by eye, and
  is drawn on a log scale when its values span more than
  :data:`LOG_SPAN` (symmetric log when some are 0). The time line is the
  median of the runs that converged; runs that did not are drawn as crosses
  along the top of the axes, labelled "failed/seeds", whatever the time
  limit, so they never squash the rest of the axis.
- ``stagnation_<label>_R<r>`` and ``movement_<label>_R<r>`` (Figs. 4-6):
  see :mod:`swarm_decision_env.study.map_figures`.
- ``scenario_stubborn``, ``scenario_swap``, ``scenario_crash``: the
  scenarios beyond the study, see :mod:`swarm_decision_env.study.scenario_figures`;
  Fig. 3 and the maps are drawn from the rows without a scenario.

``plot`` writes ``figures/manifest.json`` beside them: the files and a digest
of the rows and maps they were drawn from, so ``report`` reuses figures that
are up to date instead of drawing them again.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - the backend must be chosen first
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import FuncFormatter, NullFormatter  # noqa: E402

from swarm_decision_env.core.names import STRATEGY_ORDER, display_name  # noqa: E402
from swarm_decision_env.study import learned_figures as learned_module  # noqa: E402
from swarm_decision_env.study import map_figures, plotting  # noqa: E402
from swarm_decision_env.study import scenario_figures as scenario_module  # noqa: E402
from swarm_decision_env.study.learned_figures import learned_figures  # noqa: E402
from swarm_decision_env.study.map_figures import map_groups  # noqa: E402
from swarm_decision_env.study.plotting import FORMATS, panel_grid, save  # noqa: E402
from swarm_decision_env.study.results import MAPS, ROWS, ResultsDir  # noqa: E402
from swarm_decision_env.study.scenario_figures import has_scenarios, scenario_figures  # noqa: E402

FIGURES = "figures"
MANIFEST = "manifest.json"
LOG_SPAN = 30.0  # a row whose positive values span more than this ratio gets a log axis
METRICS = (
    ("convergence_time_s", "convergence time (s)"),
    ("collision_time_per_robot_s", "avoidance time per robot (s)"),
    ("conflicts_per_robot", "conflicts per robot"),
)
_FAIL_Y = 0.95  # axes fraction of the first row of failure crosses
_FAIL_STEP = 0.11  # axes fraction between the rows of crosses of two ranges


def ok_rows(df: pd.DataFrame) -> pd.DataFrame:
    """Return the rows of episodes that finished without an error."""
    return df[df["error"].isna()].copy()


def study_rows(df: pd.DataFrame) -> pd.DataFrame:
    """Return the rows of episodes without a scenario (the study's own task)."""
    if "stubborn_robots" not in df.columns:  # rows from before the scenario columns
        return df
    return df[df["stubborn_robots"].isna()]


def labels_in_order(df: pd.DataFrame) -> list[str]:
    """Return the policy labels, the study's strategies first."""
    labels = list(dict.fromkeys(df["label"]))
    known = [s for s in STRATEGY_ORDER if s in labels]
    return known + sorted(s for s in labels if s not in known)


def axis_scale(values: Iterable[float]) -> tuple[str, dict[str, float]]:
    """Choose the y scale of a row of panels from every value drawn in it.

    Returns:
        ``("linear", {})`` when the positive values span at most
        :data:`LOG_SPAN`, ``("log", {})`` above that, or
        ``("symlog", {"linthresh": ...})`` when some values are 0 too.
    """
    v = np.asarray(list(values), np.float64)
    v = v[np.isfinite(v)]
    pos = v[v > 0]
    if pos.size == 0 or pos.max() / pos.min() <= LOG_SPAN:
        return "linear", {}
    if (v <= 0).any():
        return "symlog", {"linthresh": float(10 ** np.floor(np.log10(pos.min())))}
    return "log", {}


def _quantiles(values: pd.DataFrame, col: str) -> pd.DataFrame:
    return values.groupby("n_robots")[col].quantile([0.25, 0.5, 0.75]).unstack()


def _failures(cur: pd.DataFrame) -> pd.DataFrame:
    counts = cur.groupby("n_robots")["converged"].agg(["size", "sum"])
    return counts[counts["sum"] < counts["size"]]


def fig3(df: pd.DataFrame, folder: Path, formats: Sequence[str] = FORMATS) -> list[Path]:
    """Draw the metrics against N (the paper's Fig. 3)."""
    labels = labels_in_order(df)
    ranges = sorted(df["comm_range"].unique())
    middle = float(df["n_robots"].min() + df["n_robots"].max()) / 2.0
    colors = plt.get_cmap("viridis")(np.linspace(0.1, 0.8, max(len(ranges), 1)))
    fig, axes = panel_grid(
        len(METRICS), len(labels), panel=(3.3, 2.2), margins=(0.9, 0.2, 0.95, 0.95),
        gaps=(0.2, 0.3), sharex=True, sharey="row",
    )  # fmt: skip
    for i, (col, title) in enumerate(METRICS):
        drawn: list[float] = []
        failed_any = False
        for j, label in enumerate(labels):
            ax = axes[i][j]
            sub = df[df["label"] == label]
            for k, (r, color) in enumerate(zip(ranges, colors, strict=True)):
                cur = sub[sub["comm_range"] == r]
                if cur.empty:
                    continue
                vals = cur[cur["converged"]] if col == "convergence_time_s" else cur
                if len(vals):
                    q = _quantiles(vals, col)
                    ax.plot(q.index, q[0.5], "o-", color=color, ms=3, lw=1.4)
                    ax.fill_between(q.index, q[0.25], q[0.75], color=color, alpha=0.2, lw=0)
                    drawn += q.to_numpy().ravel().tolist()
                if col == "convergence_time_s":
                    fails = _failures(cur)
                    failed_any |= not fails.empty
                    _draw_failures(ax, fails, color, _FAIL_Y - k * _FAIL_STEP, middle)
            if i == 0:
                ax.set_title(display_name(label))
            if j == 0:
                ax.set_ylabel(title)
            if i == len(METRICS) - 1:
                ax.set_xlabel("N (robots)")
            ax.grid(alpha=0.3)
            ax.margins(x=0.08)
        scale, kwargs = axis_scale(drawn)
        for ax in axes[i]:
            ax.set_yscale(scale, **kwargs)
        if scale != "linear":  # plain numbers (10, 100, 1000), no minor labels
            axes[i][0].yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
            axes[i][0].yaxis.set_minor_formatter(NullFormatter())
        if scale == "linear":
            axes[i][0].set_ylim(bottom=0)
        if col == "convergence_time_s" and failed_any:
            _leave_room_on_top(axes[i][0], len(ranges))
    handles = [Line2D([], [], color=c, marker="o", ms=3, label=f"R = {r} m")
               for r, c in zip(ranges, colors, strict=True)]  # fmt: skip
    handles.append(Line2D([], [], color="0.3", marker="x", ls="", ms=7, mew=2,
                          label="did not converge within the limit (failed/seeds)"))  # fmt: skip
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8,
               frameon=False, bbox_to_anchor=(0.5, 0.0))  # fmt: skip
    fig.suptitle(
        "Scalability metrics against N\nmedian over seeds, band 25th-75th percentile; "
        "time over the runs that converged",
        fontsize=11,
    )
    return save(fig, folder, "fig3_metrics", formats)


def _leave_room_on_top(ax: Any, rows: int) -> None:
    """Raise the top of the y-axis so the lines end below the rows of crosses."""
    keep = _FAIL_Y - (rows - 1) * _FAIL_STEP - 0.08  # axes fraction left to the lines
    lo, hi = ax.get_ylim()
    t = ax.yaxis.get_transform()
    t_lo, t_hi = t.transform([lo, hi])
    top = t.inverted().transform([t_lo + (t_hi - t_lo) / keep])[0]
    ax.set_ylim(lo, top)


def _draw_failures(ax: Any, fails: pd.DataFrame, color: Any, y: float, middle: float) -> None:
    """Crosses near the top of the axes (x in data, y in axes fraction), each labelled.

    The label goes on the side of the cross towards the middle of the N axis,
    so that it stays inside the axes.
    """
    trans = ax.get_xaxis_transform()
    for n, f in fails.iterrows():
        ax.plot(n, y, "x", color=color, ms=7, mew=2, transform=trans)
        right = float(n) <= middle
        ax.annotate(
            f"{int(f['size'] - f['sum'])}/{int(f['size'])}", (n, y), xycoords=trans,
            xytext=(6 if right else -6, 0), textcoords="offset points", fontsize=7,
            color=color, ha="left" if right else "right", va="center",
        )  # fmt: skip


def source_digest(root: str | Path) -> str:
    """Return a digest of the row and map files of a results folder (names, sizes, times).

    The figure modules' own sources count too, so a change of drawing code
    draws the figures again.
    """
    h = hashlib.sha256()
    for sub in (ROWS, MAPS):
        folder = Path(root) / sub
        if not folder.is_dir():
            continue
        for p in sorted(folder.iterdir()):
            st = p.stat()
            h.update(f"{sub}/{p.name} {st.st_size} {st.st_mtime_ns}\n".encode())
    for module in (__file__, map_figures.__file__, scenario_module.__file__, plotting.__file__,
                   learned_module.__file__):  # fmt: skip
        h.update(Path(module).read_bytes())  # new drawing code draws the figures again
    return h.hexdigest()[:20]


def up_to_date(root: str | Path) -> list[Path] | None:
    """Return the figures of ``root`` if they were drawn from its current rows, else None."""
    manifest = Path(root) / FIGURES / MANIFEST
    try:
        data = json.loads(manifest.read_text())
    except (OSError, ValueError):
        return None
    paths = [Path(root) / FIGURES / name for name in data.get("files", [])]
    if data.get("source") != source_digest(root) or not all(p.exists() for p in paths):
        return None
    return paths


def _fork_pool(workers: int, root: Path) -> Any:
    """A pool of forked workers for the map figures, or None to draw in this process.

    Forked before the results are read, while this process runs one thread
    (pyarrow starts a thread pool when it reads), and only where ``fork``
    exists and there are maps to draw.
    """
    import multiprocessing

    if workers <= 1 or "fork" not in multiprocessing.get_all_start_methods():
        return None
    if next((root / MAPS).glob("*.npz"), None) is None:
        return None
    return multiprocessing.get_context("fork").Pool(workers)


def _map_figure(kind: str, *args: Any) -> list[Path]:
    draw = map_figures.stagnation_figure if kind == "stagnation" else map_figures.movement_figure
    paths: list[Path] = draw(*args)
    return paths


def plot(
    root: str | Path, labels: Iterable[str] | None = None, formats: Sequence[str] = FORMATS,
    workers: int = 2,
) -> list[Path]:  # fmt: skip
    """Write every figure of a results folder into ``<root>/figures``.

    Args:
        root: A results folder written by a sweep.
        labels: Only these policy labels (default: all).
        formats: File formats, matplotlib's names (default PNG and PDF).
        workers: Processes drawing the map figures (1: this one only).

    Returns:
        The paths written, Fig. 3 first, then each (label, R)'s maps, then
        the scenario figures.
    """
    root = Path(root)
    pool = _fork_pool(workers, root)
    try:
        results = ResultsDir(root)
        df = ok_rows(results.read())
        if labels is not None:
            df = df[df["label"].isin(list(labels))]
        folder = root / FIGURES
        folder.mkdir(exist_ok=True)
        jobs: list[tuple[Any, ...]] = []
        study = study_rows(df)
        if not study.empty:
            for (label, r), by_n in sorted(map_groups(study, results).items()):
                jobs.append(("stagnation", label, r, by_n, folder, formats))
                if by_n[min(by_n)]["movement"]:
                    jobs.append(("movement", label, r, by_n, folder, formats))
        pending = [pool.apply_async(_map_figure, job) for job in jobs] if pool else []
        paths = fig3(study, folder, formats) if not study.empty else []
        for k, job in enumerate(jobs):
            paths += pending[k].get() if pool else _map_figure(*job)
        if has_scenarios(df):
            paths += scenario_figures(df, folder, formats)
        paths += learned_figures(study, folder, formats)
    finally:
        if pool is not None:
            pool.terminate()
            pool.join()
    if labels is None:
        manifest = {"source": source_digest(root), "files": [p.name for p in paths]}
        (folder / MANIFEST).write_text(json.dumps(manifest, indent=1))
    return paths
