"""Compare policies on the same evaluation seeds: the table of docs/training.md.

``swarm-decision train-compare --model runs/ppo_n24/model.zip --seeds 10 --n-robots 24``
runs every policy (the scripted baselines, ``random`` and the learned model)
through :func:`~swarm_decision_env.baselines.run_episode` on seeds
0..S-1 of the raw env with its default limit (6 000 s unless ``--max-cycles``),
writes one JSON line per episode and prints a markdown table: correct
consensus within the limit, convergence time, collision-avoidance time per
robot, stigmergy conflicts per robot and radio bytes sent per robot.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from swarm_decision_env.baselines import run_episode
from swarm_decision_env.runners.episode_runner import run_jobs


def _episode(job: tuple[str, dict[str, Any], int, dict[str, Any]]) -> dict[str, Any]:
    label, params, seed, env_kwargs = job
    result = run_episode(
        params.get("name", label), seed=seed, policy_params=params.get("params"), **env_kwargs
    )
    row = result.as_dict()
    row["label"] = label
    return row


def evaluate(
    policies: Mapping[str, dict[str, Any]],
    seeds: Sequence[int],
    env_kwargs: Mapping[str, Any],
    workers: int = 1,
    log: str | Path | None = None,
) -> list[dict[str, Any]]:
    """Run every policy on every seed; return one row per episode.

    Args:
        policies: Label to ``{"name": registry name, "params": constructor keywords}``.
        seeds: Evaluation seeds (env and policy).
        env_kwargs: Env keywords shared by all episodes.
        workers: Processes (1: in this process).
        log: Append each row as a JSON line to this file as it finishes.
    """
    jobs = [(label, spec, s, dict(env_kwargs)) for label, spec in policies.items() for s in seeds]
    rows: dict[int, dict[str, Any]] = {}

    def keep(job: tuple[int, Any], row: dict[str, Any]) -> None:
        rows[job[0]] = row
        if log is not None:  # as each finishes, so a killed run keeps what it did
            with open(log, "a") as f:
                f.write(json.dumps(row, default=str) + "\n")

    run_jobs(_numbered, list(enumerate(jobs)), keep, workers=max(1, workers))
    return [rows[i] for i in sorted(rows)]  # in job order: policy by policy, seed by seed


def _numbered(job: tuple[int, tuple[str, dict[str, Any], int, dict[str, Any]]]) -> dict[str, Any]:
    return _episode(job[1])


def _mean_std(values: list[float]) -> str:
    if not values:
        return "n/a"
    return f"{np.mean(values):.1f} +- {np.std(values):.1f}"


def table(rows: Sequence[Mapping[str, Any]]) -> str:
    """Markdown table: one line per policy label, in first-seen order."""
    labels = list(dict.fromkeys(r["label"] for r in rows))
    lines = [
        "| policy | correct consensus | wrong consensus | convergence time (s), correct runs | "
        "avoidance time per robot (s) | conflicts per robot | radio bytes per robot | episodes |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for label in labels:
        rs = [r for r in rows if r["label"] == label]
        correct = [r for r in rs if r["converged"] and r["correct"]]
        wrong = sum(1 for r in rs if r["converged"] and r["correct"] is False)
        lines.append(
            f"| {label} | {len(correct)}/{len(rs)} | {wrong}/{len(rs)} | "
            f"{_mean_std([r['convergence_time_s'] for r in correct])} | "
            f"{_mean_std([r['collision_time_per_robot_s'] for r in rs])} | "
            f"{_mean_std([r['conflicts_per_robot'] for r in rs])} | "
            f"{_mean_std([r['bytes_per_robot'] for r in rs])} | {len(rs)} |"
        )
    return "\n".join(lines)
