# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""sensor_msgs/Imu read from its CDR bytes: stamp, frame, orientation, rate, specific force."""

import struct
from typing import NamedTuple

from wbk_ros.wire.cdr import HeaderFrame, STAMP, STAMP_OFFSET

IMU_VALUES = struct.Struct('<4d72x3d72x3d')
"""Orientation, its covariance (skipped), angular velocity, its covariance (skipped), linear
acceleration: one block after the frame; the last covariance is not read."""
TRAILING_BYTES = IMU_VALUES.size + 72


class ImuMessage(NamedTuple):
    """The fields of a sensor_msgs/Imu the filter uses, in the message's `frame_id`."""

    sec: int
    nanosec: int
    frame_id: str
    orientation: tuple
    """[qx, qy, qz, qw] of frame_id in the sensor's reference frame (used only if asked)."""
    angular_velocity: tuple
    """[rad/s] in frame_id."""
    linear_acceleration: tuple
    """Specific force [m/s^2] in frame_id: +g up at rest."""


class ImuReader:
    """Reads Imu bytes; the frame is found again where the last message had it."""

    def __init__(self):
        self._frame = HeaderFrame('Imu')

    def read(self, data: bytes) -> ImuMessage:
        """Return the stamp, frame and measurements of a serialized Imu."""
        frame = self._frame
        frame.locate(data, TRAILING_BYTES)
        values = IMU_VALUES.unpack_from(data, frame.values_at)
        sec, nanosec = STAMP.unpack_from(data, STAMP_OFFSET)
        return ImuMessage(sec, nanosec, frame.frame_id, values[:4], values[4:7], values[7:])
