# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Counters and timings kept for diagnostics; plain Python, bounded in size."""

from collections import Counter
from dataclasses import dataclass, field
import math
import time

MAX_NAMES_REPORTED = 32
"""Unknown joint names remembered; a flood of random names cannot grow memory."""
MAX_NAME_LENGTH = 64
"""Characters of one unknown name reported; longer ones are cut with an ellipsis."""


@dataclass
class RateMeter:
    """Messages counted, and messages seen lost before they were taken, over a period."""

    total: int = 0
    _period_count: int = 0
    _period_lost: int = 0
    last_receipt_ns: int = 0

    def tick(self, now_ns: int) -> None:
        """Count a message received at `now_ns` on the steady clock."""
        self.total += 1
        self._period_count += 1
        self.last_receipt_ns = now_ns

    def lost(self, count: int) -> None:
        """Count messages a publisher sent that never reached the callback."""
        self._period_lost += count

    def take_rates(self, period_s: float) -> tuple:
        """(taken, sent) rates [Hz] over the period just ended; starts a new period."""
        taken = self._period_count / period_s if period_s > 0 else 0.0
        sent = (self._period_count + self._period_lost) / period_s if period_s > 0 else 0.0
        self._period_count = self._period_lost = 0
        return taken, sent

    def age_s(self, now_ns: int) -> float:
        """Seconds since the last message; inf before the first."""
        return (now_ns - self.last_receipt_ns) * 1e-9 if self.total else math.inf


@dataclass
class DurationStats:
    """Mean and max of durations over the current period; counts alone where not `timed`."""

    timed: bool = True
    _sum: float = 0.0
    _count: int = 0
    _max: float = 0.0
    total_count: int = 0

    def start(self) -> float:
        """Return the start of a duration [s] (0 where not timed)."""
        return time.perf_counter() if self.timed else 0.0

    def add(self, started: float) -> None:
        """Count a duration begun at `started` (from start())."""
        self.total_count += 1
        if self.timed:
            seconds = time.perf_counter() - started
            self._sum += seconds
            self._count += 1
            if seconds > self._max:
                self._max = seconds

    def take(self) -> tuple:
        """(mean, max) [s] over the period just ended; starts a new period."""
        result = (self._sum / self._count if self._count else 0.0, self._max)
        self._sum, self._count, self._max = 0.0, 0, 0.0
        return result


@dataclass
class InputHealth:
    """What arrived, what was refused and why."""

    joint_states: RateMeter = field(default_factory=RateMeter)
    odometry: RateMeter = field(default_factory=RateMeter)
    wrenches: RateMeter = field(default_factory=RateMeter)
    imu: RateMeter = field(default_factory=RateMeter)
    rejected: Counter = field(default_factory=Counter)
    events: Counter = field(default_factory=Counter)
    unknown_names: set = field(default_factory=set)

    def reject(self, reason: str) -> None:
        self.rejected[reason] += 1

    def note_unknown(self, names: tuple) -> None:
        for name in names:
            if len(self.unknown_names) >= MAX_NAMES_REPORTED:
                return
            self.unknown_names.add(name if len(name) <= MAX_NAME_LENGTH
                                   else name[:MAX_NAME_LENGTH - 1] + '\u2026')
