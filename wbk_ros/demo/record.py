# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""`wbk_demo --record BAG`: the demo motion written as a rosbag2 bag, for trying wbk_bag."""

from pathlib import Path

from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from wbk_ros.bag.sink import TYPESTORE
from wbk_ros.core import RobotModel
from wbk_ros.demo.gait import SteppingGait
from wbk_ros.demo.messages import DEMO_URDF, fill_messages
from wbk_ros.resources import config_file

START_NS = 1_000_000_000_000
"""Log time and stamp of the first sample [ns]."""


def record(path: Path, duration_s: float, rate_hz: float) -> int:
    """Write `duration_s` of stepping at `rate_hz`; return the number of joint states."""
    urdf = config_file(DEMO_URDF).read_text()
    gait = SteppingGait(RobotModel.from_xml(urdf))
    odom, joints = Odometry(), JointState(name=list(gait.joint_names))
    odom.header.frame_id, odom.child_frame_id = 'odom', gait.model.root_link
    count = int(duration_s * rate_hz)
    with Writer(path, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP) as bag:
        topics = {name: bag.add_connection(name, kind, typestore=TYPESTORE) for name, kind in (
            ('/robot_description', 'std_msgs/msg/String'), ('/odom', 'nav_msgs/msg/Odometry'),
            ('/joint_states', 'sensor_msgs/msg/JointState'))}
        bag.write(topics['/robot_description'], START_NS, serialize_message(String(data=urdf)))
        for i in range(count):
            stamp_ns = START_NS + int(round(i * 1e9 / rate_hz))
            sec, nanosec = divmod(stamp_ns, 1_000_000_000)
            fill_messages(gait.sample(i / rate_hz), Time(sec=sec, nanosec=nanosec), odom, joints)
            bag.write(topics['/odom'], stamp_ns, serialize_message(odom))
            bag.write(topics['/joint_states'], stamp_ns, serialize_message(joints))
    return count
