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
    text = (ROOT / "docs" / "architecture.md").read_text().split("\n## The modules\n")[1]
    listed = set(re.findall(r"^\| `([^`]+)` \|", text, re.MULTILINE))
    assert listed == _modules()


def _contract_layers(contract_id: str) -> list[str]:
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib

    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    (contract,) = [c for c in config["contracts"] if c["id"] == contract_id]
    return [" | ".join(part.strip() for part in layer.split("|")) for layer in contract["layers"]]


def _doc_layers(marker: str) -> list[str]:
    text = (ROOT / "docs" / "architecture.md").read_text()
    block = re.search(rf"<!-- {marker}: .*? -->\n```text\n(.*?)```", text, re.DOTALL)
    assert block, f"docs/architecture.md has no {marker!r} block"
    return [line.strip() for line in block.group(1).splitlines() if line.strip()]


def test_architecture_doc_shows_the_layers_of_the_import_contract() -> None:
    assert _doc_layers("layers") == _contract_layers("package-layers")
    assert _doc_layers("world layers") == _contract_layers("world-layers")


def test_the_import_contract_covers_every_subpackage() -> None:
    layers = {name.strip() for layer in _contract_layers("package-layers")
              for name in layer.split("|")}  # fmt: skip
    children = {p.stem for p in (ROOT / "swarm_decision_env").iterdir()
                if (p / "__init__.py").exists() or (p.suffix == ".py" and p.stem != "__init__")}
    assert layers == children | {"baselines", "training"}
    world_layers = _contract_layers("world-layers")
    world = {name.strip() for layer in world_layers for name in layer.split("|")}
    assert world == {p.stem for p in (ROOT / "swarm_decision_env" / "world").iterdir()
                     if p.stem != "__init__" and (p.suffix == ".py" or p.is_dir())
                     and p.name != "__pycache__"}  # fmt: skip
