"""Sweep specifications: policy x env keywords x seeds, from TOML or a preset.

A sweep file (TOML, read with :mod:`tomllib`) looks like this::

    name = "my-sweep"
    seeds = 5                      # seeds 0..4, or an explicit list [0, 7, 9]
    imports = ["mylab.policies"]   # optional: modules that register more policies

    [env]                          # every keyword of the env; a list is a grid axis
    comm_range = [0.4, 0.8, 1.2]
    max_cycles = 60000

    [[policies]]
    name = "honey_bee"             # a name known to swarm_decision_env.baselines.make
    env = { n_robots = [2, 4, 6] } # per-policy axes, override [env]

    [[policies]]
    name = "learned"
    label = "ppo-v1"               # the name used in tables and figures
    params = { path = "runs/ppo/model.zip" }
    env = { n_robots = [20, 60] }

    [maps]                         # congestion maps (off unless enabled or --maps)
    enabled = false
    intervals = { start = [0.0, 0.15], middle = [0.15, 0.85], end = [0.85, 1.0] }
    subsets = ["entered_a_from_nest", "entered_nest_from_a"]

:meth:`SweepSpec.validate` checks everything before any episode runs: unknown
policies, unknown env keywords and out-of-range values (each grid point is
built with :meth:`EnvConfig.from_kwargs`), bad intervals and subsets, empty
or repeated grid axes and seeds, sizes past the limits of
:mod:`swarm_decision_env.study.fields`. Fields are typed strictly (a boolean
is ``true`` or ``false``, a number is not a string), and names and labels are
safe file name parts. Each error names the field and, for a file, the file.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import stat
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swarm_decision_env.config.env_config import EnvConfig, keyword_names
from swarm_decision_env.config.scenario_config import SCENARIO_DEFAULTS
from swarm_decision_env.study import fields

DEFAULT_INTERVALS: dict[str, tuple[float, float]] = {
    "start": (0.0, 0.15),
    "middle": (0.15, 0.85),
    "end": (0.85, 1.0),
}
DEFAULT_SUBSETS = ("entered_a_from_nest", "entered_nest_from_a")


class SpecError(ValueError):
    """A sweep spec that cannot run; the message names the problem."""


@dataclass(frozen=True)
class PolicyEntry:
    """One policy of a sweep.

    Attributes:
        name: Registry name for :func:`swarm_decision_env.baselines.make`.
        label: Name used in the results and the figures (defaults to ``name``).
        params: Constructor keywords of the policy.
        env: Env keywords for this policy only; lists are grid axes.
    """

    name: str
    label: str = ""
    params: Mapping[str, Any] = field(default_factory=dict)
    env: Mapping[str, Any] = field(default_factory=dict)

    @property
    def display(self) -> str:
        """The label, or the name when no label was given."""
        return self.label or self.name


@dataclass(frozen=True)
class MapSpec:
    """Which congestion maps to record (see :mod:`swarm_decision_env.study.maps`).

    Attributes:
        enabled: Record maps (costs memory and time); off by default.
        intervals: Named intervals [T_s, T_f] as fractions of the episode.
        subsets: Robot subsets of the movement-change gridmap.
        cell: Cell edge in metres (0.2 in the study).
        stagnation_s: St_T, the dwell time in seconds after which a robot
            counts as stagnating (1 s in the study).
    """

    enabled: bool = False
    intervals: Mapping[str, tuple[float, float]] = field(
        default_factory=lambda: dict(DEFAULT_INTERVALS)
    )
    subsets: tuple[str, ...] = DEFAULT_SUBSETS
    cell: float = 0.2
    stagnation_s: float = 1.0


@dataclass(frozen=True)
class Task:
    """One episode of a sweep: a policy, its env keywords and a seed.

    Attributes:
        policy: Registry name.
        label: Display label.
        params: Policy constructor keywords.
        env: The env keywords given for this grid point (defaults omitted).
        seed: Seed of the env and the policy.
        key: Config hash, the row key of the results dataset.
    """

    policy: str
    label: str
    params: Mapping[str, Any]
    env: Mapping[str, Any]
    seed: int
    key: str


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in sorted(value.items())}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, bool | int | float | str) or value is None:
        return value
    return repr(value)


_FLOAT_KEYWORDS = tuple(f.name for f in dataclasses.fields(EnvConfig) if str(f.type) == "float")


def config_hash(policy: str, params: Mapping[str, Any], env: Mapping[str, Any], seed: int) -> str:
    """Return a stable hash of policy, params, the full env keywords and seed.

    A string param that names a file (a learned policy's ``path``) also
    contributes the file's SHA-256, so a retrained model gets new keys.

    The env keywords are resolved against the defaults first, so writing a
    default explicitly gives the same key as leaving it out, and an integer
    given for a float keyword (``comm_range = 1``) counts as that float. The
    scenario keywords (``SCENARIO_DEFAULTS``) count only where they differ
    from their defaults, so the keys of episodes without a scenario are the
    keys they had before those keywords existed; likewise ``beacon_relay``
    counts only when on (the world before it had no relaying beacons).

    Args:
        policy: Registry name of the policy.
        params: Policy constructor keywords.
        env: Env keywords (any subset).
        seed: Episode seed.

    Returns:
        20 hex digits of a SHA-256 over the canonical JSON.
    """
    full = EnvConfig.from_kwargs(**dict(env)).as_kwargs()
    for name in _FLOAT_KEYWORDS:
        value = full[name]
        if isinstance(value, int) and not isinstance(value, bool):
            full[name] = float(value)
    for name, default in SCENARIO_DEFAULTS.items():
        if full[name] == default:  # keys of sweeps from before the scenarios stay as they were
            del full[name]
    if not full["beacon_relay"]:  # the world before the relay: its keys stay as they were
        del full["beacon_relay"]
    record: dict[str, Any] = {
        "policy": policy, "params": _jsonable(params), "env": _jsonable(full), "seed": seed,
    }  # fmt: skip
    files = _file_digests(params)
    if policy == "learned" and "path" in params and not params.get("config"):
        # The training config beside the model changes what it does (its wrapper's
        # decision period, its modes): a changed config is another policy.
        config = _config_beside(str(params["path"]))
        if config is not None:
            files.update(_file_digests({"config_beside": config}))
    if files:  # only then: the keys of policies without files stay as they were
        record["files"] = files
    blob = json.dumps(record, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


_DIGESTS: dict[tuple[str, int, int], str] = {}


def _config_beside(path: str) -> str | None:
    """The training config a learned model at ``path`` reads (None: none, or no training)."""
    try:
        from swarm_decision_env.training.model_file import config_beside
    except ImportError:  # the training package is not installed: nothing to digest
        return None
    config = config_beside(path)
    return None if config is None else str(config)


def _file_digests(params: Mapping[str, Any]) -> dict[str, str]:
    """Return the SHA-256 of each file a string param names (a model, a config).

    A retrained model written to the same path is a different policy: hashing
    the path alone would let a resumed sweep keep the old model's rows.
    Digests are cached per (path, mtime, size) for the process.
    """
    out: dict[str, str] = {}
    for name, value in params.items():
        if not isinstance(value, str) or not value:
            continue
        path = Path(value)
        try:
            info = path.stat()
        except (OSError, ValueError):  # not a file name: the string alone is hashed
            continue
        if not stat.S_ISREG(info.st_mode):
            continue
        cache_key = (str(path.resolve()), info.st_mtime_ns, info.st_size)
        digest = _DIGESTS.get(cache_key)
        if digest is None:
            digest = _DIGESTS[cache_key] = hashlib.sha256(path.read_bytes()).hexdigest()
        out[name] = digest
    return out


def _axes(env: Mapping[str, Any]) -> Iterator[dict[str, Any]]:
    names = sorted(env)
    values = [env[k] if isinstance(env[k], list | tuple) else [env[k]] for k in names]
    for combo in itertools.product(*values):
        yield dict(zip(names, combo, strict=True))


# Env keywords a sweep refuses: its episodes are never shown.
SWEEP_EXCLUDED = frozenset({"render_mode", "render_radio_links"})


@dataclass(frozen=True)
class SweepSpec:
    """A sweep: policies x env keyword grid x seeds.

    Attributes:
        name: Name of the sweep (for the report).
        policies: The policies, each with its own env axes.
        env: Env keywords shared by every policy; lists are grid axes.
        seeds: The episode seeds.
        maps: Congestion map settings.
        imports: Modules imported (in the driver and in every worker) before
            policies are built, e.g. one that calls
            :func:`swarm_decision_env.baselines.register`.
        source: Where the spec was read from (a file), named in its errors.
    """

    name: str
    policies: tuple[PolicyEntry, ...]
    env: Mapping[str, Any] = field(default_factory=dict)
    seeds: tuple[int, ...] = (0,)
    maps: MapSpec = field(default_factory=MapSpec)
    imports: tuple[str, ...] = ()
    source: str = field(default="", compare=False)

    def settings(self) -> list[tuple[str, dict[str, Any], dict[str, Any]]]:
        """Return each policy's (name, params, env keywords) per grid point, seeds aside."""
        out = []
        for pol in self.policies:
            for point in _axes({**dict(self.env), **dict(pol.env)}):
                out.append((pol.name, dict(pol.params), point))
        return out

    def tasks(self) -> list[Task]:
        """Return every episode of the sweep, in a stable order."""
        out: list[Task] = []
        for pol in self.policies:
            merged = {**dict(self.env), **dict(pol.env)}
            for point in _axes(merged):
                for seed in self.seeds:
                    key = config_hash(pol.name, pol.params, point, seed)
                    out.append(Task(pol.name, pol.display, dict(pol.params), point, seed, key))
        return out

    def validate(self, known_policies: Sequence[str] | None = None) -> list[Task]:
        """Check the whole spec before anything runs; return its tasks.

        Args:
            known_policies: Registered policy names (default: the registry's).

        Returns:
            The tasks of the sweep.

        Raises:
            SpecError: Naming the first problem found (and the spec's file).
        """
        try:
            return self._validate(known_policies)
        except SpecError as exc:
            if self.source and not str(exc).startswith(self.source):
                raise SpecError(f"{self.source}: {exc}") from exc
            raise

    def _validate(self, known_policies: Sequence[str] | None) -> list[Task]:
        fields.check_name("name", self.name, SpecError)
        import_modules(self.imports)
        if known_policies is None:
            from swarm_decision_env.baselines import names

            known_policies = names()
        if not self.policies:
            raise SpecError(f"sweep {self.name!r} has no policies")
        if not self.seeds:
            raise SpecError(f"sweep {self.name!r} has no seeds")
        fields.check_seeds(self.seeds, SpecError)
        allowed = set(keyword_names()) - SWEEP_EXCLUDED
        labels: set[str] = set()
        for pol in self.policies:
            if pol.name not in known_policies:
                raise SpecError(
                    f"unknown policy {pol.name!r}; known policies: {sorted(known_policies)}"
                )
            _check_params(pol)
            for scope, env in (("[env]", self.env), (f"policy {pol.display!r} env", pol.env)):
                shown = sorted(set(env) & SWEEP_EXCLUDED)
                if shown:
                    raise SpecError(
                        f"{shown} in {scope}: a sweep's episodes run unseen in worker "
                        "processes (render_mode='human' would run each in real time); draw "
                        "an episode with `swarm-decision run --video` instead"
                    )
                unknown = sorted(set(env) - allowed)
                if unknown:
                    raise SpecError(
                        f"unknown env keyword(s) {unknown} in {scope}; allowed: {sorted(allowed)}"
                    )
            fields.check_name(f"policy {pol.display!r} label", pol.display, SpecError)
            labels.add(pol.display)
        if len(labels) != len(self.policies):
            raise SpecError("two policy entries share a label; give each a distinct `label`")
        fields.check_axes("[env]", self.env, SpecError)
        episodes = 0
        for pol in self.policies:
            fields.check_axes(f"policy {pol.display!r} env", pol.env, SpecError)
            merged = {**dict(self.env), **dict(pol.env)}
            episodes += fields.grid_size(merged) * len(self.seeds)
        if episodes > fields.MAX_EPISODES:
            raise SpecError(
                f"sweep {self.name!r} has {episodes} episodes: allowed at most "
                f"{fields.MAX_EPISODES} (split it into several sweeps)"
            )
        for pol in self.policies:
            merged = {**dict(self.env), **dict(pol.env)}
            for point in _axes(merged):
                try:
                    config = EnvConfig.from_kwargs(**point)
                except (TypeError, ValueError) as exc:
                    raise SpecError(f"policy {pol.display!r}, grid point {point}: {exc}") from exc
                if not self.maps.enabled or not self.maps.cell > 0.0:
                    continue  # no maps (a cell out of range is the maps check's to name)
                side = math.ceil(config.arena_size / self.maps.cell)
                if side > fields.MAX_MAP_SIDE:
                    raise SpecError(
                        f"[maps] cell={self.maps.cell} m makes {side} cells a side in the "
                        f"{config.arena_size:g} m arena of grid point {point}: allowed at most "
                        f"{fields.MAX_MAP_SIDE} (a cell of at least "
                        f"{config.arena_size / fields.MAX_MAP_SIDE:g} m)"
                    )
        tasks = self.tasks()
        owner: dict[str, str] = {}
        for t in tasks:
            if t.key in owner and owner[t.key] == t.label:
                raise SpecError(
                    f"policy {t.label!r} lists the episode (env {dict(t.env)}, seed {t.seed}) "
                    "twice: an axis repeats a value (e.g. 1 and 1.0)"
                )
            first = owner.setdefault(t.key, t.label)
            if first != t.label:
                raise SpecError(
                    f"policies {first!r} and {t.label!r} run the same episode (policy "
                    f"{t.policy!r}, params {dict(t.params)}, env {dict(t.env)}, seed {t.seed}); "
                    "its one results row cannot carry both labels: change the params or env "
                    "of one entry, or drop it"
                )
        _validate_maps(self.maps)
        return tasks

    def with_env(self, overrides: Mapping[str, Any]) -> SweepSpec:
        """Return a copy with env keywords set for every policy (``sweep --set``).

        Each key replaces the value in ``[env]`` and in every policy's own
        env (a list is a grid axis, as in a spec file); :meth:`validate`
        checks the result before anything runs.
        """
        if not overrides:
            return self
        policies = tuple(
            dataclasses.replace(pol, env={k: v for k, v in pol.env.items() if k not in overrides})
            for pol in self.policies
        )
        return dataclasses.replace(self, env={**dict(self.env), **dict(overrides)},
                                   policies=policies)  # fmt: skip

    def with_maps(self, enabled: bool = True) -> SweepSpec:
        """Return a copy with maps switched on (or off)."""
        m = self.maps
        maps = MapSpec(enabled, dict(m.intervals), tuple(m.subsets), m.cell, m.stagnation_s)
        return dataclasses.replace(self, maps=maps)

    def to_dict(self) -> dict[str, Any]:
        """Return the spec as plain data (the inverse of :func:`spec_from_dict`)."""
        return {
            "name": self.name,
            "seeds": list(self.seeds),
            "imports": list(self.imports),
            "env": _jsonable(self.env),
            "policies": [
                {"name": p.name, "label": p.display, "params": _jsonable(p.params),
                 "env": _jsonable(p.env)}
                for p in self.policies
            ],
            "maps": {
                "enabled": self.maps.enabled,
                "intervals": {k: list(v) for k, v in self.maps.intervals.items()},
                "subsets": list(self.maps.subsets),
                "cell": self.maps.cell,
                "stagnation_s": self.maps.stagnation_s,
            },
        }


def import_modules(modules: Sequence[str]) -> None:
    """Import each module (they register policies); raise SpecError naming a failure."""
    import importlib

    for m in modules:
        try:
            importlib.import_module(m)
        except Exception as exc:  # noqa: BLE001 - any import failure is a spec error
            raise SpecError(f"cannot import module {m!r} listed in `imports`: {exc}") from exc


def _check_params(pol: PolicyEntry) -> None:
    """Check the policy's keywords against its factory's signature (no policy is built)."""
    import inspect

    from swarm_decision_env.baselines import registry

    factory = registry.factory(pol.name) if pol.name in registry.names() else None
    if factory is None:
        return
    try:
        sig = inspect.signature(factory)
    except (TypeError, ValueError):
        return
    try:
        sig.bind(**dict(pol.params))
    except TypeError as exc:
        raise SpecError(f"policy {pol.display!r}: bad params {dict(pol.params)}: {exc}") from exc
    path = dict(pol.params).get("path")
    if isinstance(path, str) and not Path(path).is_file():
        raise SpecError(f"policy {pol.display!r}: params path={path!r} is not a file")
    if pol.name == "learned":
        # Reading a model file runs nothing from it (weights only), so read it now:
        # a broken model or config fails here, not in every episode.
        try:
            registry.make(pol.name, **dict(pol.params))
        except (OSError, ValueError, TypeError) as exc:
            raise SpecError(f"policy {pol.display!r}: {exc}") from exc


def _validate_maps(maps: MapSpec) -> None:
    from swarm_decision_env.study.maps import SUBSETS

    fields.read_bool("[maps] enabled", maps.enabled, SpecError)
    if not maps.intervals:
        raise SpecError("[maps] intervals is empty")
    for name, pair in maps.intervals.items():
        if not isinstance(pair, list | tuple) or len(pair) != 2:
            raise SpecError(f"[maps] interval {name!r} must be a [T_s, T_f] pair")
        ts = fields.read_number(f"[maps] interval {name!r} T_s", pair[0], SpecError)
        tf = fields.read_number(f"[maps] interval {name!r} T_f", pair[1], SpecError)
        if not 0.0 <= ts < tf <= 1.0:
            raise SpecError(
                f"[maps] interval {name!r} = [{ts}, {tf}] must satisfy 0 <= T_s < T_f <= 1"
            )
    for s in maps.subsets:
        if s not in SUBSETS:
            raise SpecError(f"[maps] unknown subset {s!r}; known subsets: {sorted(SUBSETS)}")
    cell = fields.read_number("[maps] cell", maps.cell, SpecError)
    if not 0.0 < cell <= 4.0:
        raise SpecError(f"[maps] cell={maps.cell} is out of range: allowed (0, 4] metres")
    stagnation = fields.read_number("[maps] stagnation_s", maps.stagnation_s, SpecError)
    if not 0.0 <= stagnation <= fields.MAX_STAGNATION_S:
        raise SpecError(
            f"[maps] stagnation_s={maps.stagnation_s} is out of range: allowed "
            f"[0, {fields.MAX_STAGNATION_S}] seconds"
        )


def spec_from_dict(data: Mapping[str, Any], name: str = "sweep") -> SweepSpec:
    """Build a spec from parsed TOML (or JSON) data; every field is typed strictly.

    Raises:
        SpecError: On a missing or malformed field, naming it.
    """
    known = {"name", "seeds", "env", "policies", "maps", "imports"}
    extra = sorted(map(str, set(data) - known))
    if extra:
        raise SpecError(f"unknown top-level field(s) {extra}; allowed: {sorted(known)}")
    sweep_name = fields.check_name("name", data.get("name", name), SpecError)
    seeds = fields.read_seeds(data.get("seeds", 1), SpecError)
    env = fields.read_table("[env]", data.get("env", {}), SpecError)
    fields.check_axes("[env]", env, SpecError)
    pols = data.get("policies")
    if not isinstance(pols, list) or not pols:
        raise SpecError("a sweep needs at least one [[policies]] entry with a `name`")
    entries = [_policy_entry(i, p) for i, p in enumerate(pols)]
    maps = _map_spec(fields.read_table("[maps]", data.get("maps", {}), SpecError))
    imports = fields.read_str_list("imports", data.get("imports", []), SpecError)
    return SweepSpec(sweep_name, tuple(entries), env, seeds, maps, imports)


def _policy_entry(index: int, p: Any) -> PolicyEntry:
    where = f"[[policies]] entry {index + 1}"
    if not isinstance(p, Mapping) or "name" not in p:
        raise SpecError(f"{where} {fields.short(p)} has no `name`")
    name = fields.read_str(f"{where} name", p["name"], SpecError)
    bad = sorted(map(str, set(p) - {"name", "label", "params", "env"}))
    if bad:
        raise SpecError(f"policy {name!r}: unknown field(s) {bad}")
    label = fields.read_str(f"policy {name!r} label", p.get("label", ""), SpecError)
    if label:
        fields.check_name(f"policy {name!r} label", label, SpecError)
    params = fields.read_table(f"policy {name!r} params", p.get("params", {}), SpecError)
    env = fields.read_table(f"policy {name!r} env", p.get("env", {}), SpecError)
    fields.check_axes(f"policy {label or name!r} env", env, SpecError)
    return PolicyEntry(name, label, params, env)


def _map_spec(m: Mapping[str, Any]) -> MapSpec:
    bad = sorted(map(str, set(m) - {"enabled", "intervals", "subsets", "cell", "stagnation_s"}))
    if bad:
        raise SpecError(f"[maps]: unknown field(s) {bad}")
    intervals_raw = fields.read_table(
        "[maps] intervals", m.get("intervals", DEFAULT_INTERVALS), SpecError
    )
    intervals = {}
    for key, pair in intervals_raw.items():
        where = f"[maps] intervals {key!r}"
        if not isinstance(pair, list | tuple) or len(pair) != 2:
            raise SpecError(f"{where} must be a [T_s, T_f] pair, got {fields.short(pair)}")
        intervals[str(key)] = (
            fields.read_number(f"{where} T_s", pair[0], SpecError),
            fields.read_number(f"{where} T_f", pair[1], SpecError),
        )
    return MapSpec(
        enabled=fields.read_bool("[maps] enabled", m.get("enabled", False), SpecError),
        intervals=intervals,
        subsets=fields.read_str_list("[maps] subsets", m.get("subsets", list(DEFAULT_SUBSETS)),
                                     SpecError),  # fmt: skip
        cell=fields.read_number("[maps] cell", m.get("cell", 0.2), SpecError),
        stagnation_s=fields.read_number("[maps] stagnation_s", m.get("stagnation_s", 1.0),
                                        SpecError),  # fmt: skip
    )


def load_spec(path: str | Path) -> SweepSpec:
    """Read a sweep spec from a TOML file.

    Raises:
        SpecError: If the file cannot be read or parsed, or is malformed.
    """
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10: the same parser as the tomli package
        import tomli as tomllib  # type: ignore[no-redef]

    p = Path(path)
    try:
        data = tomllib.loads(p.read_bytes().decode("utf-8"))
    except OSError as exc:
        raise SpecError(f"cannot read sweep spec {p}: {exc}") from exc
    except UnicodeDecodeError as exc:
        raise SpecError(f"sweep spec {p} is not UTF-8 text: {exc}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"sweep spec {p} is not valid TOML: {exc}") from exc
    try:
        spec = spec_from_dict(data, name=p.stem)
    except SpecError as exc:
        raise SpecError(f"{p}: {exc}") from exc
    return dataclasses.replace(spec, source=str(p))
