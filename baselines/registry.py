"""Policy registry: ``make(name, **params)`` builds a policy by name.

The scripted strategies and the random policy are built in. Other packages
(this one's ``training`` among them) add policies without ``baselines``
importing them: through :func:`register`, or through an entry point of the
group :data:`ENTRY_POINT_GROUP` whose object is the factory, loaded the first
time the policy is built (``learned`` is declared so in ``pyproject.toml``).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterable
from importlib.metadata import EntryPoint, entry_points
from typing import Any

from swarm_decision_env.baselines.division_of_labor import DivisionOfLabor
from swarm_decision_env.baselines.honey_bee import HoneyBee
from swarm_decision_env.baselines.policy import RandomPolicy, SwarmPolicy
from swarm_decision_env.baselines.stigmergy import Stigmergy
from swarm_decision_env.core.quirks import POLICY_QUIRKS

_REGISTRY: dict[str, Callable[..., SwarmPolicy]] = {
    "random": RandomPolicy,
    "honey_bee": HoneyBee,
    "stigmergy": Stigmergy,
    "division_of_labor": DivisionOfLabor,
}


ENTRY_POINT_GROUP = "swarm_decision_env.policies"
_PLUGINS: dict[str, EntryPoint] | None = None  # read once, on first use


def register(name: str, factory: Callable[..., SwarmPolicy]) -> None:
    """Register a policy factory under ``name`` (e.g. learned policies)."""
    _REGISTRY[name] = factory


def _plugins() -> dict[str, EntryPoint]:
    global _PLUGINS
    if _PLUGINS is None:
        _PLUGINS = {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}
    return _PLUGINS


def names() -> list[str]:
    """Return the registered policy names (entry points included, not yet loaded)."""
    return sorted(set(_REGISTRY) | set(_plugins()))


def quirk_params(name: str, quirks: Iterable[str]) -> dict[str, bool]:
    """The constructor flags that turn on the policy quirks among ``quirks``.

    A policy quirk is a keyword of the strategies that have the bug (e.g.
    ``first_put_zero`` of Division of Labor); a strategy without it ignores it.

    Raises:
        ValueError: If no policy has that name.
    """
    try:
        accepted = inspect.signature(factory(name)).parameters
    except (TypeError, ValueError):
        return {}
    return {q: True for q in sorted(set(quirks) & POLICY_QUIRKS) if q in accepted}


def factory(name: str) -> Callable[..., SwarmPolicy]:
    """Return the factory registered as ``name`` (a class or a function).

    Raises:
        ValueError: If no policy has that name.
    """
    if name not in _REGISTRY and name in _plugins():
        _REGISTRY[name] = _plugins()[name].load()  # imports the plugin's module now
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ValueError(f"unknown policy {name!r}; known policies: {names()}") from None


def make(name: str, **params: Any) -> SwarmPolicy:
    """Build the policy registered as ``name`` with constructor keywords ``params``.

    Raises:
        ValueError: If no policy has that name.
    """
    return factory(name)(**params)
