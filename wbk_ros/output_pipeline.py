# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Everything built per model: held state, kinematics, serialized outputs, contact publishers."""

from typing import Callable, Optional

from geometry_msgs.msg import PointStamped, TwistStamped, Vector3Stamped
import numpy as np
from rclpy.node import Node
from rclpy.publisher import Publisher

from wbk_ros import conversions
from wbk_ros.core import FrameError, RobotModel, RobotState, WholeBodyKinematics
from wbk_ros.parameters import NodeConfig
from wbk_ros.serialized_message import FramedMessage, SerializedMessage, STAMP, STAMP_BYTES
from wbk_ros.topic_names import contact_twist_topic


class OutputPipeline:
    """Turns the held state into the node's output messages, patching their bytes every update."""

    def __init__(self, node: Node, model: RobotModel, config: NodeConfig):
        self.check_frames(model, config)
        self.node = node
        self.config = config
        self.state = RobotState(model, config.base_frame or None)
        self.kinematics = WholeBodyKinematics(
            model, config.links or None, config.contact_frames, config.contact_model,
            config.reference_frame)
        links, contacts = len(self.kinematics.link_names), len(config.contact_frames)
        rows = self.kinematics.contact_rows
        self.poses = FramedMessage(lambda: conversions.pose_array(links),
                                   conversions.fill_pose_array, (links, 7))
        self.com = FramedMessage(PointStamped, conversions.fill_point, (3,))
        self.com_velocity = FramedMessage(Vector3Stamped, conversions.fill_vector, (3,))
        self.residual = SerializedMessage(
            conversions.labelled_array(('contact', 'component'), (contacts, rows)),
            conversions.fill_array, (contacts, rows))
        self.jacobian = SerializedMessage(
            conversions.labelled_array(('row', 'column'), (contacts * rows, model.nv)),
            conversions.fill_array, (contacts * rows, model.nv))
        self.twists = [FramedMessage(TwistStamped, conversions.fill_twist, (6,))
                       for _ in config.contact_frames]
        self.twist_frames = (tuple(config.contact_frames) if config.reference_frame == 'LOCAL'
                             else (None,) * contacts)
        """Header frame_id of each contact twist; None means the world frame."""
        self.pub_twists = [node.create_publisher(TwistStamped, contact_twist_topic(frame), 10)
                           for frame in config.contact_frames]
        self.send = {name: raw_sender(getattr(node, name)) for name in (
            'pub_poses', 'pub_com', 'pub_com_velocity', 'pub_residual', 'pub_jacobian')}
        self.send_twists = [raw_sender(publisher) for publisher in self.pub_twists]
        self._residual_values = self.residual.values.reshape(-1)
        self._world_frame: Optional[str] = None
        """The frame the stamped outputs are laid out for; set by the first publish."""
        self.has_residual = False
        """The last update had velocities, so `residual` holds its J_c v."""

    @staticmethod
    def check_frames(model: RobotModel, config: NodeConfig) -> None:
        """Raise FrameError naming the parameter whose frame the model lacks or cannot use."""
        try:
            model.root_from_frame(config.base_frame or model.root_link)
        except FrameError as error:
            raise FrameError(f'parameter "base_frame": {error}') from None
        for parameter, role in (('links', 'link'), ('contact_frames', 'contact frame')):
            for name in getattr(config, parameter):
                try:
                    model.frame_id(name, role)
                except FrameError as error:
                    raise FrameError(f'parameter "{parameter}": {error}') from None

    @property
    def residual_norms(self) -> Optional[np.ndarray]:
        """Per-contact norm of J_c v at the last update; None when it had no velocities."""
        return np.linalg.norm(self.residual.values, axis=1) if self.has_residual else None

    def publish(self, stamp: tuple, world_frame: str, with_jacobian: bool) -> None:
        """Compute the kinematics of the held state and publish every output, stamped (s, ns)."""
        state, send = self.state, self.send
        k = self.kinematics.update(state.q, state.v if state.has_velocity else None)
        if world_frame != self._world_frame:
            self._frame_outputs(world_frame)
        stamp_bytes = STAMP.pack(*stamp)
        for buffer in self._stamped:
            buffer[STAMP_BYTES] = stamp_bytes
        poses, com = self._framed_poses, self._framed_com
        k.write_link_poses(poses.values)
        send['pub_poses'](poses.buffer)
        com.values[:] = k.com()
        send['pub_com'](com.buffer)
        if with_jacobian:
            self.jacobian.values[:] = k.contact_jacobian()
            send['pub_jacobian'](self.jacobian.buffer)
        self.has_residual = k.has_velocity
        if k.has_velocity:
            self._publish_velocities(k)

    def _publish_velocities(self, k) -> None:
        send, velocity = self.send, self._framed_com_velocity
        velocity.values[:] = k.com_velocity()
        send['pub_com_velocity'](velocity.buffer)
        self._residual_values[:] = k.contact_residual()
        send['pub_residual'](self.residual.buffer)
        for message, send_twist, twist in zip(self._framed_twists, self.send_twists,
                                              k.contact_velocities()):
            message.values[:] = twist
            send_twist(message.buffer)

    def _frame_outputs(self, world_frame: str) -> None:
        """Lay out the stamped outputs for a new world frame (contact twists in LOCAL excepted)."""
        self._framed_poses = self.poses.framed(world_frame)
        self._framed_com = self.com.framed(world_frame)
        self._framed_com_velocity = self.com_velocity.framed(world_frame)
        self._framed_twists = [message.framed(frame or world_frame)
                               for frame, message in zip(self.twist_frames, self.twists)]
        self._stamped = [message.buffer for message in (
            self._framed_poses, self._framed_com, self._framed_com_velocity,
            *self._framed_twists)]
        """The buffers whose header stamp every update rewrites."""
        self._world_frame = world_frame

    def destroy(self) -> None:
        """Remove the per-contact publishers."""
        for publisher in self.pub_twists:
            self.node.destroy_publisher(publisher)
        self.pub_twists, self.send_twists = [], []


def raw_sender(publisher: Publisher) -> Callable[[bytearray], None]:
    """
    Return the function that publishes CDR bytes on `publisher`, without rclpy's per-call checks.

    It takes bytes or a bytearray (copied as it is published), so a message's own buffer is
    sent without a copy into `bytes` first.

    `Publisher.publish(bytes)` type-checks and takes the handle's use guard on every call, half
    of its cost. The guard keeps a publisher from being destroyed while it publishes; here every
    publish and every destroy runs in the node's one mutually exclusive callback group, so they
    never overlap.
    """
    return publisher.handle.publish_raw
