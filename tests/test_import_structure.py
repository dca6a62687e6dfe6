"""The package's structure: no import loop, baselines independent of training, codes once.

Every module of ``swarm_decision_env`` (with ``baselines/`` and ``training/``
installed under it) is parsed, and every import in it, at the top or inside
a function, is an edge of the import graph.
"""

from __future__ import annotations

import ast
import re
from graphlib import CycleError, TopologicalSorter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = {
    "swarm_decision_env": "swarm_decision_env",
    "baselines": "swarm_decision_env.baselines",
    "training": "swarm_decision_env.training",
}


def _modules() -> dict[str, Path]:
    out = {}
    for folder, prefix in FOLDERS.items():
        for path in (ROOT / folder).rglob("*.py"):
            parts = [p for p in path.relative_to(ROOT / folder).with_suffix("").parts]
            out[".".join([prefix, *[p for p in parts if p != "__init__"]])] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """The package modules that ``name`` imports anywhere in its source."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        targets: list[str] = []
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
                package = package[: len(package) - (node.level - 1)]
                base = ".".join(package + ([node.module] if node.module else []))
            if base.startswith("swarm_decision_env"):
                for alias in node.names:
                    full = f"{base}.{alias.name}"
                    targets.append(full if full in MODULES else base)
        elif isinstance(node, ast.Import):
            targets = [a.name for a in node.names if a.name.startswith("swarm_decision_env")]
        for target in targets:
            while target not in MODULES and "." in target:
                target = target.rsplit(".", 1)[0]
            if target != name:
                found.add(target)
    return found


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def test_no_import_loop_among_the_package_modules() -> None:
    try:
        tuple(TopologicalSorter(GRAPH).static_order())
    except CycleError as err:
        raise AssertionError(f"import loop: {' -> '.join(err.args[1])}") from None


def test_baselines_import_nothing_from_training() -> None:
    wrong = {
        (name, target)
        for name, targets in GRAPH.items()
        if name.startswith("swarm_decision_env.baselines")
        for target in targets
        if target.startswith("swarm_decision_env.training")
    }
    assert not wrong


# Names of the robot constants and of the zone / opinion / tag / key codes.
_CODE = re.compile(
    r"^\s*(ZONE_\w+|OPINION_(UNDECIDED|A|B)|TAG_(NONE|A|B)|KEY_(A|B)|NEST|ROBOT_RADIUS|"
    r"WHEEL_DISTANCE|ROBOT_MASS|TICKS_PER_SECOND)\s*(:[^=]*)?=[^=]",
    re.MULTILINE,
)


def test_the_codes_and_constants_are_defined_once() -> None:
    owners = {}
    for name, path in MODULES.items():
        text = path.read_text()
        for match in _CODE.finditer(text):
            owners.setdefault(match.group(1), []).append(name)
        if re.search(r"class \w+\((enum\.)?IntEnum\)", text):
            owners.setdefault("IntEnum", []).append(name)
    constants = "swarm_decision_env.core.constants"
    assert all(where == [constants] for where in owners.values()), owners
    assert {"ZONE_A", "OPINION_A", "TAG_A", "KEY_A", "ROBOT_RADIUS", "IntEnum"} <= set(owners)


def test_zone_and_opinion_map_onto_each_other() -> None:
    from swarm_decision_env.core.constants import (
        Opinion,
        Zone,
        key_of,
        opinion_of,
        other_site,
        zone_of,
    )

    assert [opinion_of(z) for z in Zone] == [Opinion.UNDECIDED, Opinion.A, Opinion.B]
    assert [zone_of(o) for o in Opinion] == [Zone.NEST, Zone.A, Zone.B]
    assert other_site(Zone.A) == Zone.B and other_site(Opinion.B) == Opinion.A
    assert (key_of(Zone.A), key_of(Opinion.B)) == (0, 1)
