# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The Imu reader against rclpy's serialization."""

import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Imu
from wbk_ros.core import StateError
from wbk_ros.wire.imu import ImuReader


def imu_message(frame='imu_link', stamp=(12, 345)) -> Imu:
    msg = Imu()
    msg.header.frame_id = frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = (
        0.1, 0.2, 0.3, 0.927)
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = 0.5, -0.25, 2.0
    (msg.linear_acceleration.x, msg.linear_acceleration.y,
     msg.linear_acceleration.z) = (0.125, -0.5, 9.75)
    msg.orientation_covariance[0] = msg.linear_acceleration_covariance[8] = 7.0
    return msg


@pytest.mark.parametrize('frame', ['', 'imu', 'base_imu_link'])
def test_reader_gives_what_rclpy_serialized(frame):
    reader = ImuReader()
    for stamp in [(12, 345), (13, 0)]:
        msg = reader.read(serialize_message(imu_message(frame, stamp)))
        assert (msg.sec, msg.nanosec, msg.frame_id) == (*stamp, frame)
        assert msg.orientation == (0.1, 0.2, 0.3, 0.927)
        assert msg.angular_velocity == (0.5, -0.25, 2.0)
        assert msg.linear_acceleration == (0.125, -0.5, 9.75)


def test_a_cut_message_is_refused():
    data = serialize_message(imu_message())
    with pytest.raises(StateError):
        ImuReader().read(data[:-10])
