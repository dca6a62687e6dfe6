"""Training throughput: robot-decisions per second of a PPO run, and where the time goes.

Two parts, in one process on this machine (quote ratios, not absolutes):

1. ``train``: a training run of ``--timesteps`` robot-decisions (default
   1,000,000) with the given config (default ``training/configs/ppo_scale.toml``),
   into a temporary folder; prints the wall time, robot-decisions per second
   and the split the run's ``timing.json`` records: rollouts (the env copies
   in their worker processes, features, the policy's forward pass) against
   PPO updates.
2. ``rollout``: inside a rollout, one env copy of each size of the config
   stepped in this process with random actions for ``--seconds`` seconds
   (configs in ``mode = "primitives"``), its time split between the env's
   own tick (``step_batch``: physics, sensors, radio, stigmergy, task), the
   on-board feature tracker
   (``Controller.observe`` and assembling the features) and decoding the
   decisions into env actions (``Controller.act``).

    python benchmarks/training_throughput.py [--config CFG] [--timesteps 1000000]
        [--parts train rollout] [--seconds 10]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from swarm_decision_env.env.parallel_env import SwarmDecisionEnv
from swarm_decision_env.training.config import TrainConfig
from swarm_decision_env.training.features import FeatureTracker
from swarm_decision_env.training.modes import Controller
from swarm_decision_env.training.wrappers import LearnableSwarmEnv

DEFAULT_CONFIG = Path(__file__).resolve().parent.parent / "training" / "configs" / "ppo_scale.toml"


def train_part(config: TrainConfig, timesteps: int) -> dict[str, Any]:
    """Train for ``timesteps`` into a temporary folder; return its timing."""
    from swarm_decision_env.training.train import TIMING_FILE, train

    with tempfile.TemporaryDirectory() as tmp:
        run = config.with_overrides([f"total_timesteps={timesteps}", f'out_dir="{tmp}/run"'])
        run.checkpoint_every = 0
        start = time.perf_counter()
        path = train(run)
        wall = time.perf_counter() - start
        timing = json.loads((path.parent / TIMING_FILE).read_text())
    timing["wall_with_setup_s"] = round(wall, 2)
    return timing


def _timed(cls: type, name: str, totals: dict[str, float], label: str) -> None:
    """Wrap ``cls.name`` so its wall time adds up in ``totals[label]`` (this process only)."""
    inner = getattr(cls, name)

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        try:
            return inner(*args, **kwargs)
        finally:
            totals[label] += time.perf_counter() - start

    setattr(cls, name, wrapper)


def rollout_part(config: TrainConfig, seconds: float) -> list[dict[str, Any]]:
    """Step one copy per size with random actions; split its time by component."""
    totals: dict[str, float] = defaultdict(float)
    _timed(SwarmDecisionEnv, "step_batch", totals, "env tick")
    _timed(FeatureTracker, "update", totals, "features")
    _timed(FeatureTracker, "features", totals, "features")
    _timed(Controller, "act", totals, "decode")
    _timed(Controller, "decide", totals, "decode")
    rows = []
    for n in config.swarm_sizes():
        env = LearnableSwarmEnv(**{**config.env_kwargs(), "n_robots": n})
        env.reset_arrays(seed=0)
        totals.clear()
        rng = np.random.default_rng(0)
        nvec = np.asarray(env.action_space(env.possible_agents[0]).nvec)
        steps, start = 0, time.perf_counter()
        while time.perf_counter() - start < seconds:
            actions = rng.integers(0, nvec, size=(n, len(nvec)))
            actions[:, 1] = 0  # undecided: no consensus ends the episode mid-timing
            step = env.step_arrays(actions)
            steps += 1
            if step.episode is not None:
                env.reset_arrays()
        wall = time.perf_counter() - start
        other = wall - sum(totals.values())
        rows.append(
            {"N": n, "decisions/s": n * steps / wall,
             **{k: v / wall for k, v in totals.items()}, "other": other / wall}
        )  # fmt: skip
        env.close()
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=DEFAULT_CONFIG)
    parser.add_argument("--timesteps", type=int, default=1_000_000)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--parts", nargs="+", default=["train", "rollout"],
                        choices=["train", "rollout"])  # fmt: skip
    args = parser.parse_args()
    config = TrainConfig.load(args.config)
    print(f"config: {args.config.name}; sizes {config.swarm_sizes()} x {config.copies}, "
          f"{config.workers} workers, physics {config.env.get('physics', 'pymunk')}")  # fmt: skip
    if "train" in args.parts:
        t = train_part(config, args.timesteps)
        print("\n| robot-decisions | wall (s) | decisions/s | rollout share | update share |")
        print("| --- | --- | --- | --- | --- |")
        wall = t["rollout_s"] + t["update_s"]
        print(
            f"| {t['timesteps']:,} | {t['wall_s']:.1f} | {t['decisions_per_s']:,.0f} | "
            f"{t['rollout_s'] / wall:.0%} | {t['update_s'] / wall:.0%} |"
        )
    if "rollout" in args.parts:
        rows = rollout_part(config, args.seconds)
        print("\none copy in this process, random actions: share of its wall time")
        print("\n| N | decisions/s | env tick | features | decode | other |")
        print("| --- | --- | --- | --- | --- | --- |")
        for r in rows:
            print(
                f"| {r['N']} | {r['decisions/s']:,.0f} | {r['env tick']:.0%} | "
                f"{r['features']:.0%} | {r['decode']:.0%} | {r['other']:.0%} |"
            )


if __name__ == "__main__":
    main()
