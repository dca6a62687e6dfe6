"""Policy registry: ``make(name, **params)`` builds a policy by name."""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterable
from typing import Any

from swarm_decision_env.baselines.division_of_labor import DivisionOfLabor
from swarm_decision_env.baselines.honey_bee import HoneyBee
from swarm_decision_env.baselines.policy import RandomPolicy, SwarmPolicy
from swarm_decision_env.baselines.stigmergy import Stigmergy
from swarm_decision_env.quirks import POLICY_QUIRKS

_REGISTRY: dict[str, Callable[..., SwarmPolicy]] = {
    "random": RandomPolicy,
    "honey_bee": HoneyBee,
    "stigmergy": Stigmergy,
    "division_of_labor": DivisionOfLabor,
}


def register(name: str, factory: Callable[..., SwarmPolicy]) -> None:
    """Register a policy factory under ``name`` (e.g. learned policies)."""
    _REGISTRY[name] = factory


def names() -> list[str]:
    """Return the registered policy names."""
    return sorted(_REGISTRY)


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


def _make_learned(
    path: str, config: str | None = None, deterministic: bool = False
) -> SwarmPolicy:
    """Build ``"learned"``: a trained model file; torch is imported only here.

    Args:
        path: The model file (``model.zip`` of a training run).
        config: Its training config; by default the ``config.toml`` beside it.
        deterministic: Act on the network's most likely action instead of sampling.
    """
    from swarm_decision_env.training.learned import LearnedPolicy

    return LearnedPolicy(path, config=config, deterministic=deterministic)


register("learned", _make_learned)
