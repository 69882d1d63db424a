# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_node end to end, in process: outputs against independent numbers, merging, rejections."""
import math

from geometry_msgs.msg import TwistStamped
import numpy as np
import pinocchio as pin
from pinocchio.utils import zero
import pytest
from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from support.harness import Harness
from support.kinematics_reference import random_state
from support.messages import joint_state, joint_state_of, joint_values, odometry, stamp
from support.robots import DEMO_URDF, robot_urdf, TALOS
from wbk_ros.core import RobotModel
from wbk_ros.demo.gait import STEP_PERIOD, SteppingGait
import yaml


CONTACTS = ['left_sole_link', 'right_sole_link']


@pytest.fixture
def talos_harness(request):
    executor = getattr(request, 'param', SingleThreadedExecutor)
    harness = Harness({'urdf_path': str(robot_urdf(TALOS)), 'contact_frames': CONTACTS},
                      executor)
    assert harness.connected()
    yield harness
    harness.close()


def talos_inputs(talos, seed=1, at=2.5):
    q, v = random_state(talos, np.random.default_rng(seed))
    odom = odometry(q[:7], v[:6], 'base_link', at)
    return q, v, odom, joint_state_of(talos, q, v, at)


def reference_frame_velocity(model, q, v, frame):
    """J v from Pinocchio directly, without the core: LOCAL_WORLD_ALIGNED."""
    data = model.pin_model.createData()
    jacobian = pin.computeFrameJacobian(model.pin_model, data, q, model.frame_id(frame),
                                        pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    return jacobian @ v


@pytest.mark.parametrize('talos_harness', [SingleThreadedExecutor, MultiThreadedExecutor,
                                           EventsExecutor], indirect=True,
                         ids=['single', 'multi', 'events'])
def test_talos_poses_residuals_stamps_and_frames(talos_harness, talos):
    h = talos_harness
    twists = {c: h.subscribe(TwistStamped, f'wbk/contacts/{c}/twist') for c in CONTACTS}
    q, v, odom, joints = talos_inputs(talos)
    poses = h.send(odom, joints)
    assert poses.header.stamp == joints.header.stamp
    assert poses.header.frame_id == 'odom'
    data = talos.pin_model.createData()
    pin.framesForwardKinematics(talos.pin_model, data, q)
    assert h.spin_until(lambda: h.received['names'])
    names = yaml.safe_load(h.received['names'][-1].data)
    assert names == list(talos.link_names)
    for name, pose in zip(names, poses.poses):
        expected = data.oMf[talos.frame_id(name)]
        got = pin.XYZQUATToSE3(np.array([pose.position.x, pose.position.y, pose.position.z,
                                         pose.orientation.x, pose.orientation.y,
                                         pose.orientation.z, pose.orientation.w]))
        assert got.isApprox(expected, 1e-12)
    assert h.spin_until(lambda: h.received['residual'] and all(twists.values()))
    residual = np.array(h.received['residual'][-1].data).reshape(2, 3)
    layout = h.received['residual'][-1].layout.dim
    assert [(d.label, d.size) for d in layout] == [('contact', 2), ('component', 3)]
    for row, contact in enumerate(CONTACTS):
        expected = reference_frame_velocity(talos, q, v, contact)
        np.testing.assert_allclose(residual[row], expected[:3], atol=1e-12)
        twist = twists[contact][-1]
        assert twist.header.frame_id == 'odom' and twist.header.stamp == joints.header.stamp
        got = [twist.twist.linear.x, twist.twist.linear.y, twist.twist.linear.z,
               twist.twist.angular.x, twist.twist.angular.y, twist.twist.angular.z]
        np.testing.assert_allclose(got, expected, atol=1e-12)


def test_a_new_odometry_frame_re_frames_every_stamped_output(talos_harness, talos):
    h = talos_harness
    twist = h.subscribe(TwistStamped, f'wbk/contacts/{CONTACTS[0]}/twist')
    q, v, odom, joints = talos_inputs(talos)
    for frame, at in (('odom', 2.5), ('map', 2.6), ('odom', 2.7)):
        odom = odometry(q[:7], v[:6], 'base_link', at, frame=frame)
        poses = h.send(odom, joint_state(joints.name, joints.position, joints.velocity, at))
        assert (poses.header.frame_id, poses.header.stamp) == (frame, odom.header.stamp)
        assert h.spin_until(lambda: twist and twist[-1].header.stamp == odom.header.stamp)
        assert twist[-1].header.frame_id == frame


def test_demo_stance_residual_stays_zero_through_a_step_while_the_swing_foot_moves():
    model = RobotModel.from_file(DEMO_URDF)
    gait = SteppingGait(model)
    h = Harness({'urdf_path': str(DEMO_URDF), 'contact_frames': ['l_sole', 'r_sole']})
    try:
        assert h.connected()
        stance_worst, swing_best = 0.0, 0.0
        for t in np.arange(0.0, STEP_PERIOD, 0.02):
            sample = gait.sample(t)
            before = len(h.received['residual'])
            h.send(odometry(sample.base_pose, sample.base_twist, 'base_link', 1 + t),
                   joint_state(gait.joint_names, sample.joint_positions,
                               sample.joint_velocities, 1 + t))
            assert h.spin_until(lambda: len(h.received['residual']) == before + 1)
            left, right = np.array(h.received['residual'][-1].data).reshape(2, 3)
            stance_worst = max(stance_worst, np.linalg.norm(left))
            swing_best = max(swing_best, np.linalg.norm(right))
        assert stance_worst < 1e-6
        assert swing_best > 0.05
    finally:
        h.close()


def test_joint_states_from_two_publishers_merge_and_missing_block(talos_harness, talos):
    h = talos_harness
    q, v, odom, joints = talos_inputs(talos)
    half = len(joints.name) // 2
    first = joint_state(joints.name[:half], joints.position[:half], joints.velocity[:half], 2.5)
    second = joint_state(list(joints.name[half:]) + ['not_a_joint'],
                         list(joints.position[half:]) + [0.0],
                         list(joints.velocity[half:]) + [0.0], 2.5)
    h.send(odom, first, expect_poses=False)
    h.spin_for(0.2)
    assert h.received['poses'] == []
    inputs = h.diagnostics()['inputs']
    assert inputs[0] == 1 and joints.name[-1] in inputs[2]['awaiting']
    publisher_b = h.tester.create_publisher(type(joints), 'joint_states', 10)
    assert h.spin_until(lambda: publisher_b.get_subscription_count() > 0)
    count = len(h.received['poses'])
    publisher_b.publish(second)
    assert h.spin_until(lambda: len(h.received['poses']) > count)
    data = talos.pin_model.createData()
    pin.framesForwardKinematics(talos.pin_model, data, q)
    tip = h.received['poses'][-1].poses[talos.link_names.index('arm_right_7_link')].position
    expected = data.oMf[talos.frame_id('arm_right_7_link')].translation
    assert [tip.x, tip.y, tip.z] == pytest.approx(expected, abs=1e-12)
    inputs = h.diagnostics()['inputs']
    assert inputs[2]['unknown joint names ignored'] == 'not_a_joint'
    assert inputs[2]['awaiting'] == ''


def test_each_bad_message_is_counted_and_the_next_good_one_answered(talos_harness, talos):
    h = talos_harness
    q, v, odom, joints = talos_inputs(talos)
    h.send(odom, joints)
    bad = [
        ('length_mismatch', None, joint_state(joints.name, joints.position[:-1], (), 2.6)),
        ('non_finite', None, joint_state(joints.name[:1], [math.nan], (), 2.6)),
        ('zero_quaternion', odometry([0, 0, 1, 0, 0, 0, 0], zero(6), 'base_link', 2.6), None),
        ('non_finite', odometry([0, 0, math.inf, 0, 0, 0, 1], zero(6), 'base_link', 2.6), None),
        ('wrong_child_frame', odometry(q[:7], v[:6], 'imu_link', 2.6), None),
        ('out_of_range', None, joint_state(joints.name[:1], [0.0], [1.5e308], 2.6)),
    ]
    for reason, bad_odom, bad_joints in bad:
        before = h.node.health.rejected[reason]
        h.send(bad_odom, bad_joints, expect_poses=False)
        assert h.node.health.rejected[reason] == before + 1
        poses = h.send(odom, joint_state(joints.name, joints.position, joints.velocity, 2.7))
        assert poses.header.stamp.nanosec == 700_000_000
    values = h.diagnostics()['inputs'][2]
    assert values['rejected: non_finite'] == '2'
    assert values['rejected: length_mismatch'] == '1'
    assert values['rejected: zero_quaternion'] == '1'
    assert values['rejected: wrong_child_frame'] == '1'
    assert values['rejected: out_of_range'] == '1'


def test_joint_states_without_velocities_give_no_residuals_where_only_measured_ones_count(talos):
    h = Harness({'urdf_path': str(robot_urdf(TALOS)), 'contact_frames': CONTACTS,
                 'joint_velocity': 'measured'})
    try:
        assert h.connected()
        q, v, odom, joints = talos_inputs(talos)
        for at in (2.5, 2.51):
            h.send(odom, joint_state(joints.name, joints.position, (), at))
        h.spin_for(0.1)
        assert h.received['residual'] == []
        contacts = h.diagnostics()['contacts']
        assert contacts[1].startswith('residuals not published: no velocity for 32 joints: ')
    finally:
        h.close()


def test_positions_alone_give_residuals_of_their_differences(talos_harness, talos):
    h = talos_harness
    q, v, odom, _ = talos_inputs(talos)
    names, positions, _ = joint_values(talos, q, v)
    dt = 0.004
    moved = talos.integrate(q, np.concatenate([np.zeros(6), v[6:] * dt]))
    _, later, _ = joint_values(talos, moved, v)
    expected = np.concatenate([reference_frame_velocity(talos, moved, v, frame)[:3]
                               for frame in CONTACTS])
    h.send(odom, joint_state(names, positions, (), 2.5))
    h.send(odometry(q[:7], v[:6], 'base_link', 2.5 + dt), joint_state(names, later, (), 2.5 + dt))
    assert h.spin_until(lambda: any(np.allclose(msg.data, expected, atol=1e-6)
                                    for msg in h.received['residual']))


def test_model_from_the_latched_topic_is_replaced_and_a_bad_one_is_refused():
    h = Harness({})
    try:
        demo = DEMO_URDF.read_text()
        h.pub_description.publish(_string(demo))
        assert h.spin_until(lambda: h.received['names'])
        assert len(yaml.safe_load(h.received['names'][-1].data)) == 26
        talos_xml = robot_urdf(TALOS).read_text()
        h.pub_description.publish(_string(talos_xml))
        assert h.spin_until(lambda: len(h.received['names']) > 1)
        assert len(yaml.safe_load(h.received['names'][-1].data)) == 60
        h.pub_description.publish(_string('<robot name="broken"><link name="a"></robot>'))
        h.spin_for(0.3)
        assert h.node.model.name == 'talos'
        assert h.node.health.events['description_rejected'] == 1
        assert len(h.received['names']) == 2
    finally:
        h.close()


def _string(text):
    return String(data=text)


def test_sim_time_stamps_zero_stamped_joint_states_with_the_clock(talos):
    h = Harness({'urdf_path': str(robot_urdf(TALOS)), 'use_sim_time': True})
    try:
        assert h.connected()
        clock = h.tester.create_publisher(Clock, '/clock', 10)
        clock.publish(Clock(clock=stamp(1000.5)))
        assert h.spin_until(lambda: h.node.get_clock().now().nanoseconds == 1000_500_000_000)
        q, v, odom, joints = talos_inputs(talos, at=1000.4)
        joints.header.stamp = stamp(0.0)
        poses = h.send(odom, joints)
        assert (poses.header.stamp.sec, poses.header.stamp.nanosec) == (1000, 500_000_000)
        assert h.node.health.events['zero_stamp'] == 1
        assert h.node.processor.odometry_age_s() == pytest.approx(0.1)
    finally:
        h.close()
