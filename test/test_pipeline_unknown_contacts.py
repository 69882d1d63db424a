# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Contacts whose evidence is missing: split effort publishers, dead sensors, odd wrenches."""
import numpy as np
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from support.messages import joint_values, odometry, stamp
from support.robots import DEMO_URDF
from test_pipeline_contacts import (
    efforts_for,
    feed,
    forces,
    processor,
    SOLES,
    standing,
    states,
    TALOS_FEET,
    wrench,
)
from wbk_ros.core import RobotModel
from wbk_ros.core.contacts import IN_CONTACT, NOT_IN_CONTACT, UNKNOWN
from wbk_ros.pipeline.health.diagnostics import STALE, take_snapshot, WARN

DEMO = RobotModel.from_file(DEMO_URDF)


def split_joint_states(model, q, v, tau, at, with_efforts):
    """Two messages: the legs with efforts, the rest (arms, torso, head) without."""
    names, positions, velocities = joint_values(model, q, v)
    legs = [i for i, name in enumerate(names) if 'leg' in name]
    rest = [i for i in range(len(names)) if i not in legs]
    messages = []
    for part, efforts in ((legs, True), (rest, False)):
        msg = JointState(name=[names[i] for i in part],
                         position=[positions[i] for i in part],
                         velocity=[velocities[i] for i in part])
        if efforts and with_efforts:
            msg.effort = [float(tau[model.joint_slots[names[i]].idx_v]) for i in part]
        msg.header.stamp = stamp(at)
        messages.append(serialize_message(msg))
    return messages


def test_efforts_from_the_legs_publisher_alone_give_the_forces(talos):
    p, sink = processor(talos, contact_frames=list(TALOS_FEET), contact_model='surface',
                        contact_detection='effort')
    rng = np.random.default_rng(4)
    weight = talos.mass * 9.81
    for trial in range(3):
        q, v = standing(talos, rng)
        drawn = rng.standard_normal((2, 6)) * 20.0
        drawn[:, 2] = (0.3 * weight, 0.01 * weight)
        tau = efforts_for(talos, q, v, TALOS_FEET, drawn, 6)
        p.on_odometry(serialize_message(odometry(q[:7], v[:6], 'base_link', 1.0 + trial)))
        legs, rest = split_joint_states(talos, q, v, tau, 1.0 + trial, True)
        p.on_joint_state(legs)
        if trial:
            assert np.isfinite(forces(sink)).all(), "the legs' own update has its forces"
        p.on_joint_state(rest)
        assert np.allclose(forces(sink), drawn[:, 2], rtol=1e-6, atol=1e-6 * weight)
        assert states(sink) == [IN_CONTACT, NOT_IN_CONTACT]


def test_a_contact_without_the_efforts_of_its_chain_names_the_joints(talos):
    p, sink = processor(talos, contact_frames=list(TALOS_FEET), contact_model='surface',
                        contact_detection='effort')
    q, v = standing(talos, np.random.default_rng(5))
    p.on_odometry(serialize_message(odometry(q[:7], v[:6], 'base_link', 1.0)))
    for message in split_joint_states(talos, q, v, np.zeros(talos.nv), 1.0, False):
        p.on_joint_state(message)
    assert states(sink) == [UNKNOWN, UNKNOWN]
    contacts = take_snapshot(p, 1.0, now_ns=0).contacts
    assert contacts.level == WARN
    assert contacts.message.startswith('unknown: left_sole_link: no effort for 12 joints: '
                                       'leg_left_1_joint'), contacts.message


@pytest.mark.parametrize('problem, why', [
    ('silent', 'r_sole: no wrench'),
    ('stale', 'r_sole: no wrench for 0.400 s'),
    ('non-finite', 'r_sole: wrench refused (wrench_non_finite)'),
    ('future', 'r_sole: wrench 0.300 s newer than the joint state')])
def test_a_dead_foot_sensor_warns_naming_the_contact_and_why(problem, why):
    p, sink = processor(DEMO, contact_frames=list(SOLES), contact_detection='wrench',
                        odom_timeout=0.1)
    p.on_wrench('l_sole', wrench('l_sole', (0, 0, 500.0), 1.0))
    if problem == 'stale':
        p.on_wrench('r_sole', wrench('r_sole', (0, 0, 500.0), 0.6))
    elif problem == 'non-finite':
        p.on_wrench('r_sole', wrench('r_sole', (0, float('nan'), 500.0), 1.0))
    elif problem == 'future':
        p.on_wrench('r_sole', wrench('r_sole', (0, 0, 500.0), 1.3))
    feed(p, DEMO, DEMO.neutral(), np.zeros(DEMO.nv), at=1.0)
    assert states(sink) == [IN_CONTACT, UNKNOWN]
    contacts = take_snapshot(p, 1.0, now_ns=0).contacts
    assert (contacts.level, contacts.message) == (WARN, f'unknown: {why}')


def test_a_wrench_with_an_empty_frame_id_is_in_its_contact_frame():
    p, sink = processor(DEMO, contact_frames=list(SOLES), contact_detection='wrench')
    p.on_wrench('l_sole', wrench('', (0, 0, 500.0), 1.0))
    p.on_wrench('r_sole', wrench('r_sole', (0, 0, 500.0), 1.0))
    feed(p, DEMO, DEMO.neutral(), np.zeros(DEMO.nv), at=1.0)
    assert states(sink) == [IN_CONTACT, IN_CONTACT]
    assert forces(sink)[0] == pytest.approx(forces(sink)[1], rel=1e-12)


def test_refused_joint_states_are_named_first_and_what_needs_updates_goes_stale(talos):
    p, sink = processor(talos, contact_frames=list(TALOS_FEET), contact_model='surface',
                        contact_detection='effort', odom_timeout=0.1)
    q, v = standing(talos, np.random.default_rng(6))
    tau = efforts_for(talos, q, v, TALOS_FEET, np.zeros((2, 6)), 6)
    names, positions, velocities = joint_values(talos, q, v)
    efforts = [float(tau[talos.joint_slots[name].idx_v]) for name in names]
    p.on_odometry(serialize_message(odometry(q[:7], v[:6], 'base_link', 1.0)), 0)

    def joints(at, receipt_s, arm_effort=None):
        values = list(efforts)
        if arm_effort is not None:
            values[names.index('arm_left_1_joint')] = arm_effort
        msg = JointState(name=names, position=positions, velocity=velocities, effort=values)
        msg.header.stamp = stamp(at)
        p.on_joint_state(serialize_message(msg), int(receipt_s * 1e9))

    joints(1.0, 1.0)
    assert take_snapshot(p, 1.0, now_ns=int(1.05e9)).contacts.level != STALE
    for i in range(1, 40):
        joints(1.0 + 0.01 * i, 1.0 + 0.01 * i, float('nan'))
    snapshot = take_snapshot(p, 1.0, now_ns=int(1.4e9))
    assert snapshot.inputs.level == WARN
    assert snapshot.inputs.message.startswith('joint states refused: non_finite'), \
        snapshot.inputs.message
    assert snapshot.contacts.level == STALE and snapshot.compute.level == STALE
    assert 'no update for 0.400 s' in snapshot.contacts.message
    p.on_odometry(serialize_message(odometry(q[:7], v[:6], 'base_link', 1.5)), int(1.5e9))
    joints(1.5, 1.5)
    snapshot = take_snapshot(p, 1.0, now_ns=int(1.51e9))
    assert snapshot.contacts.level != STALE and snapshot.inputs.level != WARN
