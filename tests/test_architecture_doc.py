"""docs/architecture.md lists every module of the package, and no module that is gone."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = {"swarm_decision_env": "", "baselines": "baselines.", "training": "training."}


def _modules() -> set[str]:
    names = set()
    for folder, prefix in FOLDERS.items():
        for path in (ROOT / folder).rglob("*.py"):
            parts = [p for p in path.relative_to(ROOT / folder).with_suffix("").parts]
            parts = [p for p in parts if p != "__init__"]
            name = prefix + ".".join(parts)
            names.add(name.rstrip(".") or "swarm_decision_env")
    return names


def test_architecture_doc_lists_every_module() -> None:
    text = (ROOT / "docs" / "architecture.md").read_text()
    listed = set(re.findall(r"^\| `([^`]+)` \|", text, re.MULTILINE))
    assert listed == _modules()
