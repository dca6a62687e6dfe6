"""Native memory stays flat over many resets (pymunk's batch buffers are recycled)."""

from __future__ import annotations

import subprocess
import sys

import pytest

# In a fresh process: the suite's own allocations would blur a 2 MiB budget.
MEASURE = """
import gc
from swarm_decision_env import swarm_decision_v0

def rss_mib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20

env = swarm_decision_v0.parallel_env(n_robots=40)
for seed in range(100):  # warm up: allocator pools, kernels loaded
    env.reset(seed=seed)
gc.collect()
before = rss_mib()
for seed in range(2000):
    env.reset(seed=seed)
gc.collect()
print(rss_mib() - before)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/statm")
def test_2000_resets_grow_rss_by_less_than_2_mib() -> None:
    # N = 40: the leak this guards against was ~5.5 KiB per reset there (11 MiB in 2,000).
    out = subprocess.run(
        [sys.executable, "-c", MEASURE], capture_output=True, text=True, timeout=300, check=True
    )
    growth = float(out.stdout.strip().splitlines()[-1])
    assert growth < 2.0, f"RSS grew {growth:.2f} MiB over 2,000 resets"
