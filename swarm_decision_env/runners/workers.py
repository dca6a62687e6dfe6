"""Process pools whose workers die with their driver, and stop at once when told.

:func:`process_pool` builds a ``concurrent.futures.ProcessPoolExecutor`` whose
workers

- die when the driver dies, however it dies (``SIGKILL`` included): on Linux
  the kernel sends them ``SIGKILL`` when their parent exits
  (``prctl(PR_SET_PDEATHSIG)``); elsewhere, and as a second guard, a daemon
  thread in each worker exits it within :data:`WATCH_INTERVAL_S` of seeing its
  parent gone. With the workers gone, the pool's resource tracker sees its
  pipe close and exits too;
- ignore ``SIGINT``: Ctrl-C in a terminal reaches the whole process group, and
  it is the driver that decides what happens to the work in flight.

:func:`kill_workers` ends every worker of a pool at once (the episodes in
flight are abandoned), so that an interrupted driver exits in well under a
second instead of waiting for them.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from multiprocessing.context import BaseContext
from typing import Any

WATCH_INTERVAL_S = 0.5
_PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>


def _die_with_parent(parent: int) -> None:
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # no libc symbol: the watch thread still runs
            pass

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(WATCH_INTERVAL_S)
        os._exit(1)

    if os.getppid() != parent:  # the driver died before the signal was armed
        os._exit(1)
    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def _init_worker(
    parent: int, initializer: Callable[..., Any] | None, initargs: tuple[Any, ...]
) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent)
    if initializer is not None:
        initializer(*initargs)


def process_pool(
    workers: int,
    *,
    mp_context: BaseContext | None = None,
    initializer: Callable[..., Any] | None = None,
    initargs: tuple[Any, ...] = (),
) -> ProcessPoolExecutor:
    """Return a process pool whose workers die with this process and ignore Ctrl-C.

    Args:
        workers: Worker processes.
        mp_context: The multiprocessing context (default: the platform's).
        initializer: Called in each worker after the guards are set up.
        initargs: Its arguments.
    """
    return ProcessPoolExecutor(
        max_workers=workers,
        mp_context=mp_context,
        initializer=_init_worker,
        initargs=(os.getpid(), initializer, tuple(initargs)),
    )


def kill_workers(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and end every worker of ``pool`` now.

    The episodes in flight are lost (their results never come back); the
    pool is shut down without waiting.
    """
    kill = getattr(pool, "kill_workers", None)  # Python 3.14+
    if kill is not None:
        kill()
    else:
        processes = dict(getattr(pool, "_processes", None) or {})
        for process in processes.values():
            if process.is_alive():
                process.kill()
        for process in processes.values():
            process.join(timeout=1.0)
    pool.shutdown(wait=False, cancel_futures=True)
