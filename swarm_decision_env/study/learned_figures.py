"""Fig. 3 with the learned policy as a fourth curve, one figure per quality setting.

``fig3_learned`` (default qualities) and ``fig3_learned_<suffix>`` (labels
``<strategy>.<suffix>``, e.g. ``.hard``): rows are the study's metrics
(convergence time, avoidance time per robot, conflicts per robot), columns
the radio ranges R, and each panel has one curve per policy against N:
the study's three strategies and the learned policy, median over seeds with
the 25th-75th percentile band. The time row is the time to the correct
consensus over the runs that reached it; a cross on a curve marks a size
where some runs did not reach it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from swarm_decision_env.core.names import display_name
from swarm_decision_env.study.learned_findings import (
    ORDER,
    has_learned,
    split_label,
    with_correct_time,
)
from swarm_decision_env.study.plotting import FORMATS, panel_grid, plt, save

ROWS = (
    ("convergence_time_s", "time to correct (s)"),
    ("collision_time_per_robot_s", "avoidance / robot (s)"),
    ("conflicts_per_robot", "conflicts / robot"),
)
COLORS = dict(zip(ORDER, ("tab:orange", "tab:green", "tab:blue", "tab:red"), strict=True))


def _one_figure(data: pd.DataFrame, suffix: str, folder: Path,
                formats: Sequence[str]) -> list[Path]:  # fmt: skip
    ranges = sorted(data["comm_range"].unique())
    bases = [b for b in ORDER if (data["base"] == b).any()]
    fig, axes = panel_grid(len(ROWS), len(ranges), panel=(3.3, 2.3),
                           margins=(0.9, 0.2, 0.95, 0.8), gaps=(0.25, 0.3),
                           sharex=True, sharey="row")  # fmt: skip
    for i, (col, title) in enumerate(ROWS):
        for j, r in enumerate(ranges):
            ax = axes[i][j]
            for base in bases:
                cur = data[(data["base"] == base) & np.isclose(data["comm_range"], r)]
                vals = cur[cur["correct_run"]] if col == "convergence_time_s" else cur
                if vals.empty:
                    continue
                q = vals.groupby("n_robots")[col].quantile([0.25, 0.5, 0.75]).unstack()
                ax.plot(q.index, q[0.5], "o-", color=COLORS[base], ms=3, lw=1.4)
                ax.fill_between(q.index, q[0.25], q[0.75], color=COLORS[base], alpha=0.15, lw=0)
                if col == "convergence_time_s":
                    done = cur.groupby("n_robots")["correct_run"].agg(["sum", "size"])
                    missed = [n for n in done.index[done["sum"] < done["size"]] if n in q.index]
                    ax.plot(missed, q[0.5].loc[missed], "x", color=COLORS[base], ms=7, mew=2)
            ax.set_yscale("symlog" if col == "conflicts_per_robot" else "log")
            ax.grid(alpha=0.3)
            if i == 0:
                ax.set_title(f"R = {r:g} m")
            if j == 0:
                ax.set_ylabel(title)
            if i == len(ROWS) - 1:
                ax.set_xlabel("N (robots)")
    handles = [Line2D([], [], color=COLORS[b], marker="o", ms=3, label=display_name(b))
               for b in bases]  # fmt: skip
    handles.append(Line2D([], [], color="0.3", marker="x", ls="", ms=7, mew=2,
                          label="some runs without a correct consensus"))  # fmt: skip
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8,
               frameon=False, bbox_to_anchor=(0.5, 0.0))  # fmt: skip
    rho = f"rho = ({data['rho_a'].iloc[0]:g}, {data['rho_b'].iloc[0]:g})"
    fig.suptitle(f"Learned policy against the study's strategies, {rho}\n"
                 "median over seeds, band 25th-75th percentile; time over the correct runs",
                 fontsize=10)  # fmt: skip
    name = "fig3_learned" + (f"_{suffix}" if suffix else "")
    return save(fig, folder, name, formats)


def learned_figures(df: pd.DataFrame, folder: Path,
                    formats: Sequence[str] = FORMATS) -> list[Path]:  # fmt: skip
    """Draw one comparison figure per quality setting; none without a learned policy."""
    if not has_learned(df):
        return []
    data = with_correct_time(df)
    parts = [split_label(lab) for lab in data["label"]]
    data = data.assign(base=[b for b, _ in parts], suffix=[s.lstrip(".") for _, s in parts])
    data = data[data["base"].isin(ORDER)]
    paths: list[Path] = []
    for suffix in sorted(set(data["suffix"])):
        paths += _one_figure(data[data["suffix"] == suffix], suffix, folder, formats)
    plt.close("all")
    return paths
