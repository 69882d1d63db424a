# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The input rules without rclpy: streams, stamps, pairing, refusals, what the report says."""
import logging

import pytest
from rclpy.serialization import serialize_message
from support.messages import joint_state, odometry
from support.recording_sink import RecordingSink
from support.robots import DEMO_URDF
from wbk_ros.core import RobotModel
from wbk_ros.pipeline.config.parameters import config_from_values, config_values
from wbk_ros.pipeline.health.diagnostics import take_snapshot, WARN
from wbk_ros.pipeline.ingest.logs import ThrottledLog
from wbk_ros.pipeline.ingest.processor import InputProcessor

MODEL = RobotModel.from_file(DEMO_URDF)
LEGS = [n for n in MODEL.joint_names if n.startswith(('l_', 'r_'))]
UPPER = [n for n in MODEL.joint_names if n not in LEGS]
POSE = [0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 1.0]
CLOCK_NS = 7_000_000_000


def processor(**parameters):
    sink = RecordingSink()
    p = InputProcessor(config_from_values(parameters), sink, lambda: CLOCK_NS,
                       ThrottledLog(logging.getLogger('test')))
    p.use_model(MODEL)
    return p, sink


def joints(names, at, velocities=True):
    return serialize_message(joint_state(names, [0.1] * len(names),
                                         [0.2] * len(names) if velocities else (), at))


def odom(at, child='base_link'):
    return serialize_message(odometry(POSE, [0.1, 0, 0, 0, 0, 0.2], child, at))


def poses(sink):
    return sink.payloads('~/link_poses')


def test_two_publishers_a_few_ms_apart_are_no_time_jump():
    p, sink = processor()
    for i in range(10):
        t = 1.0 + i * 0.01
        p.on_odometry(odom(t), 0)
        p.on_joint_state(joints(LEGS, t), 0)
        p.on_joint_state(joints(UPPER, t - 0.002), 0)
    assert p.health.events['time_jump_back'] == 0
    assert len(poses(sink)) == 19
    p.on_joint_state(joints(LEGS, 0.5), 0)
    assert p.health.events['time_jump_back'] == 1
    assert not p.state.base_known


def test_zero_stamped_odometry_takes_the_clock_and_pairs():
    p, _ = processor()
    p.on_odometry(odom(0.0), 0)
    p.on_joint_state(joints(MODEL.joint_names, CLOCK_NS * 1e-9), 0)
    assert p.health.events['zero_stamp'] == 1
    assert p.odometry_age_s() == pytest.approx(0.0)
    status = take_snapshot(p, 1.0, now_ns=0).inputs
    assert status.message == 'inputs flowing', status


@pytest.mark.parametrize('offset, side', [(0.5, 'newer'), (-0.5, 'older')])
def test_odometry_beyond_the_timeout_either_way_warns(offset, side):
    p, _ = processor()
    p.on_odometry(odom(10.0 + offset), 0)
    p.on_joint_state(joints(MODEL.joint_names, 10.0), 0)
    status = take_snapshot(p, 1.0, now_ns=0).inputs
    assert status.level == WARN and f'0.500 s {side} than the joint state' in status.message


@pytest.mark.parametrize('names, reason', [([], 'no_known_joints'),
                                           (['nope', 'also_nope'], 'no_known_joints'),
                                           (['l_knee', 'l_knee'], 'duplicate_name')])
def test_a_joint_state_naming_no_joint_or_one_twice_publishes_nothing(names, reason):
    p, sink = processor()
    p.on_odometry(odom(1.0), 0)
    p.on_joint_state(joints(MODEL.joint_names, 1.0), 0)
    count = len(poses(sink))
    p.on_joint_state(joints(names, 2.0), 0)
    assert len(poses(sink)) == count
    assert p.health.rejected == {reason: 1}


def test_unknown_names_are_cut_in_the_report():
    p, _ = processor()
    p.on_joint_state(joints(['x' * 200_000, 'l_knee'], 1.0), 0)
    listed = take_snapshot(p, 1.0, now_ns=0).inputs.values['unknown joint names ignored']
    assert listed == 'x' * 63 + '\u2026'


def test_contacts_say_which_joints_lack_velocities():
    p, _ = processor(require_all_joints=False, contact_frames=['l_sole'])
    p.on_odometry(odom(1.0), 0)
    p.on_joint_state(joints(LEGS, 1.0), 0)
    message = take_snapshot(p, 1.0, now_ns=0).contacts.message
    assert message == (f'residuals not published: no velocity for {len(UPPER)} joints: '
                       + ' '.join(UPPER))


def test_before_a_model_inputs_await_the_description_once():
    p = InputProcessor(config_from_values({}), RecordingSink(), lambda: 0,
                       ThrottledLog(logging.getLogger('test')))
    snapshot = take_snapshot(p, 1.0, now_ns=0)
    assert snapshot.inputs.message == 'awaiting robot_description'
    assert snapshot.model.message == 'awaiting robot_description'


def test_joint_states_lost_before_they_were_taken_warn():
    p, _ = processor()
    p.on_odometry(odom(1.0), 0)
    for sequence in (1, 2, 3, 10, 11, 20):
        p.on_joint_state(joints(MODEL.joint_names, 1.0 + sequence * 0.002), 0, sequence)
    status = take_snapshot(p, 1.0, now_ns=0).inputs
    assert status.values['joint_states rate [Hz]'] == '6.0'
    assert status.values['joint_states sent [Hz]'] == '20.0'
    assert status.level == WARN and status.message.startswith(
        'joint states lost before they were taken: 6 of 20 Hz')


def test_a_parameter_change_keeps_what_it_does_not_invalidate():
    p, sink = processor(require_all_joints=True)
    p.on_odometry(odom(1.0), 0)
    p.on_joint_state(joints(MODEL.joint_names, 1.0), 0)
    for name, value in (('reference_frame', 'LOCAL'), ('contact_frames', ('l_sole',)),
                        ('contact_model', 'surface'), ('links', ('l_sole', 'r_sole'))):
        p.reconfigure(config_from_values({**vars_of(p.config), name: value}), {name})
        count = len(poses(sink))
        p.on_joint_state(joints(LEGS, 2.0), 0)
        assert len(poses(sink)) == count + 1, name
    p.reconfigure(config_from_values({**vars_of(p.config), 'base_frame': 'imu_link'}),
                  {'base_frame'})
    count = len(poses(sink))
    p.on_joint_state(joints(LEGS, 3.0), 0)
    assert len(poses(sink)) == count and p.state.joints_complete
    p.on_odometry(odom(3.0, child='imu_link'), 0)
    p.on_joint_state(joints(LEGS, 3.0), 0)
    assert len(poses(sink)) == count + 1


@pytest.mark.parametrize('floating', [False, True])
def test_the_world_frame_follows_its_parameter_on_either_base(floating):
    p, sink = processor(floating_base=floating)
    p.use_model(RobotModel.from_file(DEMO_URDF, floating_base=floating))
    p.on_odometry(odom(1.0), 0)
    p.on_joint_state(joints(MODEL.joint_names, 1.0), 0)
    p.reconfigure(config_from_values({**vars_of(p.config), 'world_frame': 'map'}),
                  {'world_frame'})
    p.on_joint_state(joints(MODEL.joint_names, 1.1), 0)
    frames = [payload[16:16 + 4] for payload in poses(sink)]
    assert frames == [b'odom', b'map\x00']


def vars_of(config) -> dict:
    return config_values(config)
