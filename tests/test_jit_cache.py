"""The numba kernel cache (issue 11): one folder per source digest, a first-run notice."""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import pytest

from swarm_decision_env.core import jit_cache


def test_the_package_points_numba_at_its_digest_folder() -> None:
    folder = jit_cache.configure()
    assert folder is not None
    assert os.environ[jit_cache.ENV_VAR] == str(folder)
    if folder.parent == jit_cache.cache_root():  # not a folder the user chose
        assert folder.name == jit_cache.source_digest()


def test_the_digest_follows_the_sources(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "a.py").write_text("X = 1\n")
    monkeypatch.setattr(jit_cache, "_source_dirs", lambda: [tmp_path])
    first = jit_cache.source_digest()
    assert jit_cache.source_digest() == first
    (tmp_path / "a.py").write_text("X = 2\n")
    second = jit_cache.source_digest()
    assert second != first
    (tmp_path / "cli").mkdir()
    (tmp_path / "cli" / "main.py").write_text("# the command line: no kernel reads it\n")
    (tmp_path / "env").mkdir()
    (tmp_path / "env" / "video.py").write_text("# presentation\n")
    assert jit_cache.source_digest() == second
    (tmp_path / "env" / "parallel_env.py").write_text("Y = 1\n")
    assert jit_cache.source_digest() != second


def test_notice_only_when_nothing_is_cached(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(jit_cache, "_configured", tmp_path)
    out = io.StringIO()
    assert jit_cache.compile_notice(out) is True
    assert "first run only" in out.getvalue()
    (tmp_path / "kernel-1.py311.nbi").write_bytes(b"")
    out = io.StringIO()
    assert jit_cache.compile_notice(out) is False and out.getvalue() == ""


@pytest.mark.slow  # compiles every kernel of a fresh cache: about 40 s of CPU
def test_a_fresh_cache_compiles_once_then_loads(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k != jit_cache.ENV_VAR}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    code = (
        "from swarm_decision_env.baselines.warmup import warm_up;"
        "print(warm_up([('random', {}, {'n_robots': 3})]))"
    )
    runs = [
        subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       timeout=600)  # fmt: skip
        for _ in range(2)
    ]
    assert [r.returncode for r in runs] == [0, 0], runs[0].stderr
    assert runs[0].stdout.strip() == "True" and "first run only" in runs[0].stderr
    assert runs[1].stdout.strip() == "False" and "first run only" not in runs[1].stderr
    assert list((tmp_path / "swarm_decision_env" / "numba").glob("*/**/*.nbi"))
