"""``--set KEY=VALUE`` on the command line: one format, TOML values, in every command.

``--set n_robots=12``, ``--set floor='"tiles"'`` or ``--set floor=tiles`` (a
value that is not TOML is taken as a plain string), ``--set
rho_pairs=[[0.9, 0.1]]``. The same rule reads ``train``'s dotted keys
(``--set ppo.learning_rate=1e-3``).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: tomli is the same parser
    import tomli as tomllib  # type: ignore[no-redef]


def parse_value(raw: str) -> Any:
    """Return the TOML value ``raw`` holds, or ``raw`` itself if it is not TOML."""
    try:
        return tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        return raw


def parse_sets(items: Iterable[str], flag: str = "--set") -> dict[str, Any]:
    """Parse ``KEY=VALUE`` items into a dict (later items win).

    Raises:
        ValueError: For an item without ``=`` or with an empty key.
    """
    out: dict[str, Any] = {}
    for item in items:
        key, sep, raw = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"{flag} {item!r} is not KEY=VALUE")
        out[key.strip()] = parse_value(raw)
    return out
