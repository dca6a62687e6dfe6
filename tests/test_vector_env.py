"""The Gymnasium vector env: every robot of K copies one sub-env, copies like single envs."""

from __future__ import annotations

import os

import numpy as np
import pytest

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.vector.vector_env import SwarmVectorEnv

KW = {"max_cycles": 40, "physics": "fast"}


def _actions(space, steps: int, seed: int) -> list[dict[str, np.ndarray]]:
    space.seed(seed)
    return [space.sample() for _ in range(steps)]


def _run_vector(sizes: list[int], workers: int, steps: int) -> list[tuple]:
    venv = SwarmVectorEnv(sizes, workers=workers, **KW)
    try:
        obs, _ = venv.reset(seed=10)
        out = [(obs,)]
        for action in _actions(venv.action_space, steps, 3):
            obs, rewards, terminated, truncated, infos = venv.step(action)
            out.append((obs, rewards, terminated, truncated, infos.get("_final_obs"),
                        infos["conflicts"]))  # fmt: skip
        return out
    finally:
        venv.close()


def test_spaces_shapes_and_infos() -> None:
    venv = SwarmVectorEnv([3, 5], **KW)
    try:
        single = swarm_decision_v0.parallel_env(n_robots=5, **KW)  # the largest copy's space
        assert venv.num_envs == 8 and venv.copies == 2
        assert venv.single_observation_space == single.observation_space("robot_0")
        assert venv.single_action_space == single.action_space("robot_0")
        obs, infos = venv.reset(seed=0)
        assert obs.shape == (8, 33) and obs.dtype == np.float32
        assert obs in venv.observation_space
        assert infos["copy"].tolist() == [0, 0, 0, 1, 1, 1, 1, 1]
        obs, rewards, terminated, truncated, infos = venv.step(venv.action_space.sample())
        assert rewards.shape == terminated.shape == truncated.shape == (8,)
        for key in ("avoiding", "contact", "conflicts", "opinion", "zone"):
            assert infos[key].shape == (8,) and infos[f"_{key}"].all()
        assert rewards[0] == rewards[2] and rewards[3] == rewards[7]  # one team reward per copy
    finally:
        venv.close()


def test_copy_k_equals_a_single_env_seeded_the_same_way_across_episodes() -> None:
    """Copy k from seed s + k, reset without a seed after each episode, as one env would be."""
    sizes, steps = [2, 4], 120  # 40-tick episodes: three of them, resets included
    venv = SwarmVectorEnv(sizes, **KW)
    try:
        actions = _actions(venv.action_space, steps, 3)
        first, _ = venv.reset(seed=10)
        got = []
        for a in actions:
            obs, rewards, terminated, truncated, infos = venv.step(a)
            got.append((obs, rewards, terminated | truncated, infos))
    finally:
        venv.close()
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    episodes = 0
    for k, n in enumerate(sizes):
        a, b = offsets[k], offsets[k + 1]
        env = swarm_decision_v0.parallel_env(n_robots=n, **KW).unwrapped
        np.testing.assert_array_equal(first[a:b], env.reset_batch(seed=10 + k).observations)
        for action, (obs, rewards, done, infos) in zip(actions, got, strict=True):
            batch = env.step_batch(SwarmAction(**{key: v[a:b] for key, v in action.items()}))
            assert (rewards[a:b] == batch.rewards).all()
            ended = batch.episode is not None
            assert done[a:b].tolist() == [ended] * n
            if ended:
                episodes += 1
                assert infos["_final_obs"][a:b].all() and infos["_final_info"][a:b].all()
                final = np.stack(list(infos["final_obs"][a:b]))
                np.testing.assert_array_equal(final, batch.observations)
                last = infos["final_info"]
                np.testing.assert_array_equal(last["conflicts"][a:b], batch.conflicts)
                assert last["swarm_episode"][a] == batch.episode and last["_swarm_episode"][a]
                batch = env.reset_batch()
            np.testing.assert_array_equal(obs[a:b], batch.observations)
            np.testing.assert_array_equal(infos["opinion"][a:b], batch.opinion)  # the new episode's
    assert episodes >= 6  # every copy ended (and reset) at least three times


def test_two_workers_step_as_one() -> None:
    one = _run_vector([3, 6, 2], 1, 50)
    two = _run_vector([3, 6, 2], 2, 50)
    for a, b in zip(one, two, strict=True):
        for x, y in zip(a, b, strict=True):
            np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("workers", [1, 2])
def test_bad_actions_are_refused_by_name_and_step_nothing(workers: int) -> None:
    venv = SwarmVectorEnv([2, 3], workers=workers, **KW)
    twin = SwarmVectorEnv([2, 3], **KW)  # steps only the good actions
    try:
        venv.reset(seed=0)
        twin.reset(seed=0)
        good = venv.action_space.sample()
        with pytest.raises(KeyError, match="missing \\['opinion'\\]"):
            venv.step({k: v for k, v in good.items() if k != "opinion"})
        with pytest.raises(ValueError, match="'move' has shape \\(4, 2\\)"):
            venv.step({**good, "move": good["move"][:4]})
        bad = {**good, "move": good["move"].copy()}
        bad["move"][3, 0] = np.nan
        with pytest.raises(ValueError, match="robot_1 of copy 1: 'move' is not finite"):
            venv.step(bad)
        with pytest.raises(TypeError, match="dict of action arrays"):
            venv.step([1, 2, 3])  # type: ignore[arg-type]
        obs, *_ = venv.step(good)  # still running, and no copy moved on a refused step
        expected, *_ = twin.step(good)
        np.testing.assert_array_equal(obs, expected)
    finally:
        venv.close()
        twin.close()


def test_a_failing_worker_raises_and_closes_the_pool() -> None:
    from swarm_decision_env.runners import copy_pool

    pool = copy_pool.CopyPool(_FailingGroup, ({},), [2, 3], workers=2, name="TestPool")
    with pytest.raises(RuntimeError, match="a TestPool worker failed:(.|\\n)*boom in a worker"):
        pool.call("reset", [0, 1])
    assert pool.closed
    assert all(not proc.is_alive() for proc in pool._procs)
    with pytest.raises(RuntimeError, match="the TestPool is closed"):
        pool.call("step", [0, 1])
    with pytest.raises(ValueError, match="one item per copy"):
        copy_pool.CopyPool(_FailingGroup, ({},), [2], workers=1).call("step", [0, 1])


def test_a_failing_group_in_the_driver_raises_and_closes_the_pool() -> None:
    from swarm_decision_env.runners import copy_pool

    pool = copy_pool.CopyPool(
        _FailingHere, (os.getpid(),), [2, 3], workers=2, name="TestPool"
    )  # the first group runs in this process, the second in a worker
    assert pool.call("reset", [0, 1]) == [0, 1]
    with pytest.raises(RuntimeError, match="a TestPool worker failed:(.|\\n)*boom in the driver"):
        pool.call("step", [0, 1])
    assert pool.closed
    assert all(not proc.is_alive() for proc in pool._procs)


def test_no_shared_memory_file_outlives_construction() -> None:
    venv = SwarmVectorEnv([2, 3], workers=2, **KW)
    try:
        assert not os.path.exists(venv._shared.handle.path)  # unlinked, still mapped
        obs, _ = venv.reset(seed=0)
        assert obs.shape == (5, venv.single_observation_space.shape[0])
    finally:
        venv.close()


class _FailingHere:
    """A copy group whose step fails in the process given (the driver)."""

    def __init__(self, pid: int, sizes: list[int]) -> None:
        self.pid = pid

    def reset(self, items: list) -> list:
        return list(items)

    def step(self, items: list) -> list:
        if os.getpid() == self.pid:
            raise ArithmeticError("boom in the driver")
        return list(items)

    def close(self) -> None:
        pass


class _FailingGroup:
    """A copy group whose reset fails (module level, so that a forkserver worker imports it)."""

    def __init__(self, kwargs: dict, sizes: list[int]) -> None:
        self.sizes = sizes

    def reset(self, items: list) -> list:
        raise ArithmeticError("boom in a worker")

    def step(self, items: list) -> list:
        return list(items)

    def close(self) -> None:
        pass


def test_bad_construction_and_reset_arguments() -> None:
    with pytest.raises(ValueError, match="n_robots is not a SwarmVectorEnv keyword"):
        SwarmVectorEnv([2], n_robots=4)
    with pytest.raises(ValueError, match="sizes must list at least one"):
        SwarmVectorEnv([])
    with pytest.raises(ValueError, match="comm_range"):
        SwarmVectorEnv([2], comm_range=-1.0)
    venv = SwarmVectorEnv([2, 2])
    try:
        with pytest.raises(ValueError, match="takes no options"):
            venv.reset(options={"positions": np.zeros((2, 2))})
        with pytest.raises(ValueError, match="one seed per copy"):
            venv.reset(seed=[1, 2, 3])
        with pytest.raises(ValueError, match="seed of copy 1 must be an int >= 0"):
            venv.reset(seed=[1, -2])
        obs, _ = venv.reset(seed=[np.int64(3), None])
        assert obs.shape == (4, 33)
        venv.reset(seed=5)
        assert venv.np_random_seed == 5
    finally:
        venv.close()


def test_entry_point_builds_copies_of_one_size() -> None:
    venv = swarm_decision_v0.vector_env(copies=3, n_robots=4, physics="fast")
    try:
        assert venv.sizes == [4, 4, 4] and venv.num_envs == 12
        obs, _ = venv.reset(seed=0)
        assert obs.shape == (12, 33)
    finally:
        venv.close()
    with pytest.raises(ValueError, match="copies"):
        swarm_decision_v0.vector_env(copies=0)


def test_next_step_autoreset_follows_gymnasium_and_its_wrappers() -> None:
    """The ending step returns the last observations; the next one resets, ignoring the actions."""
    from gymnasium.vector import AutoresetMode
    from gymnasium.wrappers.vector import RecordEpisodeStatistics

    venv = SwarmVectorEnv([2, 3], autoreset_mode="NextStep", **KW)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    wrapped = RecordEpisodeStatistics(venv)
    env = swarm_decision_v0.parallel_env(n_robots=2, **KW).unwrapped
    try:
        actions = _actions(venv.action_space, 90, 4)
        obs, _ = wrapped.reset(seed=0)
        batch = env.reset_batch(seed=0)
        ended_at, pending = None, False
        for t, action in enumerate(actions):
            obs, rewards, terminated, truncated, infos = wrapped.step(action)
            if pending:  # copy 0 resets on this step, ignoring its actions; reward 0
                pending = False
                batch = env.reset_batch()
                assert rewards[0] == 0.0 and not (terminated[0] or truncated[0])
            else:
                batch = env.step_batch(SwarmAction(**{k: v[:2] for k, v in action.items()}))
                assert rewards[0] == batch.rewards
                pending = batch.episode is not None
            np.testing.assert_array_equal(obs[:2], batch.observations)
            if pending and ended_at is None:
                ended_at = t
                assert infos["_swarm_episode"][:2].all()
                assert infos["swarm_episode"][0] == batch.episode
                assert infos["_episode"][:2].all()  # the wrapper's own statistics
        assert ended_at is not None
    finally:
        wrapped.close()
    with pytest.raises(ValueError, match="autoreset_mode='Disabled' is not allowed"):
        SwarmVectorEnv([2], autoreset_mode="Disabled")
