"""Named quirks: bugs of the study's own stack, reproducible one by one.

The default world is the study's scripts on a correct simulator. Each bug of
the study's stack (ARGoS 3, the Khepera IV plugin, the Buzz scripts) that
changes results is a named quirk, off by default; ``profile="study"`` turns
them all on, and ``quirks=(...)`` picks any subset. Env quirks change the
world (sensors, the stigmergy protocol); policy quirks change the scripted
strategies and reach them through
:func:`swarm_decision_env.baselines.run_episode`, which passes the env's
active policy quirks to the strategy it builds. ``docs/quirks.md`` gives where
each lives in the study's stack and its measured effect.
"""

from __future__ import annotations

from dataclasses import dataclass

ENV = "env"
POLICY = "policy"
PROFILES = ("default", "study")


@dataclass(frozen=True)
class Quirk:
    """One bug of the study's stack.

    Attributes:
        name: The quirk's name (the value in ``quirks=``).
        side: ``"env"`` (the world) or ``"policy"`` (the scripted strategies).
        summary: What it does, one line.
    """

    name: str
    side: str
    summary: str


QUIRKS: dict[str, Quirk] = {
    q.name: q
    for q in (
        Quirk(
            "light_index",
            ENV,
            "the light sensor picks its centre sensor as round(bearing / 15 deg) mod 8 "
            "instead of / 45 deg, so for about half of all bearings at most 2 sensors read",
        ),
        Quirk(
            "proximity_inside_miss",
            ENV,
            "a proximity ray that starts inside another robot's body reads nothing "
            "instead of 1.0",
        ),
        Quirk(
            "keep_local_on_equal",
            ENV,
            "a stigmergy conflict between equal values keeps the local entry, so two "
            "equal entries with one clock bounce and count a conflict every tick",
        ),
        Quirk(
            "first_put_zero",
            POLICY,
            "a Division of Labor sampler's first put writes 0.0 (its belief variable "
            "starts at 0 and is put before the first batch of samples is averaged)",
        ),
        Quirk(
            "networker_tie_reset",
            POLICY,
            "a Division of Labor networker that reads two equal aggregates resets its "
            "opinion to undecided",
        ),
    )
}

ENV_QUIRKS = frozenset(n for n, q in QUIRKS.items() if q.side == ENV)
POLICY_QUIRKS = frozenset(n for n, q in QUIRKS.items() if q.side == POLICY)


def resolve_quirks(profile: str, quirks: tuple[str, ...] | None) -> frozenset[str]:
    """Return the active quirks of a profile and an explicit selection.

    Args:
        profile: ``"default"`` (no quirk) or ``"study"`` (every quirk).
        quirks: Explicit quirk names, or None for the profile's set. An
            explicit selection replaces the profile's set.

    Raises:
        ValueError: On an unknown profile or quirk name.
    """
    if profile not in PROFILES:
        raise ValueError(f"profile={profile!r} is not allowed: choose one of {list(PROFILES)}")
    if quirks is None:
        return frozenset(QUIRKS) if profile == "study" else frozenset()
    unknown = sorted(set(quirks) - set(QUIRKS))
    if unknown:
        raise ValueError(
            f"quirks={tuple(quirks)!r} has unknown name(s) {unknown}: allowed {sorted(QUIRKS)}"
        )
    return frozenset(quirks)


def study_quirks(without: tuple[str, ...] = ()) -> tuple[str, ...]:
    """Every quirk but those in ``without``, sorted: ``quirks=study_quirks(("light_index",))``."""
    resolve_quirks("default", without)  # names checked
    return tuple(sorted(set(QUIRKS) - set(without)))
