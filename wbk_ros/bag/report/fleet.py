# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The fleet summary of a batch: one row per bag, as CSV, as a plot and as a line on stdout.

A row: the bag, its robot (the model's name), start time and duration of log time, exit code,
updates and joint states, rejections by reason, and per contact frame the time in contact,
slip events and worst stance slip (the largest |J_c v| while in contact) over the run.
"""

import csv
from datetime import datetime, timezone
import math
from pathlib import Path
from typing import Optional

from wbk_ros.bag.report.plotting import pyplot

PANEL_INCHES = (10.0, 3.0)
DPI = 100
NAME_ROTATION, NAME_FONT = 30.0, 'small'
"""The bag names under the lower panel: turned [deg], and their font size."""
MARGIN_INCHES = {'left': 0.9, 'right': 0.2, 'top': 0.4, 'names': 0.2}
"""Room for the y labels, beside the plot, for the title, and under the names (tick marks)."""


def summary_row(name: str, source: str, code: int, line: str, run, seconds: float) -> dict:
    """Return a bag's row from its finished run (None where it was refused before starting)."""
    row = failed_row(name, source, line, code)
    row['seconds'] = seconds
    if run is None:
        return row
    first, last = run.first_ns, run.sink.log_ns
    model = run.processor.model
    row.update({
        'robot': model.name if model is not None else '',
        'start_ns': first,
        'duration_s': (last - first) * 1e-9 if first is not None and last else 0.0,
        'updates': run.events.updates, 'joint_states': run.events.joint_states,
        'rejected': dict(run.events.refused)})
    if run.tally is not None:
        row['contacts'] = [
            {'frame': frame, 'in_contact_s': tally.in_contact_s,
             'slip_events': tally.event_count,
             'worst_slip': tally.worst if math.isfinite(tally.worst) else None}
            for frame, tally in zip(run.tally.contact_frames, run.tally.tallies)]
    return row


def failed_row(name: str, source: str, line: str, code: int = 1) -> dict:
    """Return the row of a bag with nothing to report: refused, or its worker gone."""
    return {'bag': name, 'input': source, 'exit': code, 'said': line, 'robot': '',
            'start_ns': None, 'duration_s': 0.0, 'updates': 0, 'joint_states': 0,
            'rejected': {}, 'contacts': [], 'seconds': 0.0}


def worst_slip(row: dict) -> float:
    """Return the worst stance slip [m/s] of a row over its contacts (nan where none stood)."""
    values = [c['worst_slip'] for c in row['contacts'] if c['worst_slip'] is not None]
    return max(values) if values else math.nan


def start_time(row: dict) -> str:
    """Return the row's start time, ISO 8601 in UTC ('' where nothing was read)."""
    if row['start_ns'] is None:
        return ''
    return datetime.fromtimestamp(row['start_ns'] * 1e-9, timezone.utc).isoformat(
        timespec='milliseconds')


def bag_line(row: dict, resumed: bool = False) -> str:
    """Return the one line a bag gets on stdout."""
    events = sum(c['slip_events'] for c in row['contacts'])
    worst = worst_slip(row)
    slip = f', worst stance slip {worst:.3g} m/s' if math.isfinite(worst) else ''
    said = f'; {row["said"]}' if row['said'] else ''
    done = ' (done before, kept)' if resumed else ''
    return (f'{row["bag"]}: exit {row["exit"]}{done}, {row["robot"] or "no model"}, '
            f'{row["duration_s"]:.1f} s, {row["updates"]} updates, {events} slip events'
            f'{slip}{said}')


def columns(rows: list) -> tuple:
    """Return (rejection reasons, contact frames) over every row, in order of first sight."""
    reasons = sorted({reason for row in rows for reason in row['rejected']})
    frames: list = []
    for row in rows:
        frames += [c['frame'] for c in row['contacts'] if c['frame'] not in frames]
    return reasons, frames


def write_csv(rows: list, path: Path) -> None:
    """Write summary.csv: one row per bag, in the batch's order."""
    reasons, frames = columns(rows)
    header = (['bag', 'robot', 'start_time', 'duration_s', 'exit', 'updates', 'joint_states']
              + [f'rejected.{reason}' for reason in reasons]
              + [f'{frame}.{field}' for frame in frames
                 for field in ('in_contact_s', 'slip_events', 'worst_slip_mps')] + ['said'])
    with open(path, 'w', newline='') as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        for row in rows:
            contacts = {c['frame']: c for c in row['contacts']}
            cells = [row['bag'], row['robot'], start_time(row), f'{row["duration_s"]:.3f}',
                     row['exit'], row['updates'], row['joint_states']]
            cells += [row['rejected'].get(reason, 0) for reason in reasons]
            for frame in frames:
                contact = contacts.get(frame)
                cells += ([f'{contact["in_contact_s"]:.3f}', contact['slip_events'],
                           _number(contact['worst_slip'])] if contact else ['', '', ''])
            writer.writerow(cells + [row['said']])


def _number(value: Optional[float]) -> str:
    return '' if value is None else repr(value)


def write_png(rows: list, path: Path) -> None:
    """Plot slip events per bag and contact, and each bag's worst stance slip."""
    figure = summary_figure(rows)
    figure.savefig(path, dpi=DPI)
    pyplot().close(figure)


def summary_figure(rows: list):
    """Return the fleet summary's figure: slip events per contact above, worst slip below."""
    from matplotlib.ticker import MaxNLocator
    _, frames = columns(rows)
    names = [row['bag'] for row in rows]
    figure, (events, worst) = pyplot().subplots(
        2, 1, figsize=(PANEL_INCHES[0], 2 * PANEL_INCHES[1]), sharex=True)
    width = 0.8 / max(len(frames), 1)
    for k, frame in enumerate(frames):
        counts = [next((c['slip_events'] for c in row['contacts'] if c['frame'] == frame), 0)
                  for row in rows]
        events.bar([i - 0.4 + width * (k + 0.5) for i in range(len(rows))], counts, width,
                   label=frame)
    events.set_ylabel('slip events')
    events.yaxis.set_major_locator(MaxNLocator(integer=True))
    if frames:
        events.legend(fontsize='small', ncol=min(len(frames), 4))
    slips = [worst_slip(row) for row in rows]
    worst.bar(range(len(rows)), [0.0 if math.isnan(s) else s for s in slips],
              color=['tab:red' if row['exit'] else 'tab:blue' for row in rows])
    for i, row in enumerate(rows):
        if row['exit']:
            worst.annotate(f'exit {row["exit"]}', (i, 0), ha='center', va='bottom',
                           fontsize='small')
    worst.set_ylabel('worst stance slip [m/s]')
    worst.set_xticks(range(len(rows)), names, rotation=NAME_ROTATION, ha='right',
                     fontsize=NAME_FONT)
    figure.suptitle(f'{len(rows)} bags: slip events per contact, and the worst slip of each '
                    '(red: damaged or refused)')
    _leave_room(figure, names)
    return figure


def _leave_room(figure, names: list) -> None:
    """
    Set the margins: fixed ones for the title and the y labels, the turned names' below and left.

    The names are measured alone: a tight layout would lay out every text of the figure once
    more before it is drawn (a third of the plot's time). Each name hangs left of its bar, by
    its width turned, and down, by its width and height turned.
    """
    from matplotlib.font_manager import FontProperties
    renderer = figure.canvas.get_renderer()
    font = FontProperties(size=NAME_FONT)
    turn = math.radians(NAME_ROTATION)
    hangs = []
    for name in names:
        w, h, _ = renderer.get_text_width_height_descent(name, font, ismath=False)
        hangs.append((w * math.cos(turn) + h * math.sin(turn), w * math.sin(turn)
                      + h * math.cos(turn)))
    inches_w, inches_h = figure.get_size_inches()
    right = MARGIN_INCHES['right'] * renderer.dpi
    left = MARGIN_INCHES['left'] * renderer.dpi
    for _ in range(2):
        spacing = (inches_w * renderer.dpi - left - right) / max(len(names), 1)
        left = max([MARGIN_INCHES['left'] * renderer.dpi] + [
            hang - (i + 0.5) * spacing + MARGIN_INCHES['names'] * renderer.dpi
            for i, (hang, _) in enumerate(hangs)])
    below = max((down for _, down in hangs), default=0.0)
    figure.axes[-1].set_xlim(-0.5, len(names) - 0.5)
    figure.subplots_adjust(left=left / renderer.dpi / inches_w,
                           right=1 - MARGIN_INCHES['right'] / inches_w,
                           top=1 - MARGIN_INCHES['top'] / inches_h,
                           bottom=(below / renderer.dpi + MARGIN_INCHES['names']) / inches_h,
                           hspace=0.08)
