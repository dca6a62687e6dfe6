"""Strictly typed reading of sweep spec fields, with the limits that keep a sweep sane.

Each reader takes a value as parsed from TOML (or JSON) and returns it, or
raises the error class given to it (``SpecError``, ``ResultsError``), naming
the field, the value and what is allowed. No value is coerced:
``enabled = "no"`` is an error, not ``True``.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

MAX_SEEDS = 100_000  # seeds of one sweep (a count, or the length of a list)
MAX_SEED = 2**63 - 1  # rows store the seed as int64
MAX_EPISODES = 1_000_000  # episodes of one sweep: policies x grid points x seeds
MAX_STAGNATION_S = 1e6  # [maps] stagnation_s, seconds
MAX_MAP_SIDE = 1000  # [maps] cells a side of the arena (the study: 4 m / 0.2 m = 20)
NAME_RULE = "1 to 100 letters, digits, '.', '_', '+' or '-', starting with a letter or digit"
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._+-]{0,99}")


def short(value: Any, limit: int = 60) -> str:
    """Return ``repr(value)``, cut to ``limit`` characters."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def check_name(field: str, value: Any, error: type[Exception]) -> str:
    """Return ``value`` if it is a safe name (a file name part: no '/', no '..')."""
    if not isinstance(value, str) or _NAME.fullmatch(value) is None:
        raise error(f"{field}={short(value)} is not allowed: a name is {NAME_RULE}")
    return value


def read_bool(field: str, value: Any, error: type[Exception]) -> bool:
    """Return ``value`` if it is a boolean (``true`` / ``false`` in TOML)."""
    if not isinstance(value, bool):
        raise error(f"{field} must be true or false, got {type(value).__name__} {short(value)}")
    return value


def read_number(field: str, value: Any, error: type[Exception]) -> float:
    """Return ``value`` as a finite float if it is an int or a float (not a bool or string)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise error(f"{field} must be a number, got {type(value).__name__} {short(value)}")
    try:
        number = float(value)
    except OverflowError:
        raise error(f"{field}={short(value)} is out of range: too large for a float") from None
    if not math.isfinite(number):
        raise error(f"{field}={short(value)} must be a finite number")
    return number


def read_str(field: str, value: Any, error: type[Exception]) -> str:
    """Return ``value`` if it is a string."""
    if not isinstance(value, str):
        raise error(f"{field} must be a string, got {type(value).__name__} {short(value)}")
    return value


def read_str_list(field: str, value: Any, error: type[Exception]) -> tuple[str, ...]:
    """Return ``value`` as a tuple if it is a list of strings."""
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise error(f"{field} must be a list of strings, got {short(value)}")
    return tuple(value)


def read_table(field: str, value: Any, error: type[Exception]) -> dict[str, Any]:
    """Return ``value`` as a dict if it is a table."""
    if not isinstance(value, Mapping):
        raise error(f"{field} must be a table, got {type(value).__name__} {short(value)}")
    return dict(value)


def read_seeds(value: Any, error: type[Exception]) -> tuple[int, ...]:
    """Return the seeds: a count ``n`` (seeds 0..n-1) or a list of distinct ints."""
    if isinstance(value, int) and not isinstance(value, bool):
        if not 1 <= value <= MAX_SEEDS:
            raise error(
                f"seeds={short(value)} is out of range: allowed a count in [1, {MAX_SEEDS}]"
            )
        return tuple(range(value))
    if not isinstance(value, list):
        raise error(f"seeds must be an int (a count) or a list of ints, got {short(value)}")
    return check_seeds(value, error)


def check_seeds(seeds: Sequence[Any], error: type[Exception]) -> tuple[int, ...]:
    """Return ``seeds`` if it is 1 to MAX_SEEDS distinct ints in [0, 2**63 - 1]."""
    if not 1 <= len(seeds) <= MAX_SEEDS:
        raise error(f"seeds has {len(seeds)} entries: allowed 1 to {MAX_SEEDS}")
    for s in seeds:
        if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s <= MAX_SEED:
            raise error(f"seed {short(s)} is not allowed: a seed is an int in [0, 2**63 - 1]")
    if len(set(seeds)) != len(seeds):
        dup = sorted(s for s, count in Counter(seeds).items() if count > 1)
        raise error(f"seeds repeat {dup[:10]}: each seed runs once, list it once")
    return tuple(seeds)


def check_axes(scope: str, env: Mapping[str, Any], error: type[Exception]) -> None:
    """Check the grid axes of an env table: no empty list, no repeated value, no table.

    A list is an axis (``n_robots = [2, 4]``); a keyword whose value is itself a
    list takes a list of them (``quirks = [["light_index"]]``).
    """
    for key, value in env.items():
        if isinstance(value, Mapping):
            raise error(f"{scope} {key} must be a value or a list of values, not a table")
        if isinstance(value, list | tuple):
            if not value:
                raise error(f"{scope} {key} = [] is an empty grid axis: give at least one value")
            for v in value:  # a list in an axis is one value (of quirks, say), a table is not
                if isinstance(v, Mapping):
                    raise error(f"{scope} {key} = {short(value)}: an axis holds values, not tables")
            if len({(type(v).__name__, repr(v)) for v in value}) != len(value):
                raise error(f"{scope} {key} = {short(value)} repeats a value: list each once")


def grid_size(env: Mapping[str, Any]) -> int:
    """Return the number of grid points of an env table (its axes' lengths multiplied)."""
    size = 1
    for value in env.values():
        if isinstance(value, list | tuple):
            size *= len(value)
    return size
