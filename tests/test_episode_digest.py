"""Default episodes stay bit-identical: stored digests of whole episodes.

Each case runs a fixed episode and reduces every tick (observations, rewards,
flags, infos, the episode summary) to one SHA-256 digest, compared with the
digest stored in ``tests/data/episode_digests.json``. The first six were taken
before the structure work (constants module, task layer, scenarios), in the
world without relaying beacons, which they pin; two more were taken when the
relay became the default. A refactor that changes any result by one bit
fails here. A deliberate change of the dynamics regenerates them with
``python tests/test_episode_digest.py --write`` and says why in its commit.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from swarm_decision_env import swarm_decision_v0
from swarm_decision_env.baselines import run_episode
from swarm_decision_env.config.scenario_config import SCENARIO_DEFAULTS
from swarm_decision_env.env.parallel_env import BatchStep

sys.path.insert(0, str(Path(__file__).parent))
from test_env_determinism import _canon, random_actions  # noqa: E402

DIGEST_FILE = Path(__file__).parent / "data" / "episode_digests.json"

BEFORE_RELAY = {"beacon_relay": False}
"""The world the first six digests were taken in: beacons that only tell robots their zone."""

# name -> (policy or "random", seed, env keywords, tick limit for "random")
CASES: dict[str, tuple[str, int, dict[str, Any]]] = {
    "random_n20_dict_api": ("random", 3, {"n_robots": 20, "packet_loss": 0.1, **BEFORE_RELAY}),
    "honey_bee_n12": (
        "honey_bee", 1, {"n_robots": 12, "comm_range": 0.8, "max_cycles": 1500, **BEFORE_RELAY},
    ),
    "stigmergy_n12": (
        "stigmergy", 2, {"n_robots": 12, "comm_range": 0.4, "max_cycles": 1500, **BEFORE_RELAY},
    ),
    "division_of_labor_n24": (
        "division_of_labor", 3,
        {"n_robots": 24, "comm_range": 1.2, "max_cycles": 1500, **BEFORE_RELAY},
    ),
    "division_of_labor_study_profile": (
        "division_of_labor", 4,
        {"n_robots": 12, "profile": "study", "max_cycles": 1500, **BEFORE_RELAY},
    ),
    "stigmergy_fast_physics": (
        "stigmergy", 5, {"n_robots": 20, "physics": "fast", "max_cycles": 1500, **BEFORE_RELAY},
    ),
    # Taken when the relaying beacons became the default:
    "stigmergy_relaying_beacons": (
        "stigmergy", 2, {"n_robots": 12, "comm_range": 0.4, "max_cycles": 1500},
    ),
    "division_of_labor_relaying_beacons": (
        "division_of_labor", 3, {"n_robots": 24, "comm_range": 1.2, "max_cycles": 1500},
    ),
}  # fmt: skip
RANDOM_TICKS = 300


def _random_digest(seed: int, kwargs: dict[str, Any]) -> str:
    env = swarm_decision_v0.parallel_env(**kwargs)
    h = hashlib.sha256()
    _canon(list(env.reset(seed=seed)), h)
    rng = np.random.default_rng(1000)
    for _ in range(RANDOM_TICKS):
        _canon(list(env.step(random_actions(rng, env.agents, env.config.stigmergy_keys))), h)
    _canon(env.state(), h)
    return h.hexdigest()


def _policy_digest(
    policy: str, seed: int, kwargs: dict[str, Any], ignore: tuple[str, ...] = ()
) -> str:
    h = hashlib.sha256()

    def record(step: BatchStep) -> None:
        _canon(
            [step.observations, step.rewards, step.terminated, step.truncated, step.avoiding,
             step.contact, step.conflicts, step.opinion, step.zone, step.position,
             step.heading, step.episode],
            h,
        )  # fmt: skip

    result = run_episode(policy, seed=seed, on_step=record, **kwargs)
    summary = _as_before(result.as_dict())
    for name in ignore:
        del summary["env_kwargs"][name]
    _canon(summary, h)
    return h.hexdigest()


def _as_before(result: dict[str, Any]) -> dict[str, Any]:
    """The result as the digests knew it: without the wall time, and without what came later.

    Keys added since the digests were taken (the scenario keywords at their
    defaults, ``beacon_relay`` when off, a ``scenario`` of None) are left out,
    so the digest certifies that every value that existed then is unchanged.
    """
    out = {k: v for k, v in result.items() if k != "wall_time_s"}
    if out.get("scenario", 0) is None:
        del out["scenario"]
    later = {**SCENARIO_DEFAULTS, "beacon_relay": False}
    out["env_kwargs"] = {
        k: v for k, v in out["env_kwargs"].items() if not (k in later and v == later[k])
    }
    return out


def episode_digest(name: str) -> str:
    """Return the digest of case ``name`` of :data:`CASES`."""
    policy, seed, kwargs = CASES[name]
    if policy == "random":
        return _random_digest(seed, kwargs)
    return _policy_digest(policy, seed, kwargs)


def _stored() -> dict[str, str]:
    return dict(json.loads(DIGEST_FILE.read_text()))


@pytest.mark.parametrize("name", sorted(CASES))
def test_episode_is_bit_identical_to_the_stored_digest(name: str) -> None:
    stored = _stored()
    assert name in stored, f"no stored digest for {name}: run this file with --write"
    assert episode_digest(name) == stored[name], (
        f"episode {name} differs from the digest stored before the structure work"
    )


def test_honey_bee_runs_bit_for_bit_the_same_with_relaying_beacons() -> None:
    """Honey Bee has no stigmergy: the relay changes nothing (without packet loss)."""
    policy, seed, kwargs = CASES["honey_bee_n12"]
    relaying = {**kwargs, "beacon_relay": True}
    assert _policy_digest(policy, seed, relaying, ignore=("beacon_relay",)) == _stored()[
        "honey_bee_n12"
    ]


def test_the_relay_changes_a_stigmergy_episode() -> None:
    assert _stored()["stigmergy_relaying_beacons"] != _stored()["stigmergy_n12"]


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        raise SystemExit("usage: python tests/test_episode_digest.py --write")
    digests = {n: episode_digest(n) for n in sorted(CASES)}
    DIGEST_FILE.write_text(json.dumps(digests, indent=1) + "\n")
    print(DIGEST_FILE.read_text())
