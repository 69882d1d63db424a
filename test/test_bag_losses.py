# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""No output of wbk_bag is lost silently: an error inside a run is that run's failure."""
import csv

from support.bag_files import read_bag
from test_bag import run, talos_bag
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
