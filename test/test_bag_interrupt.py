# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Ctrl-C in wbk_bag: exit 130 at once, one line, nothing unfinished left under any name."""
from collections import Counter
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from types import SimpleNamespace

import pytest
from test_bag import talos_bag
from wbk_ros.pipeline.ingest import interrupts
from wbk_ros.pipeline.ingest.logs import guarded

WBK_BAG = str(Path(sys.executable).parent / 'wbk_bag')


@pytest.fixture(scope='module')
def long_bag(tmp_path_factory):
    return talos_bag(tmp_path_factory.mktemp('interrupt'), count=6000)


def staged(folder: Path) -> list:
    return [path for path in folder.iterdir() if path.name.startswith('.')]


@pytest.mark.parametrize('jobs', ['1', '2'])
def test_ctrl_c_during_a_run_exits_130_and_leaves_no_unfinished_output(long_bag, tmp_path, jobs):
    out, numbers = tmp_path / 'out', tmp_path / 'numbers.csv'
    process = subprocess.Popen(
        [WBK_BAG, str(long_bag), '-o', str(out), '--csv', str(numbers), '--jobs', jobs,
         '-p', 'contact_frames:=[left_sole_link]'],
        stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 30
    while not staged(tmp_path) and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.02)
    assert staged(tmp_path), 'the run started writing'
    time.sleep(0.2)
    os.killpg(process.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
    sent = time.monotonic()
    _, err = process.communicate(timeout=10)
    assert process.returncode == 130, err
    assert time.monotonic() - sent < 2.0
    assert 'Traceback' not in err, err
    said = [line for line in err.splitlines() if line.startswith('wbk_bag:')]
    assert said == ['wbk_bag: interrupted; outputs not finished were not written'], err
    assert not out.exists() and not numbers.exists() and not staged(tmp_path)


class Input:
    """An input whose callback meets an error, with the health a guarded method counts in."""

    def __init__(self):
        self.health = SimpleNamespace(events=Counter())
        self.log = SimpleNamespace(error=lambda *args, **kwargs: None)

    @guarded
    def on_message(self) -> None:
        raise TypeError('Unable to convert function return value to a Python type!')


def test_an_interrupt_a_library_turned_into_another_error_is_still_an_interrupt(monkeypatch):
    assert Input().on_message() is None, 'an error of an input is counted, not raised'
    monkeypatch.setattr(interrupts, '_noted', [signal.SIGINT])
    source = Input()
    with pytest.raises(KeyboardInterrupt):
        source.on_message()
    assert source.health.events['internal_error'] == 0


@pytest.fixture(scope='module')
def batch_of_bags(tmp_path_factory):
    from support.bag_files import motion, write_bag
    from support.robots import robot_urdf, TALOS
    from wbk_ros.core import RobotModel
    folder = tmp_path_factory.mktemp('batch') / 'fleet'
    model, urdf = RobotModel.from_file(robot_urdf(TALOS)), robot_urdf(TALOS).read_text()
    for i in range(6):
        write_bag(folder / f'walk_{i}', motion(model, 4000, seed=i), urdf=urdf)
    return folder


def test_ctrl_c_in_a_batch_stops_at_once_records_interrupted_bags_and_resume_finishes(
        batch_of_bags, tmp_path):
    out = tmp_path / 'out'
    command = [WBK_BAG, str(batch_of_bags), '-o', str(out), '--jobs', '2', '--csv',
               '-p', 'contact_frames:=[left_sole_link]']
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, start_new_session=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and process.poll() is None and not (
            out.exists() and list(out.rglob('summary.json'))):
        time.sleep(0.02)
    time.sleep(0.3)
    os.killpg(process.pid, signal.SIGINT)
    sent = time.monotonic()
    stdout, err = process.communicate(timeout=20)
    assert process.returncode == 130, (stdout, err)
    assert time.monotonic() - sent < 2.5
    assert 'Traceback' not in err, err
    assert [line for line in err.splitlines() if line.startswith('wbk_bag:')] == [
        'wbk_bag: interrupted; outputs not finished were not written'], err
    rows = {path.parent.name: json.loads(path.read_text()) for path in out.rglob('summary.json')}
    assert all(row['exit'] in (0, 130) for row in rows.values()), rows
    assert any(row['exit'] == 0 for row in rows.values()) and len(rows) < 6, rows
    for folder in out.iterdir():
        if folder.is_dir() and rows.get(folder.name, {}).get('exit') != 0:
            assert not (folder / 'updates.csv').exists() and not (folder / 'bag').exists()
        assert not list(folder.rglob('.*')), list(folder.rglob('.*'))
    resumed = subprocess.run([*command, '--resume'], capture_output=True, text=True,
                             timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    rows = {path.parent.name: json.loads(path.read_text()) for path in out.rglob('summary.json')}
    assert sorted(rows) == [f'walk_{i}' for i in range(6)]
    assert all(row['exit'] == 0 for row in rows.values())
