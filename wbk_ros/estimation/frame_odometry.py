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

from wbk_ros.estimation.invariant_ekf import ContactInvariantEKF, POSITION, ROTATION, VELOCITY
from wbk_ros.estimation.so3 import skew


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
    noise variance [(rad/s)^2].
    """
    rotation, offset = imu_M_frame.rotation, imu_M_frame.translation
    world_rotation = ekf.rotation.dot(rotation)
    position = ekf.position + ekf.rotation.dot(offset)
    rate = np.asarray(gyro, dtype=float) - ekf.gyro_bias
    to_frame = rotation.T
    linear = to_frame.dot(ekf.rotation.T.dot(ekf.velocity) + np.cross(rate, offset))
    angular = to_frame.dot(rate)
    n, gyro_rows = ekf.dimension, ekf.bias_rows.start
    pose_map = np.zeros((6, n))
    pose_map[:3, POSITION] = np.eye(3)
    pose_map[:3, ROTATION] = -skew(position)
    pose_map[3:, ROTATION] = np.eye(3)
    twist_map = np.zeros((6, n))
    twist_map[:3, VELOCITY] = to_frame.dot(ekf.rotation.T)
    twist_map[:3, gyro_rows:gyro_rows + 3] = to_frame.dot(skew(offset))
    twist_map[3:, gyro_rows:gyro_rows + 3] = -to_frame
    sample = np.zeros((6, 3))
    sample[:3] = -to_frame.dot(skew(offset))
    sample[3:] = to_frame
    covariance = ekf.covariance
    pose = np.concatenate([position, pin.Quaternion(world_rotation).coeffs()])
    return FrameOdometry(pose, np.concatenate([linear, angular]),
                         pose_map.dot(covariance).dot(pose_map.T),
                         twist_map.dot(covariance).dot(twist_map.T)
                         + gyro_variance * sample.dot(sample.T))
