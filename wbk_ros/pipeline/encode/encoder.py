# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The output messages of one configuration, kept as CDR bytes: each result copied into them."""

from typing import Optional

from geometry_msgs.msg import (
    PointStamped,
    TwistStamped,
    TwistWithCovarianceStamped,
    Vector3Stamped,
)
from nav_msgs.msg import Odometry
import pinocchio as pin
from rclpy.serialization import serialize_message
from std_msgs.msg import UInt8MultiArray

from wbk_ros.core import Kinematics
from wbk_ros.pipeline.config.parameters import Config
from wbk_ros.pipeline.encode import outputs
from wbk_ros.pipeline.encode.controller_outputs import ControllerOutputs
from wbk_ros.pipeline.encode.markers import MarkerOutput
from wbk_ros.pipeline.encode.outputs import Sink
from wbk_ros.pipeline.estimate.estimator import Estimator
from wbk_ros.pipeline.estimate.result import UpdateResult
from wbk_ros.wire import conversions
from wbk_ros.wire.templates import FramedMessage, SerializedMessage, stamp_messages


class OutputEncoder:
    """
    Copies each UpdateResult into the output messages and sends them.

    Lives as long as its estimator's configuration; the world frame may change under it (the
    stamped outputs are laid out again).
    """

    def __init__(self, estimator: Estimator, sink: Sink, config: Config):
        kinematics = estimator.kinematics
        self.with_jacobian = with_jacobian = config.publish_jacobians
        self.measures_forces = estimator.stance.measures_forces
        self.with_leg_odometry = estimator.contacts.with_leg_odometry
        self._sink = sink
        links, contacts = len(kinematics.link_names), len(kinematics.contact_frames)
        rows, nv = kinematics.contact_rows, kinematics.model.nv
        self.poses = FramedMessage(lambda: conversions.pose_array(links),
                                   conversions.fill_pose_array, (links, 7))
        self.com = FramedMessage(PointStamped, conversions.fill_point, (3,))
        self.com_velocity = FramedMessage(Vector3Stamped, conversions.fill_vector, (3,))
        self.residual = SerializedMessage(
            conversions.labelled_array(('contact', 'component'), (contacts, rows)),
            conversions.fill_array, (contacts, rows))
        self.jacobian = SerializedMessage(
            conversions.labelled_array(('row', 'column'), (contacts * rows, nv)),
            conversions.fill_array, (contacts * rows, nv))
        self.twists = [FramedMessage(TwistStamped, conversions.fill_twist, (6,))
                       for _ in kinematics.contact_frames]
        local = kinematics.reference_frame == pin.ReferenceFrame.LOCAL
        self.twist_frames = (kinematics.contact_frames if local else (None,) * contacts)
        """Header frame_id of each contact twist; None means the world frame."""
        self.twist_outputs = [outputs.contact_twist(frame) for frame in kinematics.contact_frames]
        self.with_com = kinematics.model.mass > 0
        """The model has mass: the CoM outputs are sent."""
        com_outputs = outputs.COM_OUTPUTS if self.with_com else ()
        send = {output: sink.add(output) for output in (*outputs.FIXED_OUTPUTS, *com_outputs)}
        self._send_poses = send[outputs.LINK_POSES]
        self._send_com, self._send_com_velocity = (send.get(output) for output in
                                                   outputs.COM_OUTPUTS)
        self._send_residual = send[outputs.CONTACT_RESIDUAL]
        self._send_jacobian = send[outputs.CONTACT_JACOBIAN]
        """Senders bound once: an Output key hashes its fields on every lookup."""
        self.send_twists = [sink.add(output) for output in self.twist_outputs]
        self.states = SerializedMessage(
            conversions.labelled_array(('contact',), (contacts,), UInt8MultiArray),
            conversions.fill_bytes, (contacts,))
        self._send_states = send[outputs.CONTACT_STATES]
        self.optional_outputs = [*com_outputs, *self._contact_outputs(sink, contacts)]
        """Outputs only some settings have; retired when a successor has them no more."""
        self.controller = self.markers = None
        """Task, drift and momentum outputs, and the markers: None unless asked for."""
        if kinematics.task_frames or config.publish_drift or config.publish_momentum:
            self.controller = ControllerOutputs(kinematics, sink, with_jacobian,
                                                config.publish_drift, config.publish_momentum)
            self.optional_outputs += self.controller.opened
        if config.markers_rate > 0:
            self.markers = MarkerOutput(sink, config.markers_rate, kinematics, self.with_com)
            self.optional_outputs.append(outputs.MARKERS)
        self._send_odometry = None
        if config.base_source == 'imu':
            self._send_odometry = sink.add(outputs.ODOMETRY)
            self.optional_outputs.append(outputs.ODOMETRY)
        self._odometry_frames = self._odometry = None
        """(world, base) frames the ~/odometry message is laid out for, and the message."""
        self._residual_values = self.residual.values.reshape(-1)
        self._world_frame: Optional[str] = None
        """The frame the stamped outputs are laid out for; set by the first update."""
        send[outputs.LINK_NAMES](
            serialize_message(conversions.link_names_message(kinematics.link_names)))
        self.states.values[:] = estimator.stance.states
        if not self.measures_forces:
            self._send_states(self.states.buffer)

    def _contact_outputs(self, sink: Sink, contacts: int) -> list:
        """Open the normal-force and leg-odometry outputs where the estimator computes them."""
        opened = []
        if self.measures_forces:
            self.forces = SerializedMessage(
                conversions.labelled_array(('contact',), (contacts,)), conversions.fill_array,
                (contacts,))
            self._send_forces = sink.add(outputs.CONTACT_NORMAL_FORCES)
            opened.append(outputs.CONTACT_NORMAL_FORCES)
        if self.with_leg_odometry:
            self.leg_odometry = FramedMessage(TwistWithCovarianceStamped,
                                              conversions.fill_twist_with_covariance, (42,))
            self._send_leg = sink.add(outputs.LEG_ODOMETRY)
            opened.append(outputs.LEG_ODOMETRY)
        return opened

    def send_link_poses(self, k: Kinematics, stamp: tuple, world_frame: str) -> None:
        """
        Stamp and send the link poses of `k`, the update's kinematics.

        The poses go out as soon as the forward pass gives them, before the contacts are
        judged: the first output waits for nothing it does not need.
        """
        if world_frame != self._world_frame:
            self._frame_outputs(world_frame)
        self._framed_poses.stamp(*stamp)
        k.write_link_poses(self._framed_poses.values)
        self._send_poses(self._framed_poses.buffer)

    def send(self, result: UpdateResult, world_frame: str, base_frame: str) -> None:
        """
        Copy `result` into the outputs and send them (leg odometry in `base_frame`).

        With the base known, send_link_poses() has sent the poses of the same kinematics.
        Every other number is written before the next message is sent, and the messages then
        go out in one loop: the transport's code runs back to back, as warm as in a bare relay.
        """
        if result.with_base:
            k = result.kinematics
            stamp_messages(self._stamped, *result.stamp)
            if self.with_com:
                self._framed_com.values[:] = k.com()
            if self.with_jacobian:
                self.jacobian.values[:] = k.contact_jacobian()
            if k.has_velocity:
                self._write_velocities(k)
            if self.measures_forces:
                self.states.values[:] = result.contact_states
                self.forces.values[:] = result.normal_forces
            for send, buffer in self._batches[k.has_velocity]:
                send(buffer)
            if self.controller is not None:
                self.controller.send(k, result.stamp, world_frame)
            if self.markers is not None and self.markers.due(result.received_ns):
                self.markers.send(result, world_frame)
            if self._send_odometry is not None and result.base_odometry is not None:
                self._send_base_odometry(result, world_frame, base_frame)
        if self.with_leg_odometry:
            self._send_leg_odometry(result, base_frame)

    def _send_leg_odometry(self, result: UpdateResult, base_frame: str) -> None:
        """Send the result's leg odometry, if it has one."""
        leg = result.leg_odometry
        if leg is None:
            return
        message = self.leg_odometry.frame(base_frame)
        message.values[:6] = leg.twist
        message.values[6:] = leg.covariance.reshape(-1)
        message.stamp(*result.stamp)
        self._send_leg(message.buffer)

    def _send_base_odometry(self, result: UpdateResult, world_frame: str,
                            base_frame: str) -> None:
        """Send the estimated base as ~/odometry: pose in the world, twist in base_frame."""
        if self._odometry_frames != (world_frame, base_frame):
            prototype = Odometry(child_frame_id=base_frame)
            prototype.header.frame_id = world_frame
            self._odometry = SerializedMessage(prototype, conversions.fill_odometry, (85,))
            self._odometry_frames = (world_frame, base_frame)
        message = self._odometry
        message.values[:] = result.base_odometry
        message.stamp(*result.stamp)
        self._send_odometry(message.buffer)

    def _write_velocities(self, k) -> None:
        if self.with_com:
            self._framed_com_velocity.values[:] = k.com_velocity()
        self._residual_values[:] = k.contact_residual()
        for message, twist in zip(self._framed_twists, k.contact_velocities()):
            message.values[:] = twist

    def _frame_outputs(self, world_frame: str) -> None:
        """Lay out the stamped outputs for a new world frame (contact twists in LOCAL excepted)."""
        self._framed_poses = self.poses.frame(world_frame)
        self._framed_com = self.com.frame(world_frame)
        self._framed_com_velocity = self.com_velocity.frame(world_frame)
        self._framed_twists = [message.frame(frame or world_frame)
                               for frame, message in zip(self.twist_frames, self.twists)]
        self._stamped = [self._framed_com, self._framed_com_velocity, *self._framed_twists]
        """The messages but the poses whose header stamp every update rewrites."""
        self._batches = (self._batch(False), self._batch(True))
        """(sender, bytes) of the per-update messages after the poses, without and with v."""
        self._world_frame = world_frame

    def _batch(self, with_velocity: bool) -> tuple:
        """Return (sender, bytes) of the per-update messages after the link poses, in order."""
        batch = []
        if self.with_com:
            batch.append((self._send_com, self._framed_com.buffer))
        if self.with_jacobian:
            batch.append((self._send_jacobian, self.jacobian.buffer))
        if with_velocity:
            if self.with_com:
                batch.append((self._send_com_velocity, self._framed_com_velocity.buffer))
            batch.append((self._send_residual, self.residual.buffer))
            batch += [(send, message.buffer)
                      for send, message in zip(self.send_twists, self._framed_twists)]
        if self.measures_forces:
            batch += [(self._send_states, self.states.buffer),
                      (self._send_forces, self.forces.buffer)]
        return tuple(batch)

    @property
    def own_outputs(self) -> tuple:
        """Return the outputs of this set-up's frames and settings (the fixed ones aside)."""
        return (*self.twist_outputs, *self.optional_outputs)

    def retire(self, keep: tuple = ()) -> None:
        """Retire this set-up's own outputs, except those in `keep` (a successor's)."""
        for output in self.own_outputs:
            if output not in keep:
                self._sink.retire(output)
