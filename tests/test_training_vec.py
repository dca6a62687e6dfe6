"""The vectorised env meets SB3's contracts; training is reproducible; a model loads as a policy."""

from __future__ import annotations

import dataclasses
import pickle
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

from stable_baselines3.common.env_checker import check_env  # noqa: E402
from stable_baselines3.common.vec_env import VecCheckNan, VecEnv  # noqa: E402

from swarm_decision_env.baselines import make, run_episode  # noqa: E402
from swarm_decision_env.cli.app import build_parser  # noqa: E402
from swarm_decision_env.config.env_config import EnvConfig  # noqa: E402
from swarm_decision_env.training.config import TrainConfig  # noqa: E402
from swarm_decision_env.training.learned import LearnedPolicy  # noqa: E402
from swarm_decision_env.training.train import CONFIG_FILE, train  # noqa: E402
from swarm_decision_env.training.vec import make_vec_env  # noqa: E402
from swarm_decision_env.training.wrappers import LearnableSwarmEnv  # noqa: E402

torch.set_num_threads(1)
SMALL = {"n_robots": 3, "max_cycles": 60, "decision_period": 5}


class OneRobotEnv(gym.Env):
    """A one-robot swarm as a gymnasium.Env, so SB3's check_env applies to the interface."""

    def __init__(self, **kwargs: Any) -> None:
        self.par = LearnableSwarmEnv(n_robots=1, **kwargs)
        self.observation_space = self.par.observation_space("robot_0")
        self.action_space = self.par.action_space("robot_0")

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, infos = self.par.reset(seed=seed, options=options)
        return obs["robot_0"], infos["robot_0"]

    def step(self, action):
        obs, rew, term, trunc, infos = self.par.step({"robot_0": action})
        return obs["robot_0"], rew["robot_0"], term["robot_0"], trunc["robot_0"], infos["robot_0"]


@pytest.mark.parametrize("mode", ["primitives", "goal"])
def test_sb3_check_env_accepts_the_interface(mode):
    check_env(OneRobotEnv(mode=mode, max_cycles=40, decision_period=4), warn=True)


@pytest.mark.parametrize("mode", ["primitives", "goal"])
def test_vec_env_meets_the_sb3_contract(mode):
    venv = make_vec_env({**SMALL, "mode": mode}, copies=2)
    assert isinstance(venv, VecEnv) and venv.num_envs == 6
    venv = VecCheckNan(venv, raise_exception=True)
    venv.seed(5)
    obs = venv.reset()
    assert obs.shape == (6, *venv.observation_space.shape) and obs.dtype == np.float32
    venv.action_space.seed(0)
    finished = 0
    for _ in range(14):  # 12 wrapper steps end an episode of 60 ticks: auto-reset follows
        actions = np.stack([venv.action_space.sample() for _ in range(venv.num_envs)])
        obs, rewards, dones, infos = venv.step(actions)
        assert obs.shape[0] == rewards.shape[0] == dones.shape[0] == len(infos) == 6
        assert all(venv.observation_space.contains(o) for o in obs)
        for copy in (dones[:3], dones[3:]):  # a copy's robots end their episode together
            assert copy.all() or not copy.any()
        for i, (done, info) in enumerate(zip(dones, infos, strict=True)):
            if done:
                finished += 1
                assert "terminal_observation" in info and "episode" in info
                assert info["episode"]["l"] >= 1
                assert ("swarm_episode" in info) == (i % 3 == 0)  # once per copy: its first robot
    assert finished >= 6  # each copy ended (by consensus or the limit) and reset itself
    assert venv.env_is_wrapped(gym.Wrapper) == [False] * 6
    venv.close()


def test_vec_env_seed_reproduces_and_copies_differ():
    def first_obs(seed: int) -> np.ndarray:
        venv = make_vec_env(SMALL, copies=2)
        venv.seed(seed)
        return venv.reset()

    a, b = first_obs(7), first_obs(7)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a[:3], a[3:])  # copy i gets seed + i


def _rollout(venv, steps: int, seed: int = 3) -> list[np.ndarray]:
    venv.seed(seed)
    out = [venv.reset()]
    rng = np.random.default_rng(0)
    nvec = venv.action_space.nvec
    for _ in range(steps):
        obs, rewards, dones, _ = venv.step(rng.integers(0, nvec, size=(venv.num_envs, len(nvec))))
        out += [obs, rewards, dones]
    venv.close()
    return out


def test_vec_env_mixes_sizes_and_workers_change_nothing():
    kwargs = {
        "max_cycles": 40, "decision_period": 4, "rho_pairs": [[0.9, 0.1], [0.4, 0.6]],
        "comm_ranges": [0.4, 1.2],
    }  # fmt: skip
    venv = make_vec_env(kwargs, copies=2, sizes=[2, 5], workers=1)
    assert venv.num_envs == 14  # copies of each size: 2, 2, 5, 5
    assert venv.unwrapped.sizes == [2, 2, 5, 5]
    alone = _rollout(venv, 25)  # 10 steps an episode: every copy resets twice
    in_workers = _rollout(make_vec_env(kwargs, copies=2, sizes=[2, 5], workers=2), 25)
    for a, b in zip(alone, in_workers, strict=True):
        np.testing.assert_array_equal(a, b)


def test_vec_env_refuses_non_finite_actions_before_any_copy_steps():
    venv = make_vec_env(SMALL, copies=2).unwrapped
    try:
        venv.seed(0)
        venv.reset()
        nvec = venv.action_space.nvec
        actions = np.zeros((venv.num_envs, len(nvec)))
        actions[4, 0] = np.nan
        with pytest.raises(ValueError, match="sub-env 4"):
            venv.step(actions)
        obs, _, _, _ = venv.step(np.zeros((venv.num_envs, len(nvec)), np.int64))  # still runs
        assert obs.shape[0] == venv.num_envs
    finally:
        venv.close()


def test_split_copies_balances_robots():
    from swarm_decision_env.training.swarm_vec import split_copies

    groups = split_copies([6, 20, 60, 100, 150], 2)
    assert sorted(i for g in groups for i in g) == [0, 1, 2, 3, 4]
    loads = sorted(sum([6, 20, 60, 100, 150][i] for i in g) for g in groups)
    assert loads == [166, 170]  # 150 + 20 against 100 + 60 + 6
    assert split_copies([10], 4) == [[0]]


def test_learnable_env_draws_ranges_and_pairs():
    env = LearnableSwarmEnv(
        n_robots=2, max_cycles=20, rho_pairs=[[0.9, 0.1], [0.2, 0.7]], comm_ranges=[0.4, 1.2]
    )
    seen = set()
    for seed in range(12):
        env.reset(seed=seed)
        cfg = env.env.config
        seen.add((cfg.rho_a, cfg.rho_b, cfg.comm_range))
    assert seen == {(a, b, r) for a, b in [(0.9, 0.1), (0.2, 0.7)] for r in (0.4, 1.2)}
    assert len(env.envs) == 4  # one env per (pair, range), built once
    with pytest.raises(ValueError, match="comm_ranges"):
        LearnableSwarmEnv(n_robots=2, comm_ranges=[0.0])
    with pytest.raises(ValueError, match="comm_ranges"):
        LearnableSwarmEnv(n_robots=2, comm_ranges=[])


def test_learnable_env_pickles():
    env = LearnableSwarmEnv(n_robots=3, max_cycles=20, rho_pairs=[[0.8, 0.2]])
    copy = pickle.loads(pickle.dumps(env))
    assert copy.rho_pairs == [(0.8, 0.2)] and copy.possible_agents == env.possible_agents


def _config(tmp_path, name: str, seed: int = 3) -> TrainConfig:
    return TrainConfig(
        seed=seed,
        total_timesteps=2048,
        copies=2,
        out_dir=str(tmp_path / name),
        checkpoint_every=1024,
        ppo={"n_steps": 64, "batch_size": 128, "n_epochs": 2},
        wrapper={"decision_period": 5, "reward_undecided": -0.01, "reward_opinion_wrong": -0.03},
        env={"n_robots": 4, "max_cycles": 200},
    )


def _weights(path) -> list[np.ndarray]:
    policy = LearnedPolicy(path)
    return [p.detach().numpy().copy() for p in policy.network.parameters()]


def test_train_save_reload_and_run_episode(tmp_path):
    path = train(_config(tmp_path, "a"))
    assert path.exists() and (path.parent / CONFIG_FILE).exists()
    assert list((path.parent / "checkpoints").glob("model_*_steps.zip"))
    assert list((path.parent / "tb").rglob("events.out.tfevents.*"))
    saved = TrainConfig.load(path.parent / CONFIG_FILE)
    assert saved == _config(tmp_path, "a").pinned()
    assert saved.env["physics_substeps"] == EnvConfig().physics_substeps  # defaults pinned

    again = train(_config(tmp_path, "b"))
    for w1, w2 in zip(_weights(path), _weights(again), strict=True):
        np.testing.assert_array_equal(w1, w2)
    other = train(_config(tmp_path, "c", seed=4))
    assert any(
        not np.array_equal(w1, w2) for w1, w2 in zip(_weights(path), _weights(other), strict=True)
    )

    policy = make("learned", path=str(path))
    result = run_episode(policy, seed=0, n_robots=5, max_cycles=150)  # another N than trained
    assert result.policy == "learned" and result.ticks <= 150
    repeat = run_episode(make("learned", path=str(path)), seed=0, n_robots=5, max_cycles=150)
    assert repeat.as_dict() | {"wall_time_s": 0} == result.as_dict() | {"wall_time_s": 0}


def test_learned_policy_acts_per_robot(tmp_path):
    path = train(_config(tmp_path, "p"))
    env = LearnableSwarmEnv(n_robots=4, max_cycles=100)
    features, _ = env.reset(seed=0)
    policy = LearnedPolicy(path)
    stacked = np.stack(list(features.values()))
    actions, _ = policy.network.predict(stacked, deterministic=True)
    alone, _ = policy.network.predict(stacked[2:3], deterministic=True)
    np.testing.assert_array_equal(actions[2:3], alone)


def test_cli_has_the_train_commands(tmp_path):
    parser = build_parser()
    args = parser.parse_args(
        ["train", "--seed", "2", "--set", "env.n_robots=4", "--out", str(tmp_path)]
    )
    assert args.func is not None and args.seed == 2
    args = parser.parse_args(["train-compare", "--model", "m.zip", "--seeds", "3"])
    assert args.seeds == 3


def test_init_model_starts_from_the_weights_of_another_run(tmp_path):
    from swarm_decision_env.training.model_file import ModelFileError
    from swarm_decision_env.training.train import build_model

    first = train(_config(tmp_path, "first"))
    config = dataclasses.replace(_config(tmp_path, "second"), init_model=str(first))
    model = build_model(config)
    loaded = [p.detach().numpy() for p in model.policy.parameters()]
    for w1, w2 in zip(_weights(first), loaded, strict=True):
        np.testing.assert_array_equal(w1, w2)
    model.env.close()
    wider = dataclasses.replace(config, ppo={**config.ppo, "net_arch": [32]})
    with pytest.raises(ModelFileError, match="do not fit"):
        build_model(wider)
