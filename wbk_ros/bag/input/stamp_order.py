# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Recorded messages put in their stamps' order, where recorders logged them a little off."""

from collections import deque
import heapq
from typing import Iterator

from wbk_ros.bag.input.messages import BagDamage, BagMessage
from wbk_ros.wire.cdr import read_stamp, STAMP_END

STAMP_WINDOW_NS = 50_000_000
"""Log time over which one topic's messages are put in stamp order: recorders jitter by ms."""


def in_stamp_order(messages: Iterator[BagMessage], topic: str,
                   window_ns: int = STAMP_WINDOW_NS) -> Iterator[BagMessage]:
    """
    Yield messages with those of `topic` in header-stamp order within `window_ns` of log time.

    A recorder logs a message when it comes, a few ms off its stamp: the topic's messages are
    permuted among their own places by stamp, every other message keeps its place, so recorder
    jitter makes no stamp go backwards. Bytes that hold no stamp keep their place too.
    """
    held: deque = deque()
    """(log time, message or None): the messages of the window, None for a place of `topic`."""
    stamped: list = []
    """(stamp, arrival, message) of the topic's messages in the window."""
    arrival = 0
    push, pop, hold, release = heapq.heappush, heapq.heappop, held.append, held.popleft
    try:
        for message in messages:
            log_ns = message.log_ns
            if message.topic == topic and len(message.data) >= STAMP_END:
                arrival += 1
                push(stamped, (read_stamp(message.data), arrival, message))
                hold((log_ns, None))
            else:
                hold((log_ns, message))
            oldest = log_ns - window_ns
            while held[0][0] < oldest:
                kept = release()[1]
                yield kept if kept is not None else pop(stamped)[2]
    except BagDamage:
        yield from _release(held, stamped)
        raise
    yield from _release(held, stamped)


def _release(held: deque, stamped: list) -> Iterator[BagMessage]:
    while held:
        _, kept = held.popleft()
        yield kept if kept is not None else heapq.heappop(stamped)[2]
