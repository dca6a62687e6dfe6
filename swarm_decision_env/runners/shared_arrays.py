"""Named NumPy arrays in one memory map that worker processes map too.

The vector env's driver and its worker processes exchange each step's
actions and results through these arrays instead of pickling them through a
pipe: the driver writes the actions, each worker reads its copies' rows and
writes their observations and infos in place, and only a short message (and
the rare ended episode's metrics) goes through the pipe.

The map is a file in the system's shared-memory folder (``/dev/shm`` on
Linux, else the temporary folder). The driver unlinks it once every worker has
mapped it (:meth:`SharedArrays.unlink`), so it cannot outlive the processes
even if they are killed. Python's ``multiprocessing.shared_memory`` is not used
because on Python < 3.13 every process that attaches a segment registers it
with the resource tracker, which then unlinks it or warns about a leak when
that process exits; a plain mapped file has no such bookkeeping.
"""

from __future__ import annotations

import mmap
import os
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ALIGN = 64  # bytes: each array starts on a cache line


@dataclass(frozen=True)
class ArraySpec:
    """Name, shape and dtype of one shared array."""

    name: str
    shape: tuple[int, ...]
    dtype: str


@dataclass(frozen=True)
class SharedHandle:
    """What a worker needs to map the arrays (picklable): the file and the specs."""

    path: str
    specs: tuple[ArraySpec, ...]


def _layout(specs: Sequence[ArraySpec]) -> tuple[list[int], int]:
    offsets, end = [], 0
    for spec in specs:
        offsets.append(end)
        nbytes = int(np.prod(spec.shape, dtype=np.int64)) * np.dtype(spec.dtype).itemsize
        end += -(-nbytes // ALIGN) * ALIGN
    return offsets, max(end, ALIGN)


def _shm_folder() -> str:
    return "/dev/shm" if os.path.isdir("/dev/shm") else tempfile.gettempdir()


class SharedArrays(Mapping[str, np.ndarray]):
    """A set of named arrays backed by one shared file map (a read-only mapping of name to array).

    Build with :meth:`create` in the driver and :meth:`attach` in a worker.
    The arrays are zero-filled on creation.

    Args:
        handle: The file and the array specs.
        buffer: The mapped file.
    """

    def __init__(self, handle: SharedHandle, buffer: mmap.mmap) -> None:
        self.handle = handle
        offsets, _ = _layout(handle.specs)
        self._arrays = {
            spec.name: np.ndarray(spec.shape, np.dtype(spec.dtype), buffer, offset)
            for spec, offset in zip(handle.specs, offsets, strict=True)
        }

    @classmethod
    def create(cls, specs: Sequence[ArraySpec]) -> SharedArrays:
        """Create the file, size it and map it."""
        names = [s.name for s in specs]
        if len(set(names)) != len(names):
            raise ValueError(f"shared array names must be unique, got {names}")
        _, size = _layout(specs)
        fd, path = tempfile.mkstemp(prefix="swarm-vector-", dir=_shm_folder())
        try:
            os.ftruncate(fd, size)
            buffer = mmap.mmap(fd, size)
        except BaseException:
            os.close(fd)
            os.unlink(path)
            raise
        os.close(fd)  # the map keeps the file open
        return cls(SharedHandle(path, tuple(specs)), buffer)

    @classmethod
    def attach(cls, handle: SharedHandle) -> SharedArrays:
        """Map the file of ``handle`` (a worker, before the driver unlinks it)."""
        _, size = _layout(handle.specs)
        with open(handle.path, "r+b") as f:
            buffer = mmap.mmap(f.fileno(), size)
        return cls(handle, buffer)

    def unlink(self) -> None:
        """Remove the file's name (the maps stay valid); idempotent."""
        Path(self.handle.path).unlink(missing_ok=True)

    def __getitem__(self, name: str) -> np.ndarray:
        return self._arrays[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._arrays)

    def __len__(self) -> int:
        return len(self._arrays)
