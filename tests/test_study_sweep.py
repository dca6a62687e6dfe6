"""Sweeps end to end: smoke preset -> plot -> report, resume after a kill, Ray = process pool."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import matplotlib.image as mpimg
import pandas as pd
import pytest

from swarm_decision_env.baselines import names, register
from swarm_decision_env.baselines.policy import RandomPolicy
from swarm_decision_env.study import ResultsDir, commands, preset, run_sweep
from swarm_decision_env.study.findings import FINDINGS
from swarm_decision_env.study.report import write_report
from swarm_decision_env.study.runner import pending_tasks, run_task
from swarm_decision_env.study.spec import PolicyEntry, SweepSpec

CLI = [sys.executable, "-m", "swarm_decision_env.study"]


def small_spec(seeds: int = 6) -> SweepSpec:
    """Random policy, 2 sizes x 2 ranges x seeds; episodes of 150 ticks (N=6 rarely agrees)."""
    return SweepSpec(
        "small",
        (PolicyEntry("random", env={"n_robots": [6, 8]}),),
        {"comm_range": [0.4, 1.2], "max_cycles": 150},
        tuple(range(seeds)),
    )


def comparable(root: Path) -> pd.DataFrame:
    df = ResultsDir(root).read().drop(columns=["wall_time_s"])
    return df.sort_values("config_hash").reset_index(drop=True)


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("reference")
    summary = run_sweep(small_spec(), root, workers=2, progress=False)
    assert summary.ran == summary.total == 24 and summary.errors == 0
    return root


def smoke_toml(tmp_path: Path) -> list[str]:
    """The smoke preset, or the same grid on `random` while the strategies are missing."""
    spec = preset("smoke")
    if all(p.name in names() for p in spec.policies):
        return ["--preset", "smoke"]
    path = tmp_path / "smoke.toml"
    path.write_text(
        'name = "smoke"\nseeds = 1\n[env]\nmax_cycles = 200\ncomm_range = 0.8\n'
        '[[policies]]\nname = "random"\nenv = { n_robots = [2, 4] }\n'
    )
    return ["--spec", str(path)]


def test_smoke_sweep_then_plot_and_report(tmp_path: Path) -> None:
    out = tmp_path / "results"
    src = smoke_toml(tmp_path)
    run = subprocess.run(
        [*CLI, "sweep", *src, "--out", str(out), "--workers", "2", "--maps", "--no-progress"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    rows = ResultsDir(out).read()
    assert len(rows) >= 2 and rows["error"].isna().all()
    assert set(rows["config_hash"]) == {p.stem for p in (out / "maps").glob("*.npz")}

    assert commands.main(["plot", str(out)]) == 0
    pngs = sorted((out / "figures").glob("*.png"))
    names_ = {p.stem for p in pngs}
    assert "fig3_metrics" in names_
    assert any(n.startswith("stagnation_") for n in names_)
    assert any(n.startswith("movement_") for n in names_)
    for p in pngs:
        img = mpimg.imread(p)
        assert img.ndim == 3 and img.shape[0] > 50 and img.shape[1] > 50
        assert (p.with_suffix(".pdf")).read_bytes()[:5] == b"%PDF-"

    assert commands.main(["report", str(out)]) == 0
    text = (out / "report.md").read_text()
    for _, title, _, _ in FINDINGS:
        assert title in text
    assert "fig3_metrics.png" in text
    for verdict_line in [ln for ln in text.splitlines() if ln.startswith("### ")]:
        assert verdict_line.endswith(("holds", "does not hold", "not enough data"))


def test_killed_sweep_resumes_without_loss_or_duplicates(tmp_path: Path, reference: Path) -> None:
    spec = small_spec()
    spec_file = tmp_path / "small.toml"
    spec_file.write_text(
        'name = "small"\nseeds = 6\n[env]\ncomm_range = [0.4, 1.2]\nmax_cycles = 150\n'
        '[[policies]]\nname = "random"\nenv = { n_robots = [6, 8] }\n'
    )
    out = tmp_path / "results"
    cmd = [*CLI, "sweep", "--spec", str(spec_file), "--out", str(out), "--workers", "2"]
    proc = subprocess.Popen(
        [*cmd, "--no-progress"],
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    rows = out / "rows"
    deadline = time.monotonic() + 240
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if rows.is_dir() and len(list(rows.glob("*.parquet"))) >= 2:
                break
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the driver and its workers, at once
        proc.wait()
    partial = len(list(rows.glob("*.parquet")))
    assert 2 <= partial < len(spec.tasks()), "the kill must land part-way"
    assert len(pending_tasks(spec, ResultsDir(out))) == len(spec.tasks()) - partial

    again = subprocess.run([*cmd, "--no-progress"], capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert f"{partial} already done" in again.stdout
    got = comparable(out)
    assert got["config_hash"].is_unique and len(got) == len(spec.tasks())
    pd.testing.assert_frame_equal(got, comparable(reference))
    # a third run does nothing and changes nothing
    before = {p: p.read_bytes() for p in rows.iterdir()}
    third = subprocess.run([*cmd, "--no-progress"], capture_output=True, text=True, timeout=300)
    assert f"{len(spec.tasks())} already done, 0 run" in third.stdout
    assert {p: p.read_bytes() for p in rows.iterdir()} == before


def test_ray_local_cluster_gives_the_same_rows(tmp_path: Path, reference: Path) -> None:
    pytest.importorskip("ray")
    out = tmp_path / "ray"
    summary = run_sweep(small_spec(), out, backend="ray", workers=2, progress=False)
    assert summary.ran == 24
    import ray

    assert not ray.is_initialized()  # the local cluster was shut down
    pd.testing.assert_frame_equal(comparable(out), comparable(reference))


class _Exploding(RandomPolicy):
    name = "exploding"

    def act(self, observations):  # type: ignore[no-untyped-def]
        raise RuntimeError("boom at tick 1")


def test_an_episode_that_raises_is_recorded_and_the_sweep_goes_on(tmp_path: Path) -> None:
    register("exploding", _Exploding)
    spec = SweepSpec(
        "errs",
        (PolicyEntry("exploding", env={"n_robots": 3}), PolicyEntry("random", env={"n_robots": 3})),
        {"max_cycles": 20},
        (0,),
    )
    root = ResultsDir(tmp_path, create=True)
    for task in spec.validate():
        row, maps = run_task(task)
        root.write_row(row)
    df = root.read().set_index("label")
    assert "RuntimeError: boom at tick 1" in df.loc["exploding", "error"]
    assert pd.isna(df.loc["exploding", "converged"])
    assert pd.isna(df.loc["random", "error"]) and df.loc["random", "ticks"] > 0
    assert pending_tasks(spec, root) == []
    assert [t.label for t in pending_tasks(spec, root, retry_errors=True)] == ["exploding"]
    # with maps on, a row without maps is pending, but an error row only with retry_errors
    mapped = spec.with_maps(True)
    assert [t.label for t in pending_tasks(mapped, root)] == ["random"]
    assert [t.label for t in pending_tasks(mapped, root, retry_errors=True)] == [
        "exploding",
        "random",
    ]
    text = write_report(tmp_path).read_text()
    assert "## Episodes that raised" in text and "boom at tick 1" in text


def test_report_warns_when_other_env_keywords_are_pooled(tmp_path: Path) -> None:
    one = SweepSpec("one", (PolicyEntry("random", env={"n_robots": 2}),), {"max_cycles": 5}, (0,))
    run_sweep(one, tmp_path, workers=1, progress=False)
    assert "**Warning:**" not in write_report(tmp_path).read_text()
    two = SweepSpec(
        "two", (PolicyEntry("random", env={"n_robots": 2}),), {"max_cycles": [5, 6]}, (0,)
    )
    run_sweep(two, tmp_path, workers=1, progress=False)
    warning = [ln for ln in write_report(tmp_path).read_text().splitlines() if "Warning" in ln]
    assert len(warning) == 1 and "`max_cycles`" in warning[0] and "`n_robots`" not in warning[0]


def test_sweep_set_applies_an_env_keyword_to_every_row(tmp_path: Path) -> None:
    out = tmp_path / "results"
    sets = ["--set", "physics=fast", "--set", "max_cycles=20"]
    code = commands.main(["sweep", "--preset", "smoke", "--out", str(out), "--workers", "1",
                          "--no-progress", *sets])  # fmt: skip
    assert code == 0
    rows = ResultsDir(out).read()
    assert len(rows) == 6 and set(rows["physics"]) == {"fast"}  # 3 strategies x 2 sizes
    assert set(rows["max_cycles"]) == {20}
    bad = commands.main(["sweep", "--preset", "smoke", "--out", str(out), "--set", "physics=ode"])
    assert bad == 2  # refused before any episode, naming the keyword
