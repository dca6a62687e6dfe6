"""The figures of the scenarios beyond the study (the ``scenarios`` preset).

Rows are sorted into variants by their env columns (:func:`variant_of`):
``stubborn`` (only ``stubborn_share`` set, 0 included: the healthy swarm),
``swap`` (only ``site_changes``), ``crash`` (only ``failures``); rows that
combine several are left out of the figures.

- ``scenario_stubborn``: correct rate and convergence time (median, band
  from the 25th to the 75th percentile; a run that did not converge counts
  as the time limit, dotted) against the stubborn share, a line per
  strategy, a column per N.
- ``scenario_swap``: the share of voters declaring the better site, once a
  second and on the last tick (median over seeds, quartile band), a line
  per strategy, a column per N, the change marked; an episode that ended
  holds its last value to the end of the longest one.
- ``scenario_crash``: correct rate and convergence time of the healthy swarm
  beside the one with crashes, per strategy, a column per N.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from swarm_decision_env.config.scenario_config import site_schedule
from swarm_decision_env.core.constants import TICKS_PER_SECOND
from swarm_decision_env.core.names import STRATEGY_ORDER, display_name
from swarm_decision_env.study.findings import prepare
from swarm_decision_env.study.plotting import FORMATS, panel_grid, save

VARIANTS = ("stubborn", "swap", "crash")
_COLOURS = {"honey_bee": "tab:orange", "stigmergy": "tab:green", "division_of_labor": "tab:blue"}
_MARKERS = ("o", "s", "^", "D", "v")  # one per policy, so that lines on top of each other show


def variant_of(row: pd.Series) -> str | None:
    """The scenario variant of a row: "stubborn", "swap", "crash", or None (combined)."""
    changes = bool(row.get("site_changes") or "")
    failures = bool(row.get("failures") or "")
    stubborn = float(row.get("stubborn_share") or 0.0) > 0.0
    if changes and not (failures or stubborn):
        return "swap"
    if failures and not (changes or stubborn):
        return "crash"
    if not (changes or failures):
        return "stubborn"
    return None


def scenario_rows(df: pd.DataFrame) -> pd.DataFrame:
    """The rows of a scenarios sweep with ``variant`` and ``time_s`` added.

    Rows of sweeps from before the scenario keywords read as the healthy
    swarm (``stubborn_share`` 0).
    """
    out = prepare(df)
    for col, default in (("site_changes", ""), ("failures", ""), ("stubborn_share", 0.0)):
        if col not in out.columns:
            out[col] = default
        out[col] = out[col].fillna(default)
    out["variant"] = [variant_of(r) for _, r in out.iterrows()] if len(out) else []
    return out


def has_scenarios(df: pd.DataFrame) -> bool:
    """Whether ``df`` holds rows of a scenario (a failure, a site change or stubborn robots)."""
    if "stubborn_robots" not in df.columns:
        return False
    return bool(df["stubborn_robots"].notna().any())


def policies_in_order(df: pd.DataFrame) -> list[str]:
    """The registry names of the policies in ``df``, the study's strategies first."""
    names = list(dict.fromkeys(df["policy"]))
    known = [s for s in STRATEGY_ORDER if s in names]
    return known + sorted(s for s in names if s not in known)


def _colour(policy: str) -> str:
    return _COLOURS.get(policy, "tab:gray")


def _correct_rate(values: pd.Series) -> float:
    return float(values.fillna(False).astype(bool).mean())


def stubborn_figure(data: pd.DataFrame, folder: Path, formats: Sequence[str]) -> list[Path]:
    """Correct rate and convergence time against the stubborn share."""
    sub = data[data["variant"] == "stubborn"]
    if sub.empty:
        return []
    sizes = sorted(int(n) for n in sub["n_robots"].unique())
    fig, axes = panel_grid(2, len(sizes), (3.4, 2.4), (0.75, 0.2, 0.55, 0.45), sharey="row")
    for c, n in enumerate(sizes):
        at_n = sub[sub["n_robots"] == n]
        for k, policy in enumerate(policies_in_order(at_n)):
            marker = _MARKERS[k % len(_MARKERS)]
            cur = at_n[at_n["policy"] == policy]
            g = cur.groupby("stubborn_share")
            share = np.array(sorted(cur["stubborn_share"].unique())) * 100
            correct = g["correct"].agg(_correct_rate).sort_index().to_numpy() * 100
            q = g["time_s"].quantile([0.25, 0.5, 0.75]).unstack().sort_index()
            colour = _colour(policy)
            size = 8 - 2 * k  # later policies smaller, drawn on top
            axes[0, c].plot(share, correct, "-", marker=marker, ms=size, color=colour,
                            label=display_name(policy))  # fmt: skip
            axes[1, c].plot(share, q[0.5], "-", marker=marker, ms=size, color=colour)
            axes[1, c].fill_between(share, q[0.25], q[0.75], color=colour, alpha=0.2)
        limit = float(at_n["max_cycles"].max()) / TICKS_PER_SECOND
        axes[1, c].axhline(limit, color="gray", ls=":", lw=0.8)
        axes[1, c].annotate("time limit", (0.02, limit), xycoords=("axes fraction", "data"),
                            va="bottom", fontsize=7, color="gray")  # fmt: skip
        axes[0, c].set_title(f"N = {n}")
        axes[0, c].set_ylim(-5, 105)
        axes[1, c].set_xlabel("stubborn robots (% of N)")
    axes[0, 0].set_ylabel("correct (% of runs)")
    axes[1, 0].set_ylabel("convergence time (s)")
    axes[1, 0].set_yscale("log")
    axes[0, 0].legend(fontsize=8, loc="lower left")
    fig.suptitle("Stubborn robots backing the worse site", y=0.99)
    return save(fig, folder, "scenario_stubborn", formats)


def _logs(rows: pd.DataFrame) -> list[list[float | None]]:
    return [json.loads(s) for s in rows["declared_better_log"] if isinstance(s, str)]


def _series(rows: pd.DataFrame, length: int) -> np.ndarray:
    logs = _logs(rows)
    if not logs:
        return np.zeros((0, 0))
    out = np.full((len(logs), length), np.nan)
    for i, values in enumerate(logs):
        v = np.array([np.nan if x is None else x for x in values], np.float64)
        out[i, : len(v)] = v
        if len(v):
            out[i, len(v) :] = v[-1]  # an episode that ended holds its last value
    return out


def swap_figure(data: pd.DataFrame, folder: Path, formats: Sequence[str]) -> list[Path]:
    """The share of voters declaring the better site over time, around the change."""
    sub = data[data["variant"] == "swap"]
    if sub.empty:
        return []
    sizes = sorted(int(n) for n in sub["n_robots"].unique())
    fig, axes = panel_grid(1, len(sizes), (3.6, 2.6), (0.75, 0.2, 0.55, 0.45), sharey="row")
    for c, n in enumerate(sizes):
        ax = axes[0, c]
        at_n = sub[sub["n_robots"] == n]
        length = max((len(x) for x in _logs(at_n)), default=0)
        for policy, marker in zip(policies_in_order(at_n), _MARKERS, strict=False):
            series = _series(at_n[at_n["policy"] == policy], length)
            if series.size == 0:
                continue
            t = np.arange(1, series.shape[1] + 1)
            q = np.nanquantile(series, [0.25, 0.5, 0.75], axis=0) * 100
            colour = _colour(policy)
            ax.plot(t, q[1], color=colour, label=display_name(policy), marker=marker,
                    markevery=max(length // 8, 1), ms=4)  # fmt: skip
            ax.fill_between(t, q[0], q[2], color=colour, alpha=0.2)
        schedules = [site_schedule(str(s), TICKS_PER_SECOND) for s in set(at_n["site_changes"])]
        for time_s in {change.time_s for schedule in schedules for change in schedule}:
            ax.axvline(time_s, color="k", ls="--", lw=0.8)
        ax.set_title(f"N = {n}")
        ax.set_xlabel("time (s)")
        ax.set_ylim(-5, 105)
    axes[0, 0].set_ylabel("voters declaring the better site (%)")
    axes[0, 0].legend(fontsize=8, loc="center right")
    fig.suptitle("The sites swap qualities (dashed line)", y=0.99)
    return save(fig, folder, "scenario_swap", formats)


def crash_figure(data: pd.DataFrame, folder: Path, formats: Sequence[str]) -> list[Path]:
    """Correct rate and convergence time, healthy vs with crashes, per strategy."""
    crash = data[data["variant"] == "crash"]
    if crash.empty:
        return []
    healthy = data[(data["variant"] == "stubborn") & (data["stubborn_share"] == 0.0)]
    sizes = sorted(int(n) for n in crash["n_robots"].unique())
    fig, axes = panel_grid(2, len(sizes), (3.4, 2.2), (0.75, 0.2, 0.75, 0.45), sharey="row")
    width = 0.38
    for c, n in enumerate(sizes):
        policies = policies_in_order(crash[crash["n_robots"] == n])
        for k, (name, rows, shade) in enumerate(
            (("healthy", healthy, 0.45), (str(crash["failures"].iloc[0]), crash, 1.0))
        ):
            at_n = rows[rows["n_robots"] == n]
            for i, policy in enumerate(policies):
                cur = at_n[at_n["policy"] == policy]
                if cur.empty:
                    continue
                x = i + (k - 0.5) * width
                colour = _colour(policy)
                axes[0, c].bar(x, _correct_rate(cur["correct"]) * 100, width, color=colour,
                               alpha=shade, label=name if i == 0 else None)  # fmt: skip
                q = cur["time_s"].quantile([0.25, 0.5, 0.75]).to_numpy()
                axes[1, c].bar(x, q[1], width, color=colour, alpha=shade)
                axes[1, c].errorbar(x, q[1], yerr=[[q[1] - q[0]], [q[2] - q[1]]], color="k",
                                    capsize=2, lw=0.8)  # fmt: skip
        for row in (0, 1):
            axes[row, c].set_xticks(range(len(policies)))
            axes[row, c].set_xticklabels(
                [display_name(p) for p in policies] if row else [], fontsize=8, rotation=15
            )
        axes[0, c].set_title(f"N = {n}")
        axes[0, c].set_ylim(0, 105)
    axes[0, 0].set_ylabel("correct (% of runs)")
    axes[1, 0].set_ylabel("convergence time (s)")
    axes[0, 0].legend(fontsize=7, loc="lower left")
    fig.suptitle("Crashed robots (pale: healthy swarm)", y=0.99)
    return save(fig, folder, "scenario_crash", formats)


def scenario_figures(
    df: pd.DataFrame, folder: Path, formats: Sequence[str] = FORMATS
) -> list[Path]:
    """Draw every scenario figure that the rows of ``df`` allow; return the paths."""
    data = scenario_rows(df)
    paths: list[Path] = []
    paths += stubborn_figure(data, folder, formats)
    paths += swap_figure(data, folder, formats)
    paths += crash_figure(data, folder, formats)
    return paths
