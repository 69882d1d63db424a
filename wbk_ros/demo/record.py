# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""`wbk_demo --record BAG`: the demo motion (and sole wrenches) as a rosbag2 bag, for wbk_bag."""

from pathlib import Path

from builtin_interfaces.msg import Time
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer
from std_msgs.msg import String

from wbk_ros.bag.output.definitions import typestore
from wbk_ros.core import RobotModel
from wbk_ros.demo.messages import DEMO_URDF
from wbk_ros.demo.motion import DemoMotion, MotionOptions
from wbk_ros.resources import config_file

START_NS = 1_000_000_000_000
"""Log time and stamp of the first sample [ns]."""


def type_name(kind: type) -> str:
    """Return a message class's ROS type name: package/msg/Name."""
    return f'{kind.__module__.split(".")[0]}/msg/{kind.__name__}'


def record(path: Path, duration_s: float, rate_hz: float,
           options: MotionOptions = MotionOptions()) -> int:
    """Write `duration_s` of the demo motion at `rate_hz`; return the number of joint states."""
    urdf = config_file(DEMO_URDF).read_text()
    motion = DemoMotion(RobotModel.from_xml(urdf), options)
    count = int(duration_s * rate_hz)
    with Writer(path, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP) as bag:
        topics = {f'/{topic}': bag.add_connection(f'/{topic}', type_name(kind),
                                                  typestore=typestore())
                  for topic, kind in (('robot_description', String), *motion.topics)}
        bag.write(topics['/robot_description'], START_NS, serialize_message(String(data=urdf)))
        for i in range(count):
            stamp_ns = START_NS + int(round(i * 1e9 / rate_hz))
            sec, nanosec = divmod(stamp_ns, 1_000_000_000)
            for topic, msg in motion.messages(i / rate_hz, Time(sec=sec, nanosec=nanosec)):
                bag.write(topics[f'/{topic}'], stamp_ns, serialize_message(msg))
    return count
