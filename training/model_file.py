"""Read a trained model file without running any code from it.

An SB3 ``model.zip`` holds the network's weights (``policy.pth``, a torch
state dict) and a ``data`` entry (JSON whose spaces, schedules and buffers are
cloudpickle blobs). ``PPO.load`` unpickles those blobs, so a crafted file can
run any code on load. Here nothing is unpickled:

- ``policy.pth`` is read with ``torch.load(weights_only=True)``, which accepts
  tensors and plain containers only (anything else is refused);
- from ``data`` only the plain JSON fields that describe the spaces are read
  (never the ``:serialized:`` blobs), to check them against the run's config;
- the network is rebuilt from the training config beside the model
  (``net_arch``, the mode's action space, the feature space of its
  ``stigmergy_keys``), then the weights are loaded into it strictly.
"""

from __future__ import annotations

import io
import json
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces

WEIGHTS_ENTRY = "policy.pth"
DATA_ENTRY = "data"
MAX_ENTRY_BYTES = 256 * 2**20  # a PPO policy of this package is well under 1 MiB


class ModelFileError(ValueError):
    """A model file that cannot be used; the message names the file and the problem."""


def _entry(archive: zipfile.ZipFile, path: Path, name: str) -> bytes:
    try:
        info = archive.getinfo(name)
    except KeyError:
        raise ModelFileError(
            f"model file {path} has no {name!r} entry: not a stable-baselines3 model "
            f"(entries: {sorted(archive.namelist())[:10]})"
        ) from None
    if info.file_size > MAX_ENTRY_BYTES:
        raise ModelFileError(
            f"model file {path}: entry {name!r} is {info.file_size} bytes, more than the "
            f"{MAX_ENTRY_BYTES} allowed"
        )
    try:
        return archive.read(name)
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as exc:  # CRC errors included
        raise ModelFileError(f"model file {path}: entry {name!r} is damaged ({exc})") from None


def read_model(path: str | Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """Read a model file's weights and its plain (unpickled) data fields.

    Args:
        path: The ``model.zip`` of a training run.

    Returns:
        ``(state_dict, data)``: the policy's tensors by name, and the ``data``
        entry's JSON with every pickled blob left as an opaque string.

    Raises:
        ModelFileError: If the file is not a zip, lacks the SB3 entries, or its
            weights hold anything but tensors.
    """
    import pickle

    import torch

    path = Path(path)
    try:
        with zipfile.ZipFile(path) as archive:
            raw_weights = _entry(archive, path, WEIGHTS_ENTRY)
            raw_data = _entry(archive, path, DATA_ENTRY)
    except zipfile.BadZipFile as exc:
        raise ModelFileError(f"model file {path} is not a zip archive ({exc})") from None
    except OSError as exc:
        raise ModelFileError(f"cannot read model file {path}: {exc}") from None
    try:
        weights = torch.load(io.BytesIO(raw_weights), map_location="cpu", weights_only=True)
    except (pickle.UnpicklingError, RuntimeError, EOFError, ValueError, TypeError) as exc:
        raise ModelFileError(
            f"model file {path}: {WEIGHTS_ENTRY!r} is not a plain torch state dict "
            f"(refused, nothing from it ran): {str(exc).splitlines()[0]}"
        ) from None
    if not isinstance(weights, Mapping) or not all(
        isinstance(k, str) and isinstance(v, torch.Tensor) for k, v in weights.items()
    ):
        raise ModelFileError(f"model file {path}: {WEIGHTS_ENTRY!r} is not a dict of tensors")
    try:
        data = json.loads(raw_data.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ModelFileError(f"model file {path}: {DATA_ENTRY!r} is not JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ModelFileError(f"model file {path}: {DATA_ENTRY!r} is not a JSON object")
    return dict(weights), data


def _recorded_shape(field: Any) -> tuple[int, ...] | None:
    # SB3 writes a space's attributes as strings beside its pickle: "_shape": "[28]".
    if not isinstance(field, Mapping):
        return None
    shape = field.get("_shape")
    try:
        values = json.loads(shape) if isinstance(shape, str) else shape
        if not isinstance(values, list):
            return None
        return tuple(int(v) for v in values)
    except (TypeError, ValueError):  # JSONDecodeError is a ValueError
        return None


def check_spaces(
    path: Path, data: Mapping[str, Any], observation: spaces.Box, action: spaces.Space
) -> None:
    """Compare the spaces a model file records with the ones its config implies.

    Raises:
        ModelFileError: Naming the space, the file's shape and the expected one.
    """
    for name, space in (("observation_space", observation), ("action_space", action)):
        recorded = _recorded_shape(data.get(name))
        if recorded is not None and recorded != tuple(space.shape or ()):
            raise ModelFileError(
                f"model file {path}: its {name} has shape {recorded}, but its training config "
                f"gives {tuple(space.shape or ())}: the model belongs to another config"
            )
    field = data.get("action_space")
    nvec = field.get("nvec") if isinstance(field, Mapping) else None
    if isinstance(action, spaces.MultiDiscrete) and isinstance(nvec, str):
        expected = [int(v) for v in np.asarray(action.nvec).ravel()]
        try:
            recorded_nvec = [int(v) for v in nvec.strip("[]").split()]
        except ValueError:
            return
        if recorded_nvec != expected:
            raise ModelFileError(
                f"model file {path}: its action_space nvec is {recorded_nvec}, but its "
                f"training config gives {expected}"
            )


def build_network(
    path: str | Path,
    observation: spaces.Box,
    action: spaces.Space,
    net_arch: list[int],
) -> Any:
    """Rebuild a PPO policy network and load a model file's weights into it.

    Args:
        path: The model file.
        observation: The feature space the network was trained on.
        action: The mode's action space.
        net_arch: Hidden layer widths (``[ppo] net_arch`` of the run).

    Returns:
        A ``stable_baselines3`` ``ActorCriticPolicy`` in evaluation mode.

    Raises:
        ModelFileError: If the file is unusable or its weights do not fit.
    """
    from stable_baselines3.common.policies import ActorCriticPolicy

    network = ActorCriticPolicy(observation, action, lambda _: 0.0, net_arch=list(net_arch))
    load_weights(network, path, observation, action)
    network.set_training_mode(False)
    return network


def load_weights(network: Any, path: str | Path, observation: spaces.Box,
                 action: spaces.Space) -> None:  # fmt: skip
    """Load a model file's weights into ``network`` (an ``ActorCriticPolicy``).

    Raises:
        ModelFileError: If the file is unusable, its spaces differ from
            ``observation`` and ``action``, or its weights do not fit.
    """
    path = Path(path)
    weights, data = read_model(path)
    check_spaces(path, data, observation, action)
    try:
        network.load_state_dict(weights, strict=True)
    except RuntimeError as exc:
        detail = " ".join(str(exc).split())[:400]
        layers = network.mlp_extractor.policy_net
        widths = [m.out_features for m in layers if hasattr(m, "out_features")]
        raise ModelFileError(
            f"model file {path}: its weights do not fit the network "
            f"(net_arch={widths}, {observation.shape[0]} features): {detail}"
        ) from None


MODEL_CONFIG = "config.toml"  # the training run's config, written beside its model


def config_beside(path: str | Path) -> Path | None:
    """The training config that goes with the model file ``path``, None if there is none.

    The run's ``config.toml`` beside the model, or one folder up (a run's
    checkpoints sit in a subfolder of it).
    """
    path = Path(path)
    for candidate in (path.parent / MODEL_CONFIG, path.parent.parent / MODEL_CONFIG):
        if candidate.is_file():
            return candidate
    return None
