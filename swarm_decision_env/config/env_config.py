"""Validated configuration of the swarm decision environment.

Every keyword of :func:`swarm_decision_env.swarm_decision_v0.parallel_env` is a
field of :class:`EnvConfig`. The defaults are the reference parameters of the
study (see ``docs/environment.md`` for where each one comes from). Values are
checked once, at construction: a wrong type is a ``TypeError`` and a value out
of range a ``ValueError``, each naming the keyword, the value and the allowed
range, so nothing fails later in the middle of an episode. An int given for a
float keyword is stored as that float (one too large for a float is a
``ValueError`` naming it), so the kernels only ever see the types they expect.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from swarm_decision_env.core.constants import (  # noqa: F401 - the robot constants, also read from here
    CONFLICT_HANDLER_NAMES,
    MAX_MESSAGE_BYTES,
    ROBOT_MASS,
    ROBOT_RADIUS,
    TICKS_PER_SECOND,
    WHEEL_DISTANCE,
)
from swarm_decision_env.core.nest import nest_capacity
from swarm_decision_env.core.quirks import resolve_quirks
from swarm_decision_env.core.validation import (
    as_float,
    check_bool,
    check_choice,
    check_float,
    check_int,
)

FLOOR_MODELS = ("bernoulli", "tiles")
PLACEMENTS = ("uniform", "normal")
CONFLICT_HANDLERS = CONFLICT_HANDLER_NAMES  # the built-in handlers (world.comms.stigmergy)
RENDER_MODES = ("human", "rgb_array")
PHYSICS_BACKENDS = ("pymunk", "fast")

MAX_TILES_PER_SIDE = 4096  # floor="tiles": the grid is at most 4096 x 4096 tiles
MAX_CYCLES = 2**31 - 1  # ticks (about 6.8 simulated years); results store int64 columns


def _check_conflict_handler(handler: Any) -> None:
    # The radio kernel calls the handler from numba: a plain Python function or
    # one with the wrong arity would only fail there, mid-episode, so check now.
    from numba.core.dispatcher import Dispatcher

    expected = "(local_value, local_writer, incoming_value, incoming_writer) -> bool"
    if not isinstance(handler, Dispatcher):
        raise TypeError(
            f"conflict_handler must be one of {list(CONFLICT_HANDLERS)} or a numba.njit "
            f"function {expected}, got {handler!r}"
        )
    arity = len(inspect.signature(handler.py_func).parameters)
    if arity != 4:
        raise TypeError(
            f"conflict_handler must take 4 arguments {expected}, got {handler!r} taking {arity}"
        )
    # Compile it for the kernel's argument types (float64, int64, float64, int64)
    # now: a typing error would otherwise surface inside the first step.
    try:
        result = handler(0.5, 0, 0.25, 1)
    except Exception as err:
        raise TypeError(
            f"conflict_handler {handler!r} fails on (0.5, 0, 0.25, 1), a call as the radio "
            f"kernel makes it {expected}: {type(err).__name__}: {err}"
        ) from None
    if not isinstance(result, bool | np.bool_):
        raise TypeError(
            f"conflict_handler must return a bool {expected}, got {handler!r} returning "
            f"{type(result).__name__} {result!r}"
        )


@dataclass(frozen=True)
class EnvConfig:
    """Every keyword of the environment, with the study's reference defaults.

    Attributes:
        n_robots: Swarm size N (>= 1). The study sweeps 2 to 150.
        comm_range: Radio range R in metres, in [0, arena diagonal] (5.66 m in
            the 4 m arena); the study uses 0.4, 0.8, 1.2.
        rho_a: Fill ratio (probability of white) of zone A, in [0, 1].
        rho_b: Fill ratio of zone B, in [0, 1].
        floor: ``"bernoulli"`` (each ground reading a fresh draw, as the
            reference configuration) or ``"tiles"`` (a persistent tile grid per
            episode, as the paper's text describes).
        tile_size: Tile edge in metres for ``floor="tiles"``, in (0, 1], and at
            least ``arena_size / 4096`` with the tile floor (at most 4096 tiles a side).
        placement: ``"uniform"`` over the nest or ``"normal"`` around its centre.
        placement_std: Standard deviation (x, y share it) of the normal placement,
            in metres, in (0, 2].
        packet_bytes: Radio packet budget per robot per tick, in bytes; at least the
            largest message (68 B) so that every message can be sent.
        packet_loss: Probability that one packet from a sender to one receiver is
            lost, in [0, 1).
        beacon_relay: The beacons relay the stigmergy as the study's beacons do
            (Khepera robots running the same script): 10 more stigmergy nodes
            at the beacon positions, sending at the beacon range one stigmergy
            message a tick in the room their zone broadcast leaves (none on
            every tenth tick, Buzz's swarm list), their own conflicts left out
            of the metrics. On by default (the study's stack does it); off,
            the beacons only tell robots their zone (docs/physics_fidelity.md).
        max_cycles: Episode length limit in ticks (10 ticks per second), in
            [1, 2**31 - 1].
        physics_substeps: Chipmunk substeps per tick, in [1, 100]. The default 10
            is ARGoS's; fewer are cheaper but shift the study's metrics at high
            density (docs/physics_fidelity.md), so lower it only knowingly.
        physics: The rigid-body backend: ``"pymunk"`` (Chipmunk through pymunk,
            the reference) or ``"fast"`` (the same model compiled with numba,
            :class:`~swarm_decision_env.world.physics.fast.FastSwarmPhysics`: a lone
            robot, a single contact or a wall slide follow pymunk to rounding,
            a jam solves its contacts in another order; docs/physics_fidelity.md,
            "Physics backends").
        max_speed: Wheel speed limit in m/s, in (0, 2].
        arena_size: Side of the square arena in metres, in [2, 100]; the zones,
            beacons and light scale with it (4 m in the study).
        stigmergy_keys: Number of virtual stigmergy keys, in [1, 16] (the study uses
            two: the aggregates of zone A and zone B).
        conflict_handler: How equal-timestamp entries by different writers are
            resolved: ``"max_value"`` (the study), ``"min_value"``, or a
            ``numba.njit`` function ``(local_value, local_writer, incoming_value,
            incoming_writer) -> bool`` returning True to keep the incoming entry.
            It must pick the same entry whichever side holds it (the built-in
            ones break value ties by the larger writer id), or the two robots
            re-broadcast their entries and count a conflict every tick.
        reward_time: Team reward per tick before consensus (a time penalty).
        reward_correct: Team reward on the tick the swarm agrees on the better zone.
        reward_wrong: Team reward on the tick the swarm agrees on the worse zone.
        reward_avoidance: Team reward per robot-tick in collision avoidance,
            divided by N.
        reward_conflict: Team reward per stigmergy conflict, divided by N.
        reward_radio_byte: Team reward per byte sent on the radio, divided by N.
        privileged_observations: Append ground-truth position and heading
            (x, y, cos, sin) to each observation; off by default, for analysis
            and ablations only.
        render_mode: ``None``, ``"rgb_array"`` or ``"human"``.
        render_radio_links: Draw a line between robots within radio range.
        profile: ``"default"`` (the study's scripts on a correct simulator) or
            ``"study"`` (every quirk of the study's stack on, to reproduce its
            published numbers); see :mod:`swarm_decision_env.core.quirks`.
        quirks: Explicit quirk names (a tuple, any subset of
            :data:`swarm_decision_env.core.quirks.QUIRKS`, or one string joining them
            with "+", e.g. ``"light_index+first_put_zero"``; ``""`` is none)
            replacing the profile's set; None (default) takes the profile's.
        site_changes: Changes of the sites' fill ratios during the episode:
            ``((time_s, rho_a, rho_b), ...)`` or ``"300:0.1:0.9+600:0.9:0.1"``;
            stored as that canonical string, ``""`` (default) for none. See
            :mod:`swarm_decision_env.config.scenario_config` and docs/scenarios.md.
        failures: Robots that fail: ``((kind, amount, time_s), ...)`` or
            ``"crash:0.1@300+mute:3@0"``, kind ``"crash"``, ``"mute"`` or
            ``"motor"``, amount a count (int) or a share (float in (0, 1]);
            stored as the canonical string, ``""`` (default) for none.
        stubborn_share: Share of robots that always vote, broadcast and put
            ``stubborn_opinion`` whatever their policy says, in [0, 1).
        stubborn_opinion: What the stubborn robots back: ``"worse"`` (default;
            the worse site at the start of the episode), ``"better"``, ``"A"``
            or ``"B"``.
        stubborn_put_period: Ticks between two stigmergy puts of a stubborn
            robot (its zone's key 1.0, the other keys 0.0), in [1, 10**6].
    """

    n_robots: int = 20
    comm_range: float = 0.8
    rho_a: float = 0.9
    rho_b: float = 0.1
    floor: str = "bernoulli"
    tile_size: float = 0.1
    placement: str = "uniform"
    placement_std: float = 0.5
    packet_bytes: int = 75
    packet_loss: float = 0.0
    beacon_relay: bool = True
    max_cycles: int = 60_000
    physics_substeps: int = 10
    physics: str = "pymunk"
    max_speed: float = 0.5
    arena_size: float = 4.0
    stigmergy_keys: int = 2
    conflict_handler: str | Callable[..., bool] = "max_value"
    reward_time: float = -0.01
    reward_correct: float = 10.0
    reward_wrong: float = -10.0
    reward_avoidance: float = 0.0
    reward_conflict: float = 0.0
    reward_radio_byte: float = 0.0
    privileged_observations: bool = False
    render_mode: str | None = None
    render_radio_links: bool = False
    profile: str = "default"
    quirks: tuple[str, ...] | str | None = None
    site_changes: tuple[tuple[float, float, float], ...] | str = ""
    failures: tuple[tuple[str, int | float, float], ...] | str = ""
    stubborn_share: float = 0.0
    stubborn_opinion: str = "worse"
    stubborn_put_period: int = 50

    def __post_init__(self) -> None:
        """Validate every field; raise TypeError or ValueError naming it."""
        # NumPy scalars (a sweep over np.arange, a value read from an array) are
        # the numbers they hold: store them as Python int / float / bool.
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.generic) and isinstance(value, np.bool_ | np.number):
                object.__setattr__(self, f.name, value.item())
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if str(f.type) == "float" and isinstance(value, int) and not isinstance(value, bool):
                object.__setattr__(self, f.name, as_float(f.name, value))
        check_int("n_robots", self.n_robots, 1)
        check_float("comm_range", self.comm_range, 0.0)
        check_float("rho_a", self.rho_a, 0.0, 1.0)
        check_float("rho_b", self.rho_b, 0.0, 1.0)
        check_choice("floor", self.floor, FLOOR_MODELS)
        check_float("tile_size", self.tile_size, 0.0, 1.0, low_open=True)
        check_choice("placement", self.placement, PLACEMENTS)
        check_float("placement_std", self.placement_std, 0.0, 2.0, low_open=True)
        check_int("packet_bytes", self.packet_bytes, MAX_MESSAGE_BYTES, 65_535)
        check_float("packet_loss", self.packet_loss, 0.0, 1.0, high_open=True)
        check_int("max_cycles", self.max_cycles, 1, MAX_CYCLES)
        check_int("physics_substeps", self.physics_substeps, 1, 100)
        check_choice("physics", self.physics, PHYSICS_BACKENDS)
        check_float("max_speed", self.max_speed, 0.0, 2.0, low_open=True)
        check_float("arena_size", self.arena_size, 2.0, 100.0)
        # A range beyond the arena's diagonal reaches every robot already: rejected,
        # not clamped, so that a table never shows a range that did not apply.
        check_float("comm_range", self.comm_range, 0.0, self.arena_size * math.sqrt(2.0))
        if (
            self.floor == "tiles"
            and math.ceil(self.arena_size / self.tile_size) > MAX_TILES_PER_SIDE
        ):
            # The grid is drawn at every reset: a tiny tile would exhaust memory there.
            low = self.arena_size / MAX_TILES_PER_SIDE
            raise ValueError(
                f"tile_size={self.tile_size!r} is out of range for floor='tiles' in a "
                f"{self.arena_size} m arena: allowed [{low:.6g}, 1.0] (at most "
                f"{MAX_TILES_PER_SIDE} tiles per side)"
            )
        check_int("stigmergy_keys", self.stigmergy_keys, 1, 16)
        if isinstance(self.conflict_handler, str):
            check_choice("conflict_handler", self.conflict_handler, CONFLICT_HANDLERS)
        else:
            _check_conflict_handler(self.conflict_handler)
        for name in (
            "reward_time",
            "reward_correct",
            "reward_wrong",
            "reward_avoidance",
            "reward_conflict",
            "reward_radio_byte",
        ):
            check_float(name, getattr(self, name), -math.inf)
        check_bool("privileged_observations", self.privileged_observations)
        check_bool("beacon_relay", self.beacon_relay)
        if self.render_mode is not None:
            check_choice("render_mode", self.render_mode, RENDER_MODES)
        check_bool("render_radio_links", self.render_radio_links)
        if isinstance(self.quirks, str):  # "a+b": the form a sweep file's axis can hold
            names = tuple(q for q in self.quirks.split("+") if q)
            object.__setattr__(self, "quirks", names)
        if self.quirks is not None:
            if not isinstance(self.quirks, tuple | list):
                raise TypeError(
                    f"quirks must be a tuple of quirk names, a '+'-joined string of them "
                    f"or None, got {type(self.quirks).__name__} {self.quirks!r}"
                )
            if not all(isinstance(q, str) for q in self.quirks):
                raise TypeError(f"quirks must hold quirk names (str), got {self.quirks!r}")
            object.__setattr__(self, "quirks", tuple(sorted(set(self.quirks))))
        active = resolve_quirks(self.profile, self.quirks)
        if "keep_local_on_equal" in active and not isinstance(self.conflict_handler, str):
            raise ValueError(
                "quirks: 'keep_local_on_equal' changes a built-in conflict handler's ties; "
                f"it cannot apply to the custom conflict_handler={self.conflict_handler!r}"
            )
        self._check_scenario()
        capacity = nest_capacity(self.arena_size)
        if self.n_robots > capacity:
            raise ValueError(
                f"n_robots={self.n_robots} is out of range: allowed [1, {capacity}], "
                f"the most that the nest of a {self.arena_size} m arena holds without "
                "overlap (raise arena_size for more)"
            )

    def _check_scenario(self) -> None:
        from swarm_decision_env.config import scenario_config as sc

        tps = TICKS_PER_SECOND
        changes = sc.canonical_site_changes(self.site_changes, self.max_cycles, tps)
        object.__setattr__(self, "site_changes", changes)
        failures = sc.canonical_failures(self.failures, self.max_cycles, tps)
        object.__setattr__(self, "failures", failures)
        check_float("stubborn_share", self.stubborn_share, 0.0, 1.0, high_open=True)
        check_choice("stubborn_opinion", self.stubborn_opinion, sc.STUBBORN_OPINIONS)
        check_int("stubborn_put_period", self.stubborn_put_period, 1, sc.MAX_PUT_PERIOD)
        sc.check_scenario(
            self.n_robots, self.rho_a, self.rho_b, failures, self.stubborn_share,
            self.stubborn_opinion, tps,
        )  # fmt: skip

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> EnvConfig:
        """Build a config, raising ``TypeError`` that lists the allowed keywords.

        Args:
            **kwargs: Any subset of the fields of :class:`EnvConfig`.

        Returns:
            The validated config.
        """
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(kwargs) - names)
        if unknown:
            raise TypeError(
                f"unknown keyword argument(s) {unknown}; allowed keywords: {sorted(names)}"
            )
        return cls(**kwargs)

    def as_kwargs(self) -> dict[str, Any]:
        """Return the keywords that rebuild this config (for pickling and tables)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @property
    def active_quirks(self) -> frozenset[str]:
        """The quirks in force: the profile's set, or the explicit ``quirks``."""
        # After validation ``quirks`` is a sorted tuple of names or None.
        return resolve_quirks(self.profile, None if self.quirks is None else tuple(self.quirks))

    @property
    def ticks_per_second(self) -> int:
        """Control ticks per simulated second (10, as ARGoS in the study)."""
        return TICKS_PER_SECOND


def keyword_names() -> list[str]:
    """Return the names of all environment keywords, in declaration order."""
    return [f.name for f in dataclasses.fields(EnvConfig)]
