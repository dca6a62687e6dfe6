"""A Markdown reproduction report of a results folder.

``write_report(root)`` draws the figures (:mod:`.figures`; figures that
``plot`` drew from the same rows are reused), checks each of the paper's
findings (:mod:`.findings`) and writes ``<root>/report.md``: the
sweep's extent, a verdict table, the numbers behind each verdict, the figures
and a per-configuration summary table, all from the rows without a scenario;
rows with one add the section "Scenarios beyond the study"
(:mod:`.scenario_findings`).
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

import swarm_decision_env
from swarm_decision_env.core.constants import TICKS_PER_SECOND as TPS
from swarm_decision_env.study.figures import (
    FIGURES,
    labels_in_order,
    ok_rows,
    plot,
    study_rows,
    up_to_date,
)
from swarm_decision_env.study.findings import check_all, prepare
from swarm_decision_env.study.learned_findings import learned_section
from swarm_decision_env.study.markdown import markdown_table
from swarm_decision_env.study.results import ResultsDir, env_columns
from swarm_decision_env.study.scenario_figures import has_scenarios
from swarm_decision_env.study.scenario_findings import scenario_section

REPORT = "report.md"


def _share_true(column: pd.Series) -> float:
    # ``correct`` is None where no zone is better (rho_a == rho_b): not judged.
    judged = column.dropna()
    return float(judged.astype(bool).mean()) if len(judged) else math.nan


def _percent(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{value:.0%}"


def summary_table(df: pd.DataFrame) -> str:
    """Return the per-configuration medians (label, R, N) as a Markdown table."""
    data = prepare(df)
    g = data.groupby(["label", "comm_range", "n_robots"])
    s = pd.DataFrame({
        "seeds": g.size(),
        "converged": g["converged"].mean(),
        "correct": g["correct"].agg(_share_true),
        "time_s": g["time_s"].median(),
        "avoid_s": g["collision_time_per_robot_s"].median(),
        "conflicts": g["conflicts_per_robot"].median(),
    }).reset_index()
    order = {lab: i for i, lab in enumerate(labels_in_order(df))}
    s = s.sort_values(["label", "comm_range", "n_robots"], key=lambda c: c.map(order)
                      if c.name == "label" else c)
    rows = [[r.label, r.comm_range, r.n_robots, r.seeds, f"{r.converged:.0%}", _percent(r.correct),
             f"{r.time_s:.1f}", f"{r.avoid_s:.2f}", f"{r.conflicts:.2f}"] for r in s.itertuples()]
    return markdown_table(["policy", "R (m)", "N", "seeds", "converged", "correct",
                           "median time (s)*", "median avoidance/robot (s)",
                           "median conflicts/robot"], rows)


def pooled_keywords(df: pd.DataFrame) -> list[str]:
    """Return the env keywords besides N and R that take several values within a policy.

    The figures, the findings and the summary group rows by policy, R and N
    only, so rows that differ in such a keyword are pooled there.
    """
    cols = [c for c in env_columns() if c not in ("n_robots", "comm_range") and c in df.columns]
    return [c for c in cols if (df.groupby("label")[c].nunique(dropna=False) > 1).any()]


def write_report(root: str | Path) -> Path:
    """Write ``<root>/report.md`` (and the figures); return its path.

    Raises:
        ResultsError: If ``root`` is not a readable results folder.
    """
    root = Path(root)
    results = ResultsDir(root)
    raw = results.read()
    every = ok_rows(raw)
    df = study_rows(every)  # the study's findings and tables: rows without a scenario
    figures = up_to_date(root) or plot(root)
    verdicts = check_all(df)
    lines = [
        "# Reproduction report: congestion and scalability in robot swarms",
        "",
        f"Results folder `{root.name}`, package version "
        f"{', '.join(sorted(set(raw['version'].dropna()))) or swarm_decision_env.__version__}. "
        f"{len(raw)} episodes, {len(raw) - len(every)} raised an error.",
        "",
    ]
    if not df.empty:
        per_config = df.groupby(["label", "comm_range", "n_robots"]).size()
        lines += [
            f"- policies: {', '.join(labels_in_order(df))}",
            f"- N: {sorted(int(n) for n in df['n_robots'].unique())}",
            f"- R (m): {sorted(float(r) for r in df['comm_range'].unique())}",
            f"- seeds per configuration: {int(per_config.min())} to {int(per_config.max())}",
            f"- time limit (s): {sorted(float(m) / TPS for m in df['max_cycles'].unique())}",
            "",
            "Times are medians over seeds of the convergence time, counting a run that did not "
            "converge as the time limit.",
            "",
        ]
        pooled = pooled_keywords(df)
        if pooled:
            lines += [
                f"**Warning:** {', '.join(f'`{c}`' for c in pooled)} take several values within "
                "a policy. The figures, the findings and the summary group rows by policy, R and "
                "N only, so they pool those settings: put each setting in its own results folder "
                "to see it on its own.",
                "",
            ]
    lines += ["## Findings", ""]
    lines.append(markdown_table(
        ["#", "finding", "source", "verdict"],
        [[i + 1, v.title, v.source, f"**{v.verdict}**"] for i, v in enumerate(verdicts)],
    ))
    lines.append("")
    for i, v in enumerate(verdicts):
        lines += [f"### {i + 1}. {v.title}: {v.verdict}", "", f"Source: {v.source}.", "",
                  v.evidence, ""]
    pngs = [p for p in figures if p.suffix == ".png"]
    if pngs:
        lines += ["## Figures", ""]
        for p in pngs:
            lines += [f"![{p.stem}]({FIGURES}/{p.name})", ""]
    if not df.empty:
        lines += ["## Per-configuration summary", "", summary_table(df), "",
                  "\\* a run that did not converge counts as the time limit.", ""]
    if has_scenarios(every):
        lines += scenario_section(every)
    lines += learned_section(df)
    errors = raw[raw["error"].notna()]
    if not errors.empty:
        lines += ["## Episodes that raised", ""]
        lines.append(markdown_table(
            ["config_hash", "policy", "N", "R", "seed", "error"],
            [[r.config_hash, r.label, r.n_robots, r.comm_range, r.seed,
              str(r.error).splitlines()[0]] for r in errors.itertuples()],
        ))
        lines.append("")
    path = root / REPORT
    tmp = path.with_name(f".{REPORT}.tmp")
    tmp.write_text("\n".join(lines))
    tmp.replace(path)
    return path
