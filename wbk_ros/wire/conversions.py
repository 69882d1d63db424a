# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Message conversion: numpy into ROS messages, and message stamps into nanoseconds."""

from array import array
from typing import Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import (
    PointStamped,
    Pose,
    PoseArray,
    PoseStamped,
    TwistStamped,
    TwistWithCovarianceStamped,
    Vector3Stamped,
)
from nav_msgs.msg import Odometry
import numpy as np
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, String, UInt8MultiArray
import yaml


def stamp_ns(stamp: Time) -> int:
    """Return a message stamp in integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def pose_array(count: int) -> PoseArray:
    """Build a PoseArray of `count` poses, to be filled in place every update."""
    msg = PoseArray()
    msg.poses = [Pose() for _ in range(count)]
    return msg


def fill_pose_array(msg: PoseArray, poses: np.ndarray) -> None:
    """Write (N, 7) poses [x y z qx qy qz qw] into the PoseArray's existing Pose objects."""
    for pose, row in zip(msg.poses, poses.tolist()):
        position, orientation = pose.position, pose.orientation
        position.x, position.y, position.z = row[0], row[1], row[2]
        orientation.x, orientation.y, orientation.z, orientation.w = row[3], row[4], row[5], row[6]


def fill_pose(msg: PoseStamped, pose: np.ndarray) -> None:
    """Write [x y z qx qy qz qw] into a PoseStamped."""
    position, orientation = msg.pose.position, msg.pose.orientation
    position.x, position.y, position.z, orientation.x, orientation.y, orientation.z, \
        orientation.w = pose.tolist()


def fill_point(msg: PointStamped, point: np.ndarray) -> None:
    """Write a 3-vector into a PointStamped."""
    msg.point.x, msg.point.y, msg.point.z = point.tolist()


def fill_vector(msg: Vector3Stamped, vector: np.ndarray) -> None:
    """Write a 3-vector into a Vector3Stamped."""
    msg.vector.x, msg.vector.y, msg.vector.z = vector.tolist()


def fill_twist(msg: TwistStamped, twist: np.ndarray) -> None:
    """Write a 6-vector [linear; angular] into a TwistStamped."""
    values = twist.tolist()
    linear, angular = msg.twist.linear, msg.twist.angular
    linear.x, linear.y, linear.z = values[0], values[1], values[2]
    angular.x, angular.y, angular.z = values[3], values[4], values[5]


def fill_twist_with_covariance(msg: TwistWithCovarianceStamped, values: np.ndarray) -> None:
    """Write 42 numbers, a twist [linear; angular] then its 6 x 6 covariance, into the message."""
    twist = msg.twist.twist
    numbers = values.tolist()
    twist.linear.x, twist.linear.y, twist.linear.z = numbers[0:3]
    twist.angular.x, twist.angular.y, twist.angular.z = numbers[3:6]
    msg.twist.covariance = np.asarray(values[6:], dtype=float)


def fill_odometry(msg: Odometry, values: np.ndarray) -> None:
    """Write 85 numbers into an Odometry: pose (7), its covariance (36), twist (6), covariance."""
    numbers = values.tolist()
    pose, twist = msg.pose.pose, msg.twist.twist
    pose.position.x, pose.position.y, pose.position.z = numbers[0:3]
    (pose.orientation.x, pose.orientation.y, pose.orientation.z,
     pose.orientation.w) = numbers[3:7]
    msg.pose.covariance = np.asarray(values[7:43], dtype=float)
    twist.linear.x, twist.linear.y, twist.linear.z = numbers[43:46]
    twist.angular.x, twist.angular.y, twist.angular.z = numbers[46:49]
    msg.twist.covariance = np.asarray(values[49:], dtype=float)


def labelled_array(labels: Sequence[str], sizes: Sequence[int],
                   msg_type: type = Float64MultiArray):
    """Build a row-major MultiArray (Float64 unless told) with labelled dimensions."""
    msg = msg_type()
    strides = [int(np.prod(sizes[i:])) for i in range(len(sizes))]
    msg.layout.dim = [MultiArrayDimension(label=label, size=size, stride=stride)
                      for label, size, stride in zip(labels, sizes, strides)]
    return msg


def fill_array(msg: Float64MultiArray, values: np.ndarray) -> None:
    """Set the data of a Float64MultiArray from a numpy array (row-major)."""
    data = array('d')
    data.frombytes(np.ascontiguousarray(values, dtype=np.float64).tobytes())
    msg.data = data


def fill_bytes(msg: UInt8MultiArray, values: np.ndarray) -> None:
    """Set the data of a UInt8MultiArray from a numpy array (row-major)."""
    msg.data = np.ascontiguousarray(values, dtype=np.uint8).tobytes()


def link_names_message(names: Sequence[str]) -> String:
    """Return the link names as a YAML list, in PoseArray order."""
    return String(data=yaml.safe_dump(list(names), default_flow_style=True, width=1 << 20).strip())
