# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The demo robot's file and its motion as messages (no rclpy node: the recorder uses it too)."""

from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from wbk_ros.demo.gait import GaitSample

DEMO_URDF = 'demo_humanoid.urdf'


def fill_messages(sample: GaitSample, stamp: Time, odom: Odometry, joints: JointState) -> None:
    """Write one instant of the gait into its Odometry and JointState, both stamped `stamp`."""
    odom.header.stamp = stamp
    pose, twist = odom.pose.pose, odom.twist.twist
    x, y, z, qx, qy, qz, qw = sample.base_pose.tolist()
    pose.position.x, pose.position.y, pose.position.z = x, y, z
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = \
        qx, qy, qz, qw
    vx, vy, vz, wx, wy, wz = sample.base_twist.tolist()
    twist.linear.x, twist.linear.y, twist.linear.z = vx, vy, vz
    twist.angular.x, twist.angular.y, twist.angular.z = wx, wy, wz
    joints.header.stamp = stamp
    joints.position = sample.joint_positions.tolist()
    joints.velocity = sample.joint_velocities.tolist()
