"""Built-in sweeps: ``paper``, ``paper-study``, ``quick``, ``smoke``, ``scenarios``, ``learned``."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

from swarm_decision_env.core.constants import STRATEGIES, STUDY_RANGES, STUDY_SIZES
from swarm_decision_env.study.spec import MapSpec, PolicyEntry, SpecError, SweepSpec

HB_SIZES = list(STUDY_SIZES["honey_bee"])
DOL_SIZES = list(STUDY_SIZES["division_of_labor"])
PAPER_RANGES = list(STUDY_RANGES)
PRESETS = ("paper", "paper-study", "quick", "smoke", "scenarios", "learned")
SCENARIO_SIZES = [20, 60]
STUBBORN_SHARES = [0.0, 0.05, 0.1, 0.2]
SWAP = "200:0.1:0.9"  # the sites swap qualities at t = 200 s, after every strategy's consensus
CRASHES = "crash:0.1@10"  # 10 % of the swarm crashes at t = 10 s, in the middle of the decision
SCENARIO_VARIANTS: dict[str, dict[str, Any]] = {
    "stubborn": {"stubborn_share": STUBBORN_SHARES},
    "swap": {"site_changes": SWAP},
    "crash": {"failures": CRASHES},
}
"""The ``scenarios`` preset's variants: label suffix -> the env keywords it adds."""
LEARNED_SIZES = [6, 20, 60, 150]
LEARNED_MODEL = "ppo_scale"  # training/models/<name>/model.zip
HARD = {"rho_a": 0.4, "rho_b": 0.6}  # the hard contrast, the better site on B (label suffix .hard)
"""The ``learned`` preset's second quality setting: a close contrast with zone B the better."""


def _study(name: str, seeds: int, hb: list[int], dol: list[int], ranges: list[float],
           env: dict[str, Any]) -> SweepSpec:
    return SweepSpec(
        name=name,
        policies=(
            PolicyEntry("honey_bee", env={"n_robots": hb}),
            PolicyEntry("stigmergy", env={"n_robots": hb}),
            PolicyEntry("division_of_labor", env={"n_robots": dol}),
        ),
        env={"comm_range": ranges, **env},
        seeds=tuple(range(seeds)),
        maps=MapSpec(),
    )


def preset(name: str) -> SweepSpec:
    """Return a built-in sweep.

    - ``paper``: the study's grid (docs/environment.md): Honey Bee and
      Stigmergy over N in {2, ..., 150}, Division of Labor over
      N in {3, ..., 150}, R in {0.4, 0.8, 1.2}, 30 seeds, the full 6000 s
      limit and every other keyword at its reference default: 2,970 episodes.
    - ``paper-study``: the same grid under ``profile="study"`` (every quirk
      of the study's own stack on, docs/quirks.md): the study's world with
      its bugs, to compare with ``paper`` on the corrected one.
    - ``quick``: a few minutes on 2 cores: N in {4, 20, 60, 120}
      (DoL {6, 24, 60, 120}), R in {0.4, 1.2}, 3 seeds, limit 600 s
      (6,000 ticks, a tenth of the study's): 72 episodes.
    - ``smoke``: seconds, for CI: N in {2, 4} (DoL {3, 6}), R = 0.8, 1 seed,
      200 ticks.
    - ``learned``: the shipped learned policy (``training/models/ppo_scale``)
      as a fourth strategy beside the study's three, at N in {6, 20, 60, 150},
      R in {0.4, 0.8, 1.2}, 20 seeds, at the default qualities (label
      ``<strategy>``) and at the hard contrast rho = (0.4, 0.6), the better
      site on B (``<strategy>.hard``); limit 1200 s, the fast physics
      backend: 1,920 episodes (docs/training.md).
    - ``scenarios``: the three strategies beyond the study
      (docs/scenarios.md) at N in {20, 60}, R = 0.8, 6 seeds, limit 900 s:
      stubborn shares {0, 5, 10, 20 %} (label ``<strategy>.stubborn``), the
      sites swapping qualities at 200 s (``<strategy>.swap``) and 10 % of
      the robots crashing at 10 s (``<strategy>.crash``): 216 episodes.

    Raises:
        SpecError: For an unknown preset name.
    """
    if name == "paper":
        return _study("paper", 30, HB_SIZES, DOL_SIZES, PAPER_RANGES,
                      {"max_cycles": 60_000})
    if name == "paper-study":
        return _study("paper-study", 30, HB_SIZES, DOL_SIZES, PAPER_RANGES,
                      {"max_cycles": 60_000, "profile": "study"})
    if name == "quick":
        return _study("quick", 3, [4, 20, 60, 120], [6, 24, 60, 120], [0.4, 1.2],
                      {"max_cycles": 6_000})
    if name == "smoke":
        return _study("smoke", 1, [2, 4], [3, 6], [0.8], {"max_cycles": 200})
    if name == "scenarios":
        return _scenarios()
    if name == "learned":
        return _learned()
    raise SpecError(f"unknown preset {name!r}; presets: {PRESETS}")


def _scenarios() -> SweepSpec:
    policies = tuple(
        PolicyEntry(strategy, label=f"{strategy}.{variant}", env=dict(env))
        for strategy in STRATEGIES
        for variant, env in SCENARIO_VARIANTS.items()
    )
    return SweepSpec(
        name="scenarios",
        policies=policies,
        env={"n_robots": SCENARIO_SIZES, "comm_range": 0.8, "max_cycles": 9_000},
        seeds=tuple(range(6)),
    )



def shipped_model(name: str = LEARNED_MODEL) -> Path:
    """Return the path of a shipped model, ``training/models/<name>/model.zip``.

    Found through the installed ``swarm_decision_env.training`` package
    without importing it (no torch needed to build the spec).
    """
    spec = importlib.util.find_spec("swarm_decision_env.training")
    if spec is None or not spec.submodule_search_locations:
        raise SpecError("the learned preset needs the swarm_decision_env.training package")
    return Path(list(spec.submodule_search_locations)[0]) / "models" / name / "model.zip"


def _learned() -> SweepSpec:
    path = shipped_model()
    if not path.is_file():
        raise SpecError(f"the learned preset's model {path} is missing (a shipped model)")
    model = {"path": str(path)}
    policies = []
    for suffix, env in (("", {}), (".hard", HARD)):
        for strategy in STRATEGIES:
            policies.append(PolicyEntry(strategy, label=f"{strategy}{suffix}", env=dict(env)))
        policies.append(PolicyEntry("learned", label=f"learned{suffix}", params=model,
                                    env=dict(env)))  # fmt: skip
    return SweepSpec(
        name="learned",
        policies=tuple(policies),
        env={"n_robots": LEARNED_SIZES, "comm_range": PAPER_RANGES, "max_cycles": 12_000,
             "physics": "fast"},  # fmt: skip
        seeds=tuple(range(20)),
    )
