# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
What wbk_bag reports of a run, in memory that does not grow with the bag.

CSV rows go to disk as the updates come; the plot keeps, per pixel column, the minimum and
maximum of each series (as plotting tools decimate), so an hour-long bag needs what a minute
does. Time in contact and slip events are summed as the updates come. A gap in the updates
(longer than `gap_s`) is a gap in the plot and no time in contact.
"""

import csv
from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from wbk_ros.bag.report.plotting import pyplot
from wbk_ros.core.contacts import IN_CONTACT

PANEL_INCHES = (10.0, 2.2)
"""Width and height of one panel [in]."""
DPI = 100
COLUMNS = int(PANEL_INCHES[0] * DPI)
"""Pixel columns of a panel: the plot keeps at most twice as many buckets."""
FIRST_BUCKET_NS = 1_000_000
"""Width of a bucket until the run outgrows 2 x COLUMNS of them; it then doubles."""
NO_COM = np.full(3, np.nan)
"""The CoM series of a model without mass: nothing to plot."""
LISTED_EVENTS = 10
"""Slip events listed by time in the summary; the rest are counted."""


@dataclass(frozen=True)
class SlipEvent:
    """A run of updates in which a contact in contact moves faster than slip_threshold."""

    start_s: float
    duration_s: float
    peak: float


@dataclass
class ContactTally:
    """One contact's time in contact, worst stance speed and slip events, summed online."""

    in_contact_s: float = 0.0
    worst: float = -math.inf
    events: list = field(default_factory=list)
    """The first LISTED_EVENTS slip events."""
    event_count: int = 0
    run: Optional[list] = None
    """[start s, peak] of the slip event under way."""

    def end_run(self, at_s: float) -> None:
        """Close the slip event under way at `at_s`."""
        if self.run is not None:
            self.event_count += 1
            if len(self.events) < LISTED_EVENTS:
                self.events.append(SlipEvent(self.run[0], at_s - self.run[0], self.run[1]))
            self.run = None


class Decimated:
    """Per time bucket, the minimum and maximum of each series and whether all stood."""

    def __init__(self, series: int, contacts: int):
        self.width_ns = FIRST_BUCKET_NS
        self.low = np.full((2 * COLUMNS, series), np.inf)
        self.high = np.full((2 * COLUMNS, series), -np.inf)
        self.standing = np.ones((2 * COLUMNS, contacts), dtype=bool)
        self.filled = np.zeros(2 * COLUMNS, dtype=bool)

    def add(self, since_ns: int, values: np.ndarray, standing: np.ndarray) -> None:
        """Fold one update's values in, `since_ns` after the first update."""
        bucket = since_ns // self.width_ns
        while bucket >= len(self.filled):
            self._halve()
            bucket = since_ns // self.width_ns
        np.minimum(self.low[bucket], values, out=self.low[bucket])
        np.maximum(self.high[bucket], values, out=self.high[bucket])
        self.standing[bucket] &= standing
        self.filled[bucket] = True

    def _halve(self) -> None:
        """Merge buckets pairwise: twice as wide, half as many in use."""
        half = len(self.filled) // 2
        self.low[:half] = np.minimum(self.low[0::2], self.low[1::2])
        self.high[:half] = np.maximum(self.high[0::2], self.high[1::2])
        self.standing[:half] = self.standing[0::2] & self.standing[1::2]
        self.filled[:half] = self.filled[0::2] | self.filled[1::2]
        self.low[half:], self.high[half:] = np.inf, -np.inf
        self.standing[half:], self.filled[half:] = True, False
        self.width_ns *= 2

    def envelope(self) -> tuple:
        """Return (seconds, low, high, standing) of the buckets up to the last one filled."""
        used = int(np.flatnonzero(self.filled)[-1]) + 1 if self.filled.any() else 0
        seconds = np.arange(used) * self.width_ns * 1e-9
        low, high = self.low[:used].copy(), self.high[:used].copy()
        low[~self.filled[:used]] = high[~self.filled[:used]] = np.nan
        return seconds, low, high, self.standing[:used]


class RunTally:
    """The numbers of every update, taken in log-time order: CSV rows, tallies, the plot."""

    def __init__(self, contact_frames: Sequence[str], slip_threshold: float, rows: int,
                 csv_path: Optional[Path] = None, gap_s: float = 0.1):
        self.contact_frames = tuple(contact_frames)
        self.slip_threshold = slip_threshold
        self.rows = rows
        self.gap_ns = int(gap_s * 1e9)
        """Updates further apart than this leave a gap: no time in contact across it."""
        self.tallies = [ContactTally() for _ in self.contact_frames]
        self.updates = 0
        self.plot = Decimated(len(self.contact_frames) + 4, len(self.contact_frames))
        """Series: each contact's |J_c v|, CoM height, CoM velocity x, y, z."""
        self._first_ns: Optional[int] = None
        self._last: Optional[tuple] = None
        """(log time, in contact flags) of the last update."""
        self._csv_path = csv_path
        self._csv_stream = open(csv_path, 'w', newline='') if csv_path else None
        self._csv = csv.writer(self._csv_stream) if csv_path else None
        if self._csv is not None:
            self._csv.writerow(self._header())

    def _header(self) -> list:
        axes = ('vx', 'vy', 'vz', 'wx', 'wy', 'wz')[:self.rows]
        return (['log_time_ns'] + [f'{frame}.{axis}' for frame in self.contact_frames
                                   for axis in axes]
                + [f'{frame}.state' for frame in self.contact_frames]
                + ['com.x', 'com.y', 'com.z', 'com_velocity.x', 'com_velocity.y',
                   'com_velocity.z'])

    def add(self, log_ns: int, residual: np.ndarray, com: Optional[np.ndarray],
            com_velocity: Optional[np.ndarray], states: Sequence[int]) -> None:
        """
        Take one update's numbers: (contacts, rows) J_c v, CoM, its velocity, states.

        A model without mass has no CoM (None): empty CSV cells, a gap in the plot.
        """
        if com is None:
            com = com_velocity = NO_COM
            com_cells = ('',) * 6
        else:
            com_cells = (*map(repr, com.tolist()), *map(repr, com_velocity.tolist()))
        if self._csv is not None:
            self._csv.writerow([log_ns, *map(repr, residual.reshape(-1).tolist()), *states,
                                *com_cells])
        if self._first_ns is None:
            self._first_ns = log_ns
        seconds = (log_ns - self._first_ns) * 1e-9
        norms = np.linalg.norm(residual.reshape(len(self.contact_frames), self.rows), axis=1)
        standing = np.array([state == IN_CONTACT for state in states], dtype=bool)
        self._tally(log_ns, seconds, norms.tolist(), standing.tolist())
        self.plot.add(log_ns - self._first_ns, np.concatenate(
            (np.maximum(norms, 1e-12), com[2:3], com_velocity)), standing)
        self.updates += 1

    def _tally(self, log_ns: int, seconds: float, norms: list, standing: list) -> None:
        last = self._last
        gap = last is not None and log_ns - last[0] > self.gap_ns
        for c, tally in enumerate(self.tallies):
            if last is not None and not gap and last[1][c]:
                tally.in_contact_s += (log_ns - last[0]) * 1e-9
            if gap:
                tally.end_run((last[0] - self._first_ns) * 1e-9)
            norm, stands = norms[c], standing[c]
            if stands and math.isfinite(norm):
                tally.worst = max(tally.worst, norm)
            if stands and norm > self.slip_threshold:
                if tally.run is None:
                    tally.run = [seconds, norm]
                tally.run[1] = max(tally.run[1], norm)
            else:
                tally.end_run(seconds)
        self._last = (log_ns, standing)

    def close(self) -> None:
        """End the slip events under way at the last update, and the CSV file."""
        if self._last is not None:
            for tally in self.tallies:
                tally.end_run((self._last[0] - self._first_ns) * 1e-9)
        if self._csv_stream is not None:
            self._csv_stream.close()

    def discard(self) -> None:
        """Close and remove the CSV file: the run ended without an output."""
        self.close()
        if self._csv_path is not None:
            self._csv_path.unlink(missing_ok=True)


def summary_lines(record: RunTally) -> list:
    """One line per contact: time in contact, worst stance slip, slip events."""
    lines = []
    for frame, tally in zip(record.contact_frames, record.tallies):
        worst = f'{tally.worst:.3g} m/s' if math.isfinite(tally.worst) else 'n/a'
        listed = ', '.join(f'{e.start_s:.3f} s for {e.duration_s:.3f} s (peak {e.peak:.3g} m/s)'
                           for e in tally.events)
        more = (f' and {tally.event_count - len(tally.events)} more'
                if tally.event_count > len(tally.events) else '')
        events = f': {listed}{more}' if tally.event_count else ''
        lines.append(f'{frame}: in contact {tally.in_contact_s:.3f} s, worst stance slip {worst}, '
                     f'{tally.event_count} slip events{events}')
    return lines


def panel_count(contact_frames: Sequence[str]) -> int:
    """Return the panels of the report: one per contact, CoM height, CoM velocity."""
    return len(contact_frames) + 2


def write_png(record: RunTally, path: Path) -> None:
    """
    Plot |J_c v| per contact on a log axis with slip_threshold, then CoM height and speed.

    Each pixel column shows the range of its updates; buckets where a contact was not in
    contact (or unknown) are shaded grey; gaps stay empty.
    """
    plt = pyplot()

    panels = panel_count(record.contact_frames)
    figure, axes = plt.subplots(panels, 1, sharex=True, dpi=DPI, figsize=(
        PANEL_INCHES[0], PANEL_INCHES[1] * panels))
    seconds, low, high, standing = record.plot.envelope()
    contacts = len(record.contact_frames)
    for c, frame in enumerate(record.contact_frames):
        axis = axes[c]
        axis.fill_between(seconds, 0, 1, where=~standing[:, c], color='0.9', step='post',
                          transform=axis.get_xaxis_transform(), label='not in contact')
        _range(axis, seconds, low[:, c], high[:, c], label='|J_c v|')
        axis.set_yscale('log')
        axis.axhline(record.slip_threshold, color='tab:red', ls='--', lw=0.8,
                     label='slip_threshold')
        axis.set_ylabel(f'{frame}\n[m/s]')
        axis.legend(loc='upper right', fontsize='small')
    _range(axes[-2], seconds, low[:, contacts], high[:, contacts])
    axes[-2].set_ylabel('CoM z [m]')
    for i, label in enumerate('xyz'):
        _range(axes[-1], seconds, low[:, contacts + 1 + i], high[:, contacts + 1 + i],
               label=label)
    axes[-1].set_ylabel('CoM velocity\n[m/s]')
    axes[-1].legend(loc='upper right', fontsize='small')
    axes[-1].set_xlabel('time [s]')
    figure.tight_layout()
    figure.savefig(path, dpi=DPI, format='png')
    plt.close(figure)


def _range(axis, seconds: np.ndarray, low: np.ndarray, high: np.ndarray, **style) -> None:
    """Draw each bucket's range as a vertical stroke joined to the next: NaN leaves a gap."""
    xs = np.repeat(seconds, 2)
    ys = np.column_stack((low, high)).reshape(-1)
    axis.plot(xs, ys, lw=0.8, **style)
