# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""`wbk_demo --record BAG`: the demo motion (and sole wrenches) as a rosbag2 bag, for wbk_bag."""

from pathlib import Path
from typing import Optional

from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from wbk_ros.bag.output.sink import TYPESTORE
from wbk_ros.core import RobotModel
from wbk_ros.demo.gait import SteppingGait
from wbk_ros.demo.messages import (
    DEMO_URDF,
    fill_messages,
    fill_wrenches,
    sole_wrenches,
    WRENCH_TOPICS,
)
from wbk_ros.resources import config_file

START_NS = 1_000_000_000_000
"""Log time and stamp of the first sample [ns]."""


def record(path: Path, duration_s: float, rate_hz: float,
           slip_step: Optional[int] = None) -> int:
    """Write `duration_s` of stepping at `rate_hz`; return the number of joint states."""
    urdf = config_file(DEMO_URDF).read_text()
    gait = SteppingGait(RobotModel.from_xml(urdf), slip_step)
    odom, joints = Odometry(), JointState(name=list(gait.joint_names))
    wrenches = sole_wrenches()
    odom.header.frame_id, odom.child_frame_id = 'odom', gait.model.root_link
    count = int(duration_s * rate_hz)
    with Writer(path, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP) as bag:
        topics = {name: bag.add_connection(name, kind, typestore=TYPESTORE) for name, kind in (
            ('/robot_description', 'std_msgs/msg/String'), ('/odom', 'nav_msgs/msg/Odometry'),
            ('/joint_states', 'sensor_msgs/msg/JointState'),
            *((f'/{topic}', 'geometry_msgs/msg/WrenchStamped')
              for topic in WRENCH_TOPICS.values()))}
        bag.write(topics['/robot_description'], START_NS, serialize_message(String(data=urdf)))
        for i in range(count):
            stamp_ns = START_NS + int(round(i * 1e9 / rate_hz))
            sec, nanosec = divmod(stamp_ns, 1_000_000_000)
            sample, stamp = gait.sample(i / rate_hz), Time(sec=sec, nanosec=nanosec)
            fill_messages(sample, stamp, odom, joints)
            fill_wrenches(sample, stamp, wrenches)
            bag.write(topics['/odom'], stamp_ns, serialize_message(odom))
            for side, topic in WRENCH_TOPICS.items():
                bag.write(topics[f'/{topic}'], stamp_ns, serialize_message(wrenches[side]))
            bag.write(topics['/joint_states'], stamp_ns, serialize_message(joints))
    return count
