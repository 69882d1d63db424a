# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Whole-body kinematics core: Pinocchio only, never rclpy.

Data flows one way: a URDF becomes a `RobotModel`; joint and base inputs become a `RobotState`
(q, v); `WholeBodyKinematics.update` turns a state into `Kinematics`, which answers queries.
"""

from wbk_ros.core.errors import (
    ConfigError,
    DuplicateNameError,
    FrameError,
    LengthMismatchError,
    ModelError,
    NoKnownJointsError,
    NonFiniteError,
    NonUnitQuaternionError,
    OutOfRangeError,
    StaleKinematicsError,
    StateError,
    VelocityUnknownError,
    WbkError,
    ZeroQuaternionError,
)
from wbk_ros.core.kinematics import Kinematics, WholeBodyKinematics
from wbk_ros.core.model import RobotModel
from wbk_ros.core.reference_frames import (
    ContactDetection,
    ContactModel,
    parse_contact_detection,
    parse_contact_model,
    parse_reference_frame,
)
from wbk_ros.core.state import JointUpdate, RobotState

__all__ = [
    'ConfigError',
    'ContactDetection',
    'ContactModel',
    'DuplicateNameError',
    'FrameError',
    'JointUpdate',
    'Kinematics',
    'LengthMismatchError',
    'ModelError',
    'NoKnownJointsError',
    'NonFiniteError',
    'NonUnitQuaternionError',
    'OutOfRangeError',
    'RobotModel',
    'RobotState',
    'StaleKinematicsError',
    'StateError',
    'VelocityUnknownError',
    'WbkError',
    'WholeBodyKinematics',
    'ZeroQuaternionError',
    'parse_contact_detection',
    'parse_contact_model',
    'parse_reference_frame',
]
