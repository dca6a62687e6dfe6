"""Determinism over many ticks: the same seed replays the same episode, in any process.

PettingZoo's ``parallel_seed_test`` stops after one step; this one runs 500
ticks of seeded random actions through the dict API with every source of
randomness switched on (Bernoulli floor draws, packet loss, random puts,
gets and broadcasts) and compares every observation, reward, flag and info.
Each tick is reduced to a SHA-256 digest of a canonical encoding, so a
mismatch reports the first tick that differs. The same rollout also runs in
two fresh interpreters with different ``PYTHONHASHSEED`` (this file is the
script: ``python tests/test_env_determinism.py SEED TICKS``). A shorter
rollout at N = 150 covers the large swarm (PettingZoo's own seed checker
runs at N <= 20 only, see ``test_env_api.py``).
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from typing import Any

import numpy as np

from swarm_decision_env import swarm_decision_v0

TICKS = 500
ENV_KWARGS: dict[str, Any] = {"n_robots": 20, "comm_range": 0.8, "packet_loss": 0.2}
LARGE_KWARGS: dict[str, Any] = {"n_robots": 150, "comm_range": 1.2, "packet_loss": 0.2}


def _canon(x: Any, h: Any) -> None:
    """Feed an unambiguous encoding of ``x`` to the hash ``h``."""
    if isinstance(x, dict):
        h.update(b"{")
        for key in sorted(x):
            h.update(repr(key).encode())
            _canon(x[key], h)
        h.update(b"}")
    elif isinstance(x, np.ndarray):
        h.update(f"a{x.dtype.str}{x.shape}".encode())
        h.update(np.ascontiguousarray(x).tobytes())
    elif isinstance(x, np.generic):
        _canon(x.item(), h)
    elif isinstance(x, bool) or x is None:
        h.update(repr(x).encode())
    elif isinstance(x, float):
        h.update(b"f" + x.hex().encode())
    elif isinstance(x, int | str):
        h.update(f"{type(x).__name__}{x!r}".encode())
    elif isinstance(x, list | tuple):
        h.update(b"[")
        for item in x:
            _canon(item, h)
        h.update(b"]")
    else:
        raise TypeError(f"cannot hash {type(x).__name__} {x!r}")


def random_actions(rng: np.random.Generator, agents: list[str], keys: int) -> dict[str, dict]:
    """Per-robot action dicts drawn from ``rng``, each inside the robot's action space.

    Drawn for all robots at once: sampling the Dict space robot by robot costs
    six times the env step and would dominate the test's run time.
    """
    n = len(agents)
    move = rng.uniform(-1.0, 1.0, (n, 2)).astype(np.float32)
    broadcast = rng.integers(0, 3, n)
    belief = rng.random((n, 1), dtype=np.float32)
    put = (rng.random((n, keys)) < 0.2).astype(np.int8)
    put_value = rng.random((n, keys), dtype=np.float32)
    get = (rng.random((n, keys)) < 0.2).astype(np.int8)
    opinion = rng.integers(0, 3, n)
    return {
        agent: {
            "move": move[i],
            "broadcast": int(broadcast[i]),
            "belief": belief[i],
            "put": put[i],
            "put_value": put_value[i],
            "get": get[i],
            "opinion": int(opinion[i]),
        }
        for i, agent in enumerate(agents)
    }


def rollout(seed: int, ticks: int = TICKS, env_kwargs: dict[str, Any] | None = None) -> list[str]:
    """Run one episode with seeded random actions; return one digest per tick."""
    env = swarm_decision_v0.parallel_env(**(ENV_KWARGS if env_kwargs is None else env_kwargs))
    observations, infos = env.reset(seed=seed)
    rng = np.random.default_rng(1000)  # the same actions for every env seed
    h = hashlib.sha256()
    _canon([observations, infos], h)
    digests = [h.hexdigest()]
    for _ in range(ticks):
        assert env.agents, "the episode ended early"
        actions = random_actions(rng, env.agents, env.config.stigmergy_keys)
        h = hashlib.sha256()
        _canon(list(env.step(actions)), h)
        digests.append(h.hexdigest())
    return digests


def _first_difference(a: list[str], b: list[str]) -> int | None:
    return next((t for t, (x, y) in enumerate(zip(a, b, strict=True)) if x != y), None)


def test_same_seed_same_episode() -> None:
    one = rollout(seed=7)
    two = rollout(seed=7)
    assert _first_difference(one, two) is None


def test_same_seed_same_episode_at_n150() -> None:
    one = rollout(seed=7, ticks=150, env_kwargs=LARGE_KWARGS)
    two = rollout(seed=7, ticks=150, env_kwargs=LARGE_KWARGS)
    assert _first_difference(one, two) is None
    other = rollout(seed=8, ticks=5, env_kwargs=LARGE_KWARGS)
    assert all(x != y for x, y in zip(one, other, strict=False))


def test_other_seed_other_episode() -> None:
    one = rollout(seed=7, ticks=50)
    other = rollout(seed=8, ticks=50)
    assert one[0] != other[0]  # placement differs from the reset on
    assert all(x != y for x, y in zip(one, other, strict=True))


def test_reset_with_the_same_seed_replays() -> None:
    env = swarm_decision_v0.parallel_env(**ENV_KWARGS)
    first, _ = env.reset(seed=3)
    env.step({a: env.action_space(a).sample() for a in env.agents})
    again, _ = env.reset(seed=3)
    for agent in first:
        np.testing.assert_array_equal(first[agent], again[agent])


def test_same_seed_same_episode_across_processes() -> None:
    ticks = 200
    script = os.path.abspath(__file__)
    procs = [
        subprocess.Popen(
            [sys.executable, script, "7", str(ticks)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, "PYTHONHASHSEED": hash_seed},
        )
        for hash_seed in ("1", "2")
    ]
    outputs = []
    for proc in procs:
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
        outputs.append(out.split())
    here = rollout(seed=7, ticks=ticks)
    assert len(outputs[0]) == ticks + 1
    assert _first_difference(outputs[0], outputs[1]) is None
    assert _first_difference(outputs[0], here) is None


if __name__ == "__main__":
    print("\n".join(rollout(int(sys.argv[1]), int(sys.argv[2]))))
