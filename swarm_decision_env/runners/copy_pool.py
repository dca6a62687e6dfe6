"""Env copies stepped in groups, in this process or in worker processes.

The vector envs (:class:`swarm_decision_env.vector.vector_env.SwarmVectorEnv` and the
training package's ``SwarmVecEnv``) hold many copies of the swarm env. A
:class:`CopyPool` splits them into groups, one per worker, and forwards each
command (``reset``, ``step``) with one item per copy, so a step costs one
message per worker process, not one per copy or per robot. The first group
runs in this process (the driver steps it while the worker processes step
theirs), so ``workers`` = W keeps W processes busy, not W + 1 of which one
waits. What a group is (its ``reset`` and ``step``) is up to the
caller: any picklable factory ``factory(*args, sizes)`` that returns an
object with ``reset(items)``, ``step(items)`` and ``close()``, each taking
and returning one item per copy of the group, in order.
"""

from __future__ import annotations

import multiprocessing as mp
import traceback
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection
from typing import Any, Protocol

import numpy as np

from swarm_decision_env.core.validation import check_int

COMMANDS = ("reset", "step")


class CopyGroup(Protocol):
    """What a pool's factory builds: some copies, stepped one after the other."""

    def reset(self, items: Sequence[Any]) -> list[Any]:
        """Reset every copy, one item per copy in and out."""

    def step(self, items: Sequence[Any]) -> list[Any]:
        """Step every copy, one item per copy in and out."""

    def close(self) -> None:
        """Release the copies."""


def split_copies(sizes: Sequence[int], workers: int) -> list[list[int]]:
    """Assign copies to workers so the robots per worker are as even as possible.

    Largest copy first, each to the worker with the fewest robots so far (a
    copy's tick costs about in proportion to its N at these sizes).

    Returns:
        One list of copy indices per worker (none empty), each in copy order.
    """
    load = [0] * min(workers, len(sizes))
    groups: list[list[int]] = [[] for _ in load]
    for i in sorted(range(len(sizes)), key=lambda i: -sizes[i]):
        w = int(np.argmin(load))
        groups[w].append(i)
        load[w] += sizes[i]
    return [sorted(g) for g in groups]


def _serve(
    conn: Connection, factory: Callable[..., CopyGroup], args: tuple[Any, ...], sizes: list[int]
) -> None:
    """Serve ``(command, items)`` on ``conn`` until ``close``; errors go back as text."""
    group: CopyGroup | None = None
    try:
        group = factory(*args, sizes)
        conn.send(("ok", None))
        while True:
            command, items = conn.recv()
            if command == "close":
                break
            method = group.step if command == "step" else group.reset
            conn.send(("ok", method(items)))
    except (EOFError, KeyboardInterrupt):
        pass
    except Exception:  # noqa: BLE001 - the driver re-raises it with the traceback
        conn.send(("error", traceback.format_exc()))
    finally:
        if group is not None:
            group.close()
        conn.close()


class CopyPool:
    """Copies of an env split into groups, each stepped in its own process.

    Args:
        factory: Builds one group: ``factory(*args, sizes)`` with the swarm
            size of each of its copies (picklable, as are ``args``).
        args: The factory's leading arguments.
        sizes: Swarm size of every copy, in copy order.
        workers: Groups, each stepped by its own process: the first by this
            one, the others by ``workers - 1`` worker processes (1: every copy
            in this process). Copies are split between them by
            :func:`split_copies`.
        start_method: ``multiprocessing`` start method (default
            ``"forkserver"`` where available, else ``"spawn"``).
        name: The owner's name, for error messages.

    Raises:
        TypeError, ValueError: For a size or ``workers`` that is not an int >= 1.
        RuntimeError: With ``workers`` > 1, if a group fails (in this process
            or in a worker: its traceback in the message) or a worker dies;
            the pool is then closed and every later call raises. With one
            group (``workers`` = 1) a group's error propagates as it is and
            the pool stays open.
    """

    def __init__(
        self, factory: Callable[..., CopyGroup], args: tuple[Any, ...], sizes: Sequence[int],
        workers: int = 1, start_method: str | None = None, name: str = "CopyPool",
    ) -> None:  # fmt: skip
        if not sizes:
            raise ValueError("sizes must list at least one swarm size")
        for n in sizes:
            check_int("sizes[]", n, 1)
        check_int("workers", workers, 1)
        self.name = name
        self.sizes = [int(n) for n in sizes]
        self.closed = False
        self._local: CopyGroup | None = None
        self._conns: list[Connection] = []
        self._procs: list[Any] = []
        if workers == 1 or len(self.sizes) == 1:
            self.groups = [list(range(len(self.sizes)))]
            self._local = factory(*args, self.sizes)
            return
        self.groups = split_copies(self.sizes, workers)
        method = start_method or (
            "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        )
        ctx: Any = mp.get_context(method)
        try:
            for group in self.groups[1:]:
                parent, child = ctx.Pipe()
                self._conns.append(parent)
                proc = ctx.Process(
                    target=_serve, args=(child, factory, args, [self.sizes[i] for i in group]),
                    daemon=True,
                )  # fmt: skip
                proc.start()
                self._procs.append(proc)
                child.close()
            # The first group is built here while the workers build theirs.
            self._local = self._run_local(factory, *args, [self.sizes[i] for i in self.groups[0]])
            for conn in self._conns:
                self._receive(conn)  # the copies are built
        except BaseException:  # a worker failed, or start() could not pickle, or Ctrl-C
            self.close()
            raise

    def _run_local(self, function: Callable[..., Any], *args: Any) -> Any:
        """Call ``function`` for the first group; with workers, a failure reads as a worker's."""
        if not self._conns:
            return function(*args)
        try:
            return function(*args)
        except Exception as exc:
            raise RuntimeError(f"a {self.name} worker failed:\n{traceback.format_exc()}") from exc

    def _receive(self, conn: Connection) -> Any:
        try:
            status, data = conn.recv()
        except EOFError:
            raise RuntimeError(f"a {self.name} worker died without a reply") from None
        if status == "error":
            raise RuntimeError(f"a {self.name} worker failed:\n{data}")
        return data

    def call(self, command: str, items: Sequence[Any]) -> list[Any]:
        """Send each group its copies' items for ``command``; return results in copy order.

        Args:
            command: ``"reset"`` or ``"step"``.
            items: One item per copy.
        """
        if command not in COMMANDS:
            raise ValueError(f"command must be one of {COMMANDS}, got {command!r}")
        if self.closed:
            raise RuntimeError(f"the {self.name} is closed")
        if len(items) != len(self.sizes):
            raise ValueError(
                f"{command} takes one item per copy: {len(items)} for {len(self.sizes)} copies"
            )
        assert self._local is not None
        method = self._local.step if command == "step" else self._local.reset
        if not self._conns:
            return list(method(items))
        local, *remote = self.groups
        try:
            for conn, group in zip(self._conns, remote, strict=True):
                conn.send((command, [items[i] for i in group]))
            results: list[Any] = [None] * len(self.sizes)
            mine = self._run_local(method, [items[i] for i in local])
            for i, result in zip(local, mine, strict=True):
                results[i] = result
            for conn, group in zip(self._conns, remote, strict=True):
                for i, result in zip(group, self._receive(conn), strict=True):
                    results[i] = result
        except OSError as exc:  # a worker died: stop them all
            self.close()
            raise RuntimeError(f"a {self.name} worker is gone ({exc!r})") from exc
        except BaseException:  # a worker failed, or Ctrl-C mid-call: replies would go stale
            self.close()
            raise
        return results

    def close(self) -> None:
        """Close every group and stop the workers (idempotent)."""
        if self.closed:
            return
        self.closed = True
        if self._local is not None:
            self._local.close()
        for conn in self._conns:
            try:
                conn.send(("close", None))
            except (BrokenPipeError, EOFError, OSError):
                pass
            # Closing our end now lets a worker blocked on sending a reply that
            # nobody will read fail at once instead of at the join's timeout;
            # the close message stays readable.
            conn.close()
        for proc in self._procs:
            proc.join(timeout=10)
            if proc.is_alive():
                proc.terminate()
                proc.join(timeout=5)
