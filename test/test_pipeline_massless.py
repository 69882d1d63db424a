# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""A URDF without <inertial> (total mass 0): said once, no CoM, no NaN, thresholds asked for."""
import csv
import logging
import math
import re

import pytest
from rclpy.serialization import deserialize_message, serialize_message
from support.bag_files import motion, read_bag, write_bag
from support.messages import joint_state, odometry
from support.recording_sink import RecordingSink
from support.robots import DEMO_URDF
from visualization_msgs.msg import MarkerArray
from wbk_ros.bag.cli import main as wbk_bag
from wbk_ros.core import ConfigError, RobotModel
from wbk_ros.pipeline.config.parameters import config_from_values
from wbk_ros.pipeline.health.diagnostics import take_snapshot
from wbk_ros.pipeline.ingest.logs import ThrottledLog
from wbk_ros.pipeline.ingest.processor import InputProcessor

MASSLESS = re.sub(r'<inertial>.*?</inertial>', '', DEMO_URDF.read_text(), flags=re.S)
MODEL = RobotModel.from_xml(MASSLESS)
POSE = [0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 1.0]


def processor(caplog, **parameters):
    sink = RecordingSink()
    p = InputProcessor(config_from_values({'contact_frames': ['l_sole', 'r_sole'],
                                           **parameters}), sink, lambda: 0,
                       ThrottledLog(logging.getLogger('massless')))
    with caplog.at_level(logging.WARNING, logger='massless'):
        p.use_model(MODEL)
    return p, sink


def feed(p, at):
    names = MODEL.joint_names
    p.on_odometry(serialize_message(odometry(POSE, [0.1, 0, 0, 0, 0, 0.2], 'base_link', at)), 0)
    p.on_joint_state(serialize_message(joint_state(names, [0.1] * len(names),
                                                   [0.3] * len(names), at)), int(at * 1e9))


def test_the_model_is_massless():
    import pinocchio as pin
    assert pin.computeTotalMass(MODEL.pin_model) == 0.0


def test_no_mass_is_said_once_and_no_com_or_nan_goes_out(caplog):
    p, sink = processor(caplog)
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warnings) == 1 and 'has no mass' in warnings[0]
    for i in range(3):
        feed(p, 1.0 + 0.1 * i)
    topics = {topic for topic, _, _ in sink.sent}
    assert '~/link_poses' in topics and '~/contact_residual' in topics
    assert '~/com' not in topics and '~/com_velocity' not in topics
    for payload in sink.payloads('~/markers'):
        for marker in deserialize_message(payload, MarkerArray).markers:
            numbers = [marker.pose.position.x, marker.pose.position.y, marker.pose.position.z,
                       *(c for point in marker.points for c in (point.x, point.y, point.z))]
            assert all(math.isfinite(x) for x in numbers), marker.ns
    snapshot = take_snapshot(p, 1.0, now_ns=0)
    for status in (snapshot.model, snapshot.contacts):
        assert not any('nan' in str(value) for value in status.values.values()), status
    assert 'no mass' in snapshot.model.values['CoM']


@pytest.mark.parametrize('detection', ['wrench', 'effort'])
def test_derived_thresholds_are_refused_for_a_massless_model(caplog, detection):
    with pytest.raises(ConfigError, match='has no mass .* set contact_force_on and '
                                          'contact_force_off explicitly'):
        processor(caplog, contact_detection=detection)
    p, _ = processor(caplog, contact_detection=detection, contact_force_on=40.0,
                     contact_force_off=20.0)
    assert p.snapshot().contacts.force_on == 40.0


def test_wbk_bag_on_a_massless_model(tmp_path, capsys):
    bag = write_bag(tmp_path / 'in', motion(MODEL, 20), urdf=MASSLESS)
    assert wbk_bag([str(bag), '-o', str(tmp_path / 'out'), '-p',
                    'contact_frames:=[l_sole, r_sole]', '--quiet']) == 0
    topics = read_bag(tmp_path / 'out')
    assert len(topics['/wbk/link_poses']) == 20 and '/wbk/com' not in topics
    capsys.readouterr()
    assert wbk_bag([str(bag), '-o', str(tmp_path / 'out2'), '-p',
                    'contact_frames:=[l_sole, r_sole]', '-p', 'contact_detection:=wrench',
                    '--quiet']) == 1
    err = capsys.readouterr().err.strip()
    assert 'has no mass' in err and '\n' not in err, err


def test_wbk_bag_report_csv_and_batch_of_a_massless_model_hold_no_nan(tmp_path, capsys):
    bag = write_bag(tmp_path / 'in' / 'walk', motion(MODEL, 20), urdf=MASSLESS)
    contacts = ('-p', 'contact_frames:=[l_sole, r_sole]')
    assert wbk_bag([str(bag), '-o', str(tmp_path / 'out'), *contacts, '--quiet',
                    '--csv', str(tmp_path / 'u.csv'), '--report', str(tmp_path / 'r.png')]) == 0
    with open(tmp_path / 'u.csv') as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 20
    assert all(row[f'com{part}.{axis}'] == '' for row in rows for part in ('', '_velocity')
               for axis in 'xyz'), 'no CoM without mass: empty cells'
    assert all(value != '' for row in rows for key, value in row.items()
               if not key.startswith('com'))
    assert 'nan' not in (tmp_path / 'u.csv').read_text().lower()
    assert (tmp_path / 'r.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert wbk_bag([str(tmp_path / 'in'), '-o', str(tmp_path / 'batch'), *contacts]) == 0
    summary = (tmp_path / 'batch' / 'summary.csv').read_text()
    assert 'nan' not in summary.lower() and 'walk' in summary
