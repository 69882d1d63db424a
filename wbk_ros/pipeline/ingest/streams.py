# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Joint-state streams: each publisher, told apart by its name list, judged against its own past.

Publishers of subsets stamp a few ms apart; only a stream's own stamp going backwards is time
running back (a bag that loops, a simulator reset), and only by more than odom_timeout: a
message a little older than the last one of its stream came out of order (a best-effort
transport, a recorder's jitter) and is skipped, counted `out_of_order`, since outputs must not
go back in time. Sequence gaps are losses.
"""

from dataclasses import dataclass
import enum
from typing import Callable, Optional

from wbk_ros.pipeline.health.counters import RateMeter

MAX_STREAMS = 32
"""Joint-state streams (distinct name lists) whose stamps are remembered."""


class Verdict(enum.Enum):
    """What a joint state's stamp says against its stream's last one."""

    TAKE = 'take'
    OUT_OF_ORDER = 'out_of_order'
    JUMPED_BACK = 'time_jump_back'


@dataclass
class Stream:
    """One joint-state publisher: its last stamp [ns] and sequence number."""

    stamp_ns: int
    sequence: Optional[int]


class JointStreams:
    """The streams seen since the model (or the last forget), by name list."""

    def __init__(self, meter: RateMeter, on_clear: Callable[[], None]):
        """Count sequence gaps on `meter`; call `on_clear` when MAX_STREAMS forgets them all."""
        self._meter, self._on_clear = meter, on_clear
        self._streams: dict = {}
        self.last: tuple = (None, None)
        """(names, stream) of the last joint state: a reader hands the same tuple again."""

    def forget(self) -> None:
        """Forget every stream (a new model)."""
        self._streams, self.last = {}, (None, None)

    def judge(self, names: tuple, stamp_ns: int, sequence: Optional[int],
              tolerance_ns: float) -> Verdict:
        """
        Judge a joint state against the last one of its stream; remember it where taken.

        A stamp older than the stream's by at most `tolerance_ns` is out of order; by more, time
        jumped back (the stream then restarts at this stamp). A new stream is taken as it comes;
        past MAX_STREAMS every stream is forgotten (`self.last` then names a fresh one).
        """
        last_names, stream = self.last
        if names is not last_names:
            stream = self._streams.get(names)
            if stream is None:
                if len(self._streams) >= MAX_STREAMS:
                    self._streams.clear()
                    self._on_clear()
                stream = self._streams[names] = Stream(stamp_ns, sequence)
                self.last = (names, stream)
                return Verdict.TAKE
            self.last = (names, stream)
        if sequence is not None and stream.sequence is not None and sequence > stream.sequence + 1:
            self._meter.lost(sequence - stream.sequence - 1)
        stream.sequence = sequence
        verdict = Verdict.TAKE
        if stamp_ns < stream.stamp_ns:
            if stream.stamp_ns - stamp_ns <= tolerance_ns:
                return Verdict.OUT_OF_ORDER
            verdict = Verdict.JUMPED_BACK
        stream.stamp_ns = stamp_ns
        return verdict

    def __len__(self) -> int:
        """Streams remembered."""
        return len(self._streams)
