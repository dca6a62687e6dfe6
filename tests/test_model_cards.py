"""Every shipped model has its card, its exact config and its recipe, and loads as a policy."""

from __future__ import annotations

from pathlib import Path

import pytest

from swarm_decision_env.training.config import TrainConfig

ROOT = Path(__file__).resolve().parent.parent
MODELS = sorted(p for p in (ROOT / "training" / "models").iterdir() if p.is_dir())
SECTIONS = ("## Training command", "## Config", "## Training time", "## Comparison")


def test_there_is_a_shipped_model() -> None:
    assert MODELS, "training/models/ holds no model"


@pytest.mark.parametrize("folder", MODELS, ids=[p.name for p in MODELS])
def test_the_card_names_the_command_the_seed_and_the_figures(folder: Path) -> None:
    assert (folder / "model.zip").is_file() and (folder / "config.toml").is_file()
    card = (folder / "README.md").read_text()
    for section in SECTIONS:
        assert section in card, f"{folder.name}/README.md has no {section!r}"
    config = TrainConfig.load(folder / "config.toml")
    assert f"swarm-decision train --config training/configs/{folder.name}.toml" in card
    assert f"seed = {config.seed}" in card or f"--seed {config.seed}" in card


@pytest.mark.parametrize("folder", MODELS, ids=[p.name for p in MODELS])
def test_the_shipped_config_is_the_recipe_pinned(folder: Path) -> None:
    recipe = TrainConfig.load(ROOT / "training" / "configs" / f"{folder.name}.toml")
    assert TrainConfig.load(folder / "config.toml") == recipe.pinned(), (
        "the recipe or an env default changed since the model was trained: retrain it "
        "(or restore the recipe)"
    )


@pytest.mark.parametrize("folder", MODELS, ids=[p.name for p in MODELS])
def test_the_model_loads_as_a_policy(folder: Path) -> None:
    pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    from swarm_decision_env.baselines import make, run_episode

    result = run_episode(make("learned", path=str(folder / "model.zip")), seed=0, n_robots=6,
                         max_cycles=200)  # fmt: skip
    assert result.policy == "learned" and result.ticks <= 200
