"""Native memory stays flat over many resets (pymunk's batch buffers are recycled)."""

from __future__ import annotations

import gc
import sys

import pytest

from swarm_decision_env import swarm_decision_v0


def _rss_mib() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/statm")
def test_2000_resets_grow_rss_by_less_than_2_mib() -> None:
    # N = 40: the leak this guards against was ~5.5 KiB per reset there (11 MiB in 2,000).
    env = swarm_decision_v0.parallel_env(n_robots=40)
    for seed in range(100):  # warm up: allocator pools, numba caches
        env.reset(seed=seed)
    gc.collect()
    before = _rss_mib()
    for seed in range(2000):
        env.reset(seed=seed)
    gc.collect()
    assert _rss_mib() - before < 2.0
