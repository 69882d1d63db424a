# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_bag --tf: the robot moving in /tf and /tf_static, its description copied."""
from geometry_msgs.msg import PoseArray
import numpy as np
import pinocchio as pin
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader
from std_msgs.msg import String
from support.bag_files import motion, read_bag, write_bag
from support.robots import robot_urdf, TALOS
from test_bag import run
from wbk_ros.bag.output import tf
from wbk_ros.bag.output.definitions import typestore
from wbk_ros.core import RobotModel
from wbk_ros.wire.tf_template import TransformsTemplate
import yaml

MODEL = RobotModel.from_file(robot_urdf(TALOS))
URDF = robot_urdf(TALOS).read_text()
TF = 'tf2_msgs/msg/TFMessage'


def se3(transform) -> pin.SE3:
    t, r = transform.translation, transform.rotation
    return pin.XYZQUATToSE3(np.array([t.x, t.y, t.z, r.x, r.y, r.z, r.w]))


def assert_tree_gives(edges: dict, names: list, published: PoseArray) -> None:
    """Require each link's chain of transforms up to `odom` to compose to its published pose."""
    for name, pose in zip(names, published.poses):
        chain, frame = pin.SE3.Identity(), name
        while frame in edges:
            parent, transform = edges[frame]
            chain, frame = transform * chain, parent
        assert frame == 'odom', (name, frame)
        p, o = pose.position, pose.orientation
        expected = pin.XYZQUATToSE3(np.array([p.x, p.y, p.z, o.x, o.y, o.z, o.w]))
        assert np.allclose(chain.homogeneous, expected.homogeneous, atol=1e-12), name


def test_tf_composes_to_the_published_link_poses(tmp_path):
    bag = write_bag(tmp_path / 'in', motion(MODEL, 300), urdf=URDF)
    assert run(bag, '-o', tmp_path / 'out', '--tf', '30', '--no-copy-inputs') == 0
    topics = read_bag(tmp_path / 'out')
    assert topics['/robot_description'][0][1] == read_bag(bag)['/robot_description'][0][1]
    statics = [typestore().deserialize_cdr(data, TF) for _, data in topics['/tf_static']]
    assert len(statics) == 1
    ticks = topics['/tf']
    assert len(ticks) == 9, len(ticks)
    poses = dict(topics['/wbk/link_poses'])
    names = yaml.safe_load(deserialize_message(topics['/wbk/link_names'][0][1], String).data)
    for log_ns, data in ticks:
        message = typestore().deserialize_cdr(data, TF)
        edges = {t.child_frame_id: (t.header.frame_id, se3(t.transform))
                 for t in [*message.transforms, *statics[0].transforms]}
        stamp = message.transforms[0].header.stamp
        published = deserialize_message(poses[log_ns], PoseArray)
        assert (stamp.sec, stamp.nanosec) == (published.header.stamp.sec,
                                              published.header.stamp.nanosec)
        assert_tree_gives(edges, names, published)


def test_tf_static_is_offered_latched_and_tf_can_be_turned_off(tmp_path):
    bag = write_bag(tmp_path / 'in', motion(MODEL, 100), urdf=URDF)
    assert run(bag, '-o', tmp_path / 'out') == 0
    with Reader(tmp_path / 'out') as reader:
        connections = {c.topic: c for c in reader.connections}
        durability = connections['/tf_static'].ext.offered_qos_profiles[0].durability
        assert durability.name == 'TRANSIENT_LOCAL'
        for connection, _, data in reader.messages(connections=[connections['/tf']]):
            message = typestore().deserialize_cdr(data, connection.msgtype)
            assert message.transforms[0].header.frame_id == 'odom'
            assert message.transforms[0].child_frame_id == 'base_link'
    assert run(bag, '-o', tmp_path / 'off', '--tf', '0') == 0
    assert '/tf' not in read_bag(tmp_path / 'off')


def test_the_compiled_joints_match_numpys_and_every_transform_is_stamped(tmp_path,
                                                                         monkeypatch):
    bag = write_bag(tmp_path / 'in', motion(MODEL, 100), urdf=URDF)
    assert run(bag, '-o', tmp_path / 'compiled', '--no-copy-inputs') == 0
    monkeypatch.setattr(tf, 'compiled_relative_poses', None)
    assert run(bag, '-o', tmp_path / 'numpy', '--no-copy-inputs') == 0
    compiled, plain = (read_bag(tmp_path / name)['/tf'] for name in ('compiled', 'numpy'))
    assert len(compiled) == len(plain) == 3
    for (log_ns, data), (plain_ns, plain_data) in zip(compiled, plain):
        got, expected = (typestore().deserialize_cdr(d, TF) for d in (data, plain_data))
        assert log_ns == plain_ns
        for a, b in zip(got.transforms, expected.transforms):
            assert (a.header.stamp.sec, a.header.stamp.nanosec) == (
                b.header.stamp.sec, b.header.stamp.nanosec) == (
                got.transforms[0].header.stamp.sec, got.transforms[0].header.stamp.nanosec)
            assert (a.header.frame_id, a.child_frame_id) == (b.header.frame_id, b.child_frame_id)
            np.testing.assert_allclose(
                [a.transform.translation.x, a.transform.translation.y,
                 a.transform.translation.z, a.transform.rotation.x, a.transform.rotation.y,
                 a.transform.rotation.z, a.transform.rotation.w],
                [b.transform.translation.x, b.transform.translation.y,
                 b.transform.translation.z, b.transform.rotation.x, b.transform.rotation.y,
                 b.transform.rotation.z, b.transform.rotation.w], rtol=0, atol=1e-15)


def test_a_template_stamps_every_transform_negative_seconds_too():
    template = TransformsTemplate([('odom', 'base_link'), ('base_link', 'torso')])
    template.stamp(-3, 4_000_000_000)
    message = typestore().deserialize_cdr(bytes(template.buffer), TF)
    assert [(t.header.stamp.sec, t.header.stamp.nanosec) for t in message.transforms] == [
        (-3, 4_000_000_000)] * 2
    assert [t.transform.rotation.w for t in message.transforms] == [1.0, 1.0]


def test_a_base_frame_that_is_not_the_root_gives_one_tree_from_the_world(tmp_path):
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message
    from support.robots import DEMO_URDF
    demo = RobotModel.from_file(DEMO_URDF)
    root_M_imu = demo.root_from_frame('imu_link')
    messages = []
    for log_ns, topic, data in motion(demo, 200):
        if topic == '/odom':
            odometry = deserialize_message(data, Odometry)
            p, o = odometry.pose.pose.position, odometry.pose.pose.orientation
            world_M_root = pin.XYZQUATToSE3(np.array([p.x, p.y, p.z, o.x, o.y, o.z, o.w]))
            x, y, z, qx, qy, qz, qw = pin.SE3ToXYZQUAT(world_M_root * root_M_imu)
            odometry.child_frame_id = 'imu_link'
            p.x, p.y, p.z, o.x, o.y, o.z, o.w = x, y, z, qx, qy, qz, qw
            odometry.twist.twist.linear.x = odometry.twist.twist.angular.z = 0.0
            data = serialize_message(odometry)
        messages.append((log_ns, topic, data))
    bag = write_bag(tmp_path / 'in', messages, urdf=DEMO_URDF.read_text())
    assert run(bag, '-o', tmp_path / 'out', '-p', 'base_frame:=imu_link', '--tf', '30') == 0
    topics = read_bag(tmp_path / 'out')
    statics = typestore().deserialize_cdr(topics['/tf_static'][0][1], TF).transforms
    poses = dict(topics['/wbk/link_poses'])
    names = yaml.safe_load(deserialize_message(topics['/wbk/link_names'][0][1], String).data)
    for log_ns, data in topics['/tf']:
        transforms = [*typestore().deserialize_cdr(data, TF).transforms, *statics]
        children = [t.child_frame_id for t in transforms]
        assert len(children) == len(set(children)), 'every frame has one parent'
        edges = {t.child_frame_id: (t.header.frame_id, se3(t.transform)) for t in transforms}
        published = deserialize_message(poses[log_ns], PoseArray)
        assert_tree_gives(edges, names, published)
