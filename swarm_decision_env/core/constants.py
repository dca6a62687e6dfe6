"""The robot's and the study's constants, and the zone and opinion codes, defined once.

The Khepera IV (the study's robot) and ARGoS's control rate, then the codes
every module and kernel uses (kernels take the int values):

- :class:`Zone`: where a robot is, or which beacon it hears: ``NEST`` (0, no
  beacon), ``A`` (1), ``B`` (2).
- :class:`Opinion`: what a robot declares: ``UNDECIDED`` (0), ``A`` (1),
  ``B`` (2). A broadcast's tag is an opinion code (0: no broadcast).

The mapping between them is stated, not implied: opinion A declares zone A
and opinion B zone B, so the two share their values for A and B
(:func:`opinion_of`, :func:`zone_of`); the nest is no site, so no opinion
declares it and zone 0 maps to ``UNDECIDED``. The study's strategies keep
each site's aggregate in one stigmergy key: :data:`KEY_A` (0) and
:data:`KEY_B` (1), :func:`key_of`.
"""

from __future__ import annotations

from enum import IntEnum

# Khepera IV, the study's robot (docs/environment.md, "The world").
ROBOT_RADIUS = 0.0704
WHEEL_DISTANCE = 0.1054
ROBOT_MASS = 0.4
TICKS_PER_SECOND = 10


class Zone(IntEnum):
    """Where a robot is, or which beacon it hears."""

    NEST = 0
    A = 1
    B = 2


class Opinion(IntEnum):
    """What a robot declares (and the tag of a belief broadcast)."""

    UNDECIDED = 0
    A = 1
    B = 2


ZONE_NEST = int(Zone.NEST)
ZONE_A = int(Zone.A)
ZONE_B = int(Zone.B)
OPINION_UNDECIDED = int(Opinion.UNDECIDED)
OPINION_A = int(Opinion.A)
OPINION_B = int(Opinion.B)
TAG_NONE = OPINION_UNDECIDED  # a broadcast's tag is the opinion it carries; 0: none
TAG_A = OPINION_A
TAG_B = OPINION_B
KEY_A = 0  # the stigmergy key of zone A's aggregate in the study's strategies
KEY_B = 1  # the stigmergy key of zone B's aggregate
ZONE_NAMES: tuple[str, ...] = ("nest", "A", "B")  # indexed by Zone
OPINION_NAMES: tuple[str | None, ...] = (None, "A", "B")  # indexed by Opinion


# The study's three strategies (registry names, in the study's order), and the swarm
# sizes and radio ranges of its grid (Honey Bee and Stigmergy share their sizes).
STRATEGIES = ("honey_bee", "stigmergy", "division_of_labor")
TRAVEL_SIZES = (2, 4, 6, 10, 20, 40, 60, 80, 100, 120, 150)
DOL_SIZES = (3, 6, 9, 12, 24, 36, 60, 81, 99, 120, 150)
STUDY_SIZES: dict[str, tuple[int, ...]] = {
    "honey_bee": TRAVEL_SIZES,
    "stigmergy": TRAVEL_SIZES,
    "division_of_labor": DOL_SIZES,
}
STUDY_RANGES = (0.4, 0.8, 1.2)


def opinion_of(zone: int) -> Opinion:
    """The opinion that declares ``zone``: A for A, B for B, UNDECIDED for the nest."""
    return Opinion(int(Zone(zone)))


def zone_of(opinion: int) -> Zone:
    """The zone that ``opinion`` declares: A for A, B for B, the nest for UNDECIDED."""
    return Zone(int(Opinion(opinion)))


def other_site(code: int) -> int:
    """The other site's code (A <-> B) of a zone or opinion code of A or B.

    Raises:
        ValueError: For the nest / undecided (0), which has no other site.
    """
    if code == ZONE_A:
        return ZONE_B
    if code == ZONE_B:
        return ZONE_A
    raise ValueError(f"code {code!r} is not a site: only A (1) and B (2) have another site")


def key_of(site: int) -> int:
    """The stigmergy key of a site's aggregate (zone or opinion A: 0, B: 1)."""
    if site not in (ZONE_A, ZONE_B):
        raise ValueError(f"code {site!r} is not a site: only A (1) and B (2) have a key")
    return KEY_A if site == ZONE_A else KEY_B

# Buzz's serialised message sizes on the radio (bytes): a Honey Bee belief
# broadcast {id, belief, zone} with its headers, and a virtual stigmergy PUT.
BROADCAST_BYTES = 68
STIGMERGY_BYTES = 31
MAX_MESSAGE_BYTES = max(BROADCAST_BYTES, STIGMERGY_BYTES)

# The built-in stigmergy conflict handlers, by name (the study keeps the larger value).
CONFLICT_HANDLER_NAMES = ("max_value", "min_value")
