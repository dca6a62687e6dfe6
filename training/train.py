"""Train a shared PPO policy for every robot.

``python -m swarm_decision_env.training.train --config cfg.toml --seed 1``
(or ``swarm-decision train ...``) builds the vectorised learnable env
(:mod:`swarm_decision_env.training.vec`), trains ``stable_baselines3.PPO``
with one network for all robots, and writes into ``out_dir``:

- ``model.zip``: the final model; ``config.toml``: the exact config of the run,
  with every env keyword written out (defaults resolved);
- ``tb/``: TensorBoard logs (PPO's own, plus ``swarm/correct_rate``,
  ``swarm/converged_rate``, ``swarm/convergence_time_s`` per rollout, and
  ``swarm_n<N>/correct_rate``, ``swarm_n<N>/convergence_time_s`` per swarm
  size; ``rollout/ep_rew_mean`` averages over the last ``sum(sizes)``
  robot-episodes, at least 100);
- ``checkpoints/``: a model every ``checkpoint_every`` robot-decisions;
- ``timing.json``: where the wall time went: rollouts (env copies, features
  and the policy's forward pass), PPO updates, and robot-decisions per second.

The same config and seed give the same weights (torch on CPU, one thread).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from swarm_decision_env.training.config import TrainConfig

MODEL_FILE = "model.zip"
CONFIG_FILE = "config.toml"
TIMING_FILE = "timing.json"


def _swarm_callback() -> Any:
    from stable_baselines3.common.callbacks import BaseCallback

    class SwarmMetricsCallback(BaseCallback):
        """Log the env's episode metrics (one entry per finished swarm episode)."""

        def _on_rollout_start(self) -> None:
            self._episodes: list[dict[str, Any]] = []

        def _on_step(self) -> bool:
            infos = self.locals.get("infos", [])
            for info in infos:
                ep = info.get("swarm_episode")  # on the first robot of each copy only
                if ep is not None:
                    self._episodes.append(ep)
            return True

        def _on_rollout_end(self) -> None:
            eps = self._episodes
            if not eps:
                return
            self.logger.record("swarm/episodes", len(eps))
            judged = [e["correct"] for e in eps if e["correct"] is not None]  # None: a tie
            if judged:
                self.logger.record("swarm/correct_rate", float(np.mean(judged)))
            self.logger.record(
                "swarm/converged_rate", float(np.mean([e["converged"] for e in eps]))
            )
            times = [e["convergence_time_s"] for e in eps if e["correct"]]
            if times:
                self.logger.record("swarm/convergence_time_s", float(np.mean(times)))
            self.logger.record(
                "swarm/collision_time_per_robot_s",
                float(np.mean([e["collision_time_per_robot_s"] for e in eps])),
            )
            for n in sorted({e["n_robots"] for e in eps if "n_robots" in e}):
                mine = [e for e in eps if e.get("n_robots") == n]
                judged_n = [e["correct"] for e in mine if e["correct"] is not None]  # None: a tie
                if judged_n:
                    self.logger.record(f"swarm_n{n}/correct_rate", float(np.mean(judged_n)))
                times = [e["convergence_time_s"] for e in mine if e["correct"]]
                if times:
                    self.logger.record(f"swarm_n{n}/convergence_time_s", float(np.mean(times)))

    return SwarmMetricsCallback


class Timing:
    """Wall time of a run's rollouts and PPO updates, from the callback hooks.

    Attributes:
        rollout_s: Seconds collecting rollouts (env steps, features, policy forward).
        update_s: Seconds between rollouts: PPO's update (and its logging).
        start: ``perf_counter`` at the start of training.
    """

    def __init__(self) -> None:
        self.rollout_s = 0.0
        self.update_s = 0.0
        self.start = self._mark = time.perf_counter()
        self._in_rollout = False

    def restart(self) -> None:
        """Start the clock now (training starts; the setup before it is not counted)."""
        self.start = self._mark = time.perf_counter()
        self._in_rollout = False

    def rollout_start(self) -> None:
        """A rollout begins: the time since the last one ended was an update."""
        now = time.perf_counter()
        if not self._in_rollout:
            self.update_s += now - self._mark
        self._mark, self._in_rollout = now, True

    def rollout_end(self) -> None:
        """A rollout ends."""
        now = time.perf_counter()
        self.rollout_s += now - self._mark
        self._mark, self._in_rollout = now, False

    def as_dict(self, timesteps: int) -> dict[str, float]:
        """The totals, with robot-decisions per second over the whole run."""
        if not self._in_rollout:  # the last update, up to now
            self.update_s += time.perf_counter() - self._mark
            self._mark = time.perf_counter()
        wall = time.perf_counter() - self.start
        return {
            "timesteps": timesteps,
            "wall_s": round(wall, 2),
            "rollout_s": round(self.rollout_s, 2),
            "update_s": round(self.update_s, 2),
            "decisions_per_s": round(timesteps / wall, 1) if wall > 0 else 0.0,
        }


def _timing_callback(timing: Timing) -> Any:
    from stable_baselines3.common.callbacks import BaseCallback

    class TimingCallback(BaseCallback):
        """Feed :class:`Timing`; log ``time/rollout_total_s`` and ``time/update_total_s``."""

        def _on_training_start(self) -> None:
            timing.restart()

        def _on_rollout_start(self) -> None:
            timing.rollout_start()

        def _on_step(self) -> bool:
            return True

        def _on_rollout_end(self) -> None:
            timing.rollout_end()
            self.logger.record("time/rollout_total_s", timing.rollout_s)
            self.logger.record("time/update_total_s", timing.update_s)

    return TimingCallback()


def build_model(config: TrainConfig, tensorboard: str | None = None) -> Any:
    """Build the vectorised env and an untrained PPO model for ``config``."""
    import torch
    from stable_baselines3 import PPO

    from swarm_decision_env.training.vec import make_vec_env

    torch.set_num_threads(config.torch_threads)
    venv = make_vec_env(
        config.env_kwargs(), copies=config.copies, sizes=config.sizes, workers=config.workers
    )
    ppo = dict(config.ppo)
    ppo["batch_size"] = config.batch_size()
    net_arch = list(ppo.pop("net_arch"))
    model = PPO(
        "MlpPolicy",
        venv,
        seed=config.seed,
        device="cpu",
        tensorboard_log=tensorboard,
        policy_kwargs={"net_arch": net_arch},
        stats_window_size=max(100, config.robots()),  # ep_rew_mean over every copy's robots
        verbose=0,
        **ppo,
    )
    if config.init_model:
        from swarm_decision_env.training.model_file import load_weights

        try:  # the optimizer state starts fresh
            load_weights(model.policy, config.init_model, model.observation_space,
                         model.action_space)  # fmt: skip
        except Exception:
            venv.close()  # no worker outlives a failed build
            raise
    return model


def train(config: TrainConfig, progress: bool = False) -> Path:
    """Train with ``config``; return the path of the final model file.

    Args:
        config: The run's config (``out_dir`` is created).
        progress: Print a line per rollout to stdout.

    Returns:
        ``<out_dir>/model.zip``; ``config.toml`` lies beside it.
    """
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback

    config = config.pinned()  # every env keyword written out, defaults included
    out = Path(config.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    config.save(out / CONFIG_FILE)
    model = build_model(config, tensorboard=str(out / "tb"))
    timing = Timing()
    callbacks: list[Any] = [_swarm_callback()(), _timing_callback(timing)]
    if config.checkpoint_every > 0:
        freq = max(config.checkpoint_every // model.n_envs, 1)
        callbacks.append(CheckpointCallback(freq, str(out / "checkpoints"), name_prefix="model"))
    if progress:
        callbacks.append(_progress_callback(config.total_timesteps, timing))
    try:
        model.learn(config.total_timesteps, callback=CallbackList(callbacks), tb_log_name="ppo")
        timing_row = timing.as_dict(model.num_timesteps)
        (out / TIMING_FILE).write_text(json.dumps(timing_row, indent=1) + "\n")
        path = out / MODEL_FILE
        model.save(path)
    finally:
        model.env.close()  # stops the vec env's workers, also when training fails
    return path


def _progress_callback(total: int, timing: Timing) -> Any:
    from stable_baselines3.common.callbacks import BaseCallback

    class Progress(BaseCallback):
        """Print per rollout: timesteps, wall time, return, swarm outcomes, time split."""

        def _on_rollout_start(self) -> None:
            self._episodes: list[dict[str, Any]] = []

        def _on_step(self) -> bool:
            for info in self.locals.get("infos", []):
                if info.get("swarm_episode") is not None:
                    self._episodes.append(info["swarm_episode"])
            return True

        def _on_rollout_end(self) -> None:
            buf = self.model.ep_info_buffer
            ret = float(np.mean([e["r"] for e in buf])) if buf else float("nan")
            wall = time.perf_counter() - timing.start
            sizes = sorted({e.get("n_robots", 0) for e in self._episodes})
            outcomes = []
            for n in sizes:  # per swarm size: correct/episodes, mean time of the correct ones
                eps = [e for e in self._episodes if e.get("n_robots", 0) == n]
                times = [e["convergence_time_s"] for e in eps if e["correct"] and e["converged"]]
                mean_t = f" {np.mean(times):.0f} s" if times else ""
                outcomes.append(f"N={n}: {len(times)}/{len(eps)}{mean_t}")
            print(
                f"{self.num_timesteps}/{total} steps  {wall:.0f} s  ep_return {ret:.2f}  "
                f"rollout {timing.rollout_s:.0f} s update {timing.update_s:.0f} s  "
                f"correct {', '.join(outcomes) or '-'}",
                flush=True,
            )

    return Progress()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the training flags to ``parser``."""
    parser.add_argument(
        "--config", type=Path,
        help="TOML config file (default: the built-in defaults; training/configs/small.toml "
        "trains in about a minute)",
    )  # fmt: skip
    parser.add_argument("--seed", type=int, help="seed of the run (default: the config's, 0)")
    parser.add_argument(
        "--total-timesteps", type=int,
        help="robot-decisions to train for (default: the config's, 400000)",
    )  # fmt: skip
    parser.add_argument(
        "--copies", type=int, help="env copies in the VecEnv (default: the config's, 4)"
    )
    parser.add_argument(
        "--out", type=str, help="run folder (default: the config's out_dir, runs/ppo)"
    )
    parser.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE",
        help="override any config key, dotted, TOML value: env.n_robots=12, ppo.learning_rate=1e-3",
    )  # fmt: skip
    parser.add_argument("--quiet", action="store_true", help="print no progress lines")


def config_from_args(args: argparse.Namespace) -> TrainConfig:
    """Build the run's config from a file and the flags."""
    config = TrainConfig.load(args.config) if args.config else TrainConfig()
    overrides = list(args.set)
    for flag, key in (
        ("seed", "seed"),
        ("total_timesteps", "total_timesteps"),
        ("copies", "copies"),
    ):
        value = getattr(args, flag)
        if value is not None:
            overrides.append(f"{key}={value}")
    if args.out is not None:
        overrides.append(f"out_dir={json.dumps(args.out)}")  # a TOML string, escaped
    return config.with_overrides(overrides)


def run(args: argparse.Namespace) -> int:
    """Train from parsed flags; print where the model went."""
    config = config_from_args(args)
    start = time.perf_counter()
    path = train(config, progress=not args.quiet)
    wall = time.perf_counter() - start
    print(f"model: {path}  config: {path.parent / CONFIG_FILE}  wall: {wall:.0f} s")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m swarm_decision_env.training.train``."""
    parser = argparse.ArgumentParser(prog="swarm_decision_env.training.train", description=__doc__)
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
