"""The paper's findings as checks on a results table.

Each check returns a :class:`Verdict`: ``holds``, ``does not hold`` or
``not enough data``, with the numbers behind it. Times are compared as the
median over seeds of the *censored* convergence time: a run that did not
converge counts as the time limit (``max_cycles / 10`` s), which keeps the
median honest while fewer than half of the runs fail.

Strategies are compared at matched (N, R): each N of one strategy with the
nearest N of the other (the paper's Division of Labor sizes match the others'
by nest density); a comparison holds when it goes the paper's way in more
than half of the matched pairs. The findings come from the Results section
(inferences (1)-(4)) and the caption of its Fig. 3.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from swarm_decision_env.core.constants import STRATEGIES, TICKS_PER_SECOND

HB, STIG, DOL = STRATEGIES
HOLDS, FAILS, NO_DATA = "holds", "does not hold", "not enough data"
# (N, R) where every Honey Bee run of the paper failed to converge (Fig. 3 caption).
PAPER_FAILED = {(120, 0.4), (150, 0.4), (150, 0.8)}
PAPER_LIMIT_TICKS = 6000 * TICKS_PER_SECOND  # the study's 6000 s timeout


@dataclass
class Verdict:
    """The outcome of one finding's check.

    Attributes:
        key: Short identifier.
        title: The finding, as the paper states it.
        source: Where in the paper it comes from.
        verdict: ``holds``, ``does not hold`` or ``not enough data``.
        evidence: The numbers behind the verdict (Markdown).
    """

    key: str
    title: str
    source: str
    verdict: str
    evidence: str


def prepare(df: pd.DataFrame) -> pd.DataFrame:
    """Add ``time_s``: convergence time, or the time limit if not converged."""
    out = df.copy()
    limit = out["max_cycles"].astype(float) / TICKS_PER_SECOND
    out["time_s"] = np.where(out["converged"].astype(bool),
                             out["convergence_time_s"].astype(float), limit)
    return out


def _median(df: pd.DataFrame, label: str, col: str) -> float:
    return float(df.loc[df["label"] == label, col].median())


def _have(df: pd.DataFrame, *labels: str) -> bool:
    return all((df["label"] == lab).any() for lab in labels)


def _none_converged(df: pd.DataFrame, *labels: str) -> bool:
    sub = df[df["label"].isin(labels)] if labels else df
    return not bool(sub["converged"].any())


_CENSORED = "no run converged within the time limit, so times cannot be compared"


def _fmt(x: float) -> str:
    return "n/a" if not np.isfinite(x) else f"{x:.4g}"


def paired(df: pd.DataFrame, a: str, b: str, col: str) -> pd.DataFrame:
    """Pair each (N, R) of ``a`` with ``b``'s nearest N (log scale) at the same R.

    The paper's two N lists match by nest density (2-3, 4-6, ..., 150-150),
    so Division of Labor is compared with the others at the nearest size.

    Returns:
        Columns ``comm_range``, ``n_a``, ``n_b``, ``a`` and ``b`` (medians of ``col``).
    """
    ma = df[df["label"] == a].groupby(["comm_range", "n_robots"])[col].median()
    mb = df[df["label"] == b].groupby(["comm_range", "n_robots"])[col].median()
    rows = []
    for (r, n), va in ma.items():
        if r not in mb.index.get_level_values(0):
            continue
        nb = mb.loc[r]
        n_b = int(nb.index[np.argmin(np.abs(np.log(nb.index.to_numpy(float)) - np.log(n)))])
        rows.append({"comm_range": r, "n_a": int(n), "n_b": n_b, "a": va, "b": nb.loc[n_b]})
    return pd.DataFrame(rows, columns=["comm_range", "n_a", "n_b", "a", "b"])


def _share(pairs: pd.DataFrame, lower: bool) -> tuple[int, int]:
    """How many pairs have ``a`` below (``lower``) or above ``b``, out of how many."""
    hit = pairs["a"] < pairs["b"] if lower else pairs["a"] > pairs["b"]
    return int(hit.sum()), len(pairs)


def _majority(counts: list[tuple[int, int]]) -> bool:
    return all(m > 0 and 2 * k > m for k, m in counts)


def _faster_than_hb(df: pd.DataFrame) -> tuple[str, str]:
    if not _have(df, HB, STIG, DOL):
        return NO_DATA, "needs honey_bee, stigmergy and division_of_labor runs"
    if _none_converged(df, HB, STIG, DOL):
        return NO_DATA, _CENSORED
    hb, st, dl = (_median(df, s, "time_s") for s in (HB, STIG, DOL))
    per_r = df.groupby(["comm_range", "label"])["time_s"].median().unstack()
    rows = [f"R = {r} m: " + ", ".join(f"{c} {_fmt(per_r.loc[r, c])} s"
                                       for c in (HB, STIG, DOL) if c in per_r.columns)
            for r in per_r.index]
    k_st = _share(paired(df, STIG, HB, "time_s"), lower=True)
    k_dl = _share(paired(df, DOL, HB, "time_s"), lower=True)
    ev = (f"faster than honey_bee at {k_st[0]}/{k_st[1]} matched (N, R) for stigmergy and "
          f"{k_dl[0]}/{k_dl[1]} for division_of_labor; median time over all N and R: "
          f"honey_bee {_fmt(hb)} s, stigmergy {_fmt(st)} s, division_of_labor {_fmt(dl)} s; "
          + "; ".join(rows))
    return (HOLDS if _majority([k_st, k_dl]) else FAILS), ev


def _hb_fails_dense_short(df: pd.DataFrame) -> tuple[str, str]:
    hb = df[df["label"] == HB]
    cell = list(zip(hb["n_robots"], np.round(hb["comm_range"].astype(float), 3), strict=True))
    dense = hb[np.array([c in PAPER_FAILED for c in cell], bool)]
    # The paper's runs failed within 6000 s; one that timed out under a shorter limit
    # may still have converged within it, so it is no evidence either way.
    censored = ~dense["converged"].astype(bool) & (dense["max_cycles"] < PAPER_LIMIT_TICKS)
    dense = dense[~censored]
    rest = hb[hb["n_robots"] <= 60]
    if dense.empty or rest.empty:
        return NO_DATA, ("needs honey_bee runs in a cell where all of the paper's failed "
                         f"(N, R) in {sorted(PAPER_FAILED)} and at N <= 60"
                         + (f"; {int(censored.sum())} runs there hit a limit shorter than the "
                            "paper's 6000 s without converging, which says nothing about 6000 s"
                            if censored.any() else ""))
    fail_dense = 1.0 - dense["converged"].mean()
    fail_rest = 1.0 - rest["converged"].mean()
    cells = dense.groupby(["n_robots", "comm_range"])["converged"].agg(["size", "sum"])
    detail = ", ".join(f"N={n} R={r}: {int(c['size'] - c['sum'])}/{int(c['size'])} failed"
                       for (n, r), c in cells.iterrows())
    ev = (f"non-convergence where all of the paper's runs failed: {fail_dense:.0%} ({detail}); "
          f"at N <= 60: {fail_rest:.0%}"
          + (f"; left out: {int(censored.sum())} runs there that hit a limit shorter than "
             "6000 s without converging" if censored.any() else ""))
    return (HOLDS if fail_dense >= 0.5 and fail_dense > fail_rest else FAILS), ev


def _versioned_always_converge(df: pd.DataFrame) -> tuple[str, str]:
    sub = df[df["label"].isin([STIG, DOL])]
    if sub.empty:
        return NO_DATA, "needs stigmergy or division_of_labor runs"
    parts = []
    failed = censored = 0
    for lab, g in sub.groupby("label"):
        converged = g["converged"].astype(bool)
        good = int((converged & g["correct"].eq(True)).sum())  # None (a tie) is not good
        # The paper's runs converged within 6000 s; a timeout under a shorter limit
        # does not say that a run would not have.
        short = int((~converged & (g["max_cycles"] < PAPER_LIMIT_TICKS)).sum())
        parts.append(f"{lab}: {good}/{len(g)} converged to the better zone"
                     + (f" ({short} timed out under a limit shorter than 6000 s)" if short else ""))
        failed += len(g) - good - short
        censored += short
    verdict = FAILS if failed else NO_DATA if censored else HOLDS
    return verdict, "; ".join(parts)


def _dol_lowest(df: pd.DataFrame) -> tuple[str, str]:
    if not _have(df, HB, STIG, DOL):
        return NO_DATA, "needs all three strategies"
    if _none_converged(df, HB, STIG, DOL):
        return NO_DATA, _CENSORED
    t = {s: _median(df, s, "time_s") for s in (HB, STIG, DOL)}
    a = {s: _median(df, s, "collision_time_per_robot_s") for s in (HB, STIG, DOL)}
    counts = {
        (col, other): _share(paired(df, DOL, other, col), lower=True)
        for col in ("time_s", "collision_time_per_robot_s")
        for other in (HB, STIG)
    }
    shares = ", ".join(f"{'time' if col == 'time_s' else 'avoidance'} below {other} at "
                       f"{k}/{m}" for (col, other), (k, m) in counts.items())
    ev = (f"division_of_labor at matched (N, R): {shares}; median time: "
          + ", ".join(f"{s} {_fmt(v)} s" for s, v in t.items())
          + "; median avoidance per robot: " + ", ".join(f"{s} {_fmt(v)} s" for s, v in a.items()))
    return (HOLDS if _majority(list(counts.values())) else FAILS), ev


def _dol_more_conflicts(df: pd.DataFrame) -> tuple[str, str]:
    if not _have(df, STIG, DOL):
        return NO_DATA, "needs stigmergy and division_of_labor runs"
    st, dl = _median(df, STIG, "conflicts_per_robot"), _median(df, DOL, "conflicts_per_robot")
    pairs = paired(df, DOL, STIG, "conflicts_per_robot")
    k = _share(pairs, lower=False)
    detail = "; ".join(f"N={int(p.n_a)}/{int(p.n_b)} R={p.comm_range}: {_fmt(p.a)} vs {_fmt(p.b)}"
                       for p in pairs.itertuples())
    ev = (f"division_of_labor above stigmergy at {k[0]}/{k[1]} matched (N, R); median "
          f"conflicts per robot over all: stigmergy {_fmt(st)}, division_of_labor {_fmt(dl)}; "
          f"division_of_labor vs stigmergy: {detail}")
    return (HOLDS if _majority([k]) else FAILS), ev


def _u_shape(df: pd.DataFrame) -> tuple[str, str]:
    curves = []
    for (lab, r), g in df.groupby(["label", "comm_range"]):
        med = g.groupby("n_robots")["time_s"].median()
        if len(med) >= 3 and g["converged"].any() and med.index.min() < 20 and med.index.max() > 60:
            curves.append((lab, r, med))
    if not curves:
        return NO_DATA, "needs, per strategy and range, at least 3 N spanning N < 20 and N > 60"
    good = 0
    parts = []
    for lab, r, med in curves:
        n_best = int(med.idxmin())
        u = 20 <= n_best <= 60 and med.iloc[0] > med.min() and med.iloc[-1] > med.min()
        good += u
        parts.append(f"{lab} R={r}: minimum {_fmt(float(med.min()))} s at N={n_best}"
                     f"{' (U)' if u else ''}")
    ev = (f"{good}/{len(curves)} curves have their minimum at 20 <= N <= 60 and rise on "
          "both sides: " + "; ".join(parts))
    return (HOLDS if 2 * good > len(curves) else FAILS), ev


def _range_trend(df: pd.DataFrame, label: str, col: str, n_min: int, lower: bool,
                 unit: str) -> tuple[str, str]:
    sub = df[(df["label"] == label) & (df["n_robots"] > n_min)]
    med = sub.groupby(["n_robots", "comm_range"])[col].median().unstack()
    med = med.dropna(axis=0, how="any") if not med.empty else med
    if med.empty or med.shape[1] < 2:
        return NO_DATA, f"needs {label} runs at two or more ranges for the same N > {n_min}"
    if col == "time_s" and _none_converged(sub):
        return NO_DATA, _CENSORED
    r_lo, r_hi = med.columns.min(), med.columns.max()
    better = (med[r_hi] < med[r_lo]) if lower else (med[r_hi] > med[r_lo])
    parts = "; ".join(f"N={n}: {_fmt(med.loc[n, r_lo])} -> {_fmt(med.loc[n, r_hi])}{unit}"
                      for n in med.index)
    ev = (f"{col} median at R={r_lo} -> R={r_hi}: {parts} "
          f"({int(better.sum())}/{len(better)} N in the expected direction)")
    return (HOLDS if 2 * int(better.sum()) > len(better) else FAILS), ev


def _range_helps_hb(df: pd.DataFrame) -> tuple[str, str]:
    # Inference (4): a longer range improves Honey Bee's total time *and* its
    # time avoiding collisions; both must go the paper's way.
    checks = [_range_trend(df, HB, "time_s", 0, True, " s"),
              _range_trend(df, HB, "collision_time_per_robot_s", 0, True, " s")]  # fmt: skip
    verdicts = {v for v, _ in checks}
    verdict = FAILS if FAILS in verdicts else HOLDS if verdicts == {HOLDS} else NO_DATA
    ev = f"convergence time: {checks[0][1]}; avoidance time per robot: {checks[1][1]}"
    return verdict, ev


FINDINGS: list[tuple[str, str, str, Callable[[pd.DataFrame], tuple[str, str]]]] = [
    ("faster_than_honey_bee", "Stigmergy and Division of Labor converge faster than Honey Bee",
     "inference (1), Fig. 3", _faster_than_hb),
    ("honey_bee_dense_short_range",
     "Honey Bee fails to converge at high density and short range",
     "Fig. 3 caption: all runs failed at N=120, R=0.4 and N=150, R in {0.4, 0.8}",
     _hb_fails_dense_short),
    ("versioned_always_converge",
     "Every Stigmergy and Division of Labor run converges to the better zone",
     "Fig. 3 caption", _versioned_always_converge),
    ("dol_lowest_time_avoidance",
     "Division of Labor has the lowest convergence time and avoidance time",
     "inference (3)", _dol_lowest),
    ("dol_more_conflicts", "Division of Labor has more conflicts than Stigmergy",
     "inference (3)", _dol_more_conflicts),
    ("u_shaped_time", "Total time is U-shaped in N, with an optimum near 20-60 robots",
     "Fig. 3 caption", _u_shape),
    ("range_helps_honey_bee",
     "A longer radio range shortens Honey Bee's convergence time and its time avoiding collisions",
     "inference (4)", _range_helps_hb),
    ("range_raises_stigmergy_conflicts",
     "A longer radio range raises Stigmergy conflicts for N > 60",
     "inference (4)",
     lambda df: _range_trend(df, STIG, "conflicts_per_robot", 60, False, "")),
]


def check_all(df: pd.DataFrame) -> list[Verdict]:
    """Check every finding against the rows of finished episodes."""
    if df.empty:
        return [Verdict(k, t, s, NO_DATA, "no finished episodes") for k, t, s, _ in FINDINGS]
    data = prepare(df)
    out = []
    for key, title, source, fn in FINDINGS:
        verdict, evidence = fn(data)
        out.append(Verdict(key, title, source, verdict, evidence))
    return out
