# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The filter's estimate as nav_msgs/Odometry carries it, for any frame fixed to the IMU.

ROS's pose covariance is over (x, y, z, rotation about the world's x, y, z), the twist's over
(linear, angular) in the frame itself. The invariant error is neither: orientation error
`xi_R` is a world-axes rotation (`R_hat = exp(xi_R) R`), but the position error of a point at
world x is `xi_p - [x]_x xi_R`, and the body velocity error is `R_hat^T xi_v`. Both maps are
linear in the error state, so the covariances are `T P T^T` with the maps below; the twist adds
the gyro's sample noise, which the angular velocity carries as measured.
"""

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from wbk_ros.estimation.invariant_ekf import ContactInvariantEKF, POSITION, ROTATION
from wbk_ros.estimation.so3 import skew

try:
    from wbk_ros.estimation import _invariant_ekf
except ImportError:
    _invariant_ekf = None

ODOMETRY_VALUES = 85
"""Pose (7), its covariance (36), twist (6), its covariance (36): nav_msgs/Odometry's numbers."""


def placement_values(placement: pin.SE3) -> np.ndarray:
    """Return a placement as the compiled helper takes it: R row-major, then t."""
    return np.concatenate((placement.rotation.reshape(-1), placement.translation))


def odometry_values(ekf: ContactInvariantEKF, gyro: np.ndarray, placement: np.ndarray,
                    gyro_variance: float, out: np.ndarray) -> np.ndarray:
    """
    Write frame_odometry's numbers into `out` (85) in the order Odometry holds them.

    `placement` is imu_M_frame as placement_values gives it.
    """
    if _invariant_ekf is not None:
        _invariant_ekf.odometry(ekf.state, ekf.covariance, gyro, placement, gyro_variance, out)
        return out
    imu_M_frame = pin.SE3(placement[:9].reshape(3, 3), placement[9:])
    odometry = frame_odometry(ekf, gyro, imu_M_frame, gyro_variance)
    out[:7], out[7:43] = odometry.pose, odometry.pose_covariance.reshape(-1)
    out[43:49], out[49:] = odometry.twist, odometry.twist_covariance.reshape(-1)
    return out


class FrameOdometry(NamedTuple):
    """A frame's pose in the world and twist in itself, each with its ROS-convention covariance."""

    pose: np.ndarray
    """[x y z qx qy qz qw]."""
    twist: np.ndarray
    """[linear; angular] expressed in the frame."""
    pose_covariance: np.ndarray
    twist_covariance: np.ndarray


def frame_odometry(ekf: ContactInvariantEKF, gyro: np.ndarray, imu_M_frame: pin.SE3,
                   gyro_variance: float) -> FrameOdometry:
    """
    Return the odometry of a frame placed at `imu_M_frame` on the IMU.

    `gyro` is the last rate sample [rad/s] in the IMU frame, `gyro_variance` its per-sample
    noise variance [(rad/s)^2]. Only the blocks of P the maps read are taken: (R, v, p) for the
    pose, (v, b_g) for the twist.
    """
    rotation, offset = imu_M_frame.rotation, imu_M_frame.translation
    imu_rotation = ekf.rotation
    position = ekf.position + imu_rotation.dot(offset)
    rate = gyro - ekf.gyro_bias
    to_frame = rotation.T
    offset_cross = skew(offset)
    linear = to_frame.dot(imu_rotation.T.dot(ekf.velocity) - offset_cross.dot(rate))
    pose_map = np.zeros((6, 9))
    pose_map[:3, POSITION] = np.eye(3)
    pose_map[:3, ROTATION] = -skew(position)
    pose_map[3:, ROTATION] = np.eye(3)
    twist_map = np.zeros((6, 6))
    twist_map[:3, :3] = to_frame.dot(imu_rotation.T)
    lever = to_frame.dot(offset_cross)
    twist_map[:3, 3:] = lever
    twist_map[3:, 3:] = -to_frame
    sample = np.vstack((-lever, to_frame))
    covariance = ekf.covariance
    gyro_rows = ekf.bias_rows.start
    rows = (3, 4, 5, gyro_rows, gyro_rows + 1, gyro_rows + 2)
    twist_block = covariance[np.ix_(rows, rows)]
    quaternion = pin.Quaternion(imu_rotation.dot(rotation)).coeffs()
    pose = np.concatenate((position, quaternion if quaternion[3] >= 0 else -quaternion))
    return FrameOdometry(pose, np.concatenate((linear, to_frame.dot(rate))),
                         pose_map.dot(covariance[:9, :9]).dot(pose_map.T),
                         twist_map.dot(twist_block).dot(twist_map.T)
                         + gyro_variance * sample.dot(sample.T))
