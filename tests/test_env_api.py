"""PettingZoo's own API checks on swarm_decision_v0 (issue 2, "Done when").

Each check runs for N in {2, 20, 150} and R in {0.4, 1.2} where it takes env
keywords; ``max_cycles_test`` and ``render_test`` build their own envs and run
once. Cycle counts are kept modest: the checks sample a Dict action space per
robot per tick, which costs far more than the env step itself.
"""

from __future__ import annotations

import functools
import warnings

import pytest
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    render_test,
)

from swarm_decision_env import swarm_decision_v0

SIZES = [2, 20, 150]
RANGES = [0.4, 1.2]
GRID = [pytest.param(n, r, id=f"N{n}-R{r}") for n in SIZES for r in RANGES]


def _cycles(n: int) -> int:
    return 40 if n <= 20 else 15


@pytest.mark.parametrize(("n", "r"), GRID)
def test_parallel_api(n: int, r: float) -> None:
    env = swarm_decision_v0.parallel_env(n_robots=n, comm_range=r)
    parallel_api_test(env, num_cycles=_cycles(n))


@pytest.mark.parametrize(("n", "r"), GRID)
def test_parallel_seed(n: int, r: float) -> None:
    parallel_seed_test(
        functools.partial(swarm_decision_v0.parallel_env, n_robots=n, comm_range=r),
        num_cycles=_cycles(n),
    )


@pytest.mark.parametrize(("n", "r"), GRID)
def test_aec_api(n: int, r: float) -> None:
    env = swarm_decision_v0.env(n_robots=n, comm_range=r)
    with warnings.catch_warnings():
        # api_test suggests Box or Discrete action spaces; ours is a documented Dict.
        warnings.filterwarnings("ignore", message="Action space for each agent")
        api_test(env, num_cycles=_cycles(n))


def test_max_cycles() -> None:
    max_cycles_test(swarm_decision_v0)


@pytest.mark.parametrize(
    "env_kwargs",
    [
        pytest.param({}, id="default"),
        pytest.param(
            {"n_robots": 150, "comm_range": 1.2, "render_radio_links": True}, id="N150-links"
        ),
        pytest.param({"n_robots": 20, "floor": "tiles"}, id="N20-tiles"),
    ],
)
def test_render(env_kwargs: dict, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")  # "human" mode without a display
    render_test(functools.partial(swarm_decision_v0.env, **env_kwargs))


def test_rgb_array_frame_shape() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=20, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame is not None
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype.name == "uint8"
    assert frame.shape[0] > 100 and frame.shape[1] > 100
    assert frame.std() > 0  # not a blank canvas
