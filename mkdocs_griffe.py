"""A griffe extension for the docs site: the package-dir mapping of the wheel.

``baselines/`` and ``training/`` install as ``swarm_decision_env.baselines``
and ``swarm_decision_env.training`` (pyproject's ``package-dir``), which
griffe's static loader cannot see; this extension loads them from the
repository's folders and attaches them under the package, so that
``::: swarm_decision_env.baselines.evaluate`` works in ``docs/api.md``.
"""

from __future__ import annotations

from typing import Any

import griffe

SUBPACKAGES = {"baselines": "baselines", "training": "training"}  # member -> folder


class PackageDirs(griffe.Extension):
    """Attach the mapped folders to ``swarm_decision_env`` once it is loaded."""

    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader, **kwargs: Any) -> None:
        """Load each mapped folder and make it a member of the package."""
        if pkg.name != "swarm_decision_env":
            return
        for member, folder in SUBPACKAGES.items():
            if member in pkg.members:
                continue
            sub = loader.load(folder)
            assert isinstance(sub, griffe.Module)
            pkg.set_member(member, sub)
            loader.modules_collection.members.pop(folder, None)
