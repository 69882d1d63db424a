# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The outputs as data, and the Sink their bytes go to.

Topics are relative to the node (`~/` is its private namespace): the node resolves them with
rclpy, the bag tool against its namespace and node name. A Sink hands out one sender per output
so that an update costs one call per message, wherever the bytes go.
"""

from dataclasses import dataclass
from typing import Callable, Protocol

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import (
    PointStamped,
    PoseArray,
    PoseStamped,
    TwistStamped,
    TwistWithCovarianceStamped,
    Vector3Stamped,
)
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64MultiArray, String, UInt8MultiArray
from visualization_msgs.msg import MarkerArray

from wbk_ros.pipeline.encode.topic_names import topic_token

Sender = Callable[[bytearray], None]
"""Sends one message's CDR bytes (copied as they are sent: the buffer is reused)."""


@dataclass(frozen=True)
class Output:
    """One output topic: name relative to the node, message type, and whether it is latched."""

    topic: str
    msg_type: type
    latched: bool = False
    """Transient local, depth 1: the last message reaches late subscribers."""


LINK_POSES = Output('~/link_poses', PoseArray)
LINK_NAMES = Output('~/link_names', String, latched=True)
CONTACT_RESIDUAL = Output('~/contact_residual', Float64MultiArray)
CONTACT_JACOBIAN = Output('~/contact_jacobian', Float64MultiArray)
COM = Output('~/com', PointStamped)
COM_VELOCITY = Output('~/com_velocity', Vector3Stamped)
CONTACT_STATES = Output('~/contact_states', UInt8MultiArray, latched=True)
"""Latched: under `fixed` detection it is sent once, when the contact frames are set."""
CONTACT_NORMAL_FORCES = Output('~/contact_normal_forces', Float64MultiArray)
LEG_ODOMETRY = Output('~/leg_odometry', TwistWithCovarianceStamped)
ODOMETRY = Output('~/odometry', Odometry)
"""The base estimated from the IMU and the legs (base_source imu)."""
TASK_JACOBIAN = Output('~/task_jacobian', Float64MultiArray)
CONTACT_DRIFT = Output('~/contact_drift', Float64MultiArray)
TASK_DRIFT = Output('~/task_drift', Float64MultiArray)
ANGULAR_MOMENTUM = Output('~/angular_momentum', Vector3Stamped)
CENTROIDAL_MOMENTUM_MATRIX = Output('~/centroidal_momentum_matrix', Float64MultiArray)
MARKERS = Output('~/markers', MarkerArray)
DIAGNOSTICS = Output('/diagnostics', DiagnosticArray)
FIXED_OUTPUTS = (LINK_POSES, LINK_NAMES, CONTACT_RESIDUAL, CONTACT_JACOBIAN, CONTACT_STATES)
"""Outputs every model has, in the order they are opened."""
COM_OUTPUTS = (COM, COM_VELOCITY)
"""Outputs of a model with mass (a URDF without <inertial> has no centre of mass)."""


def contact_twist(frame: str) -> Output:
    """Return the twist output of one contact frame: `~/contacts/<token>/twist`."""
    return Output(f'~/contacts/{topic_token(frame)}/twist', TwistStamped)


def task_pose(frame: str) -> Output:
    """Return the pose output of one task frame: `~/tasks/<token>/pose`."""
    return Output(f'~/tasks/{topic_token(frame)}/pose', PoseStamped)


def task_twist(frame: str) -> Output:
    """Return the twist output of one task frame: `~/tasks/<token>/twist`."""
    return Output(f'~/tasks/{topic_token(frame)}/twist', TwistStamped)


class Sink(Protocol):
    """Where output bytes go: rclpy publishers in the node, a bag writer in wbk_bag."""

    def add(self, output: Output) -> Sender:
        """Make an output ready to send; return its sender."""

    def retire(self, output: Output) -> None:
        """Stop sending `output` (a contact frame that is gone)."""

    def at(self, log_ns: int) -> None:
        """Set the log time [ns] of the sends that follow; the driver calls it (the bag tool)."""
