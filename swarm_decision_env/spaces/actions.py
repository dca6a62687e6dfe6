"""A robot's action, and the batch of all robots' actions for one tick.

One robot's action is a ``gymnasium.spaces.Dict``:

| key | space | meaning |
| --- | --- | --- |
| move | Box(-1, 1, (2,)) | goal vector, robot frame (x forward, y left), x max speed |
| broadcast | Discrete(3) | belief broadcast this tick: 0 none, 1 tagged zone A, 2 tagged zone B |
| belief | Box(0, 1, (1,)) | value carried by the broadcast |
| put | MultiBinary(K) | put to stigmergy key k |
| put_value | Box(0, 1, (K,)) | value put to key k |
| get | MultiBinary(K) | get key k (queues a QUERY; the value is in the observation) |
| opinion | Discrete(3) | declared opinion: 0 undecided, 1 zone A, 2 zone B |

Out-of-range numbers are clipped (a move longer than 1 is scaled to length 1,
the discrete values rounded and clipped to their range); NaN or inf is a
``ValueError`` naming the robot. The env turns the dict of per-robot actions into one
:class:`SwarmAction` (arrays over robots); vectorised policies may hand a
``SwarmAction`` to ``env.unwrapped.step_batch`` directly and skip the dicts.

Inputs are taken exactly or refused, each error naming the field (and the
robot where there is one):

- ``TypeError``: a container of the wrong kind (``step(None)``, a list, a
  robot's action that is not a dict) or values that are not numbers (strings,
  bytes, dates, complex, objects); bool, int and float arrays are numbers;
- ``KeyError``: an unknown agent, a missing agent, an unknown or missing key;
- ``ValueError``: a wrong shape (no reshaping: a transposed ``(2, N)`` move is
  refused) or a value that is NaN or inf.
"""

from __future__ import annotations

import functools
import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces
from numba import njit

from swarm_decision_env.core.constants import OPINION_A, OPINION_B, OPINION_UNDECIDED  # noqa: F401 - re-exported

ACTION_KEYS = ("move", "broadcast", "belief", "put", "put_value", "get", "opinion")
_ACTION_KEY_SET = frozenset(ACTION_KEYS)
_NUMERIC_KINDS = "biuf"  # NumPy dtype kinds: bool, signed, unsigned, float
# (field, shape after the robot axis ("K": one per stigmergy key), dtype read in)
_FIELDS: tuple[tuple[str, Any, Any], ...] = (
    ("move", (2,), np.float64),
    ("broadcast", (), np.float64),
    ("belief", (), np.float64),
    ("put", "K", np.float64),
    ("put_value", "K", np.float64),
    ("get", "K", np.float64),
    ("opinion", (), np.float64),
)


@njit(cache=True)
def _clip_actions(
    move: np.ndarray, broadcast: np.ndarray, belief: np.ndarray, put: np.ndarray,
    put_value: np.ndarray, get: np.ndarray, opinion: np.ndarray, o_move: np.ndarray,
    o_bc: np.ndarray, o_belief: np.ndarray, o_put: np.ndarray, o_pv: np.ndarray,
    o_get: np.ndarray, o_op: np.ndarray,
) -> tuple[int, int]:  # fmt: skip
    # Clips into the o_ arrays (allocated by the caller: numba's boxing of returned
    # arrays costs more than NumPy's allocation); returns the first non-finite
    # robot or -1 and its field index.
    n, keys = put.shape
    for i in range(n):
        # Element by element: a sum of large finite values overflows to inf.
        bad = -1
        if not (np.isfinite(move[i, 0]) and np.isfinite(move[i, 1])):
            bad = 0
        elif not np.isfinite(broadcast[i]):
            bad = 1
        elif not np.isfinite(belief[i]):
            bad = 2
        # Loops, not np.isfinite(row): no allocation per robot.
        for k in range(keys):
            if bad < 0 and not np.isfinite(put[i, k]):
                bad = 3
        for k in range(keys):
            if bad < 0 and not np.isfinite(put_value[i, k]):
                bad = 4
        for k in range(keys):
            if bad < 0 and not np.isfinite(get[i, k]):
                bad = 5
        if bad < 0 and not np.isfinite(opinion[i]):
            bad = 6
        if bad >= 0:
            return i, bad
        mx = move[i, 0]
        my = move[i, 1]
        length = math.hypot(mx, my)
        if math.isinf(length):  # finite but huge: shrink first so the length is finite
            big = max(abs(mx), abs(my))
            mx /= big
            my /= big
            length = math.hypot(mx, my)
        scale = 1.0 / length if length > 1.0 else 1.0
        o_move[i, 0] = mx * scale
        o_move[i, 1] = my * scale
        o_bc[i] = min(max(np.rint(broadcast[i]), 0.0), 2.0)
        o_belief[i] = min(max(belief[i], 0.0), 1.0)
        o_op[i] = min(max(np.rint(opinion[i]), 0.0), 2.0)
        for k in range(keys):
            o_put[i, k] = put[i, k] != 0.0
            o_pv[i, k] = min(max(put_value[i, k], 0.0), 1.0)
            o_get[i, k] = get[i, k] != 0.0
    return -1, -1


@functools.lru_cache(maxsize=64)
def _field_shapes(
    n: int, keys: int
) -> tuple[tuple[tuple[int, ...], tuple[tuple[int, ...], ...]], ...]:
    """Per field of ``_FIELDS``: its shape for ``n`` robots and the shapes it may come in."""
    out = []
    for name, tail, _ in _FIELDS:
        shape = (n, keys) if tail == "K" else (n, *tail)
        allowed = (shape, (n, 1)) if name == "belief" else (shape,)  # the space's (1,)
        out.append((shape, allowed))
    return tuple(out)


def action_space(keys: int) -> spaces.Dict:
    """Build the action space of one robot with ``keys`` stigmergy keys."""
    return spaces.Dict(
        {
            "move": spaces.Box(-1.0, 1.0, (2,), np.float32),
            "broadcast": spaces.Discrete(3),
            "belief": spaces.Box(0.0, 1.0, (1,), np.float32),
            "put": spaces.MultiBinary(keys),
            "put_value": spaces.Box(0.0, 1.0, (keys,), np.float32),
            "get": spaces.MultiBinary(keys),
            "opinion": spaces.Discrete(3),
        }
    )


@dataclass
class SwarmAction:
    """All robots' actions for one tick, as arrays over robots.

    Attributes:
        move: Goal vectors, shape (N, 2), each of length <= 1.
        broadcast: Broadcast tags (0 none, 1 A, 2 B), shape (N,).
        belief: Broadcast values, shape (N,).
        put: Put masks, shape (N, K), bool.
        put_value: Put values, shape (N, K).
        get: Get masks, shape (N, K), bool.
        opinion: Declared opinions (0 undecided, 1 A, 2 B), shape (N,).
    """

    move: np.ndarray
    broadcast: np.ndarray
    belief: np.ndarray
    put: np.ndarray
    put_value: np.ndarray
    get: np.ndarray
    opinion: np.ndarray

    @classmethod
    def idle(cls, n: int, keys: int) -> SwarmAction:
        """Return the action that stands still, sends nothing and declares nothing."""
        return cls(
            move=np.zeros((n, 2), np.float32),
            broadcast=np.zeros(n, np.int64),
            belief=np.zeros(n, np.float32),
            put=np.zeros((n, keys), np.bool_),
            put_value=np.zeros((n, keys), np.float32),
            get=np.zeros((n, keys), np.bool_),
            opinion=np.zeros(n, np.int64),
        )

    def validated(self, agents: Sequence[str], keys: int) -> SwarmAction:
        """Return a clipped copy; raise ValueError on wrong shapes or NaN/inf.

        Args:
            agents: Agent names, used to name the robot in error messages.
            keys: Number of stigmergy keys.
        """
        n = len(agents)
        shapes = _field_shapes(n, keys)
        arrays = []
        for (name, _, dtype), (shape, allowed) in zip(_FIELDS, shapes, strict=True):
            raw = getattr(self, name)
            if type(raw) is not np.ndarray:
                try:
                    raw = np.asarray(raw)
                except (TypeError, ValueError) as err:  # ragged nested sequences
                    raise ValueError(f"action field {name!r} is not an array: {err}") from None
            if raw.dtype.kind not in _NUMERIC_KINDS:
                raise TypeError(
                    f"action field {name!r} must hold numbers (bool, int or float), got dtype "
                    f"{raw.dtype}"
                )
            if raw.shape != shape:
                if raw.shape not in allowed:
                    expected = " or ".join(str(a) for a in allowed)
                    raise ValueError(
                        f"action field {name!r} has shape {raw.shape}, expected {expected} "
                        f"({n} robots, {keys} stigmergy keys)"
                    )
                raw = raw.reshape(shape)
            arrays.append(raw.astype(dtype, copy=False))
        out = (
            np.empty((n, 2)), np.empty(n, np.int8), np.empty(n), np.empty((n, keys), np.bool_),
            np.empty((n, keys)), np.empty((n, keys), np.bool_), np.empty(n, np.int8),
        )  # fmt: skip
        robot, field_index = _clip_actions(*arrays, *out)
        if robot >= 0:
            field = ACTION_KEYS[field_index]
            raise ValueError(
                f"action of {agents[robot]}: {field!r} is not finite "
                f"({np.asarray(getattr(self, field))[robot]!r})"
            )
        return SwarmAction(*out)

    @classmethod
    def from_dicts(cls, actions: Mapping[str, Any], agents: Sequence[str]) -> SwarmAction:
        """Stack per-robot action dicts into arrays (the PettingZoo boundary).

        Args:
            actions: Agent name to that robot's action dict.
            agents: The live agents, in order; every one must have an action.

        Raises:
            TypeError: If ``actions`` or a robot's action is not a mapping, or a
                value is not a number.
            KeyError: If a robot has no action, an agent is unknown, or a
                robot's dict misses a key or has one that is not an action key.
            ValueError: If a robot's value has another shape than the others'.
        """
        if not isinstance(actions, Mapping):
            raise TypeError(
                "step() takes a dict mapping each live agent name to its action dict, got "
                f"{type(actions).__name__} {_short(actions)}"
            )
        if len(actions) != len(agents) or not all(a in actions for a in agents):
            live = set(agents)
            unknown = [a for a in actions if a not in live]
            if unknown:
                last = f"robot_{len(agents) - 1}" if agents else "none"
                raise KeyError(
                    f"unknown agent(s) {_short(unknown)}: step() takes actions for the live "
                    f"agents only ({agents[0] if agents else 'none'} ... {last})"
                )
            missing = next(a for a in agents if a not in actions)
            raise KeyError(f"no action for {missing}: step() needs an action for every live robot")
        per_robot = [actions[a] for a in agents]
        key_set = _ACTION_KEY_SET
        for agent, act in zip(agents, per_robot, strict=True):
            if type(act) is dict and act.keys() == key_set:
                continue  # the common case, checked in C; anything else is looked at below
            if not isinstance(act, Mapping):
                raise TypeError(
                    f"action of {agent} must be a dict with keys {list(ACTION_KEYS)}, got "
                    f"{type(act).__name__} {_short(act)}"
                )
            if len(act) != len(ACTION_KEYS) or not all(k in act for k in ACTION_KEYS):
                extra = [k for k in act if k not in ACTION_KEYS]
                if extra:
                    raise KeyError(
                        f"action of {agent} has unknown key(s) {_short(extra)}; expected keys "
                        f"{list(ACTION_KEYS)}"
                    )
                key = next(k for k in ACTION_KEYS if k not in act)
                raise KeyError(
                    f"action of {agent} has no {key!r}; expected keys {list(ACTION_KEYS)}"
                )
        columns = []
        for key in ACTION_KEYS:
            values = [a[key] for a in per_robot]
            try:
                column = np.array(values)
            except (TypeError, ValueError):
                column = np.empty(0, object)  # ragged: named per robot below
            if column.dtype.kind not in _NUMERIC_KINDS:
                _name_bad_robot(key, agents, values)
            columns.append(column)
        return cls(*columns)

    def to_dicts(self, agents: Sequence[str]) -> dict[str, dict[str, Any]]:
        """Split into per-robot action dicts (the inverse of :meth:`from_dicts`).

        Each robot's dict is a member of the action space: ``belief`` keeps its
        shape (1,), the discrete fields are integers.
        """
        n = len(agents)
        cols = [
            np.asarray(getattr(self, key), dtype=dtype).reshape(shape)
            for key, dtype, shape in (
                ("move", np.float32, (n, 2)),
                ("broadcast", np.int64, (n,)),
                ("belief", np.float32, (n, 1)),
                ("put", np.int8, (n, -1)),
                ("put_value", np.float32, (n, -1)),
                ("get", np.int8, (n, -1)),
                ("opinion", np.int64, (n,)),
            )
        ]
        return {
            agent: dict(zip(ACTION_KEYS, values, strict=True))
            for agent, values in zip(agents, zip(*cols, strict=True), strict=True)
        }


def _short(value: Any, limit: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _first_index(shapes: Sequence[tuple[str, tuple[int, ...]]], shape: tuple[int, ...]) -> int:
    return next(i for i, (_, s) in enumerate(shapes) if s == shape)


def _name_bad_robot(key: str, agents: Sequence[str], values: Sequence[Any]) -> None:
    """Raise the error of the first robot whose ``key`` value does not stack."""
    shapes = []
    for agent, value in zip(agents, values, strict=True):
        try:
            arr = np.asarray(value)
        except (TypeError, ValueError) as err:
            raise ValueError(f"action of {agent}: {key!r} is not an array: {err}") from None
        if arr.dtype.kind not in _NUMERIC_KINDS:
            raise TypeError(
                f"action of {agent}: {key!r} must hold numbers (bool, int or float), got "
                f"{type(value).__name__} {_short(value)}"
            )
        shapes.append((agent, arr.shape))
    # The shape most robots give is the expected one (ties: the first robot's), so
    # that an odd first robot is the one named.
    counts = Counter(shape for _, shape in shapes)
    expected = max(counts, key=lambda shape: (counts[shape], -_first_index(shapes, shape)))
    for agent, shape in shapes:
        if shape != expected:
            raise ValueError(
                f"action of {agent}: {key!r} has shape {shape}, the other robots' {expected}"
            )
    raise ValueError(f"action field {key!r} cannot be stacked over robots")
