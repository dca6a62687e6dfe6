"""Sweeps that die cleanly: no orphan after SIGKILL, a prompt Ctrl-C that keeps rows, Ray time-outs.

The sweeps here run ``idle``, a policy that never declares an opinion, so an
episode lasts exactly ``max_cycles`` ticks: short ones finish at once, long
ones are still in flight when the driver is killed or interrupted.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from swarm_decision_env.study import ResultsDir, run_sweep
from swarm_decision_env.study.spec import PolicyEntry, SweepSpec

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")

IDLE_MODULE = '''
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.baselines import register
from swarm_decision_env.baselines.policy import SwarmPolicy


class Idle(SwarmPolicy):
    name = "idle"

    def act(self, observations):
        return SwarmAction.idle(self.n, self.layout.keys)


register("idle", Idle)
'''
LONG = 5_000_000  # ticks: minutes of wall time, so these are in flight when the driver goes
START_S = 240  # a ceiling, not the usual time: a cold numba cache compiles the kernels first


def _spec_file(tmp_path: Path, short: int, long: int) -> Path:
    (tmp_path / "idle_policy.py").write_text(IDLE_MODULE)
    spec = tmp_path / "faults.toml"
    spec.write_text(
        'name = "faults"\nseeds = 1\nimports = ["idle_policy"]\n'
        '[[policies]]\nname = "idle"\nlabel = "short"\n'
        f"env = {{ n_robots = 2, max_cycles = {[20 + i for i in range(short)]} }}\n"
        '[[policies]]\nname = "idle"\nlabel = "long"\n'
        f"env = {{ n_robots = 2, max_cycles = {[LONG + i for i in range(long)]} }}\n"
    )
    return spec


def _start(tmp_path: Path, spec: Path, out: Path) -> subprocess.Popen[bytes]:
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    cmd = [sys.executable, "-m", "swarm_decision_env.study", "sweep", "--spec", str(spec),
           "--out", str(out), "--workers", "2", "--no-progress"]  # fmt: skip
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _children(pid: int) -> set[int]:
    """Every live descendant of ``pid`` (read from /proc)."""
    parents: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if fields[0] != "Z":
                parents[int(entry)] = int(fields[1])
    out: set[int] = set()
    frontier = {pid}
    while frontier:
        frontier = {p for p, parent in parents.items() if parent in frontier} - out
        out |= frontier
    return out


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _wait_for(predicate, timeout: float, what: str) -> None:  # noqa: ANN001
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)


def _rows(out: Path) -> list[Path]:
    rows = out / "rows"
    return sorted(rows.glob("*.parquet")) if rows.is_dir() else []


def test_sigkill_of_the_driver_leaves_no_process_behind(tmp_path: Path) -> None:
    out = tmp_path / "results"
    proc = _start(tmp_path, _spec_file(tmp_path, short=2, long=2), out)
    try:
        # Two workers and the resource tracker, the short rows back: the long ones run.
        running = lambda: len(_rows(out)) >= 2 and len(_children(proc.pid)) >= 3  # noqa: E731
        _wait_for(running, START_S, "workers")
        children = _children(proc.pid)
        proc.kill()
        proc.wait()
        start = time.monotonic()
        _wait_for(lambda: not any(_alive(p) for p in children), 5.0, "the workers to die")
        gone_after = time.monotonic() - start
    finally:
        proc.kill()
        for p in _children(proc.pid):
            os.kill(p, signal.SIGKILL)
    assert gone_after < 5.0
    assert len(ResultsDir(out).read()) == 2  # the finished rows are whole and readable


def test_ctrl_c_exits_within_2_s_and_keeps_every_finished_row(tmp_path: Path) -> None:
    out = tmp_path / "results"
    proc = _start(tmp_path, _spec_file(tmp_path, short=3, long=2), out)
    try:
        _wait_for(lambda: len(_rows(out)) >= 3 and len(_children(proc.pid)) >= 3, START_S, "rows")
        children = _children(proc.pid)
        start = time.monotonic()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=10)
        took = time.monotonic() - start
        _wait_for(lambda: not any(_alive(p) for p in children), 5.0, "the workers to die")
    finally:
        proc.kill()
    stderr = proc.stderr.read().decode() if proc.stderr else ""
    assert proc.returncode == 130, stderr
    assert took < 2.0, f"Ctrl-C took {took:.2f} s"
    assert "interrupted" in stderr and "Traceback" not in stderr
    df = ResultsDir(out).read()
    assert sorted(df["label"]) == ["short"] * 3  # every finished row, no half-written one


@pytest.mark.parametrize("address", ["bogus:1", "127.0.0.1:1", "ray://bogus:10001", "nonsense"])
def test_a_ray_address_that_does_not_answer_fails_fast(tmp_path: Path, address: str) -> None:
    pytest.importorskip("ray")
    spec = SweepSpec("s", (PolicyEntry("random", env={"n_robots": 2}),), {"max_cycles": 5}, (0,))
    start = time.monotonic()
    with pytest.raises(ValueError, match="Ray address"):
        run_sweep(spec, tmp_path / "results", backend="ray", address=address, progress=False)
    assert time.monotonic() - start < 15.0
