"""Shared arrays: what the driver writes a worker reads, and no file outlives the pool."""

from __future__ import annotations

import multiprocessing as mp
import os

import numpy as np
import pytest

from swarm_decision_env.runners.shared_arrays import ArraySpec, SharedArrays, SharedHandle

SPECS = (ArraySpec("obs", (3, 5), "float32"), ArraySpec("flag", (4,), "bool"),
         ArraySpec("count", (3,), "int64"))  # fmt: skip


def _double_in_a_worker(handle: SharedHandle) -> None:
    shared = SharedArrays.attach(handle)
    obs = shared["obs"]
    obs *= 2.0
    shared["flag"][1] = True
    shared["count"][:] = os.getpid()


def test_a_worker_sees_and_writes_the_drivers_arrays() -> None:
    shared = SharedArrays.create(SPECS)
    try:
        assert set(shared) == {"obs", "flag", "count"} and len(shared) == 3
        assert shared["obs"].shape == (3, 5) and shared["obs"].dtype == np.float32
        assert not shared["flag"].any()  # zero-filled
        shared["obs"][:] = np.arange(15, dtype=np.float32).reshape(3, 5)
        proc = mp.get_context("spawn").Process(target=_double_in_a_worker, args=(shared.handle,))
        proc.start()
        proc.join(timeout=60)
        assert proc.exitcode == 0
        np.testing.assert_array_equal(shared["obs"], 2.0 * np.arange(15).reshape(3, 5))
        assert shared["flag"].tolist() == [False, True, False, False]
        assert (shared["count"] == proc.pid).all()
    finally:
        shared.unlink()


def test_unlink_removes_the_file_and_keeps_the_map() -> None:
    shared = SharedArrays.create(SPECS)
    shared["count"][:] = 7
    assert os.path.exists(shared.handle.path)
    shared.unlink()
    shared.unlink()  # idempotent
    assert not os.path.exists(shared.handle.path)
    assert shared["count"].tolist() == [7, 7, 7]
    with pytest.raises(FileNotFoundError):
        SharedArrays.attach(shared.handle)


def test_names_must_be_unique() -> None:
    with pytest.raises(ValueError, match="unique"):
        SharedArrays.create([ArraySpec("a", (1,), "float64"), ArraySpec("a", (2,), "int8")])
