"""The documented observation, action, info and argument tables match the code.

CartPole's docstring drifted from its code; these tests parse the markdown
tables in the env's class docstring, in ``observation.py`` and
``actions.py``, and in ``docs/environment.md``, and compare every field name,
index range, size and bound with the real spaces, infos and config.
"""

from __future__ import annotations

import ast
import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest
from gymnasium import spaces

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.env.parallel_env import SwarmDecisionEnv
from swarm_decision_env.spaces import actions, observation
from swarm_decision_env.tasks.metrics import EpisodeMetrics

DOCS = Path(__file__).resolve().parent.parent / "docs" / "environment.md"


def table(text: str, *header: str) -> list[list[str]]:
    """Rows (cells, backticks stripped) of the markdown table with this exact header."""
    lines = [line.strip() for line in text.splitlines()]
    for i, line in enumerate(lines):
        cells = tuple(c.strip() for c in line.strip("|").split("|"))
        if line.startswith("|") and cells == header:
            rows = []
            for row in lines[i + 2 :]:
                if not row.startswith("|"):
                    break
                rows.append([c.strip().strip("`") for c in row.strip("|").split("|")])
            return rows
    raise AssertionError(f"no table with header {header!r}")


def _index_range(cell: str) -> slice:
    lo, _, hi = cell.partition("-")
    return slice(int(lo), int(hi or lo) + 1)


def _bound(cell: str, n: int, half: float) -> float:
    values = {"N - 1": n - 1, "2^31": 2.0**31, "half": half, "-half": -half}
    return float(values.get(cell, cell))


def _check_indexed_table(rows: list[list[str]], layout) -> None:
    low, high = layout.bounds()
    names = [r[1] for r in rows]
    assert names == list(layout.slices), "documented fields differ from the layout"
    for index, name, _meaning, lo, hi in rows:
        s = layout.slices[name]
        assert _index_range(index) == s, f"{name}: documented {index}, really {s}"
        if name == "privileged":  # x, y bounded by the arena; cos, sin by 1
            assert low[s][:2].tolist() == [_bound(lo, layout.n_robots, layout.arena_half)] * 2
            assert high[s][:2].tolist() == [_bound(hi, layout.n_robots, layout.arena_half)] * 2
            continue
        assert np.all(low[s] == _bound(lo, layout.n_robots, 2.0)), name
        assert np.all(high[s] == _bound(hi, layout.n_robots, 2.0)), name


@pytest.mark.parametrize("n", [pytest.param(n, id=f"N{n}") for n in (2, 20, 150)])
def test_env_docstring_table_matches_the_observation_space(n: int) -> None:
    env = swarm_decision_v0.parallel_env(n_robots=n)
    rows = table(SwarmDecisionEnv.__doc__ or "", "index", "field", "meaning", "min", "max")
    _check_indexed_table(rows, env.layout)
    space = env.observation_space("robot_0")
    assert space.shape == (env.layout.size,) and space.dtype == np.float32
    assert int(rows[-1][0].split("-")[-1]) + 1 == space.shape[0]


def test_env_docstring_size_formula() -> None:
    doc = SwarmDecisionEnv.__doc__ or ""
    m = re.search(r"size (\d+) \+ (\d+) K \((\d+) with the default K = (\d+)\)", doc)
    assert m, "the docstring states the observation size as 'size A + B K (C with ... K = D)'"
    base, per_key, default_size, default_k = map(int, m.groups())
    assert EnvConfig().stigmergy_keys == default_k
    for k in (1, 2, 3, 16):
        env = swarm_decision_v0.parallel_env(n_robots=2, stigmergy_keys=k)
        assert env.observation_space("robot_0").shape == (base + per_key * k,)
    env = swarm_decision_v0.parallel_env()
    assert env.observation_space("robot_0").shape == (default_size,)


@pytest.mark.parametrize("keys", [pytest.param(k, id=f"K{k}") for k in (1, 2, 5)])
@pytest.mark.parametrize("privileged", [False, True], ids=["plain", "privileged"])
def test_observation_module_table_matches_the_layout(keys: int, privileged: bool) -> None:
    env = swarm_decision_v0.parallel_env(
        n_robots=7, stigmergy_keys=keys, privileged_observations=privileged
    )
    layout = env.layout
    rows = table(observation.__doc__ or "", "field", "size", "meaning", "low", "high")
    if not privileged:
        rows = [r for r in rows if r[0] != "privileged"]
    assert [r[0] for r in rows] == list(layout.sizes)
    low, high = layout.bounds()
    for name, size, _meaning, lo, hi in rows:
        assert (keys if size == "K" else int(size)) == layout.sizes[name], name
        s = layout.slices[name]
        assert low[s][0] == _bound(lo, 7, layout.arena_half), name
        assert high[s][0] == _bound(hi, 7, layout.arena_half), name
    assert env.observation_space("robot_3").shape == (layout.size,)


def _space_matches(doc: str, space: spaces.Space, keys: int) -> bool:
    doc = doc.replace("K", str(keys))
    if isinstance(space, spaces.Box):
        m = re.fullmatch(r"Box\((-?[\d.]+), (-?[\d.]+), \((\d+),\)\)", doc)
        return bool(m) and (
            np.all(space.low == float(m[1]))
            and np.all(space.high == float(m[2]))
            and space.shape == (int(m[3]),)
        )
    if isinstance(space, spaces.Discrete):
        return doc == f"Discrete({space.n})"
    if isinstance(space, spaces.MultiBinary):
        return doc == f"MultiBinary({space.n})"
    return False


@pytest.mark.parametrize("keys", [pytest.param(k, id=f"K{k}") for k in (1, 2, 4)])
@pytest.mark.parametrize("source", ["actions.py", "docs/environment.md"])
def test_action_tables_match_the_action_space(keys: int, source: str) -> None:
    text = actions.__doc__ if source == "actions.py" else DOCS.read_text()
    rows = table(text or "", "key", "space", "meaning")
    space = swarm_decision_v0.parallel_env(n_robots=2, stigmergy_keys=keys).action_space("robot_0")
    assert [r[0] for r in rows] == list(actions.ACTION_KEYS)
    assert set(space.spaces) == set(actions.ACTION_KEYS)
    for key, documented, _meaning in rows:
        assert _space_matches(documented, space[key], keys), f"{key}: {documented} vs {space[key]}"


def test_environment_md_observation_table_matches() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=20, privileged_observations=True)
    rows = table(DOCS.read_text(), "index (K = 2)", "field", "meaning", "min", "max")
    _check_indexed_table(rows, env.layout)


def test_environment_md_info_table_matches_the_infos() -> None:
    info_rows = table(DOCS.read_text(), "key", "meaning")
    env = swarm_decision_v0.parallel_env(n_robots=3, max_cycles=1)
    _, infos = env.reset(seed=0)
    step_keys = set(infos["robot_0"])
    documented = [r[0] for r in info_rows]
    scenario = swarm_decision_v0.parallel_env(n_robots=3, stubborn_share=0.3)
    scenario_keys = set(scenario.reset(seed=0)[1]["robot_0"]) - step_keys
    assert scenario_keys == {"role", "fill_ratios", "voters"}
    assert set(documented) == step_keys | scenario_keys | {"episode"}
    idle = {
        a: {
            "move": np.zeros(2, np.float32),
            "broadcast": 0,
            "belief": np.zeros(1, np.float32),
            "put": np.zeros(2, np.int8),
            "put_value": np.zeros(2, np.float32),
            "get": np.zeros(2, np.int8),
            "opinion": 0,
        }
        for a in env.agents
    }
    *_, infos = env.step(idle)
    episode = infos["robot_0"]["episode"]
    episode_doc = dict(info_rows)["episode"]
    for name in episode:
        assert f"`{name}`" in episode_doc or name in episode_doc, f"episode[{name!r}] undocumented"
    assert set(episode) == {f.name for f in dataclasses.fields(EpisodeMetrics)}


def test_environment_md_argument_table_matches_the_config() -> None:
    rows = table(DOCS.read_text(), "name", "type", "default", "meaning (and source)")
    fields = {f.name: f for f in dataclasses.fields(EnvConfig)}
    assert [r[0] for r in rows] == list(fields), "documented arguments differ from EnvConfig"
    for name, _type, default, _meaning in rows:
        assert ast.literal_eval(default) == fields[name].default, name


def tables(text: str, *header: str) -> list[list[list[str]]]:
    """Every markdown table with this exact header, in order."""
    found, rest = [], text
    while True:
        try:
            rows = table(rest, *header)
        except AssertionError:
            return found
        found.append(rows)
        head = "| " + " | ".join(header) + " |"
        rest = rest[rest.index(head) + len(head) :]


@pytest.mark.parametrize("source", ["state.py", "docs/environment.md"])
@pytest.mark.parametrize("keys", [pytest.param(k, id=f"K{k}") for k in (1, 2, 3)])
def test_state_tables_match_the_state_layout(source: str, keys: int) -> None:
    from swarm_decision_env.spaces import state

    if source == "state.py":
        found = tables(state.__doc__ or "", "field", "size", "meaning", "low", "high")
    else:
        found = tables(DOCS.read_text(), "state field", "size", "meaning", "bounds")
    assert len(found) == 2, "a per-robot table and a shared one"
    env = swarm_decision_v0.parallel_env(n_robots=3, stigmergy_keys=keys)
    layout = env.state_layout
    for rows, part in zip(found, (layout.robot, layout.shared), strict=True):
        assert [r[0] for r in rows] == list(part.sizes)
        for row in rows:
            assert (keys if row[1] == "K" else int(row[1])) == part.sizes[row[0]], row[0]
    assert env.state_space.shape == (3 * layout.robot.size + layout.shared.size,)
    f = re.search(r"F = (\d+) \+ (\d+) K", DOCS.read_text() if source != "state.py" else
                  state.__doc__ or "")  # fmt: skip
    assert f and int(f[1]) + int(f[2]) * keys == layout.robot.size
