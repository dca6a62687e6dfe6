"""The ``swarm-decision run`` and ``compare`` subcommands (issue 3)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from swarm_decision_env.baselines.commands import division_of_labor_size
from swarm_decision_env.cli.app import main


def test_run_prints_the_metrics(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--strategy", "honey_bee", "-n", "20", "-r", "0.8", "--seed", "0"]) == 0
    out = capsys.readouterr().out
    for key in (
        "converged",
        "consensus",
        "correct",
        "convergence_time_s",
        "collision_time_per_robot_s",
        "conflicts_per_robot",
        "ticks",
        "wall_time_s",
    ):
        assert key in out
    assert "True" in out and " A" in out


def test_run_json_honours_max_cycles(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["run", "-s", "stigmergy", "-n", "6", "--seed", "1", "--max-cycles", "40", "--json"]
    assert main(argv) == 0
    metrics = json.loads(capsys.readouterr().out)
    assert metrics["ticks"] == 40 and metrics["converged"] is False
    assert metrics["strategy"] == "stigmergy"


def test_run_records_a_gif(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import imageio.v3 as iio

    path = tmp_path / "episode.gif"
    argv = ["run", "-s", "division_of_labor", "-n", "6", "--max-cycles", "30", "--video", str(path)]
    assert main([*argv, "--frame-every", "5"]) == 0
    frames = iio.imread(path, index=None)
    assert frames.shape[0] == 7  # ticks 0, 5, ..., 25 and the last tick
    assert frames.shape[-1] == 3
    assert "7 frames" in capsys.readouterr().out


@pytest.mark.skipif(
    importlib.util.find_spec("imageio_ffmpeg") is not None, reason="imageio-ffmpeg is installed"
)
def test_run_mp4_without_ffmpeg_is_a_clear_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", "--max-cycles", "5", "--video", str(tmp_path / "x.mp4")]) == 2
    err = capsys.readouterr().err
    assert "imageio-ffmpeg" in err and ".gif" in err
    assert not (tmp_path / "x.mp4").exists()


def test_run_rejects_a_bad_video_suffix(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--max-cycles", "5", "--video", str(tmp_path / "x.avi")]) == 2
    assert ".gif" in capsys.readouterr().err


def test_run_bad_env_value_names_the_keyword(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--rho-a", "1.5"]) == 2
    assert "rho_a" in capsys.readouterr().err


def test_run_unknown_strategy_is_refused() -> None:
    with pytest.raises(SystemExit):
        main(["run", "--strategy", "ants"])


@pytest.mark.parametrize("workers", ["1", "2"])
def test_compare_prints_a_table_of_the_three_strategies(
    workers: str, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["compare", "--seeds", "2", "-n", "6", "--max-cycles", "200", "--workers", workers]
    assert main(argv) == 0
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    for name in ("honey_bee", "stigmergy", "division_of_labor"):
        row = next(line for line in lines if line.startswith(name))
        assert "/2" in row
    assert "median conv" in captured.out
    assert "episodes" in captured.err  # the progress bar


def test_division_of_labor_sizes_follow_the_study() -> None:
    assert division_of_labor_size(20) == 24
    assert division_of_labor_size(150) == 150
    assert division_of_labor_size(7) == 9


@pytest.mark.parametrize(
    "argv", [["run", "--strategy", "learned"], ["compare", "--strategies", "learned"]]
)
def test_policies_that_need_a_model_path_are_not_offered(argv: list[str]) -> None:
    # "learned" needs path=...; run and compare cannot pass it (train-compare does).
    with pytest.raises(SystemExit):
        main([*argv, "--max-cycles", "5"])


@pytest.mark.parametrize(
    ("extra", "field"),
    [(["--seed", "-1"], "--seed"), (["--video", "x.gif", "--fps", "0"], "--fps")],
    ids=["seed", "fps"],
)
def test_run_bad_option_is_refused_before_the_episode(
    extra: list[str], field: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    extra = [str(tmp_path / a) if a.endswith(".gif") else a for a in extra]
    assert main(["run", "--max-cycles", "5", *extra]) == 2
    assert field in capsys.readouterr().err
    assert not (tmp_path / "x.gif").exists()


def test_run_many_cancels_the_episodes_not_started_when_one_raises(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Threads stand in for processes so that the calls can be counted here.
    import threading
    import time
    from concurrent.futures import ThreadPoolExecutor

    from swarm_decision_env.baselines import parallel
    from swarm_decision_env.runners import episode_runner

    calls: list[int] = []
    lock = threading.Lock()

    def fake_run_spec(spec: parallel.EpisodeSpec) -> object:
        with lock:
            calls.append(spec.seed)
        if spec.seed == 0:
            raise RuntimeError("episode 0 failed")
        time.sleep(0.05)
        return object()

    def thread_pool(workers: int, mp_context=None, initializer=None, initargs=()) -> ThreadPoolExecutor:  # noqa: ANN001, E501
        return ThreadPoolExecutor(workers, initializer=initializer, initargs=initargs)

    monkeypatch.setattr(episode_runner, "process_pool", thread_pool)
    monkeypatch.setattr(parallel, "run_spec", fake_run_spec)
    specs = [parallel.EpisodeSpec("random", seed=s) for s in range(40)]
    with pytest.raises(RuntimeError, match="episode 0 failed"):
        list(parallel.run_many(specs, workers=2, progress=False))
    assert len(calls) < 10  # without cancelling, all 40 would run before the error surfaced
