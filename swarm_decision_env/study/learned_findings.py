"""The report section of a learned policy against the study's strategies.

For results with a policy label ``learned`` (the ``learned`` preset, or any
sweep with the learned policy as a fourth strategy), a table per quality
setting (labels ``<strategy>`` and ``<strategy>.<suffix>``) with, per policy,
N and R: correct rate, converged rate, median time to the correct consensus,
and median avoidance time, stigmergy conflicts and radio bytes per robot. A
run without a correct consensus (none, or a wrong one) counts as the time
limit in the time column, so a fast wrong decision never looks fast.

Then four statements, each marked **holds** or **does not hold**:

1. At N = 60 and N = 150 (R = 0.8, default qualities) the learned policy's
   median time to the correct consensus is below Division of Labor's;
2. so is its median avoidance time per robot;
3. its median conflicts per robot are no higher than Division of Labor's;
4. at the hard contrast (label suffix ``.hard``) it is correct in at least
   95 % of the runs in every (N, R) cell (stricter than pooling the ranges).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from swarm_decision_env.core.constants import TICKS_PER_SECOND
from swarm_decision_env.core.names import display_name
from swarm_decision_env.study.markdown import table_lines

LEARNED = "learned"
DOL = "division_of_labor"
HARD = ".hard"
ORDER = ("honey_bee", "stigmergy", "division_of_labor", "learned")
TARGET_SIZES = (60, 150)
TARGET_RANGE = 0.8
CORRECT_SHARE = 0.95


def has_learned(df: pd.DataFrame) -> bool:
    """Whether the rows hold a learned policy beside a scripted one."""
    labels = set(df["label"]) if "label" in df.columns else set()
    return any(lab.split(".")[0] == LEARNED for lab in labels) and any(
        lab.split(".")[0] in ORDER[:3] for lab in labels
    )


def with_correct_time(df: pd.DataFrame) -> pd.DataFrame:
    """Add ``correct_time_s``: the time of a correct consensus, else the time limit."""
    out = df.copy()
    limit = out["max_cycles"].astype(float) / TICKS_PER_SECOND
    ok = out["converged"].fillna(False).astype(bool) & out["correct"].fillna(False).astype(bool)
    out["correct_time_s"] = np.where(ok, out["convergence_time_s"].astype(float), limit)
    out["correct_run"] = ok
    return out


def split_label(label: str) -> tuple[str, str]:
    """Split a label into policy and setting: ``"learned.hard"`` -> ``("learned", ".hard")``."""
    base, _, suffix = label.partition(".")
    return base, f".{suffix}" if suffix else ""


def comparison_table(df: pd.DataFrame, suffix: str = "") -> list[list[str]]:
    """Rows of the comparison at one quality setting: policy, N, R and the six columns."""
    data = with_correct_time(df)
    rows = []
    keyed = data.assign(base=[split_label(lab)[0] for lab in data["label"]],
                        suffix=[split_label(lab)[1] for lab in data["label"]])  # fmt: skip
    keyed = keyed[keyed["suffix"] == suffix]
    order = {name: i for i, name in enumerate(ORDER)}
    groups = keyed.groupby(["base", "n_robots", "comm_range"])
    for (base, n, r), cur in sorted(groups, key=lambda g: (order.get(g[0][0], 9), g[0][1:])):
        rows.append([
            display_name(str(base)), str(int(n)), f"{float(r):g}",
            f"{cur['correct_run'].mean():.0%}",
            f"{cur['converged'].fillna(False).astype(bool).mean():.0%}",
            f"{cur['correct_time_s'].median():.1f}",
            f"{cur['collision_time_per_robot_s'].median():.1f}",
            f"{cur['conflicts_per_robot'].median():.1f}",
            f"{cur['bytes_per_robot'].median():.0f}",
            str(len(cur)),
        ])  # fmt: skip
    return rows


HEADER = ["policy", "N", "R (m)", "correct", "converged", "time to correct (s)",
          "avoidance / robot (s)", "conflicts / robot", "radio bytes / robot", "seeds"]  # fmt: skip


def _cell(data: pd.DataFrame, label: str, n: int, r: float) -> pd.DataFrame:
    return data[(data["label"] == label) & (data["n_robots"] == n)
                & np.isclose(data["comm_range"].astype(float), r)]  # fmt: skip


def _verdict(ok: bool | None) -> str:
    return "not measured" if ok is None else ("holds" if ok else "does not hold")


def statements(df: pd.DataFrame) -> list[tuple[str, str, str]]:
    """The four statements: (statement, verdict, evidence)."""
    data = with_correct_time(df)
    out = []
    for col, what, strict in (
        ("correct_time_s", "median time to the correct consensus below Division of Labor's",
         True),
        ("collision_time_per_robot_s", "median avoidance time per robot below Division of "
         "Labor's", True),
        ("conflicts_per_robot", "median conflicts per robot no higher than Division of Labor's",
         False),
    ):  # fmt: skip
        evidence: list[str] = []
        oks: list[bool | None] = []
        for n in TARGET_SIZES:
            mine, theirs = _cell(data, LEARNED, n, TARGET_RANGE), _cell(data, DOL, n, TARGET_RANGE)
            if mine.empty or theirs.empty:
                evidence.append(f"N = {n}: not in the results")
                oks.append(None)
                continue
            a, b = float(mine[col].median()), float(theirs[col].median())
            oks.append(a < b if strict else a <= b)
            evidence.append(f"N = {n}: {a:.1f} against {b:.1f}")
        ok = None if None in oks else all(oks)
        out.append((f"At N = 60 and 150, R = {TARGET_RANGE} m: {what}", _verdict(ok),
                    "; ".join(evidence)))  # fmt: skip
    hard = data[data["label"] == LEARNED + HARD]
    if hard.empty:
        out.append((f"Correct in >= {CORRECT_SHARE:.0%} of the runs at the hard contrast at "
                    "every N", _verdict(None), "no `learned.hard` rows"))  # fmt: skip
    else:
        cells = hard.groupby(["n_robots", "comm_range"])["correct_run"].agg(["sum", "size"])
        ok = bool((cells["sum"] >= CORRECT_SHARE * cells["size"]).all())
        rho = f"({hard['rho_a'].iloc[0]:g}, {hard['rho_b'].iloc[0]:g})"
        parts = []
        for n, by_r in cells.groupby(level=0):
            ranges = ", ".join(
                f"R {r:g}: {int(c['sum'])}/{int(c['size'])}" for (_, r), c in by_r.iterrows()
            )
            parts.append(f"N = {int(n)}: {int(by_r['sum'].sum())}/{int(by_r['size'].sum())} "
                         f"({ranges})")  # fmt: skip
        text = "; ".join(parts)
        out.append((f"Correct in >= {CORRECT_SHARE:.0%} of the runs at the hard contrast "
                    f"rho = {rho}, in every (N, R) cell", _verdict(ok), text))  # fmt: skip
    return out


def learned_section(df: pd.DataFrame) -> list[str]:
    """The report's "Learned policy against the strategies" section, as Markdown lines."""
    if not has_learned(df):
        return []
    lines = ["## Learned policy against the strategies", "",
             "Time to correct: median over seeds of the time of the correct consensus; a run "
             "with none (no consensus, or a wrong one) counts as the time limit. The other "
             "columns are medians over seeds too.", ""]  # fmt: skip
    suffixes = sorted({split_label(lab)[1] for lab in df["label"]})
    for suffix in suffixes:
        sub = df[[split_label(lab)[1] == suffix for lab in df["label"]]]
        if sub.empty:
            continue
        rho = f"rho = ({sub['rho_a'].iloc[0]:g}, {sub['rho_b'].iloc[0]:g})"
        name = "default qualities" if not suffix else f"`{suffix[1:]}`"
        lines += [f"### {name.capitalize() if not suffix else name}: {rho}", "",
                  *table_lines(HEADER, comparison_table(df, suffix)), ""]  # fmt: skip
    lines += ["### Statements", "", *table_lines(
        ["#", "statement", "verdict", "evidence"],
        [[str(i + 1), s, f"**{v}**", e] for i, (s, v, e) in enumerate(statements(df))],
    ), ""]  # fmt: skip
    return lines

