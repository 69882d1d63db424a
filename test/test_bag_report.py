# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The report's numbers, taken update by update in memory that does not grow with the bag."""
import numpy as np
import pytest
from wbk_ros.bag.report.run_report import COLUMNS, LISTED_EVENTS, RunTally, summary_lines

MS = 1_000_000


def feed(record, start_ns, count, speed=0.0, states=(1, 1), step_ns=MS):
    for i in range(count):
        residual = np.array([[speed, 0.0, 0.0], [0.0, 0.0, 0.0]])
        record.add(start_ns + i * step_ns, residual, np.array([0.0, 0.0, 0.9]),
                   np.zeros(3), states)


def test_memory_stays_flat_for_any_length():
    record = RunTally(('l', 'r'), 0.05, 3)
    feed(record, 0, 5000)
    shapes = (record.plot.low.shape, record.plot.standing.shape)
    feed(record, 5000 * MS, 45_000, step_ns=10 * MS)
    assert (record.plot.low.shape, record.plot.standing.shape) == shapes
    assert shapes[0][0] == 2 * COLUMNS and record.updates == 50_000
    seconds, _, _, _ = record.plot.envelope()
    assert len(seconds) <= 2 * COLUMNS and seconds[-1] == pytest.approx(455.0, abs=1.0)


def test_a_gap_is_no_time_in_contact_and_empty_in_the_plot():
    record = RunTally(('l', 'r'), 0.05, 3, gap_s=0.1)
    feed(record, 0, 1001)
    feed(record, 3_000 * MS, 1001)
    record.close()
    assert record.tallies[0].in_contact_s == pytest.approx(2.0, abs=1e-9)
    _, low, _, _ = record.plot.envelope()
    assert np.isnan(low[:, 0]).any() and np.isfinite(low[:, 0]).sum() > 100


def test_slip_events_are_counted_beyond_those_listed():
    record = RunTally(('l', 'r'), 0.05, 3)
    for n in range(15):
        feed(record, n * 100 * MS, 10, speed=0.2)
        feed(record, n * 100 * MS + 10 * MS, 10, speed=0.0)
    record.close()
    tally = record.tallies[0]
    assert tally.event_count == 15 and len(tally.events) == LISTED_EVENTS
    assert tally.events[1].start_s == pytest.approx(0.1) and tally.events[0].duration_s == \
        pytest.approx(0.01)
    line = summary_lines(record)[0]
    assert '15 slip events' in line and 'and 5 more' in line
    assert 'worst stance slip 0.2 m/s' in line
