# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Message order: log-time order of a file without summary, and stamp order per stream."""

from collections import deque
import heapq
import logging
import struct
from typing import Iterator

from wbk_ros.bag.input.messages import BagDamage, BagMessage
from wbk_ros.wire.cdr import read_stamp, STAMP_END

LOG_ORDER_WINDOW = 256
"""Messages held to put a file's slightly out-of-order log times in order."""
STAMP_WINDOW_NS = 50_000_000
"""Log time over which one topic's messages are put in stamp order: recorders jitter by ms."""


UINT32, TWO_UINT32 = struct.Struct('<I'), struct.Struct('<II')


def stream_of(data: bytes) -> tuple:
    """
    Return what tells one publisher's joint states from another's: its name count, first name.

    The pipeline's stream is the name list; its count and first name are read around the
    alignment padding, which publishers leave as whatever their buffer held.
    """
    try:
        length = UINT32.unpack_from(data, STAMP_END)[0]
        names_at = STAMP_END + 4 + length + (-(4 + length) % 4)
        count, first = TWO_UINT32.unpack_from(data, names_at)
        return count, data[names_at + 8:names_at + 8 + first]
    except struct.error:
        return ()


def in_stamp_order(messages: Iterator[BagMessage], topic: str,
                   window_ns: int = STAMP_WINDOW_NS) -> Iterator[BagMessage]:
    """
    Yield messages with each stream of `topic` in header-stamp order within `window_ns`.

    A recorder logs a message when it comes, a few ms off its stamp: each stream's messages (one
    publisher's name list, stream_of) are permuted among their own places by stamp, every other
    message keeps its place, so recorder jitter makes no stream's stamp go backwards, while
    publishers stamped apart (arms 20 ms behind legs) keep the order they came in. Bytes that
    hold no stamp keep their place too.
    """
    held: deque = deque()
    """(log time, message, or the stream whose place it is): the messages of the window."""
    stamped: dict = {}
    """Stream -> heap of (stamp, arrival, message) of its messages in the window."""
    arrival = 0
    push, pop, hold, release = heapq.heappush, heapq.heappop, held.append, held.popleft
    try:
        for message in messages:
            log_ns = message.log_ns
            data = message.data
            if message.topic == topic and len(data) >= STAMP_END:
                arrival += 1
                stream = stream_of(data)
                heap = stamped.get(stream)
                if heap is None:
                    heap = stamped[stream] = []
                push(heap, (read_stamp(data), arrival, message))
                hold((log_ns, heap))
            else:
                hold((log_ns, message))
            oldest = log_ns - window_ns
            while held[0][0] < oldest:
                kept = release()[1]
                yield kept if kept.__class__ is not list else pop(kept)[2]
    except BagDamage:
        yield from _release(held)
        raise
    yield from _release(held)


def _release(held: deque) -> Iterator[BagMessage]:
    while held:
        _, kept = held.popleft()
        yield kept if kept.__class__ is not list else heapq.heappop(kept)[2]


def in_log_order(messages: Iterator[BagMessage], file_name: str) -> Iterator[BagMessage]:
    """
    Yield a file's messages (one without summary) in log-time order within LOG_ORDER_WINDOW.

    File order on ties. Messages further out of order are taken as they come, counted, and said
    once. Where the file is damaged, what the window holds is yielded before the damage.
    """
    heap: list = []
    last, late = None, 0
    try:
        for sequence, message in enumerate(messages):
            heapq.heappush(heap, (message.log_ns, sequence, message))
            if len(heap) > LOG_ORDER_WINDOW:
                message = heapq.heappop(heap)[2]
                if last is not None and message.log_ns < last:
                    late += 1
                last = message.log_ns if last is None else max(last, message.log_ns)
                yield message
    except BagDamage:
        while heap:
            yield heapq.heappop(heap)[2]
        raise
    finally:
        if late:
            logging.getLogger('wbk_bag').warning(
                '%s has no usable summary and %d messages came out of log-time order beyond '
                'the reorder window of %d: they were taken as they came', file_name, late,
                LOG_ORDER_WINDOW)
    while heap:
        yield heapq.heappop(heap)[2]
