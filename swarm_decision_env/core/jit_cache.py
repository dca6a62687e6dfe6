"""Where numba keeps the compiled kernels, and whether they are there yet.

Every kernel of the package is compiled with ``cache=True``: the first run
compiles them (about 30 s on a 2-core machine) and later runs load the
machine code from disk (about a second). numba decides whether a cached
kernel is stale from the timestamp of the file that defines it only, so a
kernel that inlines a function from another module would load old machine
code after that module changed. :func:`configure` therefore points numba's
cache at a folder named after a digest of the modules kernels can depend on
(the package's modules, its subpackages', and ``baselines``): an edit of one of them
starts a fresh folder, an unchanged install reuses its folder.

The folder is ``$XDG_CACHE_HOME/swarm_decision_env/numba/<digest>`` (by
default ``~/.cache/...``). A ``NUMBA_CACHE_DIR`` set by the user wins; an
unwritable cache root falls back to numba's own default (``__pycache__``
beside the sources). Folders not touched for :data:`KEEP_DAYS` days are
removed when a new one is made. numba keeps one cache folder per process, so
other numba code in a process that imports this package caches there too.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import shutil
import sys
import time
from pathlib import Path
from typing import TextIO

ENV_VAR = "NUMBA_CACHE_DIR"
KEEP_DAYS = 30
# Modules no kernel reads (command line, presentation), as paths under a source
# folder: editing them recompiles nothing. So do the folders in NO_KERNEL_FOLDERS.
NO_KERNEL_INPUTS = frozenset({
    "commands.py", "core/jit_cache.py", "core/names.py", "parallel.py", "env/rendering.py",
    "swarm_decision_v0.py", "env/video.py", "warmup.py",
})  # fmt: skip
NO_KERNEL_FOLDERS = frozenset({"cli", "study", "training"})  # training: a wheel install
# The subpackages that live outside the package folder in an editable install.
_EXTERNAL_SUBPACKAGES = ("swarm_decision_env.baselines",)

_configured: Path | None = None


def _source_dirs() -> list[Path]:
    dirs = [Path(__file__).resolve().parent.parent]  # the package folder, above core/
    for name in _EXTERNAL_SUBPACKAGES:
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError):
            spec = None
        for location in (spec.submodule_search_locations or []) if spec else []:
            dirs.append(Path(location).resolve())
    return list(dict.fromkeys(dirs))


def source_digest() -> str:
    """Return a SHA-256 digest (16 hex digits) of the sources kernels can depend on.

    The modules of the package folder, its subpackages and ``baselines`` (not
    ``study``, ``cli`` or ``training``, which define no kernel, nor
    :data:`NO_KERNEL_INPUTS`), the Python and numba versions.
    """
    h = hashlib.sha256()
    for root in _source_dirs():
        for path in sorted(root.rglob("*.py")):
            rel = path.relative_to(root)
            if rel.as_posix() in NO_KERNEL_INPUTS or NO_KERNEL_FOLDERS & set(rel.parts[:-1]):
                continue
            h.update(rel.as_posix().encode())
            h.update(path.read_bytes())
    import numba

    h.update(f"{sys.version_info[:2]} numba {numba.__version__}".encode())
    return h.hexdigest()[:16]


def cache_root() -> Path:
    """Return the folder that holds one cache folder per source digest."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "swarm_decision_env" / "numba"


def _prune(root: Path, keep: Path) -> None:
    cutoff = time.time() - KEEP_DAYS * 86400
    for old in root.iterdir():
        try:
            if old != keep and old.is_dir() and old.stat().st_mtime < cutoff:
                shutil.rmtree(old, ignore_errors=True)
        except OSError:
            continue


def configure() -> Path | None:
    """Point numba's cache at this source digest's folder; return the folder.

    Called once when the package is imported, before any kernel is defined.
    Returns the user's ``NUMBA_CACHE_DIR`` if one is set, or None when the
    cache root cannot be written (numba then caches beside the sources).
    """
    global _configured
    if _configured is not None:
        return _configured
    user = os.environ.get(ENV_VAR)
    if user:
        _configured = Path(user)
        return _configured
    folder = cache_root() / source_digest()
    try:
        new = not folder.exists()
        # Only the user may write there: numba unpickles what it finds (its design).
        folder.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
        folder.mkdir(mode=0o700, exist_ok=True)
        if not os.access(folder, os.W_OK):
            return None
        if new:
            _prune(folder.parent, folder)
    except OSError:
        return None
    os.environ[ENV_VAR] = str(folder)  # worker processes inherit it
    numba_config = sys.modules.get("numba.core.config")
    if numba_config is not None:  # numba imported before us: set its live value too
        numba_config.CACHE_DIR = str(folder)  # type: ignore[attr-defined]
    _configured = folder
    return folder


def is_warm() -> bool:
    """Return whether compiled kernels are already cached for these sources."""
    folders = [_configured] if _configured is not None else _source_dirs()
    return any(next(f.rglob("*.nbi"), None) is not None for f in folders if f.exists())


def compile_notice(stream: TextIO | None = None) -> bool:
    """Say on ``stream`` (stderr) that kernels compile now, if they are not cached.

    Returns:
        True if the notice was printed (a first run), else False.
    """
    if is_warm():
        return False
    where = f" into {_configured}" if _configured is not None else ""
    print(
        f"compiling the numba kernels{where}: first run only, about 30 s; "
        "later runs load them in about a second",
        file=stream or sys.stderr,
        flush=True,
    )
    return True
