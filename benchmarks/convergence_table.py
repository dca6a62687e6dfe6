"""Median convergence time of the three strategies over N x R, as the paper's Fig. 3.

For N in {6, 60, 150} x R in {0.4, 1.2} x (Honey Bee, Stigmergy, Division of
Labor), runs 5 seeds each at the study's defaults (rho_A = 0.9, rho_B = 0.1,
6000 s limit) on a process pool and prints, per cell, the median convergence
time in seconds over the seeds and how many converged. A run that did not
converge counts as longer than the limit, so a median over a majority of
non-converged runs reads "no conv.". Also prints the median collision time
per robot and conflicts per robot, the paper's two other Fig. 3 metrics.

    nice -n 10 python benchmarks/convergence_table.py [--seeds 5] [--workers 2]
        [--n 6 60 150] [--r 0.4 1.2] [--max-cycles 60000] [--csv out.csv]
        [--from-csv out.csv]   # print the tables of finished rows, e.g. of an interrupted run
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from collections import defaultdict

import numpy as np

from swarm_decision_env.baselines import STRATEGIES
from swarm_decision_env.baselines.parallel import EpisodeSpec, run_many

SHORT = {"honey_bee": "HB", "stigmergy": "ST", "division_of_labor": "DoL"}


def median_time(times: list[float | None], limit_s: float) -> str:
    values = sorted(math.inf if t is None else t for t in times)
    converged = sum(t is not None for t in times)
    med = float(np.median(values)) if values else math.inf
    text = "no conv." if not math.isfinite(med) else f"{med:7.1f}"
    return f"{text} ({converged}/{len(times)})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--n", type=int, nargs="+", default=[6, 60, 150])
    parser.add_argument("--r", type=float, nargs="+", default=[0.4, 1.2])
    parser.add_argument(
        "--strategies", nargs="+", default=list(STRATEGIES), choices=[*STRATEGIES, "random"]
    )
    parser.add_argument("--max-cycles", type=int, default=60_000)
    parser.add_argument("--csv", default=None, help="also write one row per episode here")
    parser.add_argument(
        "--from-csv", default=None, help="print the tables of a (partial) --csv file, run nothing"
    )
    args = parser.parse_args()
    specs = [
        EpisodeSpec(s, seed, {"n_robots": n, "comm_range": r, "max_cycles": args.max_cycles})
        for n in sorted(args.n, reverse=True)  # the long episodes first: better packing
        for r in args.r
        for s in args.strategies
        for seed in range(args.seeds)
    ]
    start = time.perf_counter()
    rows = read_rows(args.from_csv) if args.from_csv else run_rows(specs, args)
    print_tables(rows, args, time.perf_counter() - start)


def run_rows(specs: list[EpisodeSpec], args: argparse.Namespace) -> list[dict]:
    rows: list[dict] = []
    writer = None
    fh = open(args.csv, "w", newline="") if args.csv else None  # noqa: SIM115 - closed below
    try:
        for spec, res in run_many(specs, workers=args.workers, desc="convergence table"):
            row = {k: v for k, v in res.as_dict().items() if k != "env_kwargs"}
            row.update(spec.env_kwargs)
            rows.append(row)
            if fh is not None:  # one row per finished episode: an interrupted run keeps them
                if writer is None:
                    writer = csv.DictWriter(fh, fieldnames=list(row))
                    writer.writeheader()
                writer.writerow(row)
                fh.flush()
    finally:
        if fh is not None:
            fh.close()
    return rows


def read_rows(path: str) -> list[dict]:
    def parse(key: str, text: str) -> object:
        if key in ("policy", "consensus"):
            return text or None
        if key in ("converged", "correct"):
            return text == "True"
        return float(text) if text != "" else None

    with open(path, newline="") as fh:
        return [{k: parse(k, v) for k, v in row.items()} for row in csv.DictReader(fh)]


def print_tables(rows: list[dict], args: argparse.Namespace, wall: float) -> None:
    cells: dict[tuple[str, int, float], list[dict]] = defaultdict(list)
    for row in rows:
        cells[(row["policy"], int(row["n_robots"]), float(row["comm_range"]))].append(row)
    limit_s = args.max_cycles / 10.0
    head = f"{'strategy':8s} {'N':>4s} " + " ".join(f"{'R=' + str(r) + ' m':>18s}" for r in args.r)
    for title, metric in (
        ("median convergence time, s (converged/seeds)", None),
        ("median collision-avoidance time per robot, s", "collision_time_per_robot_s"),
        ("median stigmergy conflicts per robot", "conflicts_per_robot"),
    ):
        print(f"\n{title}; limit {limit_s:.0f} s\n{head}")
        for s in args.strategies:
            for n in sorted(args.n):
                out = []
                for r in args.r:
                    res = cells[(s, n, r)]
                    if not res:
                        out.append("-")
                    elif metric is None:
                        out.append(median_time([x["convergence_time_s"] for x in res], limit_s))
                    else:
                        out.append(f"{float(np.median([x[metric] for x in res])):10.2f}")
                print(f"{SHORT.get(s, s):8s} {n:4d} " + " ".join(f"{c:>18s}" for c in out))
    wrong = [r for r in rows if r["converged"] and not r["correct"]]
    print(f"\n{len(rows)} episodes, {len(wrong)} converged to the worse zone, wall {wall:.0f} s")


if __name__ == "__main__":
    main()
