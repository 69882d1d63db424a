# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Recorded messages put in their stamps' order, where recorders logged them a little off."""

from collections import deque
import heapq
from typing import Iterator

from wbk_ros.bag.input.messages import BagDamage, Record
from wbk_ros.wire.cdr import read_stamp, STAMP_END

STAMP_WINDOW_NS = 50_000_000
"""Log time over which one topic's messages are put in stamp order: recorders jitter by ms."""


def in_stamp_order(records: Iterator[Record], topic: str,
                   window_ns: int = STAMP_WINDOW_NS) -> Iterator[Record]:
    """
    Yield records with those of `topic` in header-stamp order within `window_ns` of log time.

    A recorder logs a message when it comes, a few ms off its stamp: the topic's messages are
    permuted among their own places by stamp, every other record keeps its place, so recorder
    jitter makes no stamp go backwards. Bytes that hold no stamp keep their place too.
    """
    held: deque = deque()
    """(log time, record or None): the records of the window, None for a place of `topic`."""
    stamped: list = []
    """(stamp, arrival, record) of the topic's records in the window."""
    arrival = 0
    push, pop, hold, release = heapq.heappush, heapq.heappop, held.append, held.popleft
    try:
        for record in records:
            log_ns = record.log_ns
            if record.topic == topic and len(record.data) >= STAMP_END:
                arrival += 1
                push(stamped, (read_stamp(record.data), arrival, record))
                hold((log_ns, None))
            else:
                hold((log_ns, record))
            oldest = log_ns - window_ns
            while held[0][0] < oldest:
                kept = release()[1]
                yield kept if kept is not None else pop(stamped)[2]
    except BagDamage:
        yield from _release(held, stamped)
        raise
    yield from _release(held, stamped)


def _release(held: deque, stamped: list) -> Iterator[Record]:
    while held:
        _, kept = held.popleft()
        yield kept if kept is not None else heapq.heappop(stamped)[2]
