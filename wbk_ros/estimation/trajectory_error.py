# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
How an estimated trajectory is judged against the truth, as odometry is.

The estimate's world is where it started: its position and yaw are arbitrary, roll and pitch
are not (gravity fixes them). So the estimate is aligned with the truth at its first pose in
position and yaw only; its tilt error stays an error, and it does not rotate the path.
"""

import math

import numpy as np
import pinocchio as pin

from wbk_ros.estimation.so3 import yaw_of


def start_alignment(true_start: pin.SE3, estimated_start: pin.SE3) -> pin.SE3:
    """Return the world transform that puts the estimate's start on the truth's: yaw and shift."""
    turn = yaw_of(true_start.rotation) - yaw_of(estimated_start.rotation)
    rotation = pin.utils.rotate('z', turn)
    return pin.SE3(rotation, true_start.translation - rotation.dot(estimated_start.translation))


def position_error(alignment: pin.SE3, estimate: pin.SE3, truth: pin.SE3) -> np.ndarray:
    """Return the aligned estimate's position minus the truth's [m]."""
    return alignment.act(estimate.translation) - truth.translation


def yaw_error(alignment: pin.SE3, estimate: pin.SE3, truth: pin.SE3) -> float:
    """Return the aligned estimate's yaw minus the truth's [rad], in (-pi, pi]."""
    difference = yaw_of(alignment.rotation.dot(estimate.rotation)) - yaw_of(truth.rotation)
    return math.remainder(difference, 2 * math.pi)
