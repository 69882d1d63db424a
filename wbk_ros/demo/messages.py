# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The demo robot's file and its motion as messages (no rclpy node: the recorder uses it too)."""

from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, JointState

from wbk_ros.demo.gait import GaitSample
from wbk_ros.demo.imu import IMU_FRAME, ImuSample

DEMO_URDF = 'demo_humanoid.urdf'
WRENCH_TOPICS = {'l': 'contacts/l_sole/wrench', 'r': 'contacts/r_sole/wrench'}
"""Where the node reads each sole's wrench under wrench detection."""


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
    joints.effort = sample.joint_efforts.tolist()


def imu_message() -> Imu:
    """Return the demo IMU's message: its frame, and no orientation (covariance[0] = -1)."""
    msg = Imu()
    msg.header.frame_id = IMU_FRAME
    msg.orientation_covariance[0] = -1.0
    return msg


def fill_imu(sample: ImuSample, stamp: Time, msg: Imu) -> None:
    """Write one IMU sample into its message, stamped `stamp`."""
    msg.header.stamp = stamp
    rate, force = msg.angular_velocity, msg.linear_acceleration
    rate.x, rate.y, rate.z = sample.angular_velocity.tolist()
    force.x, force.y, force.z = sample.linear_acceleration.tolist()


def sole_wrenches() -> dict:
    """Side -> the WrenchStamped of that sole's force-torque sensor (its frame is the sole)."""
    wrenches = {}
    for side in 'lr':
        wrenches[side] = WrenchStamped()
        wrenches[side].header.frame_id = f'{side}_sole'
    return wrenches


def fill_wrenches(sample: GaitSample, stamp: Time, wrenches: dict) -> None:
    """Write the soles' forces of one instant into their WrenchStamped, stamped `stamp`."""
    for side, msg in wrenches.items():
        msg.header.stamp = stamp
        force = msg.wrench.force
        force.x, force.y, force.z = sample.sole_forces[side].tolist()
