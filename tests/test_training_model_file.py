"""Model files load as weights only: nothing in a crafted file runs, mismatches are named."""

from __future__ import annotations

import base64
import io
import json
import pickle
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

from swarm_decision_env.baselines import make, run_episode  # noqa: E402
from swarm_decision_env.training.learned import LearnedPolicy  # noqa: E402
from swarm_decision_env.training.model_file import ModelFileError  # noqa: E402

MODELS = Path(__file__).resolve().parent.parent / "training" / "models"
SHIPPED = sorted(MODELS.glob("*/model.zip"))


class _Touch:
    """Unpickles to a call that creates ``marker``: what a crafted model file would run."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (Path.touch, (self.marker,))


def _rewrite(src: Path, dst: Path, **entries: bytes) -> Path:
    """Copy the zip ``src`` to ``dst`` with some entries replaced (or added)."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for name in zin.namelist():
            zout.writestr(name, entries.pop(name, None) or zin.read(name))
        for name, blob in entries.items():
            zout.writestr(name, blob)
    shutil.copy(src.parent / "config.toml", dst.parent / "config.toml")
    return dst


def _model_dir(tmp_path: Path, name: str = "run") -> Path:
    folder = tmp_path / name
    folder.mkdir()
    return folder


def test_the_shipped_models_load_and_act_as_sb3_would_run_them() -> None:
    from stable_baselines3 import PPO

    assert SHIPPED, "training/models/*/model.zip are part of the package's docs"
    rng = np.random.default_rng(0)
    for path in SHIPPED:
        policy = LearnedPolicy(path)
        trusted = PPO.load(path, device="cpu")  # our own files: safe to unpickle here
        features = rng.random((40, policy.features_space.shape[0])).astype(np.float32)
        for deterministic in (True, False):
            torch.manual_seed(3)
            ours, _ = policy.network.predict(features, deterministic=deterministic)
            torch.manual_seed(3)
            theirs, _ = trusted.predict(features, deterministic=deterministic)
            np.testing.assert_array_equal(ours, theirs)
        result = run_episode(make("learned", path=str(path)), seed=0, n_robots=4, max_cycles=80)
        assert result.policy == "learned" and 1 <= result.ticks <= 80


def test_a_crafted_data_entry_runs_nothing_on_load(tmp_path: Path) -> None:
    from stable_baselines3 import PPO

    marker = tmp_path / "pwned"
    src = SHIPPED[0]
    data = json.loads(zipfile.ZipFile(src).read("data"))
    blob = base64.b64encode(pickle.dumps(_Touch(marker))).decode()
    for name in ("observation_space", "action_space", "policy_class", "lr_schedule"):
        data[name][":serialized:"] = blob
    crafted = _rewrite(src, _model_dir(tmp_path) / "model.zip", data=json.dumps(data).encode())

    policy = LearnedPolicy(crafted)
    result = run_episode(policy, seed=0, n_robots=3, max_cycles=30)
    assert result.ticks >= 1
    assert not marker.exists(), "loading the model ran code from its data entry"

    # The file is live: SB3's own loader does run it (the reason for the weights-only path).
    with pytest.raises(Exception):  # noqa: B017 - whatever SB3 makes of the payload's result
        PPO.load(crafted, device="cpu")
    assert marker.exists()


def test_crafted_weights_are_refused_and_run_nothing(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"
    buf = io.BytesIO()
    torch.save({"mlp_extractor.policy_net.0.weight": _Touch(marker)}, buf)
    crafted = _rewrite(SHIPPED[0], _model_dir(tmp_path) / "model.zip",
                       **{"policy.pth": buf.getvalue()})  # fmt: skip
    with pytest.raises(ModelFileError, match=r"policy\.pth.*refused"):
        LearnedPolicy(crafted)
    assert not marker.exists()


def test_files_that_are_no_sb3_model_are_named(tmp_path: Path) -> None:
    folder = _model_dir(tmp_path)
    shutil.copy(SHIPPED[0].parent / "config.toml", folder / "config.toml")
    not_zip = folder / "text.zip"
    not_zip.write_text("hello")
    with pytest.raises(ModelFileError, match=r"text\.zip is not a zip archive"):
        LearnedPolicy(not_zip)
    empty = folder / "empty.zip"
    with zipfile.ZipFile(empty, "w") as z:
        z.writestr("readme.txt", "no model here")
    with pytest.raises(ModelFileError, match=r"empty\.zip has no 'policy\.pth' entry"):
        LearnedPolicy(empty)


def test_a_broken_config_beside_the_model_is_named(tmp_path: Path) -> None:
    folder = _model_dir(tmp_path)
    model = folder / "model.zip"
    shutil.copy(SHIPPED[0], model)
    (folder / "config.toml").write_text("seed = [unclosed\n")
    with pytest.raises(ModelFileError, match=r"config\.toml.*not valid TOML"):
        LearnedPolicy(model)
    (folder / "config.toml").write_bytes(b"seed = \xff\xfe\n")
    with pytest.raises(ModelFileError, match=r"config\.toml"):
        LearnedPolicy(model)


def test_a_model_for_another_config_fails_at_load_naming_the_mismatch(tmp_path: Path) -> None:
    src = SHIPPED[0]
    config = (src.parent / "config.toml").read_text()
    folder = _model_dir(tmp_path, "keys")
    shutil.copy(src, folder / "model.zip")
    (folder / "config.toml").write_text(config.replace("stigmergy_keys = 2", "stigmergy_keys = 3"))
    with pytest.raises(ModelFileError, match=r"observation_space has shape \(28,\).*\(30,\)"):
        LearnedPolicy(folder / "model.zip")

    folder = _model_dir(tmp_path, "arch")
    shutil.copy(src, folder / "model.zip")
    (folder / "config.toml").write_text(config.replace("net_arch = [64, 64]", "net_arch = [32]"))
    with pytest.raises(ModelFileError, match=r"weights do not fit.*net_arch=\[32\]"):
        LearnedPolicy(folder / "model.zip")


def test_an_env_with_other_features_is_refused_at_reset() -> None:
    with pytest.raises(ValueError, match=r"stigmergy_keys=3 \(30 features"):
        run_episode(LearnedPolicy(SHIPPED[0]), seed=0, n_robots=3, stigmergy_keys=3)


def test_a_missing_model_file_is_named_as_missing(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="model file .*model.zip does not exist"):
        make("learned", path=str(tmp_path / "nowhere" / "model.zip"))
