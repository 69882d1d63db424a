# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The node under bad input and faults: it keeps answering every good message and says why."""
from collections import Counter
import json
import math
import subprocess
import sys
import time

from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from support.harness import Harness
from support.messages import joint_state, odometry
from support.robots import DEMO_URDF, SUPPORT_DIR
from wbk_ros.core import RobotModel, RobotState, WholeBodyKinematics
from wbk_ros.demo.gait import SteppingGait


BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
FUZZ_MALFORMED = 300
FLOOD_RATE = 10_000
FLOOD_SECONDS = 5


@pytest.fixture
def demo():
    model = RobotModel.from_file(DEMO_URDF)
    harness = Harness({'urdf_path': str(DEMO_URDF), 'contact_frames': ['l_sole', 'r_sole']})
    assert harness.connected()
    yield harness, SteppingGait(model)
    harness.close()


def valid_pair(gait, t):
    sample = gait.sample(t)
    return (odometry(sample.base_pose, sample.base_twist, 'base_link', 1 + t),
            joint_state(gait.joint_names, sample.joint_positions, sample.joint_velocities, 1 + t))


def malformed(kind, gait, rng, t):
    """One malformed message of the given kind: (reason, odometry or None, joints or None)."""
    odom, joints = valid_pair(gait, t)
    names = list(joints.name)
    if kind == 'length_mismatch':
        cut = int(rng.integers(1, len(names)))
        return None, joint_state(names, joints.position[:cut], (), 1 + t)
    if kind == 'non_finite_joint':
        positions = list(joints.position)
        positions[int(rng.integers(len(names)))] = rng.choice([math.nan, math.inf, -math.inf])
        return None, joint_state(names, positions, joints.velocity, 1 + t)
    pose = [odom.pose.pose.position.x, 0.0, 0.9, 0.0, 0.0, 0.0, 1.0]
    if kind == 'zero_quaternion':
        pose[3:7] = [0.0, 0.0, 0.0, 0.0]
    elif kind == 'non_finite_odom':
        pose[int(rng.integers(7))] = math.nan
    elif kind == 'non_unit_quaternion':
        pose[6] = 1.5
    child = 'imu_link' if kind == 'wrong_child_frame' else 'base_link'
    return odometry(pose, [0.0] * 6, child, 1 + t), None


REASON = {'length_mismatch': 'length_mismatch', 'non_finite_joint': 'non_finite',
          'zero_quaternion': 'zero_quaternion', 'non_finite_odom': 'non_finite',
          'non_unit_quaternion': 'non_unit_quaternion', 'wrong_child_frame': 'wrong_child_frame'}


def deliver(h, odom=None, joints=None):
    """Publish and spin until the node has taken or refused the message."""
    if odom is not None:
        h.deliver(h.pub_odom, odom, 'base')
    if joints is not None:
        h.deliver(h.pub_joints, joints, 'joints')


@pytest.mark.slow
def test_fuzz_every_valid_joint_state_is_answered_and_rejections_are_counted(demo):
    h, gait = demo
    rng = np.random.default_rng(2026)
    deliver(h, *valid_pair(gait, 0.0))
    assert h.spin_until(lambda: len(h.received['poses']) == 1)
    sent, valid = Counter(), 1
    for i in range(FUZZ_MALFORMED):
        t = 0.001 * (i + 1)
        kind = str(rng.choice(list(REASON)))
        deliver(h, *malformed(kind, gait, rng, t))
        sent[REASON[kind]] += 1
        if i % 5 == 4:
            deliver(h, *valid_pair(gait, t))
            valid += 1
    assert h.spin_until(lambda: len(h.received['poses']) == valid, timeout=10)
    h.spin_for(0.2)
    assert len(h.received['poses']) == valid
    assert dict(h.node.health.rejected) == dict(sent)
    values = h.diagnostics()['inputs'][2]
    for reason, count in sent.items():
        assert values[f'rejected: {reason}'] == str(count)


def test_stamp_going_backwards_drops_the_odometry_pairing_until_new_odometry(demo):
    h, gait = demo
    odom, joints = valid_pair(gait, 5.0)
    h.send(odom, joints)
    _, earlier = valid_pair(gait, 1.0)
    count = len(h.received['poses'])
    deliver(h, None, earlier)
    h.spin_for(0.1)
    assert len(h.received['poses']) == count
    assert h.node.health.events['time_jump_back'] == 1
    odom, joints = valid_pair(gait, 1.01)
    assert h.send(odom, joints).header.stamp == joints.header.stamp


def test_odometry_silence_warns_after_the_timeout_and_recovers(demo):
    h, gait = demo
    h.send(*valid_pair(gait, 0.0))
    reports, t = len(h.received['diagnostics']), 0.0
    while len(h.received['diagnostics']) < reports + 2 and t < 5.0:
        t += 0.02
        h.send(None, valid_pair(gait, t)[1])
        h.spin_for(0.01)
    inputs = h.received['diagnostics'][-1].status[1]
    assert (ord(inputs.level), inputs.message) == (1, 'no odometry for longer than odom_timeout')
    reports = len(h.received['diagnostics'])
    deadline = time.monotonic() + 4.0
    while len(h.received['diagnostics']) < reports + 2 and time.monotonic() < deadline:
        h.send(*valid_pair(gait, time.monotonic()))
        h.spin_for(0.01)
    assert ord(h.received['diagnostics'][-1].status[1].level) == 0


def demo_q(gait, sample, positions) -> np.ndarray:
    """Return q: the gait's base pose with the given joint positions."""
    state = RobotState(gait.model)
    state.set_base(sample.base_pose[:3], sample.base_pose[3:], [0.0] * 3, [0.0] * 3)
    state.set_joints(gait.joint_names, positions)
    return state.q


@pytest.mark.slow
def test_a_10_khz_flood_keeps_diagnostics_flowing_and_answers_the_last_state(demo):
    h, gait = demo
    h.send(*valid_pair(gait, 0.0))
    flood, final = gait.sample(0.1).joint_positions, gait.sample(0.37).joint_positions
    plan = [list(gait.joint_names), list(flood), list(final), FLOOD_RATE, FLOOD_SECONDS]
    reports = len(h.received['diagnostics'])
    publisher = subprocess.Popen([sys.executable, str(SUPPORT_DIR / 'flood_publisher.py'),
                                  json.dumps(plan)], stdout=subprocess.PIPE, text=True)
    while publisher.poll() is None:
        h.spin_for(0.05)
        del h.received['poses'][:-1]  # the test's own copies are not the node's memory
    result = json.loads(publisher.stdout.read())
    final_stamp = tuple(result['final'])
    assert h.spin_until(lambda: (h.received['poses'][-1].header.stamp.sec,
                                 h.received['poses'][-1].header.stamp.nanosec) == final_stamp)
    assert result['sent'] > 0.5 * FLOOD_RATE * FLOOD_SECONDS, 'the flood was not a flood'
    assert len(h.received['diagnostics']) - reports >= FLOOD_SECONDS - 1
    k = WholeBodyKinematics(gait.model).update(demo_q(gait, gait.sample(0.0), final))
    got = h.received['poses'][-1].poses
    rows = [[p.position.x, p.position.y, p.position.z] for p in got]
    np.testing.assert_allclose(rows, k.link_poses()[:, :3], atol=1e-12)


def test_a_joint_publisher_restarting_with_another_subset_merges_by_name(demo):
    h, gait = demo
    h.send(*valid_pair(gait, 0.0))
    h.tester.destroy_publisher(h.pub_joints)
    h.pub_joints = h.tester.create_publisher(JointState, 'joint_states', 10)
    assert h.connected()
    names = list(gait.joint_names)
    subset = names[::-2]
    sample = gait.sample(0.0)
    moved = {name: 0.1 * (i + 1) for i, name in enumerate(subset)}
    poses = h.send(None, joint_state(subset, moved.values(), [0.0] * len(subset), 1.5))
    positions = [moved.get(name, value) for name, value in zip(names, sample.joint_positions)]
    k = WholeBodyKinematics(gait.model).update(demo_q(gait, sample, positions))
    rows = [[p.position.x, p.position.y, p.position.z] for p in poses.poses]
    np.testing.assert_allclose(rows, k.link_poses()[:, :3], atol=1e-12)
    assert h.diagnostics()['inputs'][2]['awaiting'] == ''


def chain_urdf(links: int) -> str:
    body = ['<robot name="chain">', '<link name="l0"/>']
    for i in range(1, links):
        body.append(f'<link name="l{i}"/><joint name="j{i}" type="revolute"><parent link='
                    f'"l{i - 1}"/><child link="l{i}"/><origin xyz="0 0 0.01"/><axis xyz="0 1 0"/>'
                    '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')
    return '\n'.join(body + ['</robot>'])


CHAIN = 150
"""Links of the larger model: six times the demo robot's."""


@pytest.mark.slow
def test_descriptions_replaced_by_a_larger_model_and_bad_ones_refused():
    h = Harness({})
    try:
        h.pub_description.publish(String(data=DEMO_URDF.read_text()))
        assert h.spin_until(lambda: h.received['names'])
        h.pub_description.publish(String(data=chain_urdf(CHAIN)))
        # Pinocchio's Data holds nv x nv x nv tensors: 500 joints would take 8 GB and 19 s.
        assert h.spin_until(lambda: len(h.received['names']) == 2, timeout=30)
        assert h.node.model.nv == 6 + CHAIN - 1
        joints = joint_state([f'j{i}' for i in range(1, CHAIN)], [0.1] * (CHAIN - 1),
                             [0.0] * (CHAIN - 1))
        poses = h.send(odometry([0, 0, 0, 0, 0, 0, 1], [0] * 6, 'l0'), joints)
        assert len(poses.poses) == CHAIN
        tip = poses.poses[-1].position
        expected = sum(0.01 * np.array([math.sin(0.1 * k), 0, math.cos(0.1 * k)])
                       for k in range(0, CHAIN - 1))
        assert [tip.x, tip.y, tip.z] == pytest.approx(expected, abs=1e-9)
        bad = {
            'oversized': '<robot name="big"><link name="a"/>' + ' ' * (11 << 20) + '</robot>',
            'entities': '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "x"><!ENTITY b "&a;&a;">]>'
                        '<robot name="bomb"><link name="&b;"/></robot>',
        }
        for text in bad.values():
            refused = h.node.health.events['description_rejected']
            h.pub_description.publish(String(data=text))
            assert h.spin_until(
                lambda: h.node.health.events['description_rejected'] > refused, timeout=10)
            assert h.node.model.name == 'chain'
    finally:
        h.close()


def test_a_best_effort_publisher_is_reported_until_the_qos_override_takes_it():
    refusing = Harness({'urdf_path': str(DEMO_URDF)})
    try:
        publisher = refusing.tester.create_publisher(JointState, 'joint_states', BEST_EFFORT)
        assert refusing.spin_until(
            lambda: refusing.node.health.events['incompatible_qos'] > 0, timeout=10)
        assert int(refusing.diagnostics()['inputs'][2]['event: incompatible_qos']) >= 1
        assert publisher.get_subscription_count() == 0
    finally:
        refusing.close()
    taking = Harness({'urdf_path': str(DEMO_URDF),
                      'qos_overrides./joint_states.subscription.reliability': 'best_effort'})
    try:
        publisher = taking.tester.create_publisher(JointState, 'joint_states', BEST_EFFORT)
        assert taking.spin_until(lambda: publisher.get_subscription_count() > 0, timeout=10)
        publisher.publish(joint_state(['head_yaw'], [0.3], [], 1.0))
        assert taking.spin_until(lambda: taking.node.health.joint_states.total == 1)
        assert taking.node.health.events['incompatible_qos'] == 0
    finally:
        taking.close()


class FailsOnce:
    """A listener whose first update raises, as a bug in a callback would."""

    def __init__(self):
        self.raised = False

    def __getattr__(self, name):
        return lambda *args: None

    def on_update(self, result) -> None:
        if not self.raised:
            self.raised = True
            raise RuntimeError('a bug in a callback')


def test_after_an_internal_error_the_executor_keeps_spinning_and_publishing(demo):
    h, gait = demo
    h.node.processor.add_listener(FailsOnce())
    before = len(h.received['poses'])
    h.send(*valid_pair(gait, 0.0))
    assert h.node.health.events['internal_error'] == 1
    for t in (0.01, 0.02, 0.03):
        h.send(*valid_pair(gait, t))
    assert len(h.received['poses']) == before + 4
    assert h.node.health.events['internal_error'] == 1
    assert h.diagnostics()['inputs'][2]['event: internal_error'] == '1'


def test_a_best_effort_odometry_is_taken_under_its_qos_override():
    h = Harness({'urdf_path': str(DEMO_URDF),
                 'qos_overrides./odom.subscription.reliability': 'best_effort'})
    try:
        publisher = h.tester.create_publisher(Odometry, 'odom', BEST_EFFORT)
        assert h.spin_until(lambda: publisher.get_subscription_count() > 0, timeout=10)
        gait = SteppingGait(RobotModel.from_file(DEMO_URDF))
        publisher.publish(valid_pair(gait, 0.0)[0])
        assert h.spin_until(lambda: h.node.health.odometry.total == 1)
        assert h.node.processor.state.base_known
        assert h.node.health.events['incompatible_qos'] == 0
    finally:
        h.close()


def poses_in(h, gait, seconds: float, rate: float, t0: float) -> tuple:
    """Send joint states (and odometry) at about `rate` for `seconds`: (sent, poses published)."""
    before, start = len(h.received['poses']), time.monotonic()
    sent = 0
    while time.monotonic() - start < seconds:
        odom, joints = valid_pair(gait, t0 + 0.001 * sent)
        h.pub_odom.publish(odom)
        h.pub_joints.publish(joints)
        sent += 1
        h.spin_for(1.0 / rate)
    h.spin_for(0.2)
    return sent, len(h.received['poses']) - before


def test_publish_rate_caps_the_outputs_live_and_follows_its_parameter():
    h = Harness({'urdf_path': str(DEMO_URDF), 'publish_rate': 20.0})
    try:
        assert h.connected()
        gait = SteppingGait(RobotModel.from_file(DEMO_URDF))
        h.send(*valid_pair(gait, 0.0), expect_poses=False)
        sent, published = poses_in(h, gait, 2.0, 200.0, t0=0.01)
        assert sent > 100 and 32 <= published <= 42, (sent, published, 'about 20 Hz for 2 s')
        assert h.node.set_parameters([Parameter('publish_rate', value=0.0)])[0].successful
        sent, published = poses_in(h, gait, 1.0, 50.0, t0=10.0)
        assert published == sent, 'publish_rate 0: a pose for every joint state'
    finally:
        h.close()
