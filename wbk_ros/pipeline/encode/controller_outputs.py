# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The opt-in outputs a whole-body controller reads.

Task frame poses, twists and their stacked Jacobian, the drift `Jdot v` of contacts and tasks,
and the centroidal momentum.

Each is laid out as CDR once (wire.templates) and only patched per update; none exists unless
its parameter asks for it, so the default update costs nothing here.
"""

from typing import Optional

from geometry_msgs.msg import PoseStamped, TwistStamped, Vector3Stamped
import pinocchio as pin

from wbk_ros.core import Kinematics, WholeBodyKinematics
from wbk_ros.pipeline.encode import outputs
from wbk_ros.pipeline.encode.outputs import Sink
from wbk_ros.wire import conversions
from wbk_ros.wire.templates import FramedMessage, SerializedMessage


class ControllerOutputs:
    """Task frames, drift and momentum of one kinematics set-up, sent after the fixed outputs."""

    def __init__(self, kinematics: WholeBodyKinematics, sink: Sink, with_jacobian: bool,
                 with_drift: bool, with_momentum: bool):
        tasks, contacts = kinematics.task_frames, kinematics.contact_frames
        nv, rows = kinematics.model.nv, kinematics.contact_rows
        self.with_drift, self.with_momentum = with_drift, with_momentum
        self.opened: list = []
        local = kinematics.reference_frame == pin.ReferenceFrame.LOCAL
        self._twist_frames = tasks if local else (None,) * len(tasks)
        """Header frame_id of each task twist; None means the world frame."""
        self._poses = [FramedMessage(PoseStamped, conversions.fill_pose, (7,)) for _ in tasks]
        self._twists = [FramedMessage(TwistStamped, conversions.fill_twist, (6,)) for _ in tasks]
        self._send_poses = [self._open(sink, outputs.task_pose(frame)) for frame in tasks]
        self._send_twists = [self._open(sink, outputs.task_twist(frame)) for frame in tasks]
        self.jacobian = self._array(sink, outputs.TASK_JACOBIAN, ('row', 'column'),
                                    (6 * len(tasks), nv), with_jacobian and tasks)
        self.contact_drift = self._array(sink, outputs.CONTACT_DRIFT, ('contact', 'component'),
                                         (len(contacts), rows), with_drift and contacts)
        self.task_drift = self._array(sink, outputs.TASK_DRIFT, ('task', 'component'),
                                      (len(tasks), 6), with_drift and tasks)
        self.momentum_matrix = self._array(sink, outputs.CENTROIDAL_MOMENTUM_MATRIX,
                                           ('row', 'column'), (6, nv),
                                           with_momentum and with_jacobian)
        self._angular = FramedMessage(Vector3Stamped, conversions.fill_vector, (3,))
        self._send_angular = (self._open(sink, outputs.ANGULAR_MOMENTUM) if with_momentum
                              else None)
        self._world_frame: Optional[str] = None

    def _open(self, sink: Sink, output: outputs.Output):
        self.opened.append(output)
        return sink.add(output)

    def _array(self, sink: Sink, output: outputs.Output, labels: tuple, shape: tuple,
               wanted) -> Optional[tuple]:
        """(message, sender) of a labelled Float64MultiArray output, if `wanted`."""
        if not wanted:
            return None
        message = SerializedMessage(conversions.labelled_array(labels, shape),
                                    conversions.fill_array, shape)
        return message, self._open(sink, output)

    def send(self, k: Kinematics, stamp: tuple, world_frame: str) -> None:
        """Write and send this update's outputs, stamped (sec, nanosec)."""
        if world_frame != self._world_frame:
            self._framed_poses = [pose.frame(world_frame) for pose in self._poses]
            self._framed_twists = [twist.frame(frame or world_frame) for frame, twist in
                                   zip(self._twist_frames, self._twists)]
            self._framed_angular = self._angular.frame(world_frame)
            self._world_frame = world_frame
        if self._send_poses:
            self._send_tasks(k, stamp)
        if self.jacobian is not None:
            message, send = self.jacobian
            message.values[:] = k.task_jacobian()
            send(message.buffer)
        if not k.has_velocity:
            return
        if self.contact_drift is not None:
            self._send_array(self.contact_drift, k.contact_drift())
        if self.task_drift is not None:
            self._send_array(self.task_drift, k.task_drift())
        if self._send_angular is not None:
            angular = self._framed_angular
            angular.stamp(*stamp)
            angular.values[:] = k.centroidal_momentum()[3:]
            self._send_angular(angular.buffer)
        if self.momentum_matrix is not None:
            self._send_array(self.momentum_matrix, k.centroidal_momentum_matrix())

    def _send_tasks(self, k: Kinematics, stamp: tuple) -> None:
        for message, send, pose in zip(self._framed_poses, self._send_poses, k.task_poses()):
            message.stamp(*stamp)
            message.values[:] = pose
            send(message.buffer)
        if not k.has_velocity:
            return
        for message, send, twist in zip(self._framed_twists, self._send_twists,
                                        k.task_velocities()):
            message.stamp(*stamp)
            message.values[:] = twist
            send(message.buffer)

    @staticmethod
    def _send_array(array: tuple, values) -> None:
        message, send = array
        message.values.reshape(-1)[:] = values.reshape(-1)
        send(message.buffer)
