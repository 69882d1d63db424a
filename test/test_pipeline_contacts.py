# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Contacts that come and go, through the input processor: stance, forces, leg odometry."""
import logging

from geometry_msgs.msg import TwistWithCovarianceStamped, WrenchStamped
import numpy as np
import pinocchio as pin
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, UInt8MultiArray
from support.kinematics_reference import EPS, placement, random_state
from support.messages import joint_values, odometry, stamp
from support.recording_sink import RecordingSink
from support.robots import DEMO_URDF
from wbk_ros.core import RobotModel
from wbk_ros.core.contacts import (
    IN_CONTACT,
    NOT_IN_CONTACT,
    StanceTrigger,
    UNKNOWN,
    UNMEASURED_VARIANCE,
)
from wbk_ros.pipeline.config.parameters import config_from_values
from wbk_ros.pipeline.health.diagnostics import OK, take_snapshot, WARN
from wbk_ros.pipeline.ingest.logs import ThrottledLog
from wbk_ros.pipeline.ingest.processor import InputProcessor

DEMO = RobotModel.from_file(DEMO_URDF)
SOLES = ('l_sole', 'r_sole')
TALOS_FEET = ('left_sole_link', 'right_sole_link')
SOLO_FEET = ('FL_FOOT', 'FR_FOOT', 'HL_FOOT', 'HR_FOOT')
CLOCK_NS = 7_000_000_000


def processor(model, **parameters):
    sink = RecordingSink()
    p = InputProcessor(config_from_values(parameters), sink, lambda: CLOCK_NS,
                       ThrottledLog(logging.getLogger('test')))
    p.use_model(model)
    return p, sink


def feed(p, model, q, v, at=1.0, efforts=None, base='base_link'):
    """Send the odometry of (q, v) (root = base), then the joint state, both stamped `at`."""
    p.on_odometry(serialize_message(odometry(q[:7], v[:6], base, at)))
    names, positions, velocities = joint_values(model, q, v)
    msg = JointState(name=names, position=positions, velocity=velocities)
    if efforts is not None:
        msg.effort = [float(efforts[model.joint_slots[name].idx_v]) for name in names]
    msg.header.stamp = stamp(at)
    p.on_joint_state(serialize_message(msg))


def wrench(frame, force, at=1.0):
    msg = WrenchStamped()
    msg.header.frame_id, msg.header.stamp = frame, stamp(at)
    msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = (float(f) for f in force)
    msg.wrench.torque.x = 3.0
    return serialize_message(msg)


def last(sink, topic, msg_type):
    return deserialize_message(sink.payloads(topic)[-1], msg_type)


def states(sink):
    return list(last(sink, '~/contact_states', UInt8MultiArray).data)


def forces(sink):
    return list(last(sink, '~/contact_normal_forces', Float64MultiArray).data)


def standing(model, rng):
    """Draw a random state with the base above the origin and flat (world-aligned)."""
    q, v = random_state(model, rng)
    q[:7] = [0.1, -0.2, 0.8, 0, 0, 0, 1]
    return q, v


def test_the_stance_trigger_switches_on_holds_between_and_switches_off():
    trigger = StanceTrigger(1, force_on=100.0, force_off=40.0)
    seen = [int(trigger.update([force])[0]) for force in
            (None, 70.0, 120.0, 70.0, 41.0, 39.0, 70.0, 101.0, None, 200.0)]
    assert seen == [UNKNOWN, NOT_IN_CONTACT, IN_CONTACT, IN_CONTACT, IN_CONTACT,
                    NOT_IN_CONTACT, NOT_IN_CONTACT, IN_CONTACT, UNKNOWN, IN_CONTACT]


def test_wrench_states_follow_the_thresholds_through_a_sequence():
    p, sink = processor(DEMO, contact_frames=list(SOLES), contact_detection='wrench',
                        contact_force_on=100.0, contact_force_off=40.0)
    q, v = DEMO.neutral(), np.zeros(DEMO.nv)
    q[2] = 0.9
    feed(p, DEMO, q, v, at=1.0)
    assert states(sink) == [UNKNOWN, UNKNOWN] and np.isnan(forces(sink)).all()
    sequence = [(150.0, IN_CONTACT), (60.0, IN_CONTACT), (30.0, NOT_IN_CONTACT),
                (60.0, NOT_IN_CONTACT), (120.0, IN_CONTACT)]
    for i, (force, expected) in enumerate(sequence):
        at = 1.01 + 0.01 * i
        p.on_wrench('l_sole', wrench('l_sole', (0, 0, force), at))
        feed(p, DEMO, q, v, at=at)
        assert states(sink)[0] == expected, force
        assert forces(sink)[0] == pytest.approx(force, rel=1e-12)


def test_a_sensor_frame_rotated_against_the_world_gives_the_world_normal_force():
    p, sink = processor(DEMO, contact_frames=list(SOLES), contact_detection='wrench')
    q, v = DEMO.neutral(), np.zeros(DEMO.nv)
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.3, -0.2, 0.5)).coeffs()
    names, positions, _ = joint_values(DEMO, q, v)
    positions = [0.4 if name == 'l_ankle_roll' else x for name, x in zip(names, positions)]
    p.on_odometry(serialize_message(odometry(q[:7], np.zeros(6), 'base_link', 1.0)))
    msg = JointState(name=names, position=positions, velocity=[0.0] * len(names))
    msg.header.stamp = stamp(1.0)
    force = np.array([10.0, -20.0, 300.0])
    p.on_wrench('l_sole', wrench('l_foot', force))
    p.on_joint_state(serialize_message(msg))
    rotation = placement(DEMO, p.state.q, 'l_foot').rotation
    assert forces(sink)[0] == pytest.approx((rotation @ force)[2], rel=1e-12)
    assert abs(forces(sink)[0] - force[2]) > 1.0


@pytest.mark.parametrize('problem, reason', [
    ('unknown frame', 'wrench_unknown_frame'), ('stale', None),
    ('non-finite', 'wrench_non_finite')])
def test_a_wrench_that_cannot_be_used_makes_its_contact_unknown(problem, reason):
    p, sink = processor(DEMO, contact_frames=list(SOLES), contact_detection='wrench',
                        odom_timeout=0.1)
    q, v = DEMO.neutral(), np.zeros(DEMO.nv)
    p.on_wrench('r_sole', wrench('r_sole', (0, 0, 500.0), 1.0))
    frame, force, at = 'l_sole', (0, 0, 500.0), 1.0
    if problem == 'unknown frame':
        frame = 'no_such_link'
    elif problem == 'stale':
        at = 0.5
    else:
        force = (0, float('nan'), 500.0)
    p.on_wrench('l_sole', wrench(frame, force, at))
    feed(p, DEMO, q, v, at=1.0)
    assert states(sink) == [UNKNOWN, IN_CONTACT]
    if reason:
        assert p.health.rejected[reason] == 1
    else:
        assert p.snapshot().contacts.stale_count == 1
    values = take_snapshot(p, 1.0, now_ns=0).contacts.values
    assert values['l_sole state'] == 'unknown' and values['r_sole state'] == 'in contact'


def efforts_for(model, q, v, feet, drawn, rows):
    """Return tau = h(q, v) - sum J_i^T f_i, by Pinocchio's RNEA and the feet's Jacobians."""
    pin_model = model.pin_model
    data = pin_model.createData()
    tau = pin.rnea(pin_model, data, q, v, np.zeros(model.nv))
    for foot, f in zip(feet, drawn):
        jacobian = pin.computeFrameJacobian(pin_model, data, q, model.frame_id(foot),
                                            pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        tau -= jacobian[:rows].T @ f
    return tau


@pytest.mark.parametrize('robot, feet, contact_model', [
    ('talos', TALOS_FEET, 'surface'), ('solo12', SOLO_FEET, 'point')])
def test_efforts_give_the_drawn_contact_forces_and_states(robot, feet, contact_model, request):
    model = request.getfixturevalue(robot)
    rows = 6 if contact_model == 'surface' else 3
    weight = pin.computeTotalMass(model.pin_model) * 9.81
    on, off = weight / (2 * len(feet)), weight / (4 * len(feet))
    p, sink = processor(model, contact_frames=list(feet), contact_model=contact_model,
                        contact_detection='effort')
    rng = np.random.default_rng(3)
    for trial in range(4):
        q, v = standing(model, rng)
        drawn = rng.standard_normal((len(feet), rows)) * 20.0
        drawn[:, 2] = rng.uniform(0.0, 2.0 * on, len(feet))
        drawn[0, 2], drawn[-1, 2] = 1.5 * on, 0.5 * off
        feed(p, model, q, v, at=1.0 + trial, efforts=efforts_for(model, q, v, feet, drawn, rows))
        estimated = np.array(forces(sink))
        assert np.allclose(estimated, drawn[:, 2], rtol=1e-6, atol=1e-6 * weight)
        assert states(sink)[0] == IN_CONTACT and states(sink)[-1] == NOT_IN_CONTACT
    assert p.snapshot().contacts.force_on == pytest.approx(on)


def test_a_joint_state_without_efforts_leaves_the_states_unknown(solo12):
    p, sink = processor(solo12, contact_frames=list(SOLO_FEET), contact_detection='effort')
    q, v = standing(solo12, np.random.default_rng(0))
    feed(p, solo12, q, v)
    assert states(sink) == [UNKNOWN] * 4
    names, positions, velocities = joint_values(solo12, q, v)
    bad = JointState(name=names, position=positions, velocity=velocities, effort=[1.0, 2.0])
    bad.header.stamp = stamp(1.5)
    count = len(sink.payloads('~/link_poses'))
    p.on_joint_state(serialize_message(bad))
    assert p.health.rejected['length_mismatch'] == 1
    assert len(sink.payloads('~/link_poses')) == count


def still_feet_velocity(model, q, feet, rows, rng):
    """Draw a velocity whose base twist is random and whose legs keep the feet still."""
    data = model.pin_model.createData()
    v = rng.standard_normal(model.nv)
    for foot in feet:
        jacobian = pin.computeFrameJacobian(model.pin_model, data, q, model.frame_id(foot),
                                            pin.ReferenceFrame.LOCAL)[:rows]
        leg = 6 + np.flatnonzero(np.abs(jacobian[:, 6:]).sum(axis=0) > 1e-12)
        others = np.setdiff1d(np.arange(model.nv), leg)
        v[leg] = np.linalg.lstsq(jacobian[:, leg], -jacobian[:, others] @ v[others],
                                 rcond=None)[0]
    return v


def foot_speed_by_differences(model, q, v, foot, rows):
    plus = placement(model, pin.integrate(model.pin_model, q, EPS * v), foot)
    minus = placement(model, pin.integrate(model.pin_model, q, -EPS * v), foot)
    motion = pin.log6(minus.inverse() * plus).vector / (2 * EPS)
    return np.linalg.norm(motion[:3] if rows == 3 else motion)


def leg_odometry(sink):
    return last(sink, '~/leg_odometry', TwistWithCovarianceStamped)


def twist_of(msg):
    linear, angular = msg.twist.twist.linear, msg.twist.twist.angular
    return np.array([linear.x, linear.y, linear.z, angular.x, angular.y, angular.z])


@pytest.mark.parametrize('robot, feet, contact_model', [
    ('talos', TALOS_FEET, 'surface'), ('solo12', SOLO_FEET, 'point')])
def test_leg_odometry_equals_the_base_twist_that_keeps_the_feet_still(
        robot, feet, contact_model, request):
    model = request.getfixturevalue(robot)
    rows = 6 if contact_model == 'surface' else 3
    p, sink = processor(model, contact_frames=list(feet), contact_model=contact_model,
                        publish_leg_odometry=True, joint_velocity_noise=0.0)
    rng = np.random.default_rng(5)
    for trial in range(3):
        q, _ = random_state(model, rng)
        v = still_feet_velocity(model, q, feet, rows, rng)
        for foot in feet:
            assert foot_speed_by_differences(model, q, v, foot, rows) < 1e-6
        feed(p, model, q, v, at=1.0 + trial)
        msg = leg_odometry(sink)
        assert msg.header.frame_id == 'base_link'
        assert np.allclose(twist_of(msg), v[:6], atol=1e-9)
        covariance = np.array(msg.twist.covariance).reshape(6, 6)
        assert np.all(np.diag(covariance) < 1e-3)
    v[6:] += 0.05 * rng.standard_normal(model.nv - 6)
    feed(p, model, q, v, at=9.0)
    disagreeing = np.array(leg_odometry(sink).twist.covariance).reshape(6, 6)
    assert np.trace(disagreeing) > 10 * np.trace(covariance)


def test_one_point_contact_takes_the_angular_velocity_from_odometry(solo12):
    p, sink = processor(solo12, contact_frames=['FL_FOOT'], publish_leg_odometry=True)
    rng = np.random.default_rng(8)
    q, _ = random_state(solo12, rng)
    v = still_feet_velocity(solo12, q, ['FL_FOOT'], 3, rng)
    feed(p, solo12, q, v)
    msg = leg_odometry(sink)
    assert np.allclose(twist_of(msg), v[:6], atol=1e-9)
    covariance = np.array(msg.twist.covariance).reshape(6, 6)
    assert np.allclose(np.diag(covariance)[3:], UNMEASURED_VARIANCE)


def test_leg_odometry_in_another_base_frame_and_before_any_odometry():
    rng = np.random.default_rng(11)
    q, _ = random_state(DEMO, rng)
    v = still_feet_velocity(DEMO, q, SOLES, 6, rng)
    base = 'imu_link'
    p, sink = processor(DEMO, contact_frames=list(SOLES), publish_leg_odometry=True,
                        base_frame=base, contact_model='surface')
    names, positions, velocities = joint_values(DEMO, q, v)
    msg = JointState(name=names, position=positions, velocity=velocities)
    msg.header.stamp = stamp(1.0)
    p.on_joint_state(serialize_message(msg))
    assert not p.state.base_known and not sink.payloads('~/link_poses')
    odometry_msg = leg_odometry(sink)
    base_M_root = DEMO.root_from_frame(base).inverse()
    assert odometry_msg.header.frame_id == base
    assert np.allclose(twist_of(odometry_msg), base_M_root.action @ v[:6], atol=1e-9)


def test_slips_count_only_in_stance(solo12):
    p, sink = processor(solo12, contact_frames=list(SOLO_FEET), contact_detection='wrench',
                        slip_threshold=0.05)
    rng = np.random.default_rng(2)
    q, _ = standing(solo12, rng)
    v = still_feet_velocity(solo12, q, SOLO_FEET[:3], 3, rng)
    for i, at in enumerate((1.0, 1.01, 1.02)):
        for foot in SOLO_FEET:
            load = 0.0 if foot == 'HR_FOOT' else 100.0
            p.on_wrench(foot, wrench('base_link', (0, 0, load), at))
        feed(p, solo12, q, v, at=at)
    contacts = take_snapshot(p, 1.0, now_ns=0).contacts
    assert contacts.level == OK and p.snapshot().contacts.slips == 0
    assert float(contacts.values['HR_FOOT |J_c v| [m/s]']) > 0.05
    v[6:9] += 1.0
    feed(p, solo12, q, v, at=1.03)
    contacts = take_snapshot(p, 1.0, now_ns=0).contacts
    assert contacts.level == WARN and contacts.message.endswith(': FL_FOOT')
    assert contacts.values['slips since start'] == 1


def test_a_changed_description_keeps_a_stance_held_between_the_thresholds():
    p, sink = processor(DEMO, contact_frames=list(SOLES), contact_detection='wrench',
                        contact_force_on=100.0, contact_force_off=20.0)
    q, v = DEMO.neutral(), np.zeros(DEMO.nv)
    for frame in SOLES:
        p.on_wrench(frame, wrench(frame, (0, 0, 300.0), 1.0))
    feed(p, DEMO, q, v, 1.0)
    assert states(sink) == [IN_CONTACT, IN_CONTACT]
    for frame in SOLES:
        p.on_wrench(frame, wrench(frame, (0, 0, 60.0), 1.01))
    feed(p, DEMO, q, v, 1.01)
    assert states(sink) == [IN_CONTACT, IN_CONTACT], 'held between the thresholds'
    xml = DEMO_URDF.read_text()
    p.on_description(xml.replace('name="wbk_demo_humanoid"', 'name="changed"', 1))
    assert p.model.name == 'changed'
    published = len(sink.payloads('~/contact_states'))
    for frame in SOLES:
        p.on_wrench(frame, wrench(frame, (0, 0, 60.0), 1.02))
    p.on_joint_state(serialize_message(JointState(name=['head_yaw'], position=[0.0],
                                                  velocity=[0.0], header=odometry(
                                                      q[:7], v[:6], 'base_link', 1.02).header)))
    assert len(sink.payloads('~/contact_states')) == published + 1, 'published at once'
    assert states(sink) == [IN_CONTACT, IN_CONTACT], 'the stance survives the new description'
