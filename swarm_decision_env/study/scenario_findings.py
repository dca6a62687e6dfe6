"""The report section of the scenarios beyond the study: tables and what holds.

Each statement is checked on the rows, per strategy and swarm size, and
marked **holds** or **does not hold** with the numbers behind it:

1. Stubborn robots backing the worse site lower the correct rate or slow the
   decision: at the largest stubborn share, the correct rate is lower than
   with none, or the median convergence time is at least 1.5 times as long.
2. After the sites swap qualities, the swarm re-converges on the new better
   site in most runs (more than half of them) before the time limit.
3. Crashing robots (the ``crash`` variant) leave the decision intact: the
   correct rate is no lower than the healthy swarm's by more than one run in
   ten, and the median time at most 1.5 times as long.
"""

from __future__ import annotations

import math

import pandas as pd

from swarm_decision_env.core.names import display_name
from swarm_decision_env.study.markdown import table_lines
from swarm_decision_env.study.scenario_figures import policies_in_order, scenario_rows

SLOWER = 1.5  # a median time at least this many times as long counts as slower


def _rate(values: pd.Series) -> float:
    return float(values.fillna(False).astype(bool).mean()) if len(values) else math.nan


def _pct(x: float) -> str:
    return "n/a" if math.isnan(x) else f"{x:.0%}"


def _s(x: float) -> str:
    return "n/a" if math.isnan(x) else f"{x:.1f}"


def _verdict(ok: bool) -> str:
    return "**holds**" if ok else "**does not hold**"


def _groups(sub: pd.DataFrame) -> list[tuple[int, str, pd.DataFrame]]:
    """The rows of each (N, strategy), by N, then the study's order of strategies."""
    order = policies_in_order(sub)
    keyed = sub.groupby(["n_robots", "policy"])
    ordered = sorted(keyed, key=lambda item: (item[0][0], order.index(item[0][1])))
    return [(int(n), str(policy), cur) for (n, policy), cur in ordered]


def _cell(rows: pd.DataFrame) -> str:
    return f"{_pct(_rate(rows['correct']))} / {_s(rows['time_s'].median())}"


def _stubborn(data: pd.DataFrame) -> list[str]:
    sub = data[data["variant"] == "stubborn"]
    if sub.empty or sub["stubborn_share"].nunique() < 2:
        return []
    all_shares = sorted(sub["stubborn_share"].unique())
    table, verdicts = [], []
    for n, policy, cur in _groups(sub):
        by_share = dict(tuple(cur.groupby("stubborn_share")))
        shares = sorted(by_share)
        none, most = by_share[shares[0]], by_share[shares[-1]]
        cells = [_cell(by_share[s]) if s in by_share else "n/a" for s in all_shares]
        table.append([display_name(policy), str(n), *cells, str(len(none))])
        worse = _rate(most["correct"]) < _rate(none["correct"])
        slower = most["time_s"].median() >= SLOWER * none["time_s"].median()
        verdicts.append(
            f"- {display_name(policy)}, N = {n}: correct {_pct(_rate(none['correct']))} -> "
            f"{_pct(_rate(most['correct']))}, median time {_s(none['time_s'].median())} s -> "
            f"{_s(most['time_s'].median())} s at {shares[-1]:.0%} stubborn: "
            f"{_verdict(worse or slower)}"
        )
    header = ["strategy", "N", *[f"{s:.0%} stubborn" for s in all_shares], "seeds"]
    return [
        "### Stubborn robots", "",
        "Correct rate and median convergence time (a run that did not converge counts as the "
        "time limit) as the share of stubborn robots backing the worse site grows.", "",
        *table_lines(header, table), "",
        "Each cell: correct rate / median time (s).", "",
        "Statement 1, stubborn robots lower the correct rate or slow the decision (correct "
        f"rate lower, or median time x{SLOWER} or more, at the largest share):", "",
        *verdicts, "",
    ]  # fmt: skip


def _swap(data: pd.DataFrame) -> list[str]:
    sub = data[data["variant"] == "swap"]
    if sub.empty:
        return []
    table, verdicts = [], []
    for n, policy, cur in _groups(sub):
        done = cur["reconverged"].fillna(False).astype(bool)
        times = cur.loc[done, "reconvergence_s"].astype(float)
        median = _s(times.median()) if len(times) else "never"
        table.append([display_name(policy), str(n), f"{done.sum()}/{len(cur)}", median])
        verdicts.append(
            f"- {display_name(policy)}, N = {n}: re-converged in {done.sum()} of {len(cur)} "
            f"runs: {_verdict(done.sum() > len(cur) / 2)}"
        )
    header = ["strategy", "N", "re-converged", "median re-convergence (s)"]
    return [
        "### Sites that swap qualities", "",
        f"Site changes: {', '.join(sorted(set(sub['site_changes'])))} (time:rho_a:rho_b). "
        "Re-convergence time: from the change to the first consensus on the new better site.",
        "", *table_lines(header, table), "",
        "Statement 2, the swarm re-converges on the new better site in most runs:", "",
        *verdicts, "",
    ]  # fmt: skip


def _crash(data: pd.DataFrame) -> list[str]:
    crash = data[data["variant"] == "crash"]
    healthy = data[(data["variant"] == "stubborn") & (data["stubborn_share"] == 0.0)]
    if crash.empty or healthy.empty:
        return []
    table, verdicts = [], []
    for n, policy, cur in _groups(crash):
        base = healthy[(healthy["n_robots"] == n) & (healthy["policy"] == policy)]
        if base.empty:
            continue
        c0, c1 = _rate(base["correct"]), _rate(cur["correct"])
        t0, t1 = base["time_s"].median(), cur["time_s"].median()
        table.append([display_name(policy), str(n), _pct(c0), _pct(c1), _s(t0), _s(t1)])
        ok = c1 >= c0 - 0.1 and t1 <= SLOWER * t0
        verdicts.append(
            f"- {display_name(policy)}, N = {n}: correct {_pct(c0)} -> {_pct(c1)}, median "
            f"time {_s(t0)} s -> {_s(t1)} s: {_verdict(ok)}"
        )
    header = ["strategy", "N", "correct (healthy)", "correct (crashes)",
              "median time healthy (s)", "median time crashes (s)"]  # fmt: skip
    return [
        "### Crashed robots", "",
        f"Failures: {', '.join(sorted(set(crash['failures'])))} (kind:amount@time_s); crashed "
        "robots stay in the arena as obstacles and leave the vote.", "",
        *table_lines(header, table), "",
        "Statement 3, crashes leave the decision intact (correct rate within 10 points, median "
        f"time at most x{SLOWER}):", "",
        *verdicts, "",
    ]  # fmt: skip


def scenario_section(df: pd.DataFrame) -> list[str]:
    """The report's "Scenarios beyond the study" section, as Markdown lines."""
    data = scenario_rows(df)
    body = _stubborn(data) + _swap(data) + _crash(data)
    if not body:
        return []
    return ["## Scenarios beyond the study", "", *body]
