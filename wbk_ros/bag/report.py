# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""What wbk_bag reports of a run: per-update numbers, slip events, a CSV and a PNG."""

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from wbk_ros.core.contacts import IN_CONTACT

PANEL_INCHES = (10.0, 2.2)
"""Width and height of one panel [in]."""
DPI = 100


@dataclass(frozen=True)
class SlipEvent:
    """A run of updates in which a contact in contact moves faster than slip_threshold."""

    start_s: float
    duration_s: float
    peak: float


@dataclass
class RunRecord:
    """The numbers of every update, in log-time order."""

    contact_frames: tuple
    slip_threshold: float
    times_ns: list = field(default_factory=list)
    residuals: list = field(default_factory=list)
    """Per update with velocities (the only ones kept), (contacts, rows) J_c v."""
    com: list = field(default_factory=list)
    com_velocity: list = field(default_factory=list)
    states: list = field(default_factory=list)
    """Per update, each contact's state (1 in contact, 0 not, 2 unknown)."""

    def add(self, log_ns: int, residual: np.ndarray, com: np.ndarray,
            com_velocity: np.ndarray, states: np.ndarray) -> None:
        """Keep copies of one update's numbers."""
        self.times_ns.append(log_ns)
        self.residuals.append(np.array(residual))
        self.com.append(np.array(com))
        self.com_velocity.append(np.array(com_velocity))
        self.states.append(np.array(states))

    def in_contact(self) -> np.ndarray:
        """Return the (updates, contacts) flags: in contact at that update."""
        if not self.states:
            return np.zeros((0, len(self.contact_frames)), dtype=bool)
        return np.array(self.states) == IN_CONTACT

    def contact_seconds(self, contact: int) -> float:
        """Return the time [s] a contact spent in contact: each update holds until the next."""
        seconds = self.seconds()
        held = np.diff(seconds, append=seconds[-1] if len(seconds) else 0.0)
        return float(held[self.in_contact()[:, contact]].sum())

    def seconds(self) -> np.ndarray:
        """Return update times [s] from the first update."""
        times = np.array(self.times_ns, dtype=np.int64)
        return (times - times[0]) * 1e-9 if len(times) else np.zeros(0)

    def norms(self) -> np.ndarray:
        """Return the (updates, contacts) |J_c v| [m/s]."""
        if not self.residuals:
            return np.zeros((0, len(self.contact_frames)))
        return np.linalg.norm(np.array(self.residuals), axis=2)

    def slip_events(self, contact: int) -> list:
        """Return the runs of one contact in contact and above slip_threshold."""
        seconds, norms = self.seconds(), self.norms()[:, contact]
        fast = (norms > self.slip_threshold) & self.in_contact()[:, contact]
        events, start = [], None
        for i, slipping in enumerate(np.append(fast, False)):
            if slipping and start is None:
                start = i
            elif not slipping and start is not None:
                end = min(i, len(seconds) - 1)
                events.append(SlipEvent(seconds[start], seconds[end] - seconds[start],
                                        float(norms[start:i].max())))
                start = None
        return events


def summary_lines(record: RunRecord) -> list:
    """One line per contact: time in contact, worst stance slip, slip events."""
    norms, stance = record.norms(), record.in_contact()
    lines = []
    for c, frame in enumerate(record.contact_frames):
        valid = norms[:, c][np.isfinite(norms[:, c]) & stance[:, c]]
        worst = f'{valid.max():.3g} m/s' if len(valid) else 'n/a'
        events = record.slip_events(c)
        listed = ', '.join(f'{e.start_s:.3f} s for {e.duration_s:.3f} s (peak {e.peak:.3g} m/s)'
                           for e in events[:10])
        more = f' and {len(events) - 10} more' if len(events) > 10 else ''
        lines.append(f'{frame}: in contact {record.contact_seconds(c):.3f} s, '
                     f'worst stance slip {worst}, '
                     f'{len(events)} slip events' + (f': {listed}{more}' if events else ''))
    return lines


def write_csv(record: RunRecord, path: Path) -> None:
    """Write one row per update: log time, J_c v and state of each contact, CoM, its velocity."""
    rows = record.residuals[0].shape[1] if record.residuals else 0
    header = ['log_time_ns']
    header += [f'{frame}.{axis}' for frame in record.contact_frames
               for axis in ('vx', 'vy', 'vz', 'wx', 'wy', 'wz')[:rows]]
    header += [f'{frame}.state' for frame in record.contact_frames]
    header += ['com.x', 'com.y', 'com.z', 'com_velocity.x', 'com_velocity.y', 'com_velocity.z']
    with open(path, 'w', newline='') as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        for log_ns, residual, states, com, velocity in zip(
                record.times_ns, record.residuals, record.states, record.com,
                record.com_velocity):
            writer.writerow([log_ns, *map(repr, residual.reshape(-1).tolist()),
                             *states.tolist(), *map(repr, com.tolist()),
                             *map(repr, velocity.tolist())])


def panel_count(contact_frames: Sequence[str]) -> int:
    """Return the panels of the report: one per contact, CoM height, CoM velocity."""
    return len(contact_frames) + 2


def write_png(record: RunRecord, path: Path) -> None:
    """
    Plot |J_c v| per contact on a log axis with slip_threshold, then CoM height and speed.

    Updates in which a contact is not in contact (or unknown) are shaded grey.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    panels = panel_count(record.contact_frames)
    figure, axes = plt.subplots(panels, 1, sharex=True, dpi=DPI, figsize=(
        PANEL_INCHES[0], PANEL_INCHES[1] * panels))
    seconds, norms, stance = record.seconds(), record.norms(), record.in_contact()
    for c, frame in enumerate(record.contact_frames):
        axis = axes[c]
        axis.fill_between(seconds, 0, 1, where=~stance[:, c], color='0.9', step='post',
                          transform=axis.get_xaxis_transform(), label='not in contact')
        axis.semilogy(seconds, np.maximum(norms[:, c], 1e-12), lw=0.8, label='|J_c v|')
        axis.axhline(record.slip_threshold, color='tab:red', ls='--', lw=0.8,
                     label='slip_threshold')
        axis.set_ylabel(f'{frame}\n[m/s]')
        axis.legend(loc='upper right', fontsize='small')
    com = np.array(record.com).reshape(-1, 3)
    velocity = np.array(record.com_velocity).reshape(-1, 3)
    axes[-2].plot(seconds, com[:, 2], lw=0.8)
    axes[-2].set_ylabel('CoM z [m]')
    for i, label in enumerate('xyz'):
        axes[-1].plot(seconds, velocity[:, i], lw=0.8, label=label)
    axes[-1].set_ylabel('CoM velocity\n[m/s]')
    axes[-1].legend(loc='upper right', fontsize='small')
    axes[-1].set_xlabel('time [s]')
    figure.tight_layout()
    figure.savefig(path, dpi=DPI)
    plt.close(figure)
