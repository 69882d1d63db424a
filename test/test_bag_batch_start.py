# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""A batch's fixed cost: the command starts light, the summary is drawn aside, long bags first."""

import multiprocessing
import subprocess
import sys

from matplotlib.text import Text
import pytest
from wbk_ros.bag.batch.bags import BagTask
from wbk_ros.bag.batch.runner import draws_aside, longest_first
from wbk_ros.bag.batch.summary_process import SummaryProcess
from wbk_ros.bag.report import fleet
from wbk_ros.bag.report.plotting import pyplot
from wbk_ros.bag.run.settings import RunSettings

BAG_LIBRARIES = ('numpy', 'pinocchio', 'rclpy', 'rosbags', 'mcap', 'matplotlib')


def rows(names: list, frames=('left_sole_link', 'right_sole_link'), worst=1.5) -> list:
    """Summary rows of finished bags, every other one refused."""
    made = []
    for i, name in enumerate(names):
        row = fleet.failed_row(name, f'/recordings/{name}', '' if i % 2 else 'refused', i % 2)
        row['contacts'] = [{'frame': frame, 'in_contact_s': 1.0, 'slip_events': 3 * i + k,
                            'worst_slip': worst * (i + 1) / len(names)}
                           for k, frame in enumerate(frames)]
        made.append(row)
    return made


def test_the_command_loads_no_bag_library_before_it_knows_what_to_run():
    """A batch forks its summary process first: the command's import must not load them."""
    probe = ('import sys, wbk_ros.bag.cli; '
             f'print(sorted(m for m in {BAG_LIBRARIES!r} if m in sys.modules))')
    loaded = subprocess.run([sys.executable, '-c', probe], capture_output=True, text=True,
                            check=True).stdout.strip()
    assert loaded == '[]'


def test_the_summary_drawn_in_its_own_process_is_the_one_drawn_here(tmp_path):
    summary = rows([f'walk_{i}' for i in range(5)])
    aside = SummaryProcess()
    aside.write_png(summary, tmp_path / 'aside.png')
    fleet.write_png(summary, tmp_path / 'here.png')
    assert (tmp_path / 'aside.png').read_bytes() == (tmp_path / 'here.png').read_bytes()


def test_a_summary_that_cannot_be_written_raises_as_it_would_here(tmp_path):
    missing = tmp_path / 'gone' / 'summary.png'
    with pytest.raises(FileNotFoundError) as here:
        fleet.write_png(rows(['a', 'b']), missing)
    with pytest.raises(FileNotFoundError) as aside:
        SummaryProcess().write_png(rows(['a', 'b']), missing)
    assert str(aside.value) == str(here.value)


def test_a_stopped_summary_process_is_gone():
    """A refused or interrupted batch stops its summary process: nothing is left running."""
    before = set(multiprocessing.active_children())
    aside = SummaryProcess()
    started = set(multiprocessing.active_children()) - before
    assert len(started) == 1
    aside.stop()
    assert not any(process.is_alive() for process in started)


@pytest.mark.parametrize('names, worst', [
    (['a', 'b'], 0.002),
    ([f'spot_2026-12-21_warehouse_lap_{i:03d}_after_firmware_update' for i in range(12)], 1e4),
])
def test_the_fleet_summary_keeps_every_text_inside_the_figure(names, worst):
    """The margins are set, not laid out: long names and wide tick labels must still fit."""
    figure = fleet.summary_figure(rows(names, frames=('lf', 'rf', 'lh', 'rh'), worst=worst))
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    width, height = figure.bbox.width, figure.bbox.height
    texts = [t for t in figure.findobj(Text) if t.get_visible() and t.get_text()]
    assert len(texts) > len(names)
    for text in texts:
        box = text.get_window_extent(renderer)
        assert -0.5 <= box.x0 and box.x1 <= width + 0.5, text.get_text()
        assert -0.5 <= box.y0 and box.y1 <= height + 0.5, text.get_text()
    lower = figure.axes[1]
    names_top = max(label.get_window_extent(renderer).y1 for label in lower.get_xticklabels())
    assert names_top <= lower.get_window_extent(renderer).y0, 'names under the panel'
    pyplot().close(figure)


def test_a_batch_hands_out_its_largest_bag_first(tmp_path):
    sizes = {'short': 10, 'long': 3000, 'middle': 200}
    tasks = []
    for name, size in sizes.items():
        (tmp_path / f'{name}.mcap').write_bytes(b'\0' * size)
        tasks.append(BagTask(name, str(tmp_path / f'{name}.mcap'), '', None))
    assert [task.name for task in longest_first(tasks)] == ['long', 'middle', 'short']


@pytest.mark.parametrize('jobs, report, ray, bags, aside', [
    (2, None, None, 4, True), (1, None, None, 4, False), (2, 'report.png', None, 4, False),
    (2, None, '', 4, False), (2, None, None, 1, False)])
def test_the_summary_is_drawn_aside_only_where_local_workers_leave_matplotlib_to_it(
        tmp_path, jobs, report, ray, bags, aside):
    options = RunSettings(inputs=(tmp_path,), output=tmp_path / 'out', jobs=jobs,
                          report=report, ray=ray)
    assert draws_aside([None] * bags, options) is aside
