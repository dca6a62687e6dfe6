"""Virtual stigmergy (Pinciroli et al. 2016), the robots' replicated table.

Each robot holds a replica with, per key, an entry (value, Lamport timestamp,
writer id). The protocol (also in docs/environment.md, "The world"):

- ``put(k, v)``: timestamp + 1 (1 for a new key), writer = self, queue a PUT.
- ``get(k)``: the value is the local one (it is in the observation); a QUERY
  carrying the local entry is queued (timestamp 0 if the key is unknown).
- PUT received: unknown or older locally -> store and re-broadcast; newer
  locally -> ignore; same timestamp, different writer -> a conflict: the
  handler picks the entry to keep, the conflict is counted at the receiver,
  the result is stored and re-broadcast.
- QUERY received: newer locally -> reply with a PUT of the local entry; older
  or unknown locally -> store and re-broadcast; equal with a different writer
  -> a conflict, as above. A QUERY for a key neither side knows is relayed
  (queued again, carrying nothing), as Buzz forwards it.

Re-broadcasts and replies are queued and leave with the next packet, so
information travels one hop per tick. Queueing keeps one message per key and
robot, as Buzz's out-queue does: a new one replaces the queued one only if it
carries a strictly newer entry (a local put always does).
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from numba import njit

from swarm_decision_env.core.constants import CONFLICT_HANDLER_NAMES

MSG_NONE = 0
MSG_PUT = 1
MSG_QUERY = 2


# A handler must pick the same entry on both sides of a conflict: two robots
# that each keep their own entry re-broadcast it to each other and count a
# conflict every tick, forever. The built-in ones break value ties by writer id.


@njit(cache=True)
def keep_larger_value(local_value: float, local_writer: int, value: float, writer: int) -> bool:
    """Study's conflict handler: keep the incoming entry if its value is larger.

    Equal values: the entry of the larger writer id is kept.
    """
    return value > local_value or (value == local_value and writer > local_writer)


@njit(cache=True)
def keep_smaller_value(local_value: float, local_writer: int, value: float, writer: int) -> bool:
    """Alternative conflict handler: keep the incoming entry if its value is smaller.

    Equal values: the entry of the larger writer id is kept.
    """
    return value < local_value or (value == local_value and writer > local_writer)


@njit(cache=True)
def keep_larger_value_local_ties(
    local_value: float, local_writer: int, value: float, writer: int
) -> bool:
    """The study's script as written (``keep_local_on_equal`` quirk): equal values keep local."""
    return value > local_value


@njit(cache=True)
def keep_smaller_value_local_ties(
    local_value: float, local_writer: int, value: float, writer: int
) -> bool:
    """``min_value`` with the ``keep_local_on_equal`` quirk: equal values keep local."""
    return value < local_value


KEEP_LOCAL_SUFFIX = "_keep_local"  # handler name + suffix: its keep_local_on_equal variant


_ROW_ARRAYS = (
    "known", "value", "ts", "writer", "conflicts", "q_type", "q_value", "q_ts", "q_writer",
)  # fmt: skip


class Replicas:
    """Every robot's replica of the table, its Lamport clocks, out-queue and conflict handler.

    The radio (:class:`swarm_decision_env.world.comms.radio.Radio`) decides what each
    packet carries and who hears it; the replicas apply what arrives
    (:meth:`deliver`), resolving conflicts with their handler.

    Args:
        n: Number of robots.
        keys: Number of keys.
        handler: The conflict handler, a ``numba.njit`` function
            ``(local_value, local_writer, incoming_value, incoming_writer) -> bool``
            (e.g. one of :data:`CONFLICT_HANDLERS`).
    """

    def __init__(self, n: int, keys: int, handler: Callable[..., bool]) -> None:
        """Start with every key unknown and nothing queued."""
        self.handler = handler
        self.delivery = delivery_kernel(handler)  # the kernel specialised for the handler
        self.known = np.zeros((n, keys), np.bool_)
        self.value = np.zeros((n, keys), np.float64)
        self.ts = np.zeros((n, keys), np.int64)
        self.writer = np.full((n, keys), -1, np.int64)
        self.conflicts = np.zeros(n, np.int64)
        self.q_type = np.zeros((n, keys), np.int8)
        self.q_value = np.zeros((n, keys), np.float64)
        self.q_ts = np.zeros((n, keys), np.int64)
        self.q_writer = np.full((n, keys), -1, np.int64)

    def head(self, n: int) -> Replicas:
        """The first ``n`` replicas as a view: the same memory, rows 0 .. n - 1.

        With relaying beacons the world keeps one table for robots and
        beacons; the robots' view is what observations and metrics read.
        """
        view = copy.copy(self)
        for name in _ROW_ARRAYS:
            setattr(view, name, getattr(self, name)[:n])
        return view

    def put(self, mask: np.ndarray, values: np.ndarray) -> None:
        """Apply the local puts of one tick and queue their PUT messages.

        Args:
            mask: Which (robot, key) pairs put, shape (N, K), bool.
            values: The values put, shape (N, K).
        """
        local_puts(mask, values, self.known, self.value, self.ts, self.writer,
                    self.q_type, self.q_value, self.q_ts, self.q_writer)  # fmt: skip

    def get(self, mask: np.ndarray) -> None:
        """Queue the QUERY messages of one tick's gets.

        Args:
            mask: Which (robot, key) pairs get, shape (N, K), bool.
        """
        local_gets(mask, self.known, self.value, self.ts, self.writer,
                    self.q_type, self.q_value, self.q_ts, self.q_writer)  # fmt: skip

    def deliver(
        self, indptr: np.ndarray, indices: np.ndarray, lost: np.ndarray, o_type: np.ndarray,
        o_value: np.ndarray, o_ts: np.ndarray, o_writer: np.ndarray,
    ) -> None:  # fmt: skip
        """Apply the stigmergy messages of one tick's packets to every receiver's replica.

        Args:
            indptr: CSR row pointers of who hears whom (row: receiver).
            indices: CSR sender ids.
            lost: Per (receiver, sender) link, whether its packet was lost.
            o_type: The message type each sender's packet carries per key.
            o_value: Their values.
            o_ts: Their timestamps.
            o_writer: Their writers.
        """
        self.delivery(
            indptr, indices, lost, o_type, o_value, o_ts, o_writer,
            self.known, self.value, self.ts, self.writer, self.conflicts,
            self.q_type, self.q_value, self.q_ts, self.q_writer,
        )  # fmt: skip


@njit(cache=True)
def local_puts(
    mask: np.ndarray, values: np.ndarray,
    known: np.ndarray, value: np.ndarray, ts: np.ndarray, writer: np.ndarray,
    q_type: np.ndarray, q_value: np.ndarray, q_ts: np.ndarray, q_writer: np.ndarray,
) -> None:  # fmt: skip
    """Apply one tick's local puts (the masked pairs) and queue their PUT messages."""
    n, keys = mask.shape
    for i in range(n):
        for k in range(keys):
            if not mask[i, k]:
                continue
            ts[i, k] = ts[i, k] + 1 if known[i, k] else 1
            value[i, k] = values[i, k]
            writer[i, k] = i
            known[i, k] = True
            # The new entry is newer than anything queued for the key: it replaces it.
            q_type[i, k] = MSG_PUT
            q_value[i, k] = value[i, k]
            q_ts[i, k] = ts[i, k]
            q_writer[i, k] = i


@njit(cache=True)
def local_gets(
    mask: np.ndarray,
    known: np.ndarray, value: np.ndarray, ts: np.ndarray, writer: np.ndarray,
    q_type: np.ndarray, q_value: np.ndarray, q_ts: np.ndarray, q_writer: np.ndarray,
) -> None:  # fmt: skip
    """Queue the QUERY messages of one tick's local gets (the masked pairs)."""
    n, keys = mask.shape
    for i in range(n):
        for k in range(keys):
            if not mask[i, k]:
                continue
            local_ts = ts[i, k] if known[i, k] else 0
            if q_type[i, k] != MSG_NONE and q_ts[i, k] >= local_ts:
                continue  # a message carrying this entry (or a newer one) already waits
            q_type[i, k] = MSG_QUERY
            q_value[i, k] = value[i, k]
            q_ts[i, k] = local_ts
            q_writer[i, k] = writer[i, k]


@njit(cache=True)
def _deliver(
    indptr: np.ndarray, indices: np.ndarray, lost: np.ndarray,
    o_type: np.ndarray, o_value: np.ndarray, o_ts: np.ndarray, o_writer: np.ndarray,
    known: np.ndarray, lvalue: np.ndarray, lts: np.ndarray, lwriter: np.ndarray,
    conflicts: np.ndarray,
    q_type: np.ndarray, q_value: np.ndarray, q_ts: np.ndarray, q_writer: np.ndarray,
    handler: Callable[..., bool],
) -> None:  # fmt: skip
    """Process every stigmergy message sent this tick at every receiver in range.

    Receivers take packets in increasing sender id and, within a packet, the
    PUTs before the QUERYs, each by key. The logic is written out in one loop
    (no helper calls): numba's call overhead with this many arrays dominated.

    Args:
        indptr: CSR row pointers: receivers to the senders they hear.
        indices: CSR sender ids.
        lost: Per CSR entry, whether that packet was lost.
        o_type: Message kind sent per (sender, key): MSG_NONE / MSG_PUT / MSG_QUERY.
        o_value: Entry value carried, per (sender, key).
        o_ts: Entry timestamp carried (0: the sender does not know the key).
        o_writer: Entry writer carried.
        known: Replicas: key known, per (robot, key); updated in place.
        lvalue: Replicas: values.
        lts: Replicas: timestamps.
        lwriter: Replicas: writers.
        conflicts: Conflicts counted per robot; updated in place.
        q_type: Out-queue slots per (robot, key): re-broadcasts and replies go here.
        q_value: Queued entry values.
        q_ts: Queued entry timestamps.
        q_writer: Queued entry writers.
        handler: Conflict handler (see :func:`keep_larger_value`).
    """
    n, keys = o_type.shape
    for r in range(n):
        for s_idx in range(indptr[r], indptr[r + 1]):
            if lost[s_idx]:
                continue
            s = indices[s_idx]
            # Most senders send nothing in a tick of Honey Bee (no stigmergy) or
            # of Stigmergy: skip them with one look at their keys. (No array of
            # senders: an allocation here made numba refuse to cache the kernel.)
            silent = True
            for k in range(keys):
                if o_type[s, k] != MSG_NONE:
                    silent = False
                    break
            if silent:
                continue
            for kind in range(MSG_PUT, MSG_QUERY + 1):
                for k in range(keys):
                    if o_type[s, k] != kind:
                        continue
                    value = o_value[s, k]
                    ts = o_ts[s, k]
                    writer = o_writer[s, k]
                    have = known[r, k]
                    mine = lts[r, k] if have else 0
                    store = True
                    if kind == MSG_QUERY and ts == 0:
                        # The sender does not know the key: reply if we do, else
                        # relay the query (Buzz forwards it) unless anything for
                        # the key already waits.
                        store = False
                        if not have:
                            if q_type[r, k] == MSG_NONE:
                                q_type[r, k] = MSG_QUERY
                                q_value[r, k] = 0.0
                                q_ts[r, k] = 0
                                q_writer[r, k] = -1
                            continue
                        value, ts, writer = lvalue[r, k], mine, lwriter[r, k]
                    elif have and mine > ts:
                        # Ours is newer: a QUERY gets a reply, a PUT is ignored.
                        if kind != MSG_QUERY:
                            continue
                        store = False
                        value, ts, writer = lvalue[r, k], mine, lwriter[r, k]
                    elif have and mine == ts:
                        if lwriter[r, k] == writer:
                            continue
                        conflicts[r] += 1
                        if not handler(lvalue[r, k], lwriter[r, k], value, writer):
                            value = lvalue[r, k]
                            writer = lwriter[r, k]
                    if store:
                        known[r, k] = True
                        lvalue[r, k] = value
                        lts[r, k] = ts
                        lwriter[r, k] = writer
                    # Queue a PUT of the entry unless a message for the key with
                    # the same or a newer timestamp already waits (Buzz's rule).
                    if q_type[r, k] != MSG_NONE and q_ts[r, k] >= ts:
                        continue
                    q_type[r, k] = MSG_PUT
                    q_value[r, k] = value
                    q_ts[r, k] = ts
                    q_writer[r, k] = writer


@njit(cache=True)
def _deliver_max(*args: Any) -> None:
    _deliver(*args, keep_larger_value)


@njit(cache=True)
def _deliver_min(*args: Any) -> None:
    _deliver(*args, keep_smaller_value)


@njit(cache=True)
def _deliver_max_local_ties(*args: Any) -> None:
    _deliver(*args, keep_larger_value_local_ties)


@njit(cache=True)
def _deliver_min_local_ties(*args: Any) -> None:
    _deliver(*args, keep_smaller_value_local_ties)


class BuiltinHandler(NamedTuple):
    """A built-in conflict handler: its name, its keep rule and its compiled delivery."""

    name: str
    keep: Callable[..., bool]
    delivery: Callable[..., None]


# The one table of built-in conflict handlers. Its order is the index that
# deliver_builtin branches on; the base names are core.constants.CONFLICT_HANDLER_NAMES
# (the config validates against those), each with its keep_local_on_equal variant.
BUILTIN_HANDLERS: tuple[BuiltinHandler, ...] = (
    BuiltinHandler("max_value", keep_larger_value, _deliver_max),
    BuiltinHandler("min_value", keep_smaller_value, _deliver_min),
    BuiltinHandler("max_value" + KEEP_LOCAL_SUFFIX, keep_larger_value_local_ties,
                   _deliver_max_local_ties),
    BuiltinHandler("min_value" + KEEP_LOCAL_SUFFIX, keep_smaller_value_local_ties,
                   _deliver_min_local_ties),
)  # fmt: skip
assert tuple(h.name for h in BUILTIN_HANDLERS[:2]) == CONFLICT_HANDLER_NAMES
CONFLICT_HANDLERS: dict[str, Callable[..., bool]] = {h.name: h.keep for h in BUILTIN_HANDLERS}
_KERNELS: dict[Any, Callable[..., None]] = {h.keep: h.delivery for h in BUILTIN_HANDLERS}


def builtin_index(delivery: Callable[..., None]) -> int | None:
    """Return the row of :data:`BUILTIN_HANDLERS` whose delivery this is, or None (custom)."""
    return next((i for i, h in enumerate(BUILTIN_HANDLERS) if h.delivery is delivery), None)


@njit(cache=True)
def deliver_builtin(
    index: int, indptr: np.ndarray, indices: np.ndarray, lost: np.ndarray, o_type: np.ndarray,
    o_value: np.ndarray, o_ts: np.ndarray, o_writer: np.ndarray, known: np.ndarray,
    lvalue: np.ndarray, lts: np.ndarray, lwriter: np.ndarray, conflicts: np.ndarray,
    q_type: np.ndarray, q_value: np.ndarray, q_ts: np.ndarray, q_writer: np.ndarray,
) -> None:  # fmt: skip
    """The delivery of built-in handler ``index`` (:func:`builtin_index`), for compiled callers."""
    args = (indptr, indices, lost, o_type, o_value, o_ts, o_writer, known, lvalue, lts,
            lwriter, conflicts, q_type, q_value, q_ts, q_writer)  # fmt: skip
    if index == 0:
        _deliver_max(*args)
    elif index == 1:
        _deliver_min(*args)
    elif index == 2:
        _deliver_max_local_ties(*args)
    else:
        _deliver_min_local_ties(*args)


def delivery_kernel(handler: Callable[..., bool]) -> Callable[..., None]:
    """Return the delivery kernel specialised for a conflict handler.

    The handler is bound at compile time: passing a numba function as a call
    argument costs a type lookup on every call from Python. The built-in
    handlers' kernels are cached on disk; a custom handler's kernel is compiled
    once per process.

    Args:
        handler: A ``numba.njit`` function ``(local_value, local_writer,
            incoming_value, incoming_writer) -> bool``.

    Returns:
        ``kernel(indptr, indices, lost, o_type, o_value, o_ts, o_writer, known,
        lvalue, lts, lwriter, conflicts, q_type, q_value, q_ts, q_writer)``, see
        :func:`_deliver` for the arguments.
    """
    if handler not in _KERNELS:

        @njit
        def custom(*args: Any) -> None:
            _deliver(*args, handler)

        _KERNELS[handler] = custom
    return _KERNELS[handler]
