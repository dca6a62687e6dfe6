"""The one episode runner behind compare, train-compare and sweep."""

from __future__ import annotations

import pytest

from swarm_decision_env.runners.episode_runner import JobError, run_jobs


def square_or_fail(x: int) -> int:
    if x == 3:
        raise RuntimeError("job 3 failed")
    return x * x


@pytest.mark.parametrize("workers", [1, 2])
def test_every_result_reaches_the_sink(workers: int) -> None:
    got: dict[int, int] = {}
    run_jobs(square_or_fail, [0, 1, 2, 4, 5], got.__setitem__, workers=workers)
    assert got == {0: 0, 1: 1, 2: 4, 4: 16, 5: 25}


@pytest.mark.parametrize("workers", [1, 2])
def test_an_error_is_raised_or_recorded(workers: int) -> None:
    with pytest.raises(RuntimeError, match="job 3 failed"):
        run_jobs(square_or_fail, range(6), lambda job, result: None, workers=workers)
    got: dict[int, object] = {}
    run_jobs(square_or_fail, range(6), got.__setitem__, workers=workers, errors="record")
    assert isinstance(got[3], JobError) and got[3].error.startswith("RuntimeError: job 3 failed")
    assert got[5] == 25 and len(got) == 6


def test_bad_settings_name_the_field() -> None:
    with pytest.raises(ValueError, match="workers=0"):
        run_jobs(square_or_fail, [1], print, workers=0)
    with pytest.raises(ValueError, match="backend"):
        run_jobs(square_or_fail, [1], print, backend="mpi")
    with pytest.raises(ValueError, match="errors='skip'"):
        run_jobs(square_or_fail, [1], print, errors="skip")
