"""The scenario keywords of the env config: site changes, failures, stubborn robots.

Each keyword has a tuple form and a string form (the form a sweep file's
axis or a command line holds); :class:`~swarm_decision_env.config.env_config.EnvConfig`
stores the canonical string, and :func:`site_schedule` / :func:`failure_plan`
read it back as tuples of :class:`SiteChange` / :class:`Failure`.

- ``site_changes``: ``((time_s, rho_a, rho_b), ...)`` or
  ``"time_s:rho_a:rho_b+..."``, times strictly increasing, each in
  ``[0, (max_cycles - 1) / 10]`` s (on a tick that runs), each ratio in ``[0, 1]``.
- ``failures``: ``((kind, amount, time_s), ...)`` or ``"kind:amount@time_s+..."``,
  ``kind`` one of :data:`FAILURE_KINDS`, ``amount`` an int (a number of
  robots, >= 1) or a float (a share of the swarm, in (0, 1]), ``time_s`` in
  ``[0, (max_cycles - 1) / 10]``.
- ``stubborn_share`` in [0, 1), ``stubborn_opinion`` one of
  :data:`STUBBORN_OPINIONS`, ``stubborn_put_period`` ticks in [1, 10**6].

A share becomes a number of robots as ``floor(share * n_robots + 0.5)``. At
least one robot must stay a voter (neither stubborn nor failed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from swarm_decision_env.core.validation import as_float, check_float

FAILURE_KINDS = ("crash", "mute", "motor")
STUBBORN_OPINIONS = ("worse", "better", "A", "B")
SCENARIO_DEFAULTS: dict[str, Any] = {
    "site_changes": "",
    "failures": "",
    "stubborn_share": 0.0,
    "stubborn_opinion": "worse",
    "stubborn_put_period": 50,
}
"""The scenario keywords and their defaults (the study's static, healthy, honest swarm)."""
MAX_PUT_PERIOD = 10**6


@dataclass(frozen=True)
class SiteChange:
    """A change of the two sites' fill ratios at ``time_s``.

    Attributes:
        time_s: Simulated time of the change, in seconds.
        rho_a: Zone A's fill ratio from then on.
        rho_b: Zone B's fill ratio from then on.
        tick: The first tick run with the new ratios (the tick starting at
            ``time_s``, or the next one if ``time_s`` falls between ticks).
    """

    time_s: float
    rho_a: float
    rho_b: float
    tick: int


@dataclass(frozen=True)
class Failure:
    """Robots that fail at ``time_s``.

    Attributes:
        kind: ``"crash"``, ``"mute"`` or ``"motor"``.
        amount: A number of robots (int) or a share of the swarm (float).
        time_s: Simulated time of the failure, in seconds.
        tick: The first tick run with the robots failed.
    """

    kind: str
    amount: int | float
    time_s: float
    tick: int

    def count(self, n_robots: int) -> int:
        """The number of robots that fail in a swarm of ``n_robots``."""
        return self.amount if isinstance(self.amount, int) else share_count(self.amount, n_robots)


def share_count(share: float, n_robots: int) -> int:
    """A share of the swarm as a number of robots, rounded half up."""
    return int(math.floor(share * n_robots + 0.5))


def first_tick(time_s: float, ticks_per_second: int) -> int:
    """The first tick that starts at or after ``time_s`` (tick k starts at k / tps s).

    Raises:
        ValueError: If the time is so large that its tick count is not finite.
    """
    ticks = time_s * ticks_per_second - 1e-9
    if not math.isfinite(ticks):
        raise ValueError(f"a time of {time_s!r} s is out of range: {ticks} ticks")
    return int(math.ceil(ticks))


def _number(name: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{name}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"{name}: {text!r} must be finite")
    return value + 0.0  # -0.0 and 0.0 are one value


def _as_number(name: str, value: Any) -> float:
    if isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_):
        value = as_float(name, int(value))  # a huge int: a ValueError naming it
    check_float(name, value, -math.inf)
    return float(value) + 0.0  # -0.0 and 0.0 are one time, one canonical string


def _time(name: str, value: float, max_cycles: int, tps: int) -> None:
    # The event must fall on a tick that runs: tick max_cycles - 1 is the last.
    limit = (max_cycles - 1) / tps
    if not (0.0 <= value <= limit + 1.0 / tps and first_tick(value, tps) <= max_cycles - 1):
        raise ValueError(
            f"{name}={value!r} s is out of range: allowed [0, {limit:g}] s, the start of the "
            f"last tick (max_cycles={max_cycles} ticks at {tps} ticks/s)"
        )


def _entries(name: str, value: Any, size: int) -> list[Any]:
    if isinstance(value, str):
        return [e for e in value.split("+") if e.strip()]
    if not isinstance(value, tuple | list):
        raise TypeError(
            f"{name} must be a tuple of {size}-tuples or a '+'-joined string, "
            f"got {type(value).__name__} {value!r}"
        )
    for entry in value:
        if not isinstance(entry, tuple | list) or len(entry) != size:
            raise TypeError(f"{name} entries must be {size}-tuples, got {entry!r}")
    return list(value)


def canonical_site_changes(value: Any, max_cycles: int, tps: int) -> str:
    """Validate ``site_changes`` and return its canonical string form.

    Raises:
        TypeError: A value of the wrong kind.
        ValueError: A time or ratio out of range, or times not increasing.
    """
    rows: list[tuple[float, float, float]] = []
    for entry in _entries("site_changes", value, 3):
        if isinstance(entry, str):
            parts = entry.split(":")
            if len(parts) != 3:
                raise ValueError(f"site_changes entry {entry!r} must be 'time_s:rho_a:rho_b'")
            t, a, b = (_number("site_changes", p) for p in parts)
        else:
            t, a, b = (_as_number("site_changes", v) for v in entry)
        _time("site_changes time", t, max_cycles, tps)
        for label, rho in (("rho_a", a), ("rho_b", b)):
            if not 0.0 <= rho <= 1.0:
                raise ValueError(
                    f"site_changes {label}={rho!r} at {t:g} s is out of range: allowed [0, 1]"
                )
        if rows and first_tick(t, tps) <= first_tick(rows[-1][0], tps):
            raise ValueError(
                f"site_changes times must increase by at least one tick: {t:g} s follows "
                f"{rows[-1][0]:g} s"
            )
        rows.append((t, a, b))
    return "+".join(f"{t!r}:{a!r}:{b!r}" for t, a, b in rows)


def canonical_failures(value: Any, max_cycles: int, tps: int) -> str:
    """Validate ``failures`` and return its canonical string form.

    Raises:
        TypeError: A value of the wrong kind.
        ValueError: An unknown kind, an amount or a time out of range.
    """
    rows: list[tuple[str, int | float, float]] = []
    for entry in _entries("failures", value, 3):
        amount: int | float
        if isinstance(entry, str):
            kind, sep, rest = entry.partition(":")
            amount_text, sep2, time_text = rest.partition("@")
            if not (sep and sep2):
                raise ValueError(f"failures entry {entry!r} must be 'kind:amount@time_s'")
            kind = kind.strip()
            amount_text = amount_text.strip()
            is_int = amount_text.isascii() and amount_text.isdigit()
            amount = int(amount_text) if is_int else _number("failures amount", amount_text)
            t = _number("failures time", time_text)
        else:
            kind, amount, raw_t = entry
            if isinstance(amount, np.generic) and isinstance(amount, np.integer | np.floating):
                amount = amount.item()  # a NumPy scalar is the number it holds
            if isinstance(amount, bool) or not isinstance(amount, int | float):
                raise TypeError(f"failures amount must be an int or a float, got {amount!r}")
            t = _as_number("failures time", raw_t)
        if kind not in FAILURE_KINDS:
            raise ValueError(
                f"failures kind {kind!r} is not allowed: choose one of {list(FAILURE_KINDS)}"
            )
        if isinstance(amount, int):
            if amount < 1:
                raise ValueError(
                    f"failures amount={amount!r} is out of range: a count is an int >= 1"
                )
        elif not (math.isfinite(amount) and 0.0 < amount <= 1.0):
            raise ValueError(
                f"failures amount={amount!r} is out of range: a share is a float in (0, 1]"
            )
        _time("failures time", t, max_cycles, tps)
        rows.append((kind, amount, t))
    return "+".join(f"{k}:{a!r}@{t!r}" for k, a, t in rows)


def site_schedule(canonical: str, tps: int) -> tuple[SiteChange, ...]:
    """Read the canonical ``site_changes`` string back as :class:`SiteChange` entries."""
    out = []
    for entry in filter(None, canonical.split("+")):
        t, a, b = (float(p) for p in entry.split(":"))
        out.append(SiteChange(time_s=t, rho_a=a, rho_b=b, tick=first_tick(t, tps)))
    return tuple(out)


def failure_plan(canonical: str, tps: int) -> tuple[Failure, ...]:
    """Read the canonical ``failures`` string back as :class:`Failure` entries."""
    out = []
    for entry in filter(None, canonical.split("+")):
        kind, rest = entry.split(":", 1)
        amount_text, time_text = rest.split("@")
        amount: int | float = (
            int(amount_text)
            if amount_text.isascii() and amount_text.isdigit()
            else float(amount_text)
        )
        t = float(time_text)
        out.append(Failure(kind=kind, amount=amount, time_s=t, tick=first_tick(t, tps)))
    return tuple(out)


def check_scenario(
    n_robots: int,
    rho_a: float,
    rho_b: float,
    failures: str,
    stubborn_share: float,
    stubborn_opinion: str,
    tps: int,
) -> None:
    """Check the keywords that depend on each other: one voter left, a worse site to back.

    Raises:
        ValueError: Naming the keywords and the counts.
    """
    if stubborn_opinion in ("worse", "better") and stubborn_share > 0.0 and rho_a == rho_b:
        raise ValueError(
            f"stubborn_opinion={stubborn_opinion!r} needs rho_a != rho_b (both are {rho_a!r}): "
            "name the zone, 'A' or 'B'"
        )
    stubborn = share_count(stubborn_share, n_robots)
    plan = failure_plan(failures, tps)
    for failure in plan:
        if failure.count(n_robots) == 0:  # a share that rounds to no robot: a silent no-op
            raise ValueError(
                f"failures entry {failure.kind}:{failure.amount!r}@{failure.time_s:g} strikes no "
                f"robot of n_robots={n_robots} (the share rounds to 0): give a larger share "
                "or a count of robots"
            )
    failed = sum(f.count(n_robots) for f in plan)
    if stubborn + failed > n_robots - 1:
        raise ValueError(
            f"stubborn_share={stubborn_share!r} ({stubborn} robots) and failures={failures!r} "
            f"({failed} robots) leave {n_robots - stubborn - failed} of n_robots={n_robots} "
            "voting: at least one robot must stay a voter"
        )


def scenario_active(config: Any) -> bool:
    """Whether ``config`` changes the study's task: a site change, a failure or stubborn robots."""
    return bool(config.site_changes or config.failures or config.stubborn_share > 0.0)
