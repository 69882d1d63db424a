# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_bag on a bag with an IMU and no odometry: the same estimator, the node's bytes."""

from geometry_msgs.msg import PoseArray, WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu, JointState
from support.bag_files import read_bag
from support.harness import Harness
from support.robots import DEMO_URDF
from wbk_ros.bag.cli import main as wbk_bag
from wbk_ros.bag.output.definitions import typestore
from wbk_ros.demo.motion import MotionOptions
from wbk_ros.demo.record import record

SECONDS, RATE = 3.0, 200.0
WALKING = MotionOptions(walk=True, imu=True, odometry=False, joint_velocities=False,
                        position_noise=1e-3, with_efforts=False)
PARAMETERS = ['-p', 'contact_frames:=[l_sole, r_sole]', '-p', 'markers_rate:=0.0']


@pytest.fixture(scope='module')
def imu_bag(tmp_path_factory):
    """Record the demo walking: IMU, sole wrenches, joint positions; no odometry."""
    path = tmp_path_factory.mktemp('imu') / 'walk'
    record(path, SECONDS, RATE, WALKING)
    return path


@pytest.fixture(scope='module')
def processed(imu_bag, tmp_path_factory):
    """wbk_bag's output of the IMU bag, with /tf, and what it said."""
    out = tmp_path_factory.mktemp('out') / 'out'
    code = wbk_bag([str(imu_bag), '-o', str(out), '--urdf', str(DEMO_URDF), *PARAMETERS,
                    '--tf', '1000'])
    return code, read_bag(out)


def test_a_bag_with_an_imu_and_no_odometry_takes_the_imu_and_says_so(imu_bag, tmp_path, capsys):
    code = wbk_bag([str(imu_bag), '-o', str(tmp_path / 'out'), '--urdf', str(DEMO_URDF),
                    *PARAMETERS])
    assert code == 0
    err = capsys.readouterr().err
    assert 'base_source: imu (the bag has /imu and no /odom' in err
    topics = read_bag(tmp_path / 'out')
    joint_states = len(topics['/joint_states'])
    assert len(topics['/wbk/odometry']) == joint_states
    assert len(topics['/wbk/link_poses']) == joint_states


def test_tf_carries_the_estimated_base(processed):
    code, topics = processed
    assert code == 0
    estimates = [deserialize_message(data, Odometry) for _, data in topics['/wbk/odometry']]
    by_stamp = {(m.header.stamp.sec, m.header.stamp.nanosec): m for m in estimates}
    checked = 0
    for _, data in topics['/tf']:
        for transform in typestore().deserialize_cdr(data, 'tf2_msgs/msg/TFMessage').transforms:
            if transform.child_frame_id != 'base_link':
                continue
            stamp = (transform.header.stamp.sec, transform.header.stamp.nanosec)
            if stamp not in by_stamp:
                continue
            assert transform.header.frame_id == 'odom'
            pose = by_stamp[stamp].pose.pose
            t = transform.transform.translation
            assert np.allclose((t.x, t.y, t.z), (pose.position.x, pose.position.y,
                                                 pose.position.z), atol=1e-12)
            checked += 1
    assert checked > 0.9 * SECONDS * RATE


def test_the_estimate_follows_the_walk(processed):
    _, topics = processed
    estimates = [deserialize_message(data, Odometry) for _, data in topics['/wbk/odometry']]
    first, last = estimates[0].pose.pose.position, estimates[-1].pose.pose.position
    travelled = np.hypot(last.x - first.x, last.y - first.y)
    assert travelled > 0.6


def test_node_and_wbk_bag_give_the_same_bytes(imu_bag, processed):
    _, topics = processed
    inputs = read_bag(imu_bag)
    read = ('/imu', '/joint_states', '/contacts/l_sole/wrench', '/contacts/r_sole/wrench')
    order = sorted((log_ns, topic, data) for topic in read for log_ns, data in inputs[topic])
    h = Harness({'urdf_path': str(DEMO_URDF), 'contact_frames': ['l_sole', 'r_sole'],
                 'contact_detection': 'wrench', 'base_source': 'imu', 'markers_rate': 0.0})
    try:
        received = {name: [] for name in ('odometry', 'link_poses')}
        for name, kind in (('odometry', Odometry), ('link_poses', PoseArray)):
            h.tester.create_subscription(kind, f'wbk/{name}', received[name].append,
                                         QoSProfile(depth=10000), raw=True)
        wrenches = {topic: h.tester.create_publisher(WrenchStamped, topic[1:], 10)
                    for topic in ('/contacts/l_sole/wrench', '/contacts/r_sole/wrench')}
        assert h.connected()
        assert h.spin_until(lambda: all(p.get_subscription_count() for p in wrenches.values())
                            and h.pub_imu.get_subscription_count())
        health = h.node.health
        for _, topic, data in order:
            if topic == '/imu':
                h.deliver(h.pub_imu, deserialize_message(data, Imu), 'imu')
            elif topic == '/joint_states':
                h.deliver(h.pub_joints, deserialize_message(data, JointState), 'joints')
            else:
                before = health.wrenches.total
                wrenches[topic].publish(deserialize_message(data, WrenchStamped))
                assert h.spin_until(lambda: health.wrenches.total > before)
        assert h.spin_until(lambda: len(received['link_poses']) >= len(inputs['/joint_states']))
        h.spin_for(0.2)
    finally:
        h.close()
    assert [data for _, data in topics['/wbk/odometry']] == received['odometry']
    assert [data for _, data in topics['/wbk/link_poses']] == received['link_poses']
