# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The demo motion source: the demo humanoid's description, joint states, odometry, wrenches."""

from collections import deque
from typing import Optional

import numpy as np
from rclpy.node import Node
from std_msgs.msg import String

from wbk_ros.core import RobotModel
from wbk_ros.demo.messages import DEMO_URDF
from wbk_ros.demo.motion import DemoMotion, MotionOptions
from wbk_ros.node.qos import LATCHED_QOS
from wbk_ros.resources import config_file

TRUTH_KEPT = 2000
"""True base poses remembered, by stamp, for a status line to compare an estimate with."""


class DemoSource(Node):
    """Publishes the demo motion: IMU, odometry and sole wrenches, then the joint state."""

    def __init__(self, rate_hz: float = 500.0, options: MotionOptions = MotionOptions(),
                 **kwargs):
        super().__init__('wbk_demo', **kwargs)
        urdf = config_file(DEMO_URDF).read_text()
        self.motion = DemoMotion(RobotModel.from_xml(urdf), options)
        self.gait = self.motion.gait
        self.pub_description = self.create_publisher(String, 'robot_description', LATCHED_QOS)
        self.publishers_by_topic = {topic: self.create_publisher(kind, topic, 10)
                                    for topic, kind in self.motion.topics}
        self.pub_description.publish(String(data=urdf))
        self.start_ns = self.get_clock().now().nanoseconds
        self._truth: deque = deque(maxlen=TRUTH_KEPT)
        self.distance = 0.0
        """Metres the base has travelled."""
        self.create_timer(1.0 / rate_hz, self.step)

    def truth(self, stamp_ns: int) -> Optional[tuple]:
        """Return (true base pose [x y z qx qy qz qw], distance walked) of an instant's stamp."""
        for stamp, pose, distance in reversed(self._truth):
            if stamp == stamp_ns:
                return pose, distance
        return None

    def step(self) -> None:
        """Publish the state at the current time since start."""
        now = self.get_clock().now()
        t = (now.nanoseconds - self.start_ns) * 1e-9
        messages = self.motion.messages(t, now.to_msg())
        pose = self.motion.last.base_pose.copy()
        if self._truth:
            self.distance += float(np.linalg.norm(pose[:3] - self._truth[-1][1][:3]))
        self._truth.append((now.nanoseconds, pose, self.distance))
        for topic, msg in messages:
            self.publishers_by_topic[topic].publish(msg)
