"""Our env against the study's own stack, cell by cell (``benchmarks/reference/``).

For each cell (strategy, N, R) of ``argos-dev-cells.tsv`` (the study's stack as
published) runs our env with ``profile="study"`` (every quirk on), and for each
cell of ``argos-dev-cells-light-fixed.tsv`` (the same stack with the light
index corrected) ``profile="study"`` minus the ``light_index`` quirk; prints
our median and quartiles of convergence time, avoidance time per robot and
conflicts per robot beside the reference's values, and marks each cell:

- time and avoidance are *in* when our median lies within the reference's
  min..max widened by 25 % of each end's value on each side;
- conflicts are *in* when our median is within a factor of 2 of the
  reference's median (a cell whose reference median is 0 is not judged);
  Honey Bee has no stigmergy.

    python benchmarks/reference_fidelity.py [--seeds 30] [--workers 2]
        [--table published|light-fixed|both] [--csv rows.csv] [--substeps 10]
    python benchmarks/reference_fidelity.py --ablate [--seeds 10]

30 seeds per cell by default (10 for ``--ablate``): with 10, the sampling
error of our median is about a tenth of the value on these cells, enough to
move a median near an end of a range in or out (the tables print their
counts on the first 10, 20, ... seeds beside the full ones).

``--substeps K`` runs our env with K physics substeps per tick (10, ARGoS's
count, by default): the substep choice measured against the reference.

``--ablate`` measures each quirk's effect instead: on the published cells it
runs ``profile="study"`` minus one quirk at a time and prints, per quirk and
strategy, the median over cells of (median metric without the quirk) /
(median metric with every quirk).
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import time
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from swarm_decision_env.baselines.parallel import EpisodeSpec, run_many
from swarm_decision_env.core.quirks import study_quirks

HERE = Path(__file__).resolve().parent / "reference"
TABLES = {
    "published": (HERE / "argos-dev-cells.tsv", study_quirks()),
    "light-fixed": (HERE / "argos-dev-cells-light-fixed.tsv", study_quirks(("light_index",))),
}
WIDEN = 0.25
CONFLICT_FACTOR = 2.0
METRICS = ("convergence_time_s", "avoidance_time_per_robot_s", "conflicts_per_robot")
SHORT = {"honey_bee": "HB", "stigmergy": "ST", "division_of_labor": "DoL"}


@dataclass(frozen=True)
class Cell:
    """One reference cell: its key and the reference's per-seed values."""

    strategy: str
    n_robots: int
    comm_range: float
    values: dict[str, list[float]]


def load_cells(path: Path) -> list[Cell]:
    """Read a reference TSV into cells, in file order of first appearance."""
    groups: dict[tuple[str, int, float], dict[str, list[float]]] = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f, delimiter="\t"):
            key = (row["strategy"], int(row["n_robots"]), float(row["comm_range_m"]))
            cell = groups.setdefault(key, {m: [] for m in METRICS})
            for m in METRICS:
                if row[m] not in ("-", ""):
                    cell[m].append(float(row[m]))
    return [Cell(s, n, r, v) for (s, n, r), v in groups.items()]


def time_in_range(ours: float, ref: list[float]) -> bool:
    """Our median within the reference's min..max widened by WIDEN of each end."""
    low, high = min(ref), max(ref)
    return low * (1 - WIDEN) <= ours <= high * (1 + WIDEN)


def conflicts_in_range(ours: float, ref: list[float]) -> bool | None:
    """Within a factor of 2 of the reference's median; None where it is 0."""
    med = float(np.median(ref))
    if med == 0.0:
        return None
    return med / CONFLICT_FACTOR <= ours <= med * CONFLICT_FACTOR


def quartiles(values: list[float]) -> tuple[float, float, float]:
    """25th, 50th and 75th percentiles (NaN for none)."""
    if not values:
        return math.nan, math.nan, math.nan
    q1, q2, q3 = np.percentile(values, [25, 50, 75])
    return float(q1), float(q2), float(q3)


def run_table(
    name: str, seeds: int, workers: int, rows: list[dict] | None = None, substeps: int = 10,
    beacon_relay: bool = True,
) -> list[dict]:
    """Run every cell of table ``name``; return one verdict dict per cell."""
    path, quirks = TABLES[name]
    cells = load_cells(path)
    specs = [
        EpisodeSpec(
            c.strategy, seed,
            {"n_robots": c.n_robots, "comm_range": c.comm_range, "quirks": quirks,
             "physics_substeps": substeps, "beacon_relay": beacon_relay},
        )  # fmt: skip
        for c in cells
        for seed in range(seeds)
    ]
    # Per cell and metric, (seed, value): sorted by seed below, so that a
    # verdict on the first k seeds means seeds 0 .. k - 1.
    ours: dict[tuple[str, int, float], dict[str, list[tuple[int, float]]]] = defaultdict(
        lambda: {m: [] for m in METRICS}
    )
    for spec, res in run_many(specs, workers=workers, desc=name):
        key = (spec.policy, spec.env_kwargs["n_robots"], spec.env_kwargs["comm_range"])
        time_s = res.convergence_time_s if res.converged else math.inf
        ours[key]["convergence_time_s"].append((spec.seed, time_s))
        ours[key]["avoidance_time_per_robot_s"].append((spec.seed, res.collision_time_per_robot_s))
        ours[key]["conflicts_per_robot"].append((spec.seed, res.conflicts_per_robot))
        if rows is not None:
            rows.append({"table": name, "policy": spec.policy, "seed": spec.seed,
                         **{k: v for k, v in spec.env_kwargs.items() if k != "quirks"},
                         "converged": res.converged, "time_s": res.convergence_time_s,
                         "avoid_s": res.collision_time_per_robot_s,
                         "conflicts": res.conflicts_per_robot})  # fmt: skip
    by_seed = {
        key: {m: [v for _, v in sorted(pairs)] for m, pairs in metrics.items()}
        for key, metrics in ours.items()
    }
    return judge(cells, by_seed)


def judge(
    cells: list[Cell], ours: dict[tuple[str, int, float], dict[str, list[float]]],
    first: int | None = None,
) -> list[dict]:  # fmt: skip
    """One verdict dict per cell, on our values by seed (only the ``first`` seeds if given)."""
    out = []
    for c in cells:
        mine = {m: v[:first] for m, v in ours[(c.strategy, c.n_robots, c.comm_range)].items()}
        verdict: dict[str, Any] = {
            "cell": c, "ours": {m: quartiles(mine[m]) for m in METRICS}, "values": mine,
        }  # fmt: skip
        verdict["time_in"] = time_in_range(verdict["ours"][METRICS[0]][1], c.values[METRICS[0]])
        verdict["avoid_in"] = time_in_range(verdict["ours"][METRICS[1]][1], c.values[METRICS[1]])
        verdict["conflicts_in"] = (
            conflicts_in_range(verdict["ours"][METRICS[2]][1], c.values[METRICS[2]])
            if c.values[METRICS[2]]
            else None
        )
        out.append(verdict)
    return out


def counts(verdicts: list[dict]) -> str:
    """``time in: a/n, avoidance in: b/n, conflicts in: c/m`` for a table's verdicts."""
    n = len(verdicts)
    times = sum(v["time_in"] for v in verdicts)
    avoid = sum(v["avoid_in"] for v in verdicts)
    conflicts = [v["conflicts_in"] for v in verdicts if v["conflicts_in"] is not None]
    return (f"time in: {times}/{n}, avoidance in: {avoid}/{n}, "
            f"conflicts in: {sum(conflicts)}/{len(conflicts)}")  # fmt: skip


def seed_stability(verdicts: list[dict]) -> list[str]:
    """The table's counts on the first 10, 20, ... seeds: how much our sampling moves them.

    A reference cell has 3-8 seeds and our median comes from ``--seeds``
    episodes; a median near an end of the widened range goes in and out with
    the seeds drawn, so the counts are printed for each multiple of 10 seeds.
    """
    seeds = len(verdicts[0]["values"][METRICS[0]])
    cells = [v["cell"] for v in verdicts]
    ours = {
        (c.strategy, c.n_robots, c.comm_range): v["values"]
        for c, v in zip(cells, verdicts, strict=True)
    }
    return [f"seeds 0-{k - 1}: {counts(judge(cells, ours, k))}" for k in range(10, seeds, 10)]


def _fmt_ours(q: tuple[float, float, float]) -> str:
    return f"{q[1]:.1f} [{q[0]:.1f}-{q[2]:.1f}]"


def _fmt_ref(v: list[float]) -> str:
    if not v:
        return "-"
    return f"{np.median(v):.1f} ({min(v):.1f}-{max(v):.1f})"


def _mark(flag: bool | None) -> str:
    return "-" if flag is None else ("in" if flag else "OUT")


def print_table(name: str, verdicts: list[dict]) -> None:
    """Print one table's cells as Markdown, then its counts (also on fewer seeds)."""
    print(f"\n### {name}: ours median [IQR] vs reference median (min-max)\n")
    print("| cell | time ours | time ref | | avoid ours | avoid ref | "
          "| conflicts ours | conflicts ref | |")  # fmt: skip
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for v in verdicts:
        c = v["cell"]
        o = v["ours"]
        label = f"{SHORT[c.strategy]} N={c.n_robots} R={c.comm_range}"
        conflicts = "-" if c.strategy == "honey_bee" else _fmt_ours(o[METRICS[2]])
        print(f"| {label} | {_fmt_ours(o[METRICS[0]])} | {_fmt_ref(c.values[METRICS[0]])} | "
              f"{_mark(v['time_in'])} | {_fmt_ours(o[METRICS[1]])} | "
              f"{_fmt_ref(c.values[METRICS[1]])} | {_mark(v['avoid_in'])} | {conflicts} | "
              f"{_fmt_ref(c.values[METRICS[2]])} | {_mark(v['conflicts_in'])} |")  # fmt: skip
    print(f"\n{counts(verdicts)}")
    stability = seed_stability(verdicts)
    if stability:
        print("\nthe same on fewer of our seeds (a median near a range's end moves in and out):")
        for line in stability:
            print(f"- {line}")


def _medians(cells: list[Cell], quirks: tuple[str, ...], seeds: int, workers: int,
             desc: str) -> dict[tuple[str, int, float], dict[str, float]]:  # fmt: skip
    specs = [
        EpisodeSpec(c.strategy, seed,
                    {"n_robots": c.n_robots, "comm_range": c.comm_range, "quirks": quirks})
        for c in cells
        for seed in range(seeds)
    ]  # fmt: skip
    values: dict[tuple[str, int, float], dict[str, list[float]]] = defaultdict(
        lambda: {m: [] for m in METRICS}
    )
    for spec, res in run_many(specs, workers=workers, desc=desc):
        key = (spec.policy, spec.env_kwargs["n_robots"], spec.env_kwargs["comm_range"])
        values[key]["convergence_time_s"].append(
            res.convergence_time_s if res.converged else math.inf
        )
        values[key]["avoidance_time_per_robot_s"].append(res.collision_time_per_robot_s)
        values[key]["conflicts_per_robot"].append(res.conflicts_per_robot)
    return {k: {m: float(np.median(v[m])) for m in METRICS} for k, v in values.items()}


def ablate(seeds: int, workers: int) -> None:
    """Print each quirk's effect on the published cells (see the module docstring)."""
    cells = load_cells(TABLES["published"][0])
    base = _medians(cells, study_quirks(), seeds, workers, "study")
    print("\n| quirk removed | strategy | time ratio | avoidance ratio | conflicts ratio |")
    print("| --- | --- | --- | --- | --- |")
    for quirk in study_quirks():
        other = _medians(cells, study_quirks((quirk,)), seeds, workers, f"-{quirk}")
        for strategy in SHORT:
            ratios = []
            for m in METRICS:
                r = [other[k][m] / base[k][m] for k in base
                     if k[0] == strategy and base[k][m] > 0 and math.isfinite(base[k][m])]
                ratios.append(f"{np.median(r):.2f}" if r else "-")  # fmt: skip
            print(f"| {quirk} | {SHORT[strategy]} | {' | '.join(ratios)} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--seeds", type=int, default=None, help="episodes per cell (default 30; 10 with --ablate)"
    )
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--table", choices=[*TABLES, "both"], default="both")
    parser.add_argument("--csv", default=None, help="also write one row per episode here")
    parser.add_argument("--ablate", action="store_true", help="measure each quirk's effect")
    parser.add_argument("--substeps", type=int, default=10, help="physics substeps per tick")
    parser.add_argument(
        "--beacon-relay", action=argparse.BooleanOptionalAction, default=True,
        help="the beacons relay the stigmergy (beacon_relay, the default; --no-beacon-relay: off)",
    )
    args = parser.parse_args()
    start = time.perf_counter()
    if args.ablate:
        ablate(args.seeds or 10, args.workers)
        print(f"\n{time.perf_counter() - start:.0f} s, load average {os.getloadavg()[0]:.2f}")
        return
    rows: list[dict] = []
    for name in TABLES if args.table == "both" else [args.table]:
        verdicts = run_table(
            name, args.seeds or 30, args.workers, rows, args.substeps, args.beacon_relay
        )
        print_table(name, verdicts)
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    elapsed = time.perf_counter() - start
    print(f"\n{args.substeps} substeps, {elapsed:.0f} s, {args.workers} workers, "
          f"load average {os.getloadavg()[0]:.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
