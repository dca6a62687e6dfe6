"""Annotated videos (issue 11): a header with title, clock and counts, a legend, a size."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pygame")
pytest.importorskip("imageio")

from swarm_decision_env import swarm_decision_v0  # noqa: E402
from swarm_decision_env.baselines import run_episode  # noqa: E402
from swarm_decision_env.cli.app import main  # noqa: E402
from swarm_decision_env.env.video import VideoRecorder  # noqa: E402


def _recorded(width: int, ticks: int = 12, every: int = 5) -> VideoRecorder:
    env = swarm_decision_v0.parallel_env(n_robots=6, max_cycles=ticks, render_mode="rgb_array")
    recorder = VideoRecorder(env, frame_every=every, width=width, title="Stigmergy, N = 6")
    run_episode("stigmergy", seed=0, env=env, on_step=recorder.on_step)
    return recorder


@pytest.mark.parametrize("width", [320, 600, 1000])
def test_frames_have_the_asked_width_and_codec_friendly_sides(width: int) -> None:
    recorder = _recorded(width)
    assert len(recorder.frames) == 4  # ticks 0, 5, 10 and the last one (12)
    shapes = {f.shape for f in recorder.frames}
    assert len(shapes) == 1
    h, w, c = shapes.pop()
    assert c == 3 and w == -(-width // 16) * 16 and h % 16 == 0  # rounded up to 16 pixels
    assert h > w  # the header and the legend add rows to the square arena


def test_header_shows_the_clock_moving_and_the_legend_stays() -> None:
    recorder = _recorded(480)
    first, last = recorder.frames[0], recorder.frames[-1]
    header = slice(0, 60)
    assert first.dtype == np.uint8
    assert (first[header] < 128).any()  # dark text on the white header
    assert not np.array_equal(first[header], last[header])  # the clock and counts changed
    np.testing.assert_array_equal(first[-40:], last[-40:])  # the legend did not


def test_run_video_size_flag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import imageio.v3 as iio

    path = tmp_path / "small.gif"
    argv = ["run", "-s", "honey_bee", "-n", "4", "--max-cycles", "20", "--video", str(path),
            "--video-size", "320"]  # fmt: skip
    assert main(argv) == 0
    frames = iio.imread(path, index=None)
    assert frames.shape[2] == 320
    assert main([*argv[:-1], "50"]) == 2
    assert "--video-size" in capsys.readouterr().err
