"""Scenarios beyond the study: site changes, failures, stubborn robots.

Robots stand where ``placed_env`` (conftest.py) puts them and, given the
idle action, stay there, so what each robot senses and hears is known
exactly; scripted opinions make consensus happen on a known tick.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from conftest import idle

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.spaces.actions import OPINION_A, OPINION_B
from swarm_decision_env.study.spec import config_hash
from swarm_decision_env.tasks.decision import DecisionTask
from swarm_decision_env.tasks.scenario_metrics import scenario_columns, scenario_row
from swarm_decision_env.tasks.scenarios import CRASHED, MOTOR, MUTE, ScenarioTask
from swarm_decision_env.world.comms.radio import TAG_A, TAG_B
from swarm_decision_env.world.comms.stigmergy import MSG_PUT

IN_A = (0.0, 1.5)  # zone A is y > 1
IN_B = (0.0, -1.5)
IDLE = {"move": np.zeros(2), "broadcast": 0, "belief": np.zeros(1), "put": np.zeros(2),
        "put_value": np.zeros(2), "get": np.zeros(2), "opinion": 0}  # fmt: skip


# --- keywords -------------------------------------------------------------------------------


def test_tuple_and_string_forms_give_the_same_canonical_config() -> None:
    a = EnvConfig(
        site_changes=((300, 0.1, 0.9), (600.0, 0.9, 0.1)), failures=(("crash", 0.1, 300),)
    )
    b = EnvConfig(site_changes="300:0.1:0.9+600:0.9:0.1", failures="crash:0.1@300")
    assert a.site_changes == b.site_changes == "300.0:0.1:0.9+600.0:0.9:0.1"
    assert a.failures == b.failures == "crash:0.1@300.0"
    assert EnvConfig(failures="mute:3@0").failures == "mute:3@0.0"  # an int is a count


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"site_changes": "300:0.1"}, "time_s:rho_a:rho_b"),
        ({"site_changes": "300:0.1:1.5"}, "rho_b=1.5"),
        ({"site_changes": "600:0.1:0.9+300:0.9:0.1"}, "must increase"),
        ({"site_changes": "7000:0.1:0.9"}, r"allowed \[0, 5999.9\] s"),
        ({"site_changes": "5999.95:0.1:0.9"}, "the start of the last tick"),  # tick 60000
        ({"failures": "crash:\u00b2@0"}, "failures amount"),
        ({"failures": "explode:1@0"}, "choose one of"),
        ({"failures": "crash:1.5@0"}, r"share is a float in \(0, 1\]"),
        ({"failures": "crash:0@0"}, "count is an int >= 1"),
        ({"failures": "crash:3"}, "kind:amount@time_s"),
        ({"stubborn_share": 1.0}, "stubborn_share"),
        ({"stubborn_opinion": "C"}, "stubborn_opinion"),
        ({"stubborn_put_period": 0}, "stubborn_put_period"),
        ({"n_robots": 4, "stubborn_share": 0.5, "failures": "crash:2@0"}, "at least one robot"),
        ({"stubborn_share": 0.1, "rho_a": 0.5, "rho_b": 0.5}, "needs rho_a != rho_b"),
    ],
)
def test_bad_scenario_keywords_name_the_field_and_range(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        EnvConfig(**kwargs)


def test_numpy_values_and_negative_zero_read_as_the_numbers_they_hold() -> None:
    a = EnvConfig(failures=(("crash", np.float64(0.1), np.int64(1)), ("mute", np.int64(2), 0)))
    assert a.failures == "crash:0.1@1.0+mute:2@0.0"
    assert EnvConfig(site_changes="-0.0:0.1:0.9").site_changes == "0.0:0.1:0.9"
    with pytest.raises(ValueError, match="site_changes"):
        EnvConfig(site_changes=((10**400, 0.1, 0.9),))


def test_bad_scenario_types_are_type_errors() -> None:
    with pytest.raises(TypeError, match="site_changes"):
        EnvConfig(site_changes=300)
    with pytest.raises(TypeError, match="failures"):
        EnvConfig(failures=(("crash", "1", 0.0),))


def test_the_study_task_runs_without_a_scenario_and_keys_stay_as_they_were() -> None:
    env = swarm_decision_v0.parallel_env()
    assert type(env.task) is DecisionTask
    assert isinstance(swarm_decision_v0.parallel_env(stubborn_share=0.1).task, ScenarioTask)
    # Defaults written out give the key of a sweep from before the scenario keywords.
    plain = config_hash("honey_bee", {}, {"n_robots": 6}, 0)
    explicit = config_hash(
        "honey_bee",
        {},
        {"n_robots": 6, "site_changes": "", "failures": (), "stubborn_share": 0},
        0,
    )
    assert plain == explicit
    assert config_hash("honey_bee", {}, {"n_robots": 6, "stubborn_share": 0.2}, 0) != plain


# --- site changes ---------------------------------------------------------------------------


@pytest.mark.parametrize("floor", ["bernoulli", "tiles"])
def test_a_site_change_fires_on_the_tick_that_starts_at_its_time(placed_env, floor: str) -> None:
    env = placed_env([IN_A, IN_B], rho_a=1.0, rho_b=0.0, site_changes="1.0:0.0:1.0", floor=floor)
    ground = []
    for _ in range(12):
        obs, _, _, _, infos = env.step({a: IDLE for a in env.agents})
        ground.append((obs["robot_0"][16:20].mean(), obs["robot_1"][16:20].mean()))
        assert infos["robot_0"]["fill_ratios"] == ((1.0, 0.0) if len(ground) <= 10 else (0.0, 1.0))
    # Ticks 0-9 (t = 0 ... 0.9 s) read the old floor, tick 10 (starting at t = 1.0 s) the new.
    assert ground[:10] == [(1.0, 0.0)] * 10
    assert ground[10:] == [(0.0, 1.0)] * 2
    assert env.task.better_zone() == OPINION_B


def _scripted(env, opinion_of_tick, ticks):
    """Step idle robots declaring ``opinion_of_tick(t)``; return the steps."""
    steps = []
    for t in range(ticks):
        action = idle(env)
        action.opinion[:] = opinion_of_tick(t)
        steps.append(env.step_batch(action))
        if steps[-1].episode is not None:
            break
    return steps


def test_reconvergence_time_on_a_constructed_case(placed_env) -> None:
    # A held from the start, the sites swap at t = 1 s (tick 10), B declared from tick 30:
    # the consensus on the new better site is complete at the end of tick 30, 2.1 s after.
    env = placed_env([(-1.0, 0.0), (0.0, 0.0), (1.0, 0.0)], site_changes="1:0.1:0.9")
    steps = _scripted(env, lambda t: OPINION_A if t < 30 else OPINION_B, 100)
    assert len(steps) == 31  # the early consensus on A did not end the episode
    ep = steps[-1].episode
    assert steps[-1].terminated and ep["correct"] is True and ep["consensus"] == "B"
    assert ep["convergence_time_s"] == pytest.approx(3.1)
    (change,) = ep["scenario"]["site_changes"]
    assert change["reconvergence_s"] == pytest.approx(2.1)
    declared = ep["scenario"]["declared_better"]  # once a second (t = 1, 2, 3 s), then tick 30
    assert declared == [1.0, 0.0, 0.0, 1.0]
    row = scenario_row(ep["scenario"])
    assert row["reconverged"] is True and row["reconvergence_s"] == pytest.approx(2.1)
    assert set(row) == set(scenario_columns())


def test_a_change_to_equal_sites_ends_on_any_consensus(placed_env) -> None:
    env = placed_env([(-1.0, 0.0), (1.0, 0.0)], site_changes="1:0.5:0.5")
    steps = _scripted(env, lambda t: OPINION_A, 100)
    assert len(steps) == 11 and steps[-1].terminated  # the change's tick ends it
    ep = steps[-1].episode
    assert ep["correct"] is None and ep["scenario"]["site_changes"][0]["reconvergence_s"] == 0.1
    row = scenario_row(ep["scenario"])
    assert row["reconverged"] is True and row["final_declared_better"] is None


def test_a_custom_tasks_info_reaches_every_robot() -> None:
    class Tagged(DecisionTask):
        def info(self) -> dict:
            return {"my_extra": 42}

    env = swarm_decision_v0.parallel_env(task=Tagged, n_robots=3)
    _, infos = env.reset(seed=0)
    assert all(info["my_extra"] == 42 and "role" not in info for info in infos.values())


def test_a_swarm_that_keeps_the_old_site_never_reconverges(placed_env) -> None:
    env = placed_env([(-1.0, 0.0), (1.0, 0.0)], site_changes="0.5:0.1:0.9", max_cycles=40)
    steps = _scripted(env, lambda t: OPINION_A, 100)
    assert len(steps) == 40 and steps[-1].truncated and not steps[-1].terminated
    ep = steps[-1].episode
    assert ep["consensus"] == "A" and ep["correct"] is False
    assert ep["convergence_time_s"] == pytest.approx(0.1)  # when that consensus formed
    assert ep["scenario"]["site_changes"][0]["reconvergence_s"] is None
    assert scenario_row(ep["scenario"])["reconverged"] is False


# --- failures -------------------------------------------------------------------------------


def _pair(placed_env, kind: str, **kwargs):
    env = placed_env([(-0.2, 0.0), (0.2, 0.0)], failures=f"{kind}:1@0.5", **kwargs)
    failed = int(env.task.victims[0][0])
    return env, failed, 1 - failed


def _talk_and_drive(env):
    action = idle(env)
    action.move[:, 0] = 1.0
    action.broadcast[:] = TAG_A
    action.belief[:] = 0.5
    return action


@pytest.mark.parametrize("kind", ["crash", "mute", "motor"])
def test_failed_robots_stop_moving_or_transmitting_from_their_tick(placed_env, kind: str) -> None:
    env, failed, healthy = _pair(placed_env, kind)
    moves, heard_by_healthy, heard_by_failed, sent = [], [], [], []
    for _ in range(10):
        before = env.world.positions.copy()
        obs = env.step_batch(_talk_and_drive(env)).observations
        count = env.layout.field(obs, "radio_count")[:, 0]
        moves.append(np.linalg.norm(env.world.positions - before, axis=1))
        heard_by_healthy.append(count[healthy])
        heard_by_failed.append(count[failed])
        sent.append(int(env.world.radio.outbox.bytes[failed]))
    code = {"crash": CRASHED, "mute": MUTE, "motor": MOTOR}[kind]
    assert env.task.failed[failed] == code and env.task.failed[healthy] == 0
    before, after = slice(0, 5), slice(5, 10)  # the failure starts with tick 5 (t = 0.5 s)
    assert all(m[failed] > 0.0 for m in moves[before])
    assert all(v == 1.0 for v in heard_by_healthy[before])
    still = kind in ("crash", "motor")
    quiet = kind in ("crash", "mute")
    # A robot whose wheels stop brakes within two ticks (the drive's force limit), then stands.
    assert all((m[failed] == 0.0) == still for m in moves[7:])
    assert all(m[healthy] > 0.0 for m in moves[after])
    assert all((v == 0.0) == quiet for v in heard_by_healthy[after])
    assert all((b == 0) == quiet for b in sent[after])
    # A crashed robot hears nothing either; a mute or motor-failed one still hears.
    assert all((v == 0.0) == (kind == "crash") for v in heard_by_failed[after])


def test_a_crashed_robot_keeps_its_opinion_and_leaves_the_vote(placed_env) -> None:
    env = placed_env([(-1.0, 0.0), (0.0, 0.0), (1.0, 0.0)], failures="crash:1@0.1")
    crashed = int(env.task.victims[0][0])
    # Tick 0: the crashed-to-be robot declares A, the others A and undecided; it crashes
    # with tick 1, from which everyone declares B: it stays on A, the voters agree on B.
    first = np.full(3, OPINION_A)
    first[(crashed + 1) % 3] = 0
    steps = _scripted(env, lambda t: first if t < 1 else OPINION_B, 10)
    assert len(steps) == 2
    assert env.task.roles()[crashed] == "crashed"
    assert steps[-1].opinion[crashed] == OPINION_A
    assert steps[-1].terminated and steps[-1].episode["consensus"] == "B"  # the voters agree
    assert steps[-1].episode["scenario"]["voters"] == 2


def test_failures_draw_their_robots_from_the_seed() -> None:
    def victims(seed: int) -> list[int]:
        env = swarm_decision_v0.parallel_env(n_robots=30, failures="crash:0.2@0+mute:2@1")
        env.reset(seed=seed)
        return np.sort(np.concatenate(env.task.victims)).tolist()

    assert victims(3) == victims(3)
    assert victims(3) != victims(4)
    assert len(victims(3)) == 8  # 6 crashed (20 % of 30) and 2 mute, all different robots


def test_the_scenario_draws_leave_the_placement_of_a_seed_alone() -> None:
    plain = swarm_decision_v0.parallel_env(n_robots=30)
    plain.reset(seed=9)
    scen = swarm_decision_v0.parallel_env(n_robots=30, stubborn_share=0.2, failures="crash:3@0")
    scen.reset(seed=9)
    np.testing.assert_array_equal(plain.world.positions, scen.world.positions)


# --- stubborn robots ------------------------------------------------------------------------


@pytest.mark.parametrize(("opinion", "zone"), [("worse", OPINION_B), ("better", OPINION_A),
                                               ("B", OPINION_B), ("A", OPINION_A)])  # fmt: skip
def test_a_stubborn_robots_messages_never_change(placed_env, opinion: str, zone: int) -> None:
    env = placed_env(
        [(-0.2, 0.0), (0.2, 0.0)], stubborn_share=0.4, stubborn_opinion=opinion,
        stubborn_put_period=5,
    )  # fmt: skip
    stubborn = int(np.flatnonzero(env.task.stubborn)[0])
    other = 1 - stubborn
    own = [1.0, 0.0] if zone == OPINION_A else [0.0, 1.0]
    rng = np.random.default_rng(0)
    for t in range(20):
        action = idle(env)  # the voter stays undecided: the episode goes on
        action.broadcast[stubborn] = rng.integers(0, 3)
        action.belief[stubborn] = rng.random()
        action.opinion[stubborn] = rng.integers(0, 3)
        action.put[stubborn] = rng.random(2) < 0.5
        action.put_value[stubborn] = rng.random(2)
        step = env.step_batch(action)
        out = env.world.radio.outbox
        assert step.opinion[stubborn] == zone
        if t % 5 == 0:  # a put tick: the PUTs of both keys take the packet
            assert out.bc_tag[stubborn] == 0
            np.testing.assert_array_equal(out.st_type[stubborn], [MSG_PUT, MSG_PUT])
            np.testing.assert_array_equal(out.st_value[stubborn], own)
        else:
            assert out.bc_tag[stubborn] == (TAG_A if zone == OPINION_A else TAG_B)
            assert out.bc_value[stubborn] == 1.0
            mean = env.layout.field(step.observations, "radio_mean")[other]
            assert mean[zone - 1] == pytest.approx(1.0)
    # Its replica, and the other robot's, hold its zone at 1.0 and the other at 0.0.
    np.testing.assert_array_equal(env.world.replicas.value[stubborn], own)
    np.testing.assert_array_equal(env.world.replicas.value[other], own)
    assert env.task.roles()[stubborn] == "stubborn"


def test_stubborn_robots_leave_the_vote(placed_env) -> None:
    env = placed_env([(-1.0, 0.0), (0.0, 0.0), (1.0, 0.0), (1.0, 0.5)], stubborn_share=0.25)
    steps = _scripted(env, lambda t: OPINION_A, 5)
    assert len(steps) == 1 and steps[0].terminated  # the three voters agree on tick 0
    assert steps[0].episode["correct"] is True
    assert steps[0].episode["scenario"]["stubborn"] == 1


# --- render, rows, determinism ---------------------------------------------------------------


def test_failed_and_stubborn_robots_are_drawn_distinctly(placed_env) -> None:
    from swarm_decision_env.env.rendering import ROLE_RINGS

    env = placed_env(
        [(-1.0, 0.0), (0.0, 0.0), (1.0, 0.0)], stubborn_share=0.34, failures="crash:1@0",
        render_mode="rgb_array",
    )  # fmt: skip
    env.step_batch(idle(env))
    img = env.render()
    for role in ("stubborn", "crashed"):
        colour = ROLE_RINGS[role]
        assert np.any(np.all(img == colour, axis=-1)), role
    assert not np.any(np.all(img == ROLE_RINGS["mute"], axis=-1))


def test_scenario_episodes_are_deterministic() -> None:
    from swarm_decision_env.baselines import run_episode

    kwargs = dict(n_robots=12, stubborn_share=0.1, failures="mute:1@2", max_cycles=400)
    a = run_episode("division_of_labor", seed=5, **kwargs)
    b = run_episode("division_of_labor", seed=5, **kwargs)
    assert a.scenario == b.scenario and a.ticks == b.ticks
    assert a.scenario is not None and a.scenario["stubborn"] == 1


def test_a_row_without_a_scenario_has_null_scenario_columns() -> None:
    row = scenario_row(None)
    assert set(row) == set(scenario_columns()) and all(v is None for v in row.values())


@pytest.mark.parametrize(
    "kwargs",
    [{"failures": "crash:1@1e308"}, {"site_changes": "1e308:0.1:0.9"},
     {"site_changes": ((1e308, 0.1, 0.9),)}, {"failures": "mute:1@inf"}],  # fmt: skip
    ids=["crash", "site-change", "site-change-tuple", "inf"],
)
def test_huge_event_times_are_refused_by_name(kwargs: dict[str, Any]) -> None:
    with pytest.raises(ValueError, match="time"):
        swarm_decision_v0.parallel_env(n_robots=6, **kwargs)


def test_a_failure_share_that_strikes_no_robot_is_refused() -> None:
    with pytest.raises(ValueError, match="strikes no robot of n_robots=10"):
        swarm_decision_v0.parallel_env(n_robots=10, failures="crash:0.01@0")
    swarm_decision_v0.parallel_env(n_robots=10, failures="crash:0.1@0")  # one robot
