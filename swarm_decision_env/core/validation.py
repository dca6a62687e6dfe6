"""The one set of value checks behind every config, strategy and wrapper keyword.

Each check raises, naming the keyword, the value and what is allowed: a
``TypeError`` for a value of the wrong kind (a bool is not an int, a string
is not a number), a ``ValueError`` for one out of range. NumPy scalars count
as the numbers they hold. :class:`~swarm_decision_env.config.env_config.EnvConfig`, the
scripted strategies, the training controller, wrapper and config all use
them, so the same mistake reads the same everywhere.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

_INT = (int, np.integer)
_NUMBER = (int, float, np.integer, np.floating)


def check_int(
    name: str, value: Any, low: int, high: int | None = None, *,
    type_error: type[Exception] = TypeError,
) -> None:  # fmt: skip
    """Check that ``value`` is an int in [low, high] (``high`` None: no upper limit).

    Args:
        name: The keyword, named in the error.
        value: Its value.
        low: The smallest value allowed.
        high: The largest value allowed, or None.
        type_error: The class raised for a value that is not an int (a
            config read from a file may want ``ValueError`` for both).
    """
    if isinstance(value, bool | np.bool_) or not isinstance(value, _INT):
        raise type_error(f"{name} must be an int, got {type(value).__name__} {value!r}")
    if value < low or (high is not None and value > high):
        allowed = f"[{low}, {high}]" if high is not None else f">= {low}"
        raise ValueError(f"{name}={value!r} is out of range: allowed {allowed}")


def as_float(name: str, value: int) -> float:
    """An int given for a float keyword as that float; one too large is a ``ValueError``."""
    try:
        return float(value)
    except OverflowError:
        shown = f"an int of {len(str(abs(value)))} digits"
        raise ValueError(f"{name}={shown} is out of range: too large for a float") from None


def check_float(
    name: str, value: Any, low: float, high: float = math.inf, *,
    low_open: bool = False, high_open: bool = False,
) -> None:  # fmt: skip
    """Check that ``value`` is a finite number in the interval from ``low`` to ``high``.

    Args:
        name: The keyword, named in the error.
        value: Its value.
        low: The lower bound (``-math.inf``: none).
        high: The upper bound (``math.inf``: none).
        low_open: Exclude ``low`` itself.
        high_open: Exclude ``high`` itself.
    """
    if isinstance(value, bool | np.bool_) or not isinstance(value, _NUMBER):
        raise TypeError(f"{name} must be a number, got {type(value).__name__} {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{name}={value!r} must be finite")
    too_low = value <= low if low_open else value < low
    too_high = value >= high if high_open else value > high
    if too_low or too_high:
        left = "(" if low_open else "["
        right = ")" if high_open or high == math.inf else "]"
        raise ValueError(f"{name}={value!r} is out of range: allowed {left}{low}, {high}{right}")


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> None:
    """Check that ``value`` is one of ``choices``."""
    if value not in choices:
        raise ValueError(f"{name}={value!r} is not allowed: choose one of {list(choices)}")


def check_bool(name: str, value: Any) -> None:
    """Check that ``value`` is a bool (the string "False" is not)."""
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"{name} must be a bool, got {type(value).__name__} {value!r}")
