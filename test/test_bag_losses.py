# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""No output of wbk_bag is lost silently: errors fail the run; rate caps deliver the cap."""
import csv

import pytest
from support.bag_files import motion, read_bag, write_bag
from support.robots import robot_urdf, TALOS
from test_bag import run, talos_bag
from wbk_ros.core import RobotModel
from wbk_ros.pipeline.estimate.estimator import Estimator


def test_report_and_csv_without_contact_frames_keep_tf_and_every_row(tmp_path, capsys):
    bag = talos_bag(tmp_path, count=400)
    assert run(bag, '-o', tmp_path / 'out', '--csv', tmp_path / 'u.csv', '--report',
               tmp_path / 'r.png') == 0
    out = read_bag(tmp_path / 'out')
    assert len(out['/wbk/link_poses']) == 400
    assert 10 <= len(out['/tf']) <= 14, 'about 30 Hz of a 0.4 s bag'
    assert len(out['/tf_static']) == 1
    with open(tmp_path / 'u.csv') as stream:
        assert len(list(csv.DictReader(stream))) == 400
    assert 'failed' not in capsys.readouterr().err


def test_an_error_inside_a_run_fails_it_in_one_line_with_no_output(
        tmp_path, capsys, monkeypatch):
    bag = talos_bag(tmp_path, count=50)
    judge = Estimator.judge
    calls = []

    def fails_once(self, *args):
        calls.append(1)
        if len(calls) == 20:
            raise RuntimeError('a bug in the pipeline')
        return judge(self, *args)
    monkeypatch.setattr(Estimator, 'judge', fails_once)
    assert run(bag, '-o', tmp_path / 'out', '--csv', tmp_path / 'u.csv') == 1
    err = capsys.readouterr().err
    said = [line for line in err.splitlines() if line.startswith('wbk_bag:')]
    assert said == ["wbk_bag: on_joint_state failed: RuntimeError('a bug in the pipeline'); "
                    'no output written'], err
    assert 'Traceback' not in err
    assert not (tmp_path / 'out').exists() and not (tmp_path / 'u.csv').exists()


@pytest.mark.parametrize('rate_hz, cap', [(100.0, 30.0), (333.0, 30.0), (100.0, 20.0)])
def test_a_rate_cap_delivers_the_cap_where_the_input_allows(tmp_path, rate_hz, cap):
    model = RobotModel.from_file(robot_urdf(TALOS))
    seconds = 3.0
    bag = write_bag(tmp_path / 'in', motion(model, int(seconds * rate_hz), rate_hz=rate_hz),
                    urdf=robot_urdf(TALOS).read_text())
    assert run(bag, '-o', tmp_path / 'out', '--tf', cap, '-p', f'markers_rate:={cap}') == 0
    out = read_bag(tmp_path / 'out')
    expected = seconds * cap
    assert abs(len(out['/tf']) - expected) <= 1, (len(out['/tf']), expected)
    assert abs(len(out['/wbk/markers']) - expected) <= 1, (len(out['/wbk/markers']), expected)
