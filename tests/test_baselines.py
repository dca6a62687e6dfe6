"""Behaviour tests of the three scripted strategies (issue 3).

Episode tests use the array fast path (``run_episode``); the state-machine
tests drive a single robot with hand-made observations, so that each rule of
the study's scripts (the wait and listen windows, the timer-46 put, w = 0.9,
ties, roles, the reference-bug flags) is checked exactly.
"""

from __future__ import annotations

import inspect
from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.baselines import (
    STRATEGIES,
    DivisionOfLabor,
    HoneyBee,
    Stigmergy,
    SwarmPolicy,
    make,
    names,
    run_episode,
)
from swarm_decision_env.env.parallel_env import SwarmDecisionEnv
from swarm_decision_env.spaces.actions import SwarmAction
from swarm_decision_env.spaces.observation import ObservationLayout

SIZE = {"honey_bee": 20, "stigmergy": 20, "division_of_labor": 24}
ACTION_FIELDS = ("move", "broadcast", "belief", "put", "put_value", "get", "opinion")


# --------------------------------------------------------------- helpers
def observation(
    layout: ObservationLayout,
    beacon: int = 0,
    ground: Sequence[float] = (0.5, 0.5, 0.5, 0.5),
    radio_count: Sequence[float] = (0.0, 0.0),
    radio_mean: Sequence[float] = (0.0, 0.0),
    stig: Sequence[float | None] = (None, None),
) -> np.ndarray:
    """One robot's observation (1, D): nothing near, light straight ahead."""
    obs = np.zeros((1, layout.size), np.float32)
    s = layout.slices
    obs[0, s["light"]] = [1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5]
    obs[0, s["ground"]] = ground
    obs[0, s["beacon"].start + beacon] = 1.0
    obs[0, s["radio_count"]] = radio_count
    obs[0, s["radio_mean"]] = radio_mean
    for k, value in enumerate(stig):
        if value is not None:
            obs[0, s["stig_known"].start + k] = 1.0
            obs[0, s["stig_value"].start + k] = value
            obs[0, s["stig_timestamp"].start + k] = 1.0
    return obs


def one_robot(policy: SwarmPolicy, robot_id: int) -> ObservationLayout:
    layout = ObservationLayout(keys=2, n_robots=1)
    policy.reset([f"robot_{robot_id}"], layout, seed=0)
    return layout


GROUND = (1.0, 1.0, 1.0, 0.0)  # sample = mean of the 4 sensors = 0.75 (exact in float32)


def sample_and_return(policy: SwarmPolicy, layout: ObservationLayout, zone: int) -> None:
    """Take the robot through S_T = 50 samples in ``zone`` (belief 0.75) back to the nest.

    The tick it first hears the zone's beacon it still follows the light (no
    sample); 50 sampling ticks follow; the first tick in the nest makes it a
    decision maker without moving. The next act is the wait's timer 1.
    """
    for _ in range(51):
        policy.act(observation(layout, beacon=zone, ground=GROUND))
    policy.act(observation(layout))


def record(policy: SwarmPolicy, obs_seq: list[np.ndarray]) -> list[SwarmAction]:
    return [policy.act(o) for o in obs_seq]


# --------------------------------------------------------------- registry
def test_registry_builds_the_three_strategies() -> None:
    assert set(STRATEGIES) <= set(names())
    assert isinstance(make("honey_bee"), HoneyBee)
    assert isinstance(make("stigmergy", weight=0.5), Stigmergy)
    assert isinstance(make("division_of_labor"), DivisionOfLabor)


@pytest.mark.parametrize(
    ("factory", "kwargs", "field"),
    [
        (HoneyBee, {"samples": 0}, "samples"),
        (HoneyBee, {"listen_fraction": 1.5}, "listen_fraction"),
        (HoneyBee, {"diffusion_speed": 0.0}, "diffusion_speed"),
        (Stigmergy, {"update_tick": 50}, "update_tick"),
        (Stigmergy, {"weight": -0.1}, "weight"),
        (DivisionOfLabor, {"roles": ("A", "C")}, "roles"),
        (DivisionOfLabor, {"networker_read_every": 0}, "networker_read_every"),
    ],
    ids=lambda v: v.__name__ if isinstance(v, type) else None,
)
def test_bad_parameters_name_the_field(factory: Any, kwargs: dict, field: str) -> None:
    with pytest.raises(ValueError, match=field):
        factory(**kwargs)


@pytest.mark.parametrize(
    ("factory", "field"),
    [
        (Stigmergy, "tie_leaves_no_group"),
        (DivisionOfLabor, "first_put_zero"),
        (DivisionOfLabor, "networker_tie_reset"),
    ],
    ids=["Stigmergy", "DivisionOfLabor", "DivisionOfLabor-tie-reset"],
)
def test_bug_flags_must_be_bools(factory: Any, field: str) -> None:
    # A string from a config file or command line ("False") must not switch a flag on.
    with pytest.raises(TypeError, match=field):
        factory(**{field: "False"})
    assert getattr(factory(**{field: np.bool_(True)}), field) is True


def test_numpy_numbers_are_accepted() -> None:
    # Values from a numpy parameter grid (np.arange gives np.int64) are numbers too.
    assert HoneyBee(wait_per_belief=np.int64(100)).wait_per_belief == 100.0
    assert Stigmergy(wait_ticks=np.int64(50), weight=np.float32(0.5)).weight == 0.5
    with pytest.raises(TypeError, match="weight"):
        Stigmergy(weight=np.bool_(True))


# --------------------------------------------------------------- convergence
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize(
    ("rho_a", "rho_b", "better"), [(0.9, 0.1, "A"), (0.1, 0.9, "B")], ids=["A-better", "B-better"]
)
@pytest.mark.parametrize("strategy", STRATEGIES)
def test_converges_to_the_better_zone(
    strategy: str, rho_a: float, rho_b: float, better: str, seed: int
) -> None:
    res = run_episode(
        strategy, seed=seed, n_robots=SIZE[strategy], comm_range=0.8, rho_a=rho_a, rho_b=rho_b
    )
    assert res.converged and res.consensus == better and res.correct
    assert res.convergence_time_s is not None and res.convergence_time_s < 1000.0


def test_run_episode_refuses_what_it_would_ignore() -> None:
    with pytest.raises(TypeError, match="policy_params"):
        run_episode(make("stigmergy"), policy_params={"weight": 0.5}, max_cycles=5)
    with pytest.raises(TypeError, match="env"):
        run_episode("stigmergy", env=SwarmDecisionEnv(n_robots=3), n_robots=3)


def test_same_seed_same_episode() -> None:
    a = run_episode("stigmergy", seed=4, n_robots=10, max_cycles=400)
    b = run_episode("stigmergy", seed=4, n_robots=10, max_cycles=400)
    strip = ("wall_time_s",)
    assert {k: v for k, v in a.as_dict().items() if k not in strip} == {
        k: v for k, v in b.as_dict().items() if k not in strip
    }


# --------------------------------------------------------------- decentralisation
def _observation_history(strategy: str, n: int, ticks: int) -> list[np.ndarray]:
    env = SwarmDecisionEnv(n_robots=n, comm_range=0.8)
    policy = NoConsensus(make(strategy))  # keeps the episode going
    step = env.reset_batch(seed=3)
    policy.reset(env.possible_agents, env.layout, seed=3)
    history = [step.observations.copy()]
    for _ in range(ticks):
        step = env.step_batch(policy.act(step.observations))
        history.append(step.observations.copy())
    return history


@pytest.mark.parametrize("strategy", STRATEGIES)
def test_a_robots_action_depends_only_on_its_own_observations(strategy: str) -> None:
    n, j, other = 12, 1, 0
    history = _observation_history(strategy, n, 700)
    env = SwarmDecisionEnv(n_robots=n)
    plain, perturbed = make(strategy), make(strategy)
    for p in (plain, perturbed):
        p.reset(env.possible_agents, env.layout, seed=3)
    rng = np.random.default_rng(0)
    j_changed = False
    others = np.arange(n) != j
    for t, obs in enumerate(history):
        bent = obs.copy()
        # Robot j sees another robot's world (a valid observation history), plus noise.
        bent[j] = history[(t + 37) % len(history)][other]
        bent[j, env.layout.slices["proximity"]] = rng.random(8) * 0.5
        a, b = plain.act(obs), perturbed.act(bent)
        for name in ACTION_FIELDS:
            np.testing.assert_array_equal(getattr(a, name)[others], getattr(b, name)[others], name)
            j_changed |= not np.array_equal(getattr(a, name)[j], getattr(b, name)[j])
    assert j_changed, "the perturbation should change robot j's own actions"


class Spy(SwarmPolicy):
    """Wraps a strategy and records every argument the evaluator hands it."""

    name = "spy"

    def __init__(self, inner: SwarmPolicy) -> None:
        super().__init__()
        self.inner = inner
        self.calls: list[tuple[str, tuple, dict]] = []

    def reset(self, agents: Any, layout: Any, seed: Any = None) -> None:
        self.calls.append(("reset", (agents, layout, seed), {}))
        super().reset(agents, layout, seed)
        self.inner.reset(agents, layout, seed)

    def act(self, observations: Any) -> SwarmAction:
        self.calls.append(("act", (observations,), {}))
        return self.inner.act(observations)


class NoConsensus(Spy):
    """A strategy whose declared opinions never all agree (the episode runs on)."""

    def act(self, observations: Any) -> SwarmAction:
        action = self.inner.act(observations)
        action.opinion = np.arange(len(action.opinion)) % 2 + 1
        return action


def _holds_env_state(value: Any, depth: int = 0) -> bool:
    from swarm_decision_env.config.env_config import EnvConfig
    from swarm_decision_env.env.parallel_env import BatchStep
    from swarm_decision_env.world.simulator import World

    if isinstance(value, SwarmDecisionEnv | World | EnvConfig | BatchStep):
        return True
    if depth > 3:
        return False
    if isinstance(value, dict):
        return any(_holds_env_state(v, depth + 1) for v in value.values())
    if isinstance(value, list | tuple):
        return any(_holds_env_state(v, depth + 1) for v in value)
    if hasattr(value, "__dict__") and not isinstance(value, type):
        return any(_holds_env_state(v, depth + 1) for v in vars(value).values())
    return False


@pytest.mark.parametrize("strategy", STRATEGIES)
def test_the_policy_only_ever_receives_observations(strategy: str) -> None:
    for method, params in (("act", ["observations"]), ("reset", ["agents", "layout", "seed"])):
        sig = inspect.signature(getattr(make(strategy), method))
        assert list(sig.parameters) == params
    spy = Spy(make(strategy))
    run_episode(spy, seed=0, n_robots=9, max_cycles=300)
    kinds = [c[0] for c in spy.calls]
    assert kinds[0] == "reset" and set(kinds[1:]) == {"act"}
    agents, layout, seed = spy.calls[0][1]
    assert all(isinstance(a, str) for a in agents) and isinstance(layout, ObservationLayout)
    assert isinstance(seed, int)
    for _, (obs,), _ in spy.calls[1:]:
        assert isinstance(obs, np.ndarray) and obs.dtype == np.float32
        assert obs.shape == (9, layout.size)
    assert not _holds_env_state(spy.inner), "the policy must not keep the env or its state"


@pytest.mark.parametrize("strategy", STRATEGIES)
def test_predict_on_pettingzoo_dicts_matches_act_on_arrays(strategy: str) -> None:
    env = swarm_decision_v0.parallel_env(n_robots=9, comm_range=0.8)
    observations, _ = env.reset(seed=5)
    agents = env.possible_agents
    on_dicts, on_arrays = make(strategy), make(strategy)
    for p in (on_dicts, on_arrays):
        p.reset(agents, env.unwrapped.layout, seed=5)
    for _ in range(300):
        actions, _ = on_dicts.predict(observations)
        expected = on_arrays.act(np.stack([observations[a] for a in agents]))
        for name in ACTION_FIELDS:
            got = np.stack([np.asarray(actions[a][name]).reshape(-1) for a in agents])
            want = np.asarray(getattr(expected, name), np.float64).reshape(len(agents), -1)
            np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-7, err_msg=name)
        observations, _, _, _, _ = env.step(actions)
        if not env.agents:
            break


@pytest.mark.parametrize("strategy", [*STRATEGIES, "random"])
def test_predict_before_reset_says_so(strategy: str) -> None:
    observations, _ = swarm_decision_v0.parallel_env(n_robots=3).reset(seed=0)
    with pytest.raises(RuntimeError, match="reset"):
        make(strategy).predict(observations)


# --------------------------------------------------------------- avoidance counter
@pytest.mark.parametrize("strategy", STRATEGIES)
def test_avoidance_counter_agrees_with_the_env(strategy: str) -> None:
    env = SwarmDecisionEnv(n_robots=24, comm_range=0.8)
    policy = make(strategy)
    step = env.reset_batch(seed=1)
    policy.reset(env.possible_agents, env.layout, seed=1)
    env_count = np.zeros(24, np.int64)
    for _ in range(600):
        env_count += step.avoiding  # the flags of the observation handed to act
        action = policy.act(step.observations)
        np.testing.assert_array_equal(policy.last_avoiding, step.avoiding)
        step = env.step_batch(action)
        if step.episode is not None:
            break
    assert env_count.sum() > 0
    np.testing.assert_array_equal(policy.avoid_ticks, env_count)


# --------------------------------------------------------------- Honey Bee rules
def _honey_bee_wait(
    robot_id: int, zone: int, heard: dict[int, tuple[int, float]], when: str = "always"
) -> tuple[HoneyBee, list[SwarmAction]]:
    """Sample in ``zone`` (belief 0.75), then wait in the nest hearing ``heard``."""
    hb = HoneyBee()
    layout = one_robot(hb, robot_id)
    sample_and_return(hb, layout, zone)
    count = [heard.get(1, (0, 0.0))[0], heard.get(2, (0, 0.0))[0]]
    mean = [heard.get(1, (0, 0.0))[1], heard.get(2, (0, 0.0))[1]]
    seq = []
    for t in range(77):  # timer t + 1: the decision at int(100 b) + 1 = 76, then a follower
        on = when == "always" or (when == "early" and t <= 45)
        seq.append(
            observation(
                layout, radio_count=count if on else (0, 0), radio_mean=mean if on else (0, 0)
            )
        )
    return hb, record(hb, seq)


def test_honey_bee_broadcasts_its_belief_for_100_times_belief_ticks() -> None:
    hb, actions = _honey_bee_wait(0, 1, {})
    tags = np.array([a.broadcast[0] for a in actions])
    # Broadcasts at timer 1 .. int(100 * 0.75) + 1, the decision tick included, tagged A.
    assert (tags[:76] == 1).all() and tags[76] == 0
    np.testing.assert_allclose([a.belief[0] for a in actions[:76]], 0.75)
    assert hb.zone[0] == 1 and hb.cycles[0] == 1


def test_honey_bee_switches_when_the_other_zone_is_heard_better() -> None:
    hb, actions = _honey_bee_wait(0, 1, {2: (2, 0.9)})
    assert hb.zone[0] == 2 and actions[-1].opinion[0] == 2


def test_honey_bee_listens_only_in_the_last_40_percent() -> None:
    # L = int(40 * 0.75) = 30: it starts listening at timer 46 and counts what it hears
    # from timer 47 to the decision at 76 (30 ticks), earlier ones not.
    hb, _ = _honey_bee_wait(0, 1, {2: (2, 0.9)}, when="early")
    assert hb.zone[0] == 1


def test_honey_bee_hears_the_first_tick_of_its_listen_window() -> None:
    hb = HoneyBee()
    layout = one_robot(hb, 0)
    sample_and_return(hb, layout, 1)
    heard = observation(layout, radio_count=(0, 2), radio_mean=(0, 0.9))
    seq = [heard if t == 46 else observation(layout) for t in range(77)]  # timer 47 only
    record(hb, seq)
    assert hb.zone[0] == 2


def test_honey_bee_timer_freezes_while_it_steers_back_from_a_zone() -> None:
    hb = HoneyBee()
    layout = one_robot(hb, 0)
    sample_and_return(hb, layout, 1)
    record(hb, [observation(layout) for _ in range(10)])
    assert hb.timer[0] == 10
    away = record(hb, [observation(layout, beacon=1) for _ in range(5)])
    assert hb.timer[0] == 11  # the tick it drifts in still counts, then it is a nester
    assert [a.broadcast[0] for a in away] == [1, 0, 0, 0, 0]
    assert all(a.move[0, 0] < 0 for a in away[1:])  # antiphototaxis: the light is ahead
    record(hb, [observation(layout), observation(layout)])  # back: no move, then timer 12
    assert hb.timer[0] == 12


def test_honey_bee_counts_its_own_belief_and_keeps_on_ties() -> None:
    hb, _ = _honey_bee_wait(0, 1, {2: (1, 0.75)})  # 0.75 vs own 0.75: a tie keeps A
    assert hb.zone[0] == 1
    hb, _ = _honey_bee_wait(0, 1, {2: (1, 0.7)})  # no A heard: own 0.75 > 0.7, keeps A
    assert hb.zone[0] == 1
    hb, _ = _honey_bee_wait(1, 2, {1: (2, 0.7)})  # same for a B robot
    assert hb.zone[0] == 2
    hb, _ = _honey_bee_wait(1, 2, {1: (2, 0.8), 2: (1, 0.7)})  # B: (0.7 k + 0.75) / (k + 1) < 0.8
    assert hb.zone[0] == 1


def test_honey_bee_even_ids_start_on_a_odd_on_b() -> None:
    hb = HoneyBee()
    hb.reset([f"robot_{i}" for i in (4, 7, 0, 3)], ObservationLayout(keys=2, n_robots=4))
    np.testing.assert_array_equal(hb.zone, [1, 2, 1, 2])


# --------------------------------------------------------------- Stigmergy rules
def _stigmergy_wait(
    stig_at_45: tuple, stig_at_end: tuple, **params: Any
) -> tuple[Stigmergy, list[SwarmAction]]:
    """Wait timer t + 1 for t in 0..50: the put at timer 46, the decision at timer 51."""
    st = Stigmergy(**params)
    layout = one_robot(st, 0)  # zone A
    sample_and_return(st, layout, 1)
    seq = [observation(layout, stig=stig_at_45 if t <= 45 else stig_at_end) for t in range(51)]
    return st, record(st, seq)


def test_stigmergy_updates_its_zone_at_timer_46_with_weight_09() -> None:
    st, actions = _stigmergy_wait((0.5, 0.2), (0.725, 0.2))
    puts = [t for t, a in enumerate(actions) if a.put.any()]
    assert puts == [45]
    a = actions[45]
    assert a.put[0].tolist() == [True, False] and a.get[0, 0]
    np.testing.assert_allclose(a.put_value[0, 0], 0.5 + 0.9 * (0.75 - 0.5))
    assert actions[50].get[0].tolist() == [True, True]  # the decision gets both
    assert all(a.broadcast[0] == 0 for a in actions)
    assert st.zone[0] == 1


def test_stigmergy_unknown_aggregate_reads_zero() -> None:
    _, actions = _stigmergy_wait((None, None), (0.675, None))
    np.testing.assert_allclose(actions[45].put_value[0, 0], 0.9 * 0.75)


def test_stigmergy_follows_the_larger_aggregate() -> None:
    st, _ = _stigmergy_wait((0.5, 0.2), (0.3, 0.6))
    assert st.zone[0] == 2


def test_stigmergy_tie_keeps_the_zone_unless_the_reference_bug_is_asked_for() -> None:
    st, actions = _stigmergy_wait((0.5, 0.5), (0.5, 0.5))
    assert st.zone[0] == 1 and actions[-1].opinion[0] == 1
    st, actions = _stigmergy_wait((0.5, 0.5), (0.5, 0.5), tie_leaves_no_group=True)
    assert st.zone[0] == 0 and actions[-1].opinion[0] == 0
    layout = st.layout
    for _ in range(51):  # waits W_T again in the nest, decides once the aggregates differ
        st.act(observation(layout, stig=(0.3, 0.6)))
    assert st.zone[0] == 2


# --------------------------------------------------------------- Division of Labor rules
def test_division_of_labor_roles_follow_id_mod_3() -> None:
    dol = DivisionOfLabor()
    dol.reset([f"robot_{i}" for i in range(6)], ObservationLayout(keys=2, n_robots=6))
    np.testing.assert_array_equal(dol.zone, [1, 2, 0, 1, 2, 0])


@pytest.mark.parametrize("first_put_zero", [False, True])
def test_division_of_labor_sampler_puts_every_s_t_samples(first_put_zero: bool) -> None:
    dol = DivisionOfLabor(first_put_zero=first_put_zero)
    layout = one_robot(dol, 0)  # samples zone A
    # The arrival tick follows the light; the 50 samples come after it.
    actions = record(dol, [observation(layout, beacon=1, ground=GROUND) for _ in range(51)])
    assert [t for t, a in enumerate(actions) if a.put.any()] == [50]
    first = actions[50]
    assert first.put[0].tolist() == [True, False] and first.get[0].tolist() == [True, True]
    # Its own estimate x = 0 + 0.9 (0.75 - 0); the quirk skips the update while the key
    # is unknown locally, so the first put is 0.0.
    x = 0.0 if first_put_zero else 0.675
    np.testing.assert_allclose(first.put_value[0, 0], x)
    assert first.opinion[0] == 1  # x >= the unknown other aggregate (0.0): its own zone
    # The sampler's estimate is its own, whatever the replica holds for its key (0.5).
    seq = [observation(layout, beacon=1, ground=GROUND, stig=(0.5, 0.3)) for _ in range(50)]
    second = record(dol, seq)[-1]
    np.testing.assert_allclose(second.put_value[0, 0], x + 0.9 * (0.75 - x))
    assert second.opinion[0] == 1
    seq = [observation(layout, beacon=1, ground=GROUND, stig=(0.5, 0.95)) for _ in range(50)]
    assert record(dol, seq)[-1].opinion[0] == 2  # the other zone's aggregate is larger


def test_division_of_labor_networker_reads_every_tick_and_holds_the_larger() -> None:
    dol = DivisionOfLabor()
    layout = one_robot(dol, 2)
    a = dol.act(observation(layout))
    assert a.get[0].tolist() == [True, True] and not a.put.any() and a.opinion[0] == 0
    assert dol.act(observation(layout, stig=(0.2, 0.6))).opinion[0] == 2
    assert dol.act(observation(layout, stig=(0.6, 0.6))).opinion[0] == 2  # tie keeps
    assert dol.act(observation(layout, stig=(0.7, 0.6))).opinion[0] == 1
    quirk = DivisionOfLabor(networker_tie_reset=True)
    layout = one_robot(quirk, 2)
    assert quirk.act(observation(layout, stig=(0.2, 0.6))).opinion[0] == 2
    assert quirk.act(observation(layout, stig=(0.6, 0.6))).opinion[0] == 0  # tie resets


def test_run_episode_hands_the_env_policy_quirks_to_the_strategy() -> None:
    from swarm_decision_env.baselines.registry import quirk_params

    assert quirk_params("division_of_labor", {"first_put_zero", "light_index"}) == {
        "first_put_zero": True
    }
    assert quirk_params("honey_bee", {"first_put_zero", "networker_tie_reset"}) == {}
    study = run_episode("division_of_labor", seed=0, n_robots=6, max_cycles=200, profile="study")
    explicit = run_episode(
        "division_of_labor", seed=0, n_robots=6, max_cycles=200,
        quirks=("first_put_zero", "keep_local_on_equal", "light_index", "networker_tie_reset",
                "proximity_inside_miss"),
    )  # fmt: skip
    assert study.as_dict() | {"wall_time_s": 0, "env_kwargs": {}} == explicit.as_dict() | {
        "wall_time_s": 0, "env_kwargs": {}
    }


def test_division_of_labor_networkers_stay_in_the_nest_and_samplers_in_their_zone() -> None:
    env = SwarmDecisionEnv(n_robots=24, comm_range=0.8, max_cycles=1500)
    policy = NoConsensus(make("division_of_labor"))
    step = env.reset_batch(seed=2)
    policy.reset(env.possible_agents, env.layout, seed=2)
    role = policy.inner.ids % 3
    zones = []
    while step.episode is None:
        step = env.step_batch(policy.act(step.observations))
        zones.append(step.zone.copy())
    # A robot knows its zone only from the beacons, heard from y = +-1.0 to +-1.07 on, and
    # turns back with a soft turn: the ground-truth zone edge is crossed by about 0.1 m.
    late = np.array(zones[500:])
    assert (late[:, role == 2] == 0).mean() > 0.8  # diffusing freely: about 0.5
    assert (late[:, role == 0] == 1).mean() > 0.8  # about 0.25
    assert (late[:, role == 1] == 2).mean() > 0.8
