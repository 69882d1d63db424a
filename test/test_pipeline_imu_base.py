# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""base_source imu: the base estimated from the IMU and the legs, judged against the truth."""

import logging

import numpy as np
import pinocchio as pin
import pytest
from rclpy.serialization import serialize_message
from support.demo_feed import (
    CHI_SQUARE_3_99,
    DEMO_PARAMETERS,
    demo_processor,
    estimates,
    feed,
    pose_of,
    routes,
    stamp_of,
    stamp_seconds,
    START_S,
    walking_motion,
)
from wbk_ros.core import ConfigError
from wbk_ros.estimation.trajectory_error import position_error, start_alignment
from wbk_ros.pipeline.config.parameters import config_from_values
from wbk_ros.pipeline.health.diagnostics import diagnostics_message, OK, take_snapshot, WARN

RATE = 250.0


@pytest.fixture(scope='module')
def walked():
    """Eight seconds of the demo walking, its base from a noisy, biased IMU and the legs."""
    p, sink = demo_processor(base_source='imu')
    truth = feed(p, walking_motion(), 0.0, 8.0, RATE)
    return p, estimates(sink), truth


def test_every_joint_state_after_the_first_gives_the_estimated_base(walked):
    p, sent, truth = walked
    assert len(sent) >= len(truth) - 2
    assert {(msg.header.frame_id, msg.child_frame_id) for msg in sent} == {('odom', 'base_link')}
    assert p.imu_base.restarts == 0


def test_position_drifts_less_than_one_percent_of_the_distance_walked(walked):
    _, sent, truth = walked
    first, last = sent[0], sent[-1]
    start, end = truth[stamp_seconds(first)], truth[stamp_seconds(last)]
    align = start_alignment(pin.XYZQUATToSE3(start.base_pose), pose_of(first))
    error = position_error(align, pose_of(last), pin.XYZQUATToSE3(end.base_pose))
    times = sorted(t for t in truth if t >= stamp_seconds(first))
    path = np.array([truth[t].base_pose[:3] for t in times])
    distance = np.sum(np.linalg.norm(np.diff(path[:, :2], axis=0), axis=1))
    assert distance > 1.5
    assert np.linalg.norm(error[:2]) < 0.01 * distance, (error, distance)


def test_roll_and_pitch_hold_to_a_degree(walked):
    _, sent, truth = walked
    for msg in sent[len(sent) // 4::25]:
        estimate = pose_of(msg).rotation
        true = pin.XYZQUATToSE3(truth[stamp_seconds(msg)].base_pose).rotation
        tilt = pin.log3(estimate.dot(true.T))
        assert np.degrees(np.linalg.norm(tilt[:2])) < 1.0


def test_the_velocitys_99_percent_ellipsoid_holds_its_error_in_95_percent(walked):
    _, sent, truth = walked
    inside = []
    for msg in sent[len(sent) // 10:]:
        linear = msg.twist.twist.linear
        error = np.array((linear.x, linear.y, linear.z)) - truth[stamp_seconds(msg)].base_twist[:3]
        covariance = np.array(msg.twist.covariance).reshape(6, 6)[:3, :3]
        inside.append(error.dot(np.linalg.solve(covariance, error)) <= CHI_SQUARE_3_99)
    assert np.mean(inside) >= 0.95


def test_yaw_and_horizontal_position_variances_grow(walked):
    _, sent, _ = walked
    early, late = (np.array(sent[i].pose.covariance).reshape(6, 6) for i in (50, -1))
    assert late[5, 5] > early[5, 5]
    assert late[0, 0] > early[0, 0] and late[1, 1] > early[1, 1]


def test_odometry_is_not_taken_under_imu():
    p, sink = demo_processor(base_source='imu')
    motion = walking_motion(odometry=True)
    feed(p, motion, 0.0, 0.4, RATE)
    reference, reference_sink = demo_processor(base_source='imu')
    feed(reference, walking_motion(odometry=True), 0.0, 0.4, RATE, skip=('odom',))
    assert sink.payloads('~/odometry') == reference_sink.payloads('~/odometry')


def test_an_imu_that_falls_silent_restarts_the_filter_and_says_so(caplog):
    p, sink = demo_processor(base_source='imu')
    motion = walking_motion()
    with caplog.at_level(logging.WARNING):
        feed(p, motion, 0.0, 0.5, RATE)
        before = len(sink.payloads('~/odometry'))
        feed(p, motion, 0.5, 1.0, RATE, skip=('imu',))
        silent = len(sink.payloads('~/odometry')) - before
        assert not p.state.base_known
        feed(p, motion, 1.0, 1.5, RATE)
    assert p.imu_base.restarts == 1
    assert 'base filter restarted: no IMU sample for' in caplog.text
    assert silent <= p.config.odom_timeout * RATE + 1
    assert len(sink.payloads('~/odometry')) - before - silent > 0.9 * RATE * 0.5


def test_a_nan_sample_is_refused_and_counted_and_nothing_else_is_lost():
    p, sink = demo_processor(base_source='imu')

    def poisoned(topic, msg, t):
        if topic == 'imu' and abs(t - 0.4) < 1e-9:
            msg.angular_velocity.x = float('nan')
        return serialize_message(msg)

    feed(p, walking_motion(), 0.0, 0.8, RATE, change=poisoned)
    assert p.health.rejected['imu_non_finite'] == 1
    assert p.imu_base.restarts == 0
    assert len(sink.payloads('~/odometry')) >= 0.8 * RATE - 2


def test_an_imu_frame_moved_by_a_joint_is_refused():
    p, sink = demo_processor(base_source='imu')

    def on_the_hand(topic, msg, t):
        if topic == 'imu':
            msg.header.frame_id = 'l_hand'
        return serialize_message(msg)

    feed(p, walking_motion(), 0.0, 0.2, RATE, change=on_the_hand)
    assert p.health.rejected['imu_unusable_frame'] == int(0.2 * RATE)
    assert sink.payloads('~/odometry') == []


def test_time_running_back_restarts_the_filter():
    p, sink = demo_processor(base_source='imu')
    motion = walking_motion()
    feed(p, motion, 0.0, 0.6, RATE)
    feed(p, walking_motion(), 0.0, 0.6, RATE)
    assert p.imu_base.restarts >= 1
    assert len(sink.payloads('~/odometry')) > 1.9 * 0.6 * RATE - 10


@pytest.mark.parametrize('values, refusal', [
    ({'base_source': 'imu'}, 'needs contact_frames'),
    ({'base_source': 'imu', 'contact_frames': ['l_sole'], 'floating_base': False},
     'floating base'),
])
def test_an_imu_base_without_what_it_needs_is_refused(values, refusal):
    with pytest.raises(ConfigError, match=refusal):
        config_from_values(values)


def test_switching_to_the_imu_at_run_time_starts_the_filter():
    p, sink = demo_processor()
    motion = walking_motion(odometry=True, joint_velocities=True, position_noise=0.0)
    feed(p, motion, 0.0, 0.4, RATE)
    assert sink.payloads('~/odometry') == []
    p.reconfigure(config_from_values({**DEMO_PARAMETERS, 'base_source': 'imu'}),
                  {'base_source'})
    feed(p, motion, 0.4, 0.8, RATE)
    assert len(sink.payloads('~/odometry')) > 0.9 * 0.4 * RATE


def test_diagnostics_report_the_estimate_and_the_estimated_velocities():
    p, _ = demo_processor(base_source='imu')
    feed(p, walking_motion(), 0.0, 0.5, RATE)
    health = take_snapshot(p, 1.0)
    assert health.base.level == OK, health.base.message
    assert health.base.message.startswith('estimated from the IMU and 1 stance contacts')
    assert health.base.values['imu frame'] == 'imu_link'
    assert health.inputs.level == OK, health.inputs.message
    estimated = health.inputs.values['joint velocities estimated from positions']
    assert estimated.startswith(f'{len(p.model.joint_names)}: ')
    message = diagnostics_message(health, '/wbk', None)
    assert [status.name for status in message.status][-1] == '/wbk: base estimate'


def test_diagnostics_say_when_the_imu_is_awaited_or_silent():
    p, _ = demo_processor(base_source='imu')
    health = take_snapshot(p, 1.0)
    assert (health.base.level, health.base.message) == (WARN, 'awaiting imu')
    feed(p, walking_motion(), 0.0, 0.2, RATE)
    later = take_snapshot(p, 1.0, now_ns=p.health.imu.last_receipt_ns + 3_000_000_000)
    assert later.base.level == WARN
    assert later.base.message.startswith('no IMU sample for 3.0')


def test_imu_samples_that_run_ahead_of_the_joint_states_give_the_same_estimate():
    in_order, sink = demo_processor(base_source='imu')
    feed(in_order, walking_motion(), 0.0, 1.0, RATE)
    batched, batched_sink = demo_processor(base_source='imu')
    motion, route = walking_motion(), routes(batched)
    instants = [[(topic, serialize_message(msg)) for topic, msg in
                 motion.messages(k / RATE, stamp_of(START_S + k / RATE))]
                for k in range(int(RATE))]
    for block in range(0, len(instants), 5):
        chunk = instants[block:block + 5]
        for topic, data in (m for instant in chunk for m in instant if m[0] == 'imu'):
            route[topic](data)
        for topic, data in (m for instant in chunk for m in instant if m[0] != 'imu'):
            route[topic](data)
    assert batched_sink.payloads('~/odometry') == sink.payloads('~/odometry')


def test_contact_frames_changed_under_the_imu_restart_the_filter_on_the_new_ones():
    p, sink = demo_processor(base_source='imu')
    motion = walking_motion()
    feed(p, motion, 0.0, 0.4, RATE)
    p.reconfigure(config_from_values({**DEMO_PARAMETERS, 'base_source': 'imu',
                                      'contact_frames': ['l_sole']}), {'contact_frames'})
    before = len(sink.payloads('~/odometry'))
    feed(p, motion, 0.4, 0.8, RATE)
    assert p.health.events['internal_error'] == 0
    assert p.imu_base.contact_frames == ('l_sole',)
    assert len(sink.payloads('~/odometry')) - before > 0.9 * 0.4 * RATE


def test_odom_timeout_changed_under_the_imu_applies_to_the_filter():
    p, _ = demo_processor(base_source='imu')
    feed(p, walking_motion(), 0.0, 0.2, RATE)
    filter_before = p.imu_base
    p.reconfigure(config_from_values({**DEMO_PARAMETERS, 'base_source': 'imu',
                                      'odom_timeout': 0.5}), {'odom_timeout'})
    assert p.imu_base is filter_before and p.imu_base.timeout_ns == 500_000_000
