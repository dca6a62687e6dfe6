"""One runner for many independent episodes: a local process pool or a Ray cluster.

``swarm-decision compare`` (:mod:`swarm_decision_env.baselines.parallel`),
``train-compare`` (:mod:`swarm_decision_env.training.compare`) and ``sweep``
(:mod:`swarm_decision_env.study.runner`) all run their episodes through
:func:`run_jobs`, so a fix to how jobs are farmed out, shown and stopped
lands once:

- ``fn(job)`` runs for every job, ``workers`` at a time, and
  ``sink(job, result)`` gets each result in the driver as soon as it is back
  (a sweep writes its row there); with ``workers=1`` the jobs run in this
  process (no start-up cost, debuggers work);
- at most ``2 * workers`` jobs are queued at once, so when one raises, or on
  Ctrl-C, or when ``sink`` raises, the jobs not started are cancelled,
  every result already back is still handed to ``sink``, the workers are
  killed (:func:`swarm_decision_env.runners.workers.kill_workers`) and the exception
  goes on to the caller: nothing waits for a job in flight, and nothing
  finished is lost;
- ``errors="record"`` turns a job's exception into a :class:`JobError`
  result (its type, message and a short traceback) instead: the error row
  of a table, the other jobs go on;
- a tqdm progress bar (``progress=True``) counts the results handed to
  ``sink``;
- ``backend="ray"`` runs the jobs as Ray tasks of one CPU each, on a local
  cluster of ``workers`` CPUs or the cluster at ``address``; an address that
  does not answer fails within :data:`RAY_CONNECT_TIMEOUT_S` seconds.
"""

from __future__ import annotations

import socket
import threading
import traceback
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from dataclasses import dataclass
from multiprocessing.context import BaseContext
from typing import Any

from tqdm import tqdm

from swarm_decision_env.runners.workers import kill_workers, process_pool

BACKENDS = ("process", "ray")
ERROR_MODES = ("raise", "record")
RAY_CONNECT_TIMEOUT_S = 30.0  # an address that does not answer fails within this


@dataclass(frozen=True)
class JobError:
    """The result of a job that raised, with ``errors="record"``.

    Attributes:
        error: ``"Type: message"``, then a short traceback.
    """

    error: str


class _Recording:
    """``fn`` that returns a :class:`JobError` instead of raising (picklable)."""

    def __init__(self, fn: Callable[[Any], Any]) -> None:
        self.fn = fn

    def __call__(self, job: Any) -> Any:
        try:
            return self.fn(job)
        except Exception as exc:  # noqa: BLE001 - recorded, the other jobs go on
            return JobError(f"{type(exc).__name__}: {exc}\n{traceback.format_exc(limit=8)}")


def run_jobs(
    fn: Callable[[Any], Any],
    jobs: Iterable[Any],
    sink: Callable[[Any, Any], None],
    *,
    workers: int = 1,
    backend: str = "process",
    address: str | None = None,
    errors: str = "raise",
    progress: bool = False,
    desc: str = "episodes",
    mp_context: BaseContext | None = None,
    initializer: Callable[..., Any] | None = None,
    initargs: tuple[Any, ...] = (),
) -> None:
    """Run ``fn`` on every job and hand each ``(job, result)`` to ``sink`` as it finishes.

    Args:
        fn: The job function, picklable (a module-level function or a
            ``functools.partial`` of one) unless ``workers=1``.
        jobs: The jobs (each picklable for a pool).
        sink: Called in this process with each job and its result.
        workers: Parallel jobs (1: in this process).
        backend: ``"process"`` (a local process pool) or ``"ray"``.
        address: The Ray cluster to join (``backend="ray"``); None starts a
            local one of ``workers`` CPUs.
        errors: ``"raise"`` (the first job that raises stops the run) or
            ``"record"`` (its result is a :class:`JobError`).
        progress: Show a progress bar on stderr.
        desc: The progress bar's label.
        mp_context: The pool's multiprocessing context (default: the platform's).
        initializer: Called once in each pool worker (e.g. kernel warm-up).
        initargs: Its arguments.

    Raises:
        ValueError: A bad ``workers``, ``backend`` or ``errors``, or a Ray
            address that does not answer.
        Exception: With ``errors="raise"``, the first error a job raised.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers={workers!r} is out of range: allowed an int >= 1")
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; choose one of {list(BACKENDS)}")
    if errors not in ERROR_MODES:
        raise ValueError(f"errors={errors!r} is not allowed: choose one of {list(ERROR_MODES)}")
    todo = list(jobs)
    if not todo:
        return
    run = _Recording(fn) if errors == "record" else fn
    bar = tqdm(total=len(todo), desc=desc, unit="ep", disable=not progress)

    def hand(job: Any, result: Any) -> None:
        sink(job, result)
        bar.update(1)

    try:
        if backend == "ray":
            _ray_jobs(run, todo, hand, workers, address)
        elif workers == 1:
            for job in todo:
                hand(job, run(job))
        else:
            pool = process_pool(
                min(workers, len(todo)), mp_context=mp_context, initializer=initializer,
                initargs=initargs,
            )  # fmt: skip
            _pool_jobs(pool, run, todo, hand, workers)
    finally:
        bar.close()


def _pool_jobs(
    pool: Any, fn: Callable[[Any], Any], jobs: Sequence[Any], hand: Callable[[Any, Any], None],
    workers: int,
) -> None:  # fmt: skip
    todo = iter(jobs)
    running: dict[Future[Any], Any] = {}  # submitted, not yet handed over
    finished: list[Future[Any]] = []  # back from a worker, not yet handed over
    try:
        for job in todo:
            running[pool.submit(fn, job)] = job
            if len(running) >= 2 * workers:
                break
        while running:
            if not finished:
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                finished.extend(done)
            fut = finished[0]
            hand(running[fut], fut.result())
            del running[fut]
            finished.pop(0)
            nxt = next(todo, None)
            if nxt is not None:
                running[pool.submit(fn, nxt)] = nxt
        pool.shutdown(wait=True)
    except BaseException:
        for fut in running:
            fut.cancel()
        try:
            for fut in list(running):  # every result already back is still handed over
                if fut.done() and not fut.cancelled() and fut.exception() is None:
                    hand(running.pop(fut), fut.result())
        finally:
            kill_workers(pool)
        raise


def check_address(address: str, timeout: float) -> None:
    """Fail fast, naming the reason, if nothing listens at a Ray ``host:port``.

    Raises:
        ValueError: An address that is not ``auto`` or host:port, or does not answer.
    """
    target = address.removeprefix("ray://")
    host, sep, port = target.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ValueError(
            f"Ray address {address!r} is not 'auto' or host:port (e.g. 10.0.0.5:6379, "
            "ray://10.0.0.5:10001)"
        )
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout):
            pass
    except OSError as exc:
        raise ValueError(
            f"Ray address {address!r} does not answer ({exc or type(exc).__name__}); "
            "start the cluster there or fix --address"
        ) from None


def connect_ray(address: str | None, workers: int) -> None:
    """Start a local Ray cluster of ``workers`` CPUs, or join the one at ``address``.

    Raises:
        ValueError: If the address does not answer as a Ray cluster in time.
    """
    import ray

    if not address:
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
        return
    if address != "auto":
        check_address(address, min(5.0, RAY_CONNECT_TIMEOUT_S))
    # Something listens but may not be Ray: ray.init would retry for ever, so it
    # runs in a daemon thread that this process does not wait for past the limit.
    failure: list[BaseException] = []

    def connect() -> None:
        try:
            ray.init(address=address, include_dashboard=False, log_to_driver=False)
        except BaseException as exc:  # noqa: BLE001 - handed to the caller
            failure.append(exc)

    thread = threading.Thread(target=connect, name="ray-connect", daemon=True)
    thread.start()
    thread.join(RAY_CONNECT_TIMEOUT_S)
    if thread.is_alive():
        raise ValueError(
            f"Ray address {address!r} did not answer as a Ray cluster within "
            f"{RAY_CONNECT_TIMEOUT_S:.0f} s; start the cluster there or fix --address"
        )
    if failure:
        raise ValueError(f"cannot connect to Ray at {address!r}: {failure[0]}") from failure[0]


def _ray_jobs(
    fn: Callable[[Any], Any], jobs: Sequence[Any], hand: Callable[[Any, Any], None],
    workers: int, address: str | None,
) -> None:  # fmt: skip
    try:
        import ray
    except ImportError as exc:
        raise ValueError(
            "the ray backend needs ray: pip install 'swarm-decision-env[distributed]'"
        ) from exc
    started = False
    if not ray.is_initialized():
        connect_ray(address, workers)
        started = True
    pending: dict[Any, Any] = {}
    try:
        remote = ray.remote(num_cpus=1)(_call)
        pending = {remote.remote(fn, job): job for job in jobs}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                hand(pending.pop(ref), ray.get(ref))
    except BaseException:
        for ref in pending:  # the jobs in flight are abandoned, not awaited
            ray.cancel(ref, force=True)
        raise
    finally:
        if started:
            ray.shutdown()


def _call(fn: Callable[[Any], Any], job: Any) -> Any:
    return fn(job)
