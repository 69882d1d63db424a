# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""A rate cap that delivers its rate: the first update at or after each period on a grid."""

from typing import Optional


class RateCap:
    """
    At most `rate` updates a second, and that many where the updates come faster.

    The periods lie on a grid from the first update taken: an update is due at or after the
    start of the next period, so 100 Hz updates capped at 30 Hz give 30 Hz (waiting a whole
    period from the last update taken would give 25). A gap longer than a period, or time that
    runs back, starts the grid again at the update taken.
    """

    def __init__(self, rate: float):
        self.period_ns = int(round(1e9 / rate))
        self._next_ns: Optional[int] = None
        """Start of the next period: the first update at or after it is due."""

    def due(self, now_ns: int) -> bool:
        """Tell whether an update at `now_ns` is to be taken (time run back: yes)."""
        next_ns = self._next_ns
        return next_ns is None or now_ns >= next_ns or now_ns < next_ns - self.period_ns

    def restart(self) -> None:
        """Forget the grid: the next update is due (a new model)."""
        self._next_ns = None

    def took(self, now_ns: int) -> None:
        """Note the update taken at `now_ns`."""
        next_ns, period = self._next_ns, self.period_ns
        if next_ns is None or not next_ns - period <= now_ns < next_ns + period:
            self._next_ns = now_ns + period
        else:
            self._next_ns = next_ns + period
