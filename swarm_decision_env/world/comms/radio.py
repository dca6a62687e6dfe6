"""Range-limited radio with a per-robot packet budget, as Buzz on ARGoS.

Every tick each robot sends at most one packet of ``packet_bytes`` (75 B in
the study). Its out-queue holds at most one belief broadcast and one
stigmergy message per key; the packet takes them in Buzz's priority order,
broadcast first, then stigmergy PUTs, then QUERYs (each by key), and stops at
the first message that does not fit: the rest wait for the next tick. This
is where communication congestion comes from.

Message sizes follow Buzz's serialisation (a float 9 B, an int 5 B, a string
3 B + its length): a belief broadcast {id, belief, zone} with its topic and
headers takes 68 B, a stigmergy PUT or QUERY (key, value, timestamp, writer,
headers) 31 B, so a packet carries one broadcast or two stigmergy messages.

A receiver hears a packet when it is within the sender's range (no
occlusion); with ``packet_loss`` > 0 each (sender, receiver) packet is lost
independently. Receivers process packets in increasing sender id. A
scenario can silence robots (their packets reach nobody and count no bytes)
and deafen robots (they hear nothing): :meth:`Radio.exchange`'s ``silent``
and ``deaf`` masks. With ``beacon_relay`` the beacons are radio nodes too
(the rows after the robots), each with the room its zone broadcast leaves
(:func:`beacon_budget`) as its byte budget.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from swarm_decision_env.core.constants import (  # noqa: F401 - TAG_A, TAG_B, the sizes: re-exported
    BROADCAST_BYTES,
    MAX_MESSAGE_BYTES,
    STIGMERGY_BYTES,
    TAG_A,
    TAG_B,
    TAG_NONE,
)
from swarm_decision_env.world.comms.stigmergy import MSG_NONE, MSG_PUT, MSG_QUERY, Replicas

# A relaying beacon (``beacon_relay``): its zone broadcast {id, zone} on topic
# "zones" is 36 B, 40 with the packet's robot id and its length prefix; Buzz
# queues the swarm list (5 B, 7 with its length) every SWARM_LIST_PERIOD steps,
# served before the stigmergy; a stigmergy message costs its 31 B and a 2-byte
# length in the exact count.
BEACON_BROADCAST_BYTES = 40
SWARM_LIST_BYTES = 7
SWARM_LIST_PERIOD = 10
LENGTH_PREFIX_BYTES = 2


def beacon_budget(tick: int, packet_bytes: int) -> int:
    """Bytes of stigmergy a relaying beacon can send on ``tick`` (in 31-byte messages).

    The room left by its zone broadcast (and, on every tenth tick from the
    first, its swarm list), in whole stigmergy messages with their length
    prefix: one message a tick in the study's 75-byte packets, none on the
    swarm list's ticks.
    """
    room = packet_bytes - BEACON_BROADCAST_BYTES
    if tick % SWARM_LIST_PERIOD == 0:
        room -= SWARM_LIST_BYTES
    return max(room, 0) // (STIGMERGY_BYTES + LENGTH_PREFIX_BYTES) * STIGMERGY_BYTES



class Outbox:
    """What each robot sent in one tick (the snapshot receivers read)."""

    def __init__(self, n: int, keys: int) -> None:
        """Allocate the arrays for ``n`` robots and ``keys`` stigmergy keys."""
        self.bc_tag = np.zeros(n, np.int8)
        self.bc_value = np.zeros(n, np.float64)
        self.st_type = np.zeros((n, keys), np.int8)
        self.st_value = np.zeros((n, keys), np.float64)
        self.st_ts = np.zeros((n, keys), np.int64)
        self.st_writer = np.zeros((n, keys), np.int64)
        self.bytes = np.zeros(n, np.int64)


@njit(cache=True)
def fill_packets(
    budgets: np.ndarray, bc_pending: np.ndarray, bc_tag: np.ndarray, bc_value: np.ndarray,
    q_type: np.ndarray, q_value: np.ndarray, q_ts: np.ndarray, q_writer: np.ndarray,
    o_tag: np.ndarray, o_value: np.ndarray, o_type: np.ndarray, o_svalue: np.ndarray,
    o_ts: np.ndarray, o_writer: np.ndarray, o_bytes: np.ndarray,
) -> None:  # fmt: skip
    """Fill each sender's packet from its queues within its byte budget (the ``o_*`` outbox)."""
    n, keys = q_type.shape
    for i in range(n):
        left = budgets[i]
        full = False
        o_tag[i] = TAG_NONE
        if bc_pending[i]:
            if BROADCAST_BYTES <= left:
                o_tag[i] = bc_tag[i]
                o_value[i] = bc_value[i]
                bc_pending[i] = False
                left -= BROADCAST_BYTES
            else:
                full = True
        for k in range(keys):
            o_type[i, k] = MSG_NONE
        for kind in (MSG_PUT, MSG_QUERY):
            for k in range(keys):
                if full or q_type[i, k] != kind:
                    continue
                if STIGMERGY_BYTES > left:
                    full = True
                    continue
                o_type[i, k] = kind
                o_svalue[i, k] = q_value[i, k]
                o_ts[i, k] = q_ts[i, k]
                o_writer[i, k] = q_writer[i, k]
                q_type[i, k] = MSG_NONE
                left -= STIGMERGY_BYTES
        o_bytes[i] = budgets[i] - left


@njit(cache=True)
def queue_broadcasts_kernel(
    tags: np.ndarray, values: np.ndarray, pending: np.ndarray, q_tag: np.ndarray,
    q_value: np.ndarray,
) -> None:  # fmt: skip
    """Queue each robot's belief broadcast of this tick (tag and value), if it sends one."""
    for i in range(tags.shape[0]):
        if tags[i] != TAG_NONE:
            pending[i] = True
            q_tag[i] = tags[i]
            q_value[i] = values[i]


@njit(cache=True)
def hear_broadcasts_kernel(
    indptr: np.ndarray, indices: np.ndarray, lost: np.ndarray,
    o_tag: np.ndarray, o_value: np.ndarray, heard: np.ndarray,
) -> None:  # fmt: skip
    """Write into ``heard`` what each receiver hears of its senders' belief broadcasts."""
    n = indptr.shape[0] - 1
    for r in range(n):
        heard[r, :] = 0.0
        for s_idx in range(indptr[r], indptr[r + 1]):
            s = indices[s_idx]
            tag = o_tag[s]
            if tag == TAG_NONE or lost[s_idx]:
                continue
            heard[r, 2 * (tag - 1)] += 1.0
            heard[r, 2 * (tag - 1) + 1] += o_value[s]


@njit(cache=True)
def mask_links(
    indptr: np.ndarray, indices: np.ndarray, silent: np.ndarray, deaf: np.ndarray,
    o_tag: np.ndarray, o_type: np.ndarray, o_bytes: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """The lost flags of silent senders' and deaf receivers' links (``Radio.losses``, no loss).

    A silent node's packet is emptied; ``silent`` and ``deaf`` are masks over
    the radio nodes, or empty for none.
    """
    lost = np.zeros(indices.shape[0], np.bool_)
    if silent.shape[0]:
        for i in range(silent.shape[0]):
            if silent[i]:
                o_tag[i] = TAG_NONE
                o_type[i, :] = MSG_NONE
                o_bytes[i] = 0
        for q in range(indices.shape[0]):
            lost[q] = silent[indices[q]]
    if deaf.shape[0]:
        for r in range(indptr.shape[0] - 1):
            if deaf[r]:
                for q in range(indptr[r], indptr[r + 1]):
                    lost[q] = True
    return lost


class Radio:
    """The swarm's radio: broadcast slots, the packet budget, loss and links.

    Each tick it fills every robot's packet (its broadcast slot, then the
    messages of its replica's out-queue that fit), decides who hears whom
    and which packets are lost, and hands the stigmergy messages to the
    replicas' :meth:`~swarm_decision_env.world.comms.stigmergy.Replicas.deliver`.

    Args:
        n: Number of robots.
        keys: Number of stigmergy keys.
        packet_bytes: Packet budget per robot per tick.
        packet_loss: Probability that one sender-to-receiver packet is lost.
    """

    def __init__(self, n: int, keys: int, packet_bytes: int, packet_loss: float) -> None:
        """Start with empty broadcast slots."""
        self.packet_loss = packet_loss
        self.budgets = np.full(n, packet_bytes, np.int64)  # bytes each node may send a tick
        self.bc_pending = np.zeros(n, np.bool_)
        self.bc_tag = np.zeros(n, np.int8)
        self.bc_value = np.zeros(n, np.float64)
        self.outbox = Outbox(n, keys)
        self.heard = np.zeros((n, 4), np.float64)  # count A, sum A, count B, sum B
        self.links: tuple[np.ndarray, np.ndarray] = (
            np.zeros(n + 1, np.int64),
            np.zeros(0, np.int64),
        )

    def queue_broadcasts(self, tags: np.ndarray, values: np.ndarray) -> None:
        """Queue one belief broadcast per robot whose tag is not TAG_NONE (latest wins)."""
        queue_broadcasts_kernel(tags, values, self.bc_pending, self.bc_tag, self.bc_value)

    def losses(
        self, indptr: np.ndarray, indices: np.ndarray, rng: np.random.Generator,
        silent: np.ndarray | None = None, deaf: np.ndarray | None = None,
    ) -> np.ndarray:  # fmt: skip
        """Which of this tick's links lose their packet; keep the links as :attr:`links`.

        Call after the outbox is filled: a silent robot's packet is emptied
        there. See :meth:`exchange` for the arguments.

        Returns:
            One flag per entry of ``indices`` (a sender-to-receiver link).
        """
        o = self.outbox
        lost: np.ndarray
        if self.packet_loss > 0.0:
            lost = np.asarray(rng.random(indices.shape[0]) < self.packet_loss)
        else:
            lost = np.zeros(indices.shape[0], np.bool_)
        if silent is not None and silent.any():
            o.bc_tag[silent] = TAG_NONE
            o.st_type[silent] = MSG_NONE
            o.bytes[silent] = 0
            lost |= silent[indices]
        if deaf is not None and deaf.any():
            receiver = np.repeat(np.arange(indptr.shape[0] - 1), np.diff(indptr))
            lost |= deaf[receiver]
        self.links = (indptr, indices)
        return lost

    def exchange(
        self, indptr: np.ndarray, indices: np.ndarray, replicas: Replicas,
        rng: np.random.Generator, silent: np.ndarray | None = None,
        deaf: np.ndarray | None = None,
    ) -> None:  # fmt: skip
        """Send one packet per robot and deliver it to the robots in range.

        Args:
            indptr: CSR row pointers of the robots within radio range (row:
                receiver, entries: the senders it can hear).
            indices: CSR neighbour ids.
            replicas: The stigmergy replicas (updated in place).
            rng: The env's generator (packet loss).
            silent: Robots that transmit nothing this tick (shape (N,) bool):
                their packet is emptied, its messages dropped, no bytes sent.
            deaf: Robots that receive nothing this tick (shape (N,) bool).
        """
        o = self.outbox
        q = replicas
        fill_packets(
            self.budgets, self.bc_pending, self.bc_tag, self.bc_value,
            q.q_type, q.q_value, q.q_ts, q.q_writer,
            o.bc_tag, o.bc_value, o.st_type, o.st_value, o.st_ts, o.st_writer, o.bytes,
        )  # fmt: skip
        lost = self.losses(indptr, indices, rng, silent, deaf)
        hear_broadcasts_kernel(indptr, indices, lost, o.bc_tag, o.bc_value, self.heard)
        replicas.deliver(indptr, indices, lost, o.st_type, o.st_value, o.st_ts, o.st_writer)
