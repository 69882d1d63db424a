# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The demo motion source: the demo humanoid's description, joint states, odometry, wrenches."""

from typing import Optional

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from wbk_ros.core import RobotModel
from wbk_ros.demo.gait import SteppingGait
from wbk_ros.demo.messages import (
    DEMO_URDF,
    fill_messages,
    fill_wrenches,
    sole_wrenches,
    WRENCH_TOPICS,
)
from wbk_ros.node.qos import LATCHED_QOS
from wbk_ros.resources import config_file


class DemoSource(Node):
    """Publishes stepping in place: odometry and sole wrenches, then the joint state."""

    def __init__(self, rate_hz: float = 500.0, slip_step: Optional[int] = None,
                 with_efforts: bool = True, **kwargs):
        super().__init__('wbk_demo', **kwargs)
        urdf = config_file(DEMO_URDF).read_text()
        self.gait = SteppingGait(RobotModel.from_xml(urdf), slip_step, with_efforts)
        self.pub_description = self.create_publisher(String, 'robot_description', LATCHED_QOS)
        self.pub_odom = self.create_publisher(Odometry, 'odom', 10)
        self.pub_joints = self.create_publisher(JointState, 'joint_states', 10)
        self.pub_wrenches = {side: self.create_publisher(WrenchStamped, topic, 10)
                             for side, topic in WRENCH_TOPICS.items()}
        self.msg_wrenches = sole_wrenches()
        self.pub_description.publish(String(data=urdf))
        self.msg_joints = JointState(name=list(self.gait.joint_names))
        self.msg_odom = Odometry()
        self.msg_odom.header.frame_id = 'odom'
        self.msg_odom.child_frame_id = self.gait.model.root_link
        self.start_ns = self.get_clock().now().nanoseconds
        self.create_timer(1.0 / rate_hz, self.step)

    def step(self) -> None:
        """Publish the state at the current time since start."""
        now = self.get_clock().now()
        sample = self.gait.sample((now.nanoseconds - self.start_ns) * 1e-9)
        fill_messages(sample, now.to_msg(), self.msg_odom, self.msg_joints)
        fill_wrenches(sample, now.to_msg(), self.msg_wrenches)
        self.pub_odom.publish(self.msg_odom)
        for side, publisher in self.pub_wrenches.items():
            publisher.publish(self.msg_wrenches[side])
        self.pub_joints.publish(self.msg_joints)
