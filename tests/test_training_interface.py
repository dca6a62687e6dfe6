"""The learnable interface: features, action decoding, the ParallelEnv wrapper, the config."""

from __future__ import annotations

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

from swarm_decision_env.baselines.primitives import LightTracker, avoid, limit_turn, phototaxis
from swarm_decision_env.spaces.observation import ObservationLayout
from swarm_decision_env.training.config import TrainConfig, to_toml
from swarm_decision_env.training.features import AGE_CAP, FeatureLayout, FeatureTracker
from swarm_decision_env.training.modes import MAX_GOAL_ANGLE, Controller, action_space
from swarm_decision_env.training.wrappers import LearnableSwarmEnv

LAYOUT = ObservationLayout(keys=2, n_robots=3)


def _obs(n: int, beacon: list[int], ground: list[float]) -> np.ndarray:
    obs = np.zeros((n, LAYOUT.size), np.float32)
    s = LAYOUT.slices
    obs[np.arange(n), s["beacon"].start + np.array(beacon)] = 1.0
    obs[:, s["ground"]] = np.array(ground, np.float32)[:, None]
    return obs


def test_running_mean_covers_the_last_samples_of_each_zone():
    tracker = FeatureTracker(3, LAYOUT, samples=4)
    # robot 0 in zone A reads 1, 1, 0, 0, 0, 0: the last 4 average 0; robot 1 in B reads 1;
    # robot 2 stays in the nest and never samples.
    for value in (1.0, 1.0, 0.0, 0.0, 0.0, 0.0):
        tracker.update(_obs(3, [1, 2, 0], [value, 1.0, 0.5]))
    f = tracker.features(_obs(3, [1, 2, 0], [0.0, 1.0, 0.5]))
    lay = FeatureLayout(2)
    np.testing.assert_allclose(lay.field(f, "sample_mean"), [[0.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    np.testing.assert_allclose(lay.field(f, "sample_fill"), [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    # beacon ages: 0 for the zone heard this tick, saturated for a zone never heard
    np.testing.assert_allclose(lay.field(f, "beacon_age"), [[0.0, 1.0], [1.0, 0.0], [1.0, 1.0]])


def test_partial_window_mean_and_beacon_age_grow():
    tracker = FeatureTracker(1, ObservationLayout(keys=2, n_robots=1), samples=50)
    lay1 = ObservationLayout(keys=2, n_robots=1)
    obs = np.zeros((1, lay1.size), np.float32)
    obs[0, lay1.slices["beacon"].start + 1] = 1.0
    obs[0, lay1.slices["ground"]] = 0.75
    tracker.update(obs)
    nest = np.zeros_like(obs)
    nest[0, lay1.slices["beacon"].start] = 1.0
    for _ in range(5):
        tracker.update(nest)
    f = tracker.features(nest)
    lay = FeatureLayout(2)
    assert lay.field(f, "sample_mean")[0, 0] == pytest.approx(0.75)
    assert lay.field(f, "sample_fill")[0, 0] == pytest.approx(1 / 50)
    assert lay.field(f, "beacon_age")[0, 0] == pytest.approx(5 / AGE_CAP)


def test_features_lie_in_their_space_and_do_not_depend_on_swarm_size():
    env = LearnableSwarmEnv(n_robots=6, max_cycles=50)
    obs, _ = env.reset(seed=1)
    space = env.observation_space("robot_0")
    assert all(space.contains(o) for o in obs.values())
    assert FeatureLayout(2).space() == LearnableSwarmEnv(
        n_robots=2, max_cycles=5
    ).observation_space("robot_0")


def test_primitives_decode_to_the_baselines_primitives():
    env = LearnableSwarmEnv(n_robots=4, max_cycles=50)
    env.reset(seed=0)
    base = env.unwrapped
    ctrl = env.controller
    for _ in range(5):  # let the light memory settle
        ctrl.decide(np.tile([1, 0, 0, 0, 0], (4, 1)))
        step = base.step_batch(ctrl.act())
        ctrl.observe(step.observations)
    raw = step.observations
    light = LightTracker(4)
    light.last = ctrl.tracker.light_dir.copy()
    ctrl.decide(np.array([[0, 0, 0, 0, 0], [1, 1, 1, 1, 1], [2, 2, 2, 2, 0], [1, 0, 0, 0, 0]]))
    action = ctrl.act()
    goal = np.array([[1.0, 0.0], *phototaxis(light.last[1:], np.array([True, False, True]))])
    expected, _ = avoid(LAYOUT.field(raw, "proximity"), goal)
    np.testing.assert_allclose(action.move, limit_turn(expected, MAX_GOAL_ANGLE))
    np.testing.assert_array_equal(action.opinion, [0, 1, 2, 0])
    np.testing.assert_array_equal(action.broadcast, [0, 1, 2, 0])
    np.testing.assert_array_equal(
        action.put, [[False, False], [True, False], [False, True], [False, False]]
    )
    np.testing.assert_array_equal(action.get[:, 0], [False, True, False, False])
    later = ctrl.act()  # puts and gets go out on the decision's first tick only
    assert not later.put.any() and not later.get.any()
    np.testing.assert_array_equal(later.broadcast, [0, 1, 2, 0])


def test_goal_mode_drives_the_goal_vector_without_avoidance():
    ctrl = Controller("goal", decision_period=3, avoidance=False)
    lay = ObservationLayout(keys=2, n_robots=2)
    ctrl.reset(lay, np.zeros((2, lay.size), np.float32))
    a = np.zeros((2, 12), np.float32)
    a[0, :2] = [0.5, 0.2]
    a[1, :2] = [0.3, -0.1]
    a[0, 2:5] = [0, 0, 1]  # opinion B
    a[1, 5:8] = [0, 1, 0]  # broadcast A
    ctrl.decide(a)
    action = ctrl.act()
    np.testing.assert_allclose(action.move, a[:, :2], rtol=1e-6)
    np.testing.assert_array_equal(action.opinion, [2, 0])
    np.testing.assert_array_equal(action.broadcast, [0, 1])
    assert action_space("goal").shape == (12,)


def test_decisions_are_held_for_the_decision_period():
    env = LearnableSwarmEnv(n_robots=3, max_cycles=100, decision_period=7)
    env.reset(seed=0)
    env.step({a: np.array([0, 0, 0, 0, 0]) for a in env.agents})
    assert env.unwrapped.tracker.ticks == 7


def test_parallel_api():
    parallel_api_test(
        LearnableSwarmEnv(n_robots=3, max_cycles=40, decision_period=4), num_cycles=15
    )


def test_same_seed_same_trajectory_and_rho_pairs_are_drawn():
    def roll(seed: int) -> tuple[list[float], list[float]]:
        env = LearnableSwarmEnv(n_robots=3, max_cycles=30, rho_pairs=[[0.9, 0.1], [0.1, 0.9]])
        space = env.action_space("robot_0")
        space.seed(seed)
        rhos, values = [], []
        for episode in range(6):
            obs, _ = env.reset(seed=seed if episode == 0 else None)
            rhos.append(env.unwrapped.config.rho_a)
            while env.agents:
                obs, rew, *_ = env.step({a: space.sample() for a in env.agents})
                values.append(float(sum(o.sum() for o in obs.values())) + rew["robot_0"])
        return rhos, values

    assert roll(3) == roll(3)
    rhos = [r for seed in range(4) for r in roll(seed)[0]]
    assert {0.9, 0.1} <= set(rhos)


def test_reward_terms_sum_over_the_held_ticks():
    env = LearnableSwarmEnv(
        n_robots=3, max_cycles=100, decision_period=5, reward_undecided=-1.0,
        reward_opinion_wrong=-2.0,
        rho_pairs=[[0.9, 0.1]], reward_time=-0.5,
    )  # fmt: skip
    env.reset(seed=0)
    # robot 0 declares A (better), robot 1 nothing, robot 2 B (worse), for 5 ticks each
    _, rewards, term, _, _ = env.step(
        dict(
            zip(
                env.agents,
                np.array([[0, 1, 0, 0, 0], [0, 0, 0, 0, 0], [0, 2, 0, 0, 0]]),
                strict=True,
            )
        )
    )
    assert not any(term.values())
    assert rewards["robot_0"] == pytest.approx(-2.5)
    assert rewards["robot_1"] == pytest.approx(-2.5 - 5.0)
    assert rewards["robot_2"] == pytest.approx(-2.5 - 10.0)


def test_episode_end_reports_metrics_and_truncation():
    env = LearnableSwarmEnv(n_robots=2, max_cycles=12, decision_period=5)
    env.reset(seed=0)
    infos = {}
    steps = 0
    while env.agents:
        _, _, _, trunc, infos = env.step({a: np.array([0, 0, 0, 0, 0]) for a in env.agents})
        steps += 1
    assert steps == 3 and all(trunc.values())
    assert infos["robot_0"]["TimeLimit.truncated"] is True
    assert infos["robot_0"]["swarm_episode"]["ticks"] == 12


def test_bad_arguments_raise():
    with pytest.raises(TypeError, match="unknown keyword"):
        LearnableSwarmEnv(n_robot=3)
    with pytest.raises(ValueError, match="mode"):
        LearnableSwarmEnv(mode="fast")
    with pytest.raises(ValueError, match="rho_pairs"):
        LearnableSwarmEnv(rho_pairs=[[0.9]])
    with pytest.raises(ValueError, match="decision_period"):
        LearnableSwarmEnv(decision_period=0)


def test_config_round_trips_and_overrides(tmp_path):
    cfg = TrainConfig().with_overrides(
        ["env.n_robots=6", "ppo.learning_rate=1e-3", "wrapper.mode=goal", "seed=4"]
    )
    assert cfg.env["n_robots"] == 6 and cfg.ppo["learning_rate"] == 1e-3
    assert cfg.wrapper["mode"] == "goal" and cfg.seed == 4
    cfg.save(tmp_path / "c.toml")
    assert TrainConfig.load(tmp_path / "c.toml") == cfg
    assert "[env]" in to_toml(cfg.as_dict())
    with pytest.raises(ValueError, match="unknown"):
        TrainConfig().with_overrides(["ppo.learning_rat=1"])
    with pytest.raises(TypeError, match="unknown keyword"):
        TrainConfig().with_overrides(["env.n_robot=3"])
    assert TrainConfig().with_overrides(["wrapper.rho_pairs=[]"]).env_kwargs()["rho_pairs"] is None


def test_out_flag_keeps_the_path_verbatim(tmp_path):
    import argparse

    from swarm_decision_env.training.train import add_arguments, config_from_args

    parser = argparse.ArgumentParser()
    add_arguments(parser)
    for out in ("runs\\new", 'runs/a"b', "C:\\runs\\try"):
        assert config_from_args(parser.parse_args(["--out", out])).out_dir == out


def test_config_reads_toml_without_tomllib():
    """Python 3.10 has no tomllib: the config module falls back to tomli."""
    import subprocess
    import sys

    code = (
        "import sys, tomllib; sys.modules['tomli'] = tomllib; sys.modules['tomllib'] = None; "
        "from swarm_decision_env.training.config import TrainConfig; "
        "assert TrainConfig().with_overrides(['seed=2', 'env.n_robots=6']).env['n_robots'] == 6"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_baselines_import_does_not_import_torch():
    import subprocess
    import sys

    code = (
        "import sys, swarm_decision_env.baselines as b; "
        "assert 'learned' in b.names(); assert 'torch' not in sys.modules, 'torch imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_wrapper_spaces_are_one_object_per_agent_and_do_not_keep_the_wrapper_alive() -> None:
    import gc
    import weakref

    env = LearnableSwarmEnv(n_robots=3, max_cycles=10)
    agent = env.possible_agents[0]
    assert env.observation_space(agent) is env.observation_space(agent)
    assert env.action_space(agent) is env.action_space(agent)
    assert env.observation_space(agent) is not env.observation_space(env.possible_agents[1])
    ref = weakref.ref(env)
    del env
    gc.collect()
    assert ref() is None
