"""The one-call ticks (a group of copies, or one env) are the tick made of many calls.

``SwarmVectorEnv`` steps a group's copies through
:class:`swarm_decision_env.batched.group_tick.GroupTick` when every copy allows it,
and through each env's ``step_validated`` otherwise; a single env's
``step_validated`` runs its tick through
:class:`swarm_decision_env.batched.group_tick.EnvTick` where it can. Each must give
the same observations, rewards, flags, per-robot infos and episode ends as
the tick of separate calls (``World.step`` and ``DecisionTask.end_tick``),
bit for bit, across resets, in both auto-reset modes and for every world the
one-call tick takes.
"""

from __future__ import annotations

from typing import Any
from unittest import mock

import numpy as np
import pytest

import swarm_decision_env.env.parallel_env as env_module
import swarm_decision_env.vector.vector_env as vector
from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.batched.group_tick import supports, supports_world
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.tasks.decision import DecisionTask
from swarm_decision_env.vector.vector_env import SwarmVectorEnv
from swarm_decision_env.world.comms.stigmergy import keep_larger_value


def _local_group(venv: SwarmVectorEnv) -> Any:
    """The copies this process steps (all of them with ``workers=1``)."""
    return venv._pool._local


def _run(sizes: list[int], steps: int, kwargs: dict[str, Any], batched: bool,
         monkeypatch: pytest.MonkeyPatch) -> tuple[list[Any], bool]:  # fmt: skip
    with monkeypatch.context() as m:
        if not batched:  # every copy through World.step and DecisionTask.end_tick
            m.setattr(vector, "supports", lambda env: False)
            m.setattr(env_module, "supports_world", lambda env: False)
        venv = SwarmVectorEnv(sizes, **kwargs)
        try:
            out: list[Any] = [venv.reset(seed=5)[0]]
            used = _local_group(venv).group is not None
            venv.action_space.seed(7)
            for _ in range(steps):
                action = venv.action_space.sample()
                action["opinion"] = np.where(action["opinion"] == 2, 1, action["opinion"])
                out.append(venv.step(action))
        finally:
            venv.close()
    return out, used


def _assert_same(a: Any, b: Any) -> None:
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for key in a:
            _assert_same(a[key], b[key])
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            _assert_same(x, y)
    elif isinstance(a, np.ndarray) and a.dtype == object:
        assert a.shape == b.shape
        for x, y in zip(a, b, strict=True):
            _assert_same(x, y)
    elif isinstance(a, np.ndarray):
        np.testing.assert_array_equal(a, b)
    else:
        assert a == b


CASES: dict[str, dict[str, Any]] = {
    "default": {},
    "no-relay": {"beacon_relay": False},
    "tiles": {"floor": "tiles", "comm_range": 1.2},
    "study-profile": {"profile": "study"},
    "min-handler": {"conflict_handler": "min_value", "stigmergy_keys": 3},
    "next-step": {"autoreset_mode": "NextStep"},
    # No better zone, no radio, the congestion terms of the reward, one-tick episodes.
    "edges": {"rho_a": 0.5, "rho_b": 0.5, "comm_range": 0.0, "reward_avoidance": -0.1,
              "reward_conflict": -0.05, "reward_radio_byte": -0.001},
    "one-tick": {"max_cycles": 1},
}
SIZES = {"edges": [1, 3, 2]}


def _shrink(env: Any) -> None:
    """Leave room for two contacts, pairs and candidates: the next tick's call stops."""
    physics = env.world.physics
    st = physics.state
    physics.state = st._replace(  # as a fresh world with that room would start
        con_i=np.zeros((4, 2), np.int64), con_f=np.zeros((2, 13)),
        pair_i=st.pair_i[:, :2].copy(), pair_f=st.pair_f[:, :2].copy(),
        scratch=np.zeros(2, np.int64),
    )  # fmt: skip


@pytest.mark.parametrize("case", list(CASES))
def test_the_batched_step_is_the_per_copy_step(case: str, monkeypatch: pytest.MonkeyPatch) -> None:
    kwargs: dict[str, Any] = {"physics": "fast", "max_cycles": 60, **CASES[case]}
    sizes = SIZES.get(case, [3, 7, 2])
    batched, used = _run(sizes, 150, kwargs, True, monkeypatch)
    plain, plain_used = _run(sizes, 150, kwargs, False, monkeypatch)
    assert used and not plain_used
    _assert_same(batched, plain)
    ends = sum(int(step[2].any() or step[3].any()) for step in batched[1:])
    assert ends >= 3  # episodes ended (by consensus or the limit) and the copies went on


def test_a_physics_buffer_that_runs_out_mid_step_is_grown(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    kwargs: dict[str, Any] = {"physics": "fast", "max_cycles": 10**6}
    plain, _ = _run([20, 12], 80, kwargs, False, monkeypatch)
    venv = SwarmVectorEnv([20, 12], **kwargs)
    try:
        got: list[Any] = [venv.reset(seed=5)[0]]
        copies = _local_group(venv)
        for env in copies.envs:
            _shrink(env)
        copies.group.refresh()
        venv.action_space.seed(7)
        for _ in range(80):
            action = venv.action_space.sample()
            action["opinion"] = np.where(action["opinion"] == 2, 1, action["opinion"])
            got.append(venv.step(action))
        grown = copies.envs[0].world.physics.state
        assert min(grown.con_i.shape[1], grown.pair_i.shape[1], grown.scratch.shape[0]) > 2
    finally:
        venv.close()
    _assert_same(got, plain)


def test_worlds_the_batched_step_does_not_take_step_copy_by_copy() -> None:
    def env(**kw: Any) -> Any:
        e = swarm_decision_v0.parallel_env(n_robots=3, **kw).unwrapped
        e.reset_batch(seed=0)
        return e

    assert supports(env(physics="fast"))
    assert not supports(env())  # pymunk
    assert not supports(env(physics="fast", packet_loss=0.1))
    assert not supports(env(physics="fast", privileged_observations=True))
    assert not supports(env(physics="fast", failures="crash:1@0"))  # a scenario's task
    custom = env(physics="fast", conflict_handler=keep_larger_value)
    assert supports(custom)  # the built-in handler passed as a function
    # The single env's world tick takes any task and privileged observations too.
    assert supports_world(env(physics="fast", failures="crash:1@0"))
    assert supports_world(env(physics="fast", privileged_observations=True))
    assert not supports_world(env())
    assert not supports_world(env(physics="fast", packet_loss=0.1))


def _episodes(
    kwargs: dict[str, Any], fused: bool, ticks: int, n: int = 7, move_at: int | None = None,
    shrink: bool = False,
) -> tuple[list[Any], Any]:
    """Every tick's BatchStep, state, readings and counters of one env over several episodes.

    Returns them and the env.
    """
    env = swarm_decision_v0.parallel_env(n_robots=n, **kwargs).unwrapped
    # Separate calls: the env never finds the one-call tick supported.
    world_tick = env_module.supports_world if fused else _never
    with mock.patch.object(env_module, "supports_world", world_tick):
        return _run_episodes(env, fused, ticks, n, move_at, shrink)


def _never(env: Any) -> bool:
    return False


def _run_episodes(
    env: Any, fused: bool, ticks: int, n: int, move_at: int | None, shrink: bool
) -> tuple[list[Any], Any]:
    rng = np.random.default_rng(3)
    out: list[Any] = [env.reset_batch(seed=11).observations]
    if shrink:
        _shrink(env)
    space = env.action_space(env.possible_agents[0])
    space.seed(4)
    for t in range(ticks):
        if move_at is not None and t == move_at:  # a test's mid-episode move
            env.world.move_robots(rng.uniform(-1.5, 1.5, (n, 2)), rng.uniform(-3, 3, n))
        d = {a: space.sample() for a in env.possible_agents}
        for act in d.values():
            act["opinion"] = min(int(act["opinion"]), 1)
        batch = env.step_batch(SwarmAction.from_dicts(d, env.possible_agents))
        assert (env._fused is not False) == fused
        r = env.world.readings
        out.append((vars(batch), env.state(), vars(r), env.world.ticks, env.tracker.ticks,
                    env.tracker.consensus, env.tracker.avoid_ticks.copy(),
                    env.tracker.bytes_sent.copy(), env.world.positions.copy()))  # fmt: skip
        if batch.terminated or batch.truncated:
            out.append(env.reset_batch().observations)
    return out, env


# The single env's one-call world tick beyond the study's task: scenario events
# (crashes and mutes make silent and deaf robots, a site change redraws the floor),
# stubborn robots, relaying beacons, privileged observations.
ENV_CASES: dict[str, dict[str, Any]] = {
    **{c: kw for c, kw in CASES.items() if c != "next-step"},
    "scenario": {"failures": "crash:2@0.5+mute:1@1+motor:1@1.5", "stubborn_share": 0.2,
                 "site_changes": "2:0.2:0.8", "max_cycles": 60},
    "scenario-tiles": {"failures": "mute:2@0.3", "site_changes": "1:0.3:0.7", "floor": "tiles",
                       "comm_range": 0.4, "max_cycles": 60},
    "privileged": {"privileged_observations": True},
    "scenario-no-relay": {"failures": "mute:2@0.5", "stubborn_share": 0.2, "beacon_relay": False,
                          "max_cycles": 60},
}  # fmt: skip


@pytest.mark.parametrize("case", list(ENV_CASES))
def test_one_env_s_one_call_tick_is_the_tick_of_separate_calls(case: str) -> None:
    kwargs: dict[str, Any] = {"physics": "fast", "max_cycles": 40, **ENV_CASES[case]}
    n = 2 if case == "edges" else 7
    fused, _ = _episodes(kwargs, True, 130, n)
    plain, _ = _episodes(kwargs, False, 130, n)
    _assert_same(fused, plain)
    assert sum(1 for step in fused if isinstance(step, np.ndarray)) >= 3  # episodes ended


def test_one_env_s_one_call_tick_follows_a_mid_episode_move() -> None:
    kwargs: dict[str, Any] = {"physics": "fast", "max_cycles": 10**6}
    fused, _ = _episodes(kwargs, True, 60, 20, move_at=25)
    plain, _ = _episodes(kwargs, False, 60, 20, move_at=25)
    _assert_same(fused, plain)


def test_one_env_s_one_call_tick_grows_a_physics_buffer_that_runs_out() -> None:
    kwargs: dict[str, Any] = {"physics": "fast", "max_cycles": 10**6}
    plain, _ = _episodes(kwargs, False, 80, 20)
    fused, env = _episodes(kwargs, True, 80, 20, shrink=True)
    _assert_same(fused, plain)
    grown = env.world.physics.state
    assert min(grown.con_i.shape[1], grown.pair_i.shape[1]) > 2  # both ran out, mid-tick


def test_an_env_the_one_call_tick_does_not_take_steps_through_separate_calls() -> None:
    env = swarm_decision_v0.parallel_env(n_robots=3, packet_loss=0.2, physics="fast").unwrapped
    env.reset_batch(seed=0)
    env.step_batch(SwarmAction.idle(3, env.config.stigmergy_keys))
    assert env._fused is False


class _ReplacingTask(DecisionTask):
    """A custom task that replaces world arrays and writes what robots observe."""

    def begin_tick(self, world: Any, action: SwarmAction) -> SwarmAction:
        if self.tick == 5:  # a new array, not written in place: the call must see it
            world.radio.budgets = np.full_like(world.radio.budgets, 31)
        return action

    def end_tick(self, world: Any, action: SwarmAction, avoid: Any, before: int) -> Any:
        verdict = super().end_tick(world, action, avoid, before)
        world.replicas.known[0] = False  # observed by robot 0 from the next observation on
        return verdict


def _custom_task_steps(fused: bool) -> list[Any]:
    from swarm_decision_env.env.parallel_env import SwarmDecisionEnv

    env = SwarmDecisionEnv(task=_ReplacingTask, n_robots=8, physics="fast", max_cycles=10**6)
    env.reset_batch(seed=3)
    if not fused:
        env._fused = False  # World.step and the task in parts
    space = env.action_space(env.possible_agents[0])
    space.seed(5)
    out = []
    for _ in range(30):
        d = {a: space.sample() for a in env.possible_agents}
        for act in d.values():
            act["opinion"] = 0
        batch = env.step_batch(SwarmAction.from_dicts(d, env.possible_agents))
        out.append((vars(batch), env.world.radio.outbox.bytes.copy()))
    assert (env._fused is not False) == fused
    return out


def test_a_custom_task_that_replaces_arrays_gets_the_tick_of_separate_calls() -> None:
    _assert_same(_custom_task_steps(True), _custom_task_steps(False))
