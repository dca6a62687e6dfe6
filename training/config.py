"""Training configuration: PPO hyperparameters, wrapper options and env keywords.

A run is fully described by one :class:`TrainConfig`, read from a TOML file
and overridden by flags; the exact config is written beside the model as
``config.toml``, so ``--config <run>/config.toml`` repeats the run. Layout::

    seed = 0
    total_timesteps = 400000     # robot-decisions (one per robot per wrapper step)
    copies = 4                   # env copies of each size
    sizes = [20, 60, 150]        # swarm sizes (default []: [env] n_robots)
    workers = 2                  # processes that step the copies (1: the trainer's own)
    out_dir = "runs/ppo_n24"
    checkpoint_every = 100000    # robot-decisions between checkpoints
    init_model = ""              # start from this model's weights (fine-tuning; "" = fresh)

    [ppo]                        # stable_baselines3.PPO keywords
    learning_rate = 0.0003
    n_steps = 64
    net_arch = [64, 64]

    [wrapper]                    # LearnableSwarmEnv options
    mode = "primitives"
    decision_period = 10
    rho_pairs = [[0.9, 0.1], [0.1, 0.9]]
    comm_ranges = [0.4, 0.8, 1.2]  # R drawn per episode (default []: [env] comm_range)

    [env]                        # SwarmDecisionEnv keywords (reward weights included)
    n_robots = 24
    max_cycles = 3000
    reward_time = -0.01
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.core.validation import check_int

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: tomli is the same parser
    import tomli as tomllib  # type: ignore[no-redef]

PPO_DEFAULTS: dict[str, Any] = {
    "learning_rate": 3e-4,
    "n_steps": 64,
    "batch_size": 0,  # 0: a quarter of the rollout (see TrainConfig.batch_size)
    "n_epochs": 5,
    "gamma": 0.98,
    "gae_lambda": 0.95,
    "clip_range": 0.2,
    "ent_coef": 0.01,
    "vf_coef": 0.5,
    "max_grad_norm": 0.5,
    "net_arch": [64, 64],
}
WRAPPER_DEFAULTS: dict[str, Any] = {
    "mode": "primitives",
    "decision_period": 10,
    "samples": 50,
    "avoidance": True,
    "reward_undecided": 0.0,
    "reward_opinion_wrong": 0.0,
    "rho_pairs": [[0.9, 0.1], [0.1, 0.9]],
    "comm_ranges": [],
}
ENV_DEFAULTS: dict[str, Any] = {"n_robots": 24, "max_cycles": 3000}


@dataclass
class TrainConfig:
    """Everything one training run needs.

    Attributes:
        seed: Seeds torch, numpy, the action space and every env copy.
        total_timesteps: PPO timesteps: robot-decisions, summed over robots.
        copies: Env copies of each swarm size in the ``VecEnv``.
        sizes: Swarm sizes of the copies (empty: the ``[env]`` ``n_robots``);
            the ``VecEnv`` has ``copies * sum(sizes)`` sub-envs, and
            ``sizes`` overrides ``[env] n_robots``.
        workers: Processes that step the env copies (1: in the trainer's).
        out_dir: Run folder: model, config, TensorBoard logs, checkpoints.
        checkpoint_every: Robot-decisions between checkpoints (0: none).
        torch_threads: torch CPU threads (1 keeps runs reproducible and polite).
        init_model: A model file (``model.zip`` of an earlier run with the same
            spaces and ``net_arch``) whose policy and value weights the run
            starts from, read without running code from it; ``""`` starts
            fresh. The optimizer state starts fresh either way.
        ppo: Keywords of ``stable_baselines3.PPO`` (``net_arch`` goes to
            ``policy_kwargs``).
        wrapper: Keywords of :class:`~swarm_decision_env.training.wrappers.LearnableSwarmEnv`.
        env: Keywords of :class:`~swarm_decision_env.env.parallel_env.SwarmDecisionEnv`.
    """

    seed: int = 0
    total_timesteps: int = 400_000
    copies: int = 4
    sizes: list[int] = field(default_factory=list)
    workers: int = 1
    out_dir: str = "runs/ppo"
    checkpoint_every: int = 100_000
    torch_threads: int = 1
    init_model: str = ""
    ppo: dict[str, Any] = field(default_factory=lambda: dict(PPO_DEFAULTS))
    wrapper: dict[str, Any] = field(default_factory=lambda: dict(WRAPPER_DEFAULTS))
    env: dict[str, Any] = field(default_factory=lambda: dict(ENV_DEFAULTS))

    def __post_init__(self) -> None:
        """Validate the sections (unknown keys are errors, not ignored)."""
        for name, low in (
            ("seed", 0), ("total_timesteps", 1), ("copies", 1), ("checkpoint_every", 0),
            ("torch_threads", 1), ("workers", 1),
        ):  # fmt: skip
            check_int(name, getattr(self, name), low, type_error=ValueError)
        if not isinstance(self.sizes, list | tuple):
            raise ValueError(f"sizes={self.sizes!r} must be a list of swarm sizes (>= 1)")
        for n in self.sizes:
            check_int("sizes[]", n, 1, type_error=ValueError)
        self.sizes = [int(n) for n in self.sizes]
        if not isinstance(self.init_model, str):
            raise ValueError(f"init_model={self.init_model!r} must be a model file path or \"\"")
        for section, allowed in (("ppo", PPO_DEFAULTS), ("wrapper", WRAPPER_DEFAULTS)):
            unknown = sorted(set(getattr(self, section)) - set(allowed))
            if unknown:
                raise ValueError(
                    f"unknown [{section}] key(s) {unknown}; allowed: {sorted(allowed)}"
                )
        self.ppo = {**PPO_DEFAULTS, **self.ppo}
        self.wrapper = {**WRAPPER_DEFAULTS, **self.wrapper}
        EnvConfig.from_kwargs(**self.env)  # raises on unknown keywords or bad values

    def env_kwargs(self) -> dict[str, Any]:
        """Keywords of ``LearnableSwarmEnv``: wrapper options plus env keywords.

        An empty ``rho_pairs`` list means the env's own ``rho_a`` and ``rho_b``;
        an empty ``comm_ranges`` list the env's own ``comm_range``.
        """
        wrapper = dict(self.wrapper)
        for key in ("rho_pairs", "comm_ranges"):
            if not wrapper.get(key):
                wrapper[key] = None
        return {**wrapper, **self.env}

    def swarm_sizes(self) -> list[int]:
        """Return the swarm size of each group of copies (``sizes``, else ``[env] n_robots``)."""
        return list(self.sizes) or [EnvConfig.from_kwargs(**self.env).n_robots]

    def robots(self) -> int:
        """Return the sub-envs of the ``VecEnv``: ``copies * sum(sizes)``."""
        return self.copies * sum(self.swarm_sizes())

    def batch_size(self) -> int:
        """Return PPO's mini-batch size (``[ppo] batch_size``; 0 means a quarter of the rollout).

        The default 0 picks ``n_steps * copies * sum(sizes) / 4``: four whole
        mini-batches per epoch whenever the rollout is a multiple of 4 (it is
        with the default ``n_steps = 64``), so PPO never warns of a truncated
        one at any swarm size. For the N = 24 runs (4 copies) it is 1536.
        """
        size = int(self.ppo["batch_size"])
        if size > 0:
            return size
        return max(int(self.ppo["n_steps"]) * self.robots() // 4, 2)

    def pinned(self) -> TrainConfig:
        """Return a copy whose ``[env]`` lists every env keyword, defaults resolved.

        ``train`` writes this form beside the model, so a later change of an env
        default (e.g. ``physics_substeps``) cannot change what the file means.
        Keywords without a TOML form (``None``, a custom ``conflict_handler``
        function) are left out.
        """
        resolved = EnvConfig.from_kwargs(**self.env).as_kwargs()
        env = {k: v for k, v in resolved.items() if isinstance(v, bool | int | float | str)}
        data = self.as_dict()
        data["env"] = env
        data["ppo"]["batch_size"] = self.batch_size()
        return TrainConfig.from_dict(data)

    def as_dict(self) -> dict[str, Any]:
        """The config as nested plain data (what ``config.toml`` holds)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TrainConfig:
        """Build from nested data; unknown top-level keys raise ``ValueError``."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ValueError(f"unknown config key(s) {unknown}; allowed: {sorted(names)}")
        return cls(**data)

    @classmethod
    def load(cls, path: str | Path) -> TrainConfig:
        """Read a TOML config file.

        Raises:
            ValueError: If the file is not UTF-8 TOML, naming the file.
        """
        try:
            with open(path, "rb") as f:
                data = tomllib.load(f)
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise ValueError(f"config file {path} is not valid TOML: {exc}") from None
        return cls.from_dict(data)

    def with_overrides(self, overrides: list[str]) -> TrainConfig:
        """Apply ``key=value`` overrides (dotted keys, TOML values), e.g. ``env.n_robots=12``."""
        data = self.as_dict()
        for item in overrides:
            key, sep, raw = item.partition("=")
            if not sep:
                raise ValueError(f"override {item!r} is not key=value")
            try:
                value = tomllib.loads(f"v = {raw}")["v"]
            except tomllib.TOMLDecodeError:
                value = raw  # a bare string
            parts = key.strip().split(".")
            target = data
            for part in parts[:-1]:
                if part not in ("ppo", "wrapper", "env"):
                    raise ValueError(f"override {item!r}: unknown section {part!r}")
                target = target[part]
            target[parts[-1]] = value
        return TrainConfig.from_dict(data)

    def save(self, path: str | Path) -> None:
        """Write the config as TOML (readable back with :meth:`load`)."""
        Path(path).write_text(to_toml(self.as_dict()))


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"cannot write {value!r} to TOML")
        return repr(value)
    if isinstance(value, str):
        escaped = value.replace("\\", "\\\\").replace('"', '\\"')
        return f'"{escaped}"'
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} {value!r} to TOML")


def to_toml(data: dict[str, Any]) -> str:
    """Write nested plain data (one level of tables) as TOML; None values are left out."""
    lines = [
        f"{k} = {_toml_value(v)}"
        for k, v in data.items()
        if not isinstance(v, dict) and v is not None
    ]
    for name, table in data.items():
        if isinstance(table, dict):
            lines += ["", f"[{name}]"]
            lines += [f"{k} = {_toml_value(v)}" for k, v in table.items() if v is not None]
    return "\n".join(lines) + "\n"
