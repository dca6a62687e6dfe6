"""Run a sweep: every pending episode on a process pool or a Ray cluster.

Workers run episodes and return rows (and maps); the driver writes each row
to the results folder as soon as it comes back, so results never depend on
the workers sharing a file system with the driver (true of Ray clusters).

A sweep dies cleanly: the local workers die with the driver (even a
``SIGKILL``ed one, see :mod:`swarm_decision_env.runners.workers`); on Ctrl-C or a dead
worker the rows already back are written, the episodes in flight are
abandoned at once and the exception goes on to the caller; a Ray address
that does not answer fails within
:data:`swarm_decision_env.runners.episode_runner.RAY_CONNECT_TIMEOUT_S` seconds. The
pool, Ray and the progress bar are :func:`swarm_decision_env.runners.episode_runner.run_jobs`,
shared with ``compare`` and ``train-compare``.
"""

from __future__ import annotations

import json
import os
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.runners.episode_runner import BACKENDS, run_jobs
from swarm_decision_env.study.results import ResultsDir, metric_columns
from swarm_decision_env.study.spec import MapSpec, SweepSpec, Task, import_modules
from swarm_decision_env.tasks.scenario_metrics import scenario_row


@dataclass
class SweepSummary:
    """What a sweep did.

    Attributes:
        total: Episodes in the spec.
        skipped: Episodes already in the results (not re-run).
        ran: Episodes run now.
        errors: Episodes run now that raised (recorded with their error).
        wall_time_s: Wall-clock seconds of the sweep.
        robot_ticks: Robot-ticks simulated by the episodes run now.
    """

    total: int
    skipped: int
    ran: int
    errors: int
    wall_time_s: float
    robot_ticks: int


def run_task(
    task: Task, maps: MapSpec | None = None, imports: Sequence[str] = ()
) -> tuple[dict[str, Any], dict[str, Any] | None]:
    """Run one episode; return its row and its maps (or None).

    An exception in the episode is caught and recorded in the row's
    ``error`` column, with the metrics left empty.

    Args:
        task: The episode.
        maps: Map settings, or None for no maps.
        imports: Modules to import first (they register policies).
    """
    import swarm_decision_env
    from swarm_decision_env.baselines import run_episode

    full = EnvConfig.from_kwargs(**dict(task.env)).as_kwargs()
    row: dict[str, Any] = {
        "config_hash": task.key,
        "policy": task.policy,
        "label": task.label,
        "policy_params": json.dumps(dict(task.params), sort_keys=True, default=repr),
        "seed": task.seed,
        **full,
        "version": swarm_decision_env.__version__,
        "error": None,
    }
    recorder = None
    start = time.perf_counter()
    try:
        import_modules(imports)
        if maps is not None and maps.enabled:
            from swarm_decision_env.study.maps import MapRecorder

            recorder = MapRecorder(
                full["arena_size"],
                maps.intervals,
                maps.subsets,
                maps.cell,
                round(maps.stagnation_s * EnvConfig().ticks_per_second),
            )
        result = run_episode(
            task.policy,
            seed=task.seed,
            policy_params=dict(task.params),
            on_step=recorder.on_step if recorder is not None else None,
            **dict(task.env),
        )
        res = result.as_dict()
        row.update({k: res[k] for k in metric_columns()})
        row.update(scenario_row(res["scenario"]))
    except Exception as exc:  # noqa: BLE001 - recorded in the row, the sweep goes on
        row["error"] = f"{type(exc).__name__}: {exc}\n{traceback.format_exc(limit=8)}"
        recorder = None
    row["wall_time_s"] = time.perf_counter() - start
    return row, recorder.result() if recorder is not None else None


def pending_tasks(spec: SweepSpec, results: ResultsDir, retry_errors: bool = False) -> list[Task]:
    """Return the tasks of ``spec`` that the results folder does not hold yet.

    With maps enabled, an episode whose maps are missing is pending too (it
    is re-run and its row rewritten with the same values), unless its row
    recorded an error: such a row has no maps and is re-run only with
    ``retry_errors``.
    """
    have = results.keys()
    errors = results.error_keys() if retry_errors or spec.maps.enabled else set()
    if retry_errors:
        have -= errors
    out: dict[str, Task] = {}
    for t in spec.tasks():
        no_maps = spec.maps.enabled and t.key not in errors and not results.has_maps(t.key)
        if t.key not in have or no_maps:
            out.setdefault(t.key, t)
    return list(out.values())


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    *,
    backend: str = "process",
    workers: int | None = None,
    address: str | None = None,
    retry_errors: bool = False,
    progress: bool = True,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> SweepSummary:
    """Validate ``spec``, then run its pending episodes into ``out``.

    Everything is checked before the first episode: the spec (policies,
    keywords, values) and the results folder.

    Args:
        spec: The sweep.
        out: Results folder (created if missing).
        backend: ``"process"`` (a local process pool; with one worker, the
            episodes run in this process) or ``"ray"``.
        workers: Parallel episodes (default: the number of cores).
        address: Ray cluster address (``ray`` backend); a local cluster with
            ``workers`` CPUs when None.
        retry_errors: Re-run episodes whose rows recorded an error.
        progress: Show a progress bar with ETA.
        on_row: Called with each row after it is written.

    Returns:
        A :class:`SweepSummary`.
    """
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; choose one of {list(BACKENDS)}")
    if backend == "ray":
        try:
            import ray  # noqa: F401 - checked before anything runs
        except ImportError as exc:
            raise ValueError(
                "the ray backend needs ray: pip install 'swarm-decision-env[distributed]'"
            ) from exc
    if workers is None:
        workers = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers={workers!r} is out of range: allowed an int >= 1")
    tasks = spec.validate()
    results = ResultsDir(out, create=True)
    todo = pending_tasks(spec, results, retry_errors)
    results.write_spec(spec.name, spec.to_dict())
    start = time.perf_counter()
    counts = {"ran": 0, "errors": 0, "robot_ticks": 0}
    if todo:

        def sink(row: dict[str, Any], maps: dict[str, Any] | None) -> None:
            if maps is not None:
                from swarm_decision_env.study.maps import save_maps

                save_maps(results.map_path(row["config_hash"]), maps)
            results.write_row(row)
            counts["ran"] += 1
            if row["error"] is not None:
                counts["errors"] += 1
            else:
                counts["robot_ticks"] += int(row["ticks"]) * int(row["n_robots"])
            if on_row is not None:
                on_row(row)

        run_jobs(
            partial(run_task, maps=spec.maps, imports=tuple(spec.imports)),
            todo,
            lambda _task, result: sink(*result),
            workers=workers,
            backend=backend,
            address=address,
            progress=progress,
            desc=f"sweep {spec.name}",
            mp_context=get_context("spawn"),
        )
    ran, errors, robot_ticks = counts["ran"], counts["errors"], counts["robot_ticks"]
    return SweepSummary(
        total=len(tasks),
        skipped=len(tasks) - len(todo),
        ran=ran,
        errors=errors,
        wall_time_s=time.perf_counter() - start,
        robot_ticks=robot_ticks,
    )
