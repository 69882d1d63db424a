# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Everything built per model: held state, kinematics, prebuilt messages, contact publishers."""

from typing import Optional

from geometry_msgs.msg import PointStamped, TwistStamped, Vector3Stamped
import numpy as np
from rclpy.node import Node

from wbk_ros import conversions
from wbk_ros.core import FrameError, RobotModel, RobotState, WholeBodyKinematics
from wbk_ros.parameters import NodeConfig
from wbk_ros.topic_names import contact_twist_topic


class OutputPipeline:
    """Turns the held state into the node's output messages, reusing them every update."""

    def __init__(self, node: Node, model: RobotModel, config: NodeConfig):
        self.check_frames(model, config)
        self.node = node
        self.config = config
        self.state = RobotState(model, config.base_frame or None)
        self.kinematics = WholeBodyKinematics(
            model, config.links or None, config.contact_frames, config.contact_model,
            config.reference_frame)
        contacts, rows = len(config.contact_frames), self.kinematics.contact_rows
        self.msg_poses = conversions.pose_array(len(self.kinematics.link_names))
        self.msg_com = PointStamped()
        self.msg_com_velocity = Vector3Stamped()
        self.msg_residual = conversions.labelled_array(('contact', 'component'), (contacts, rows))
        self.msg_jacobian = conversions.labelled_array(
            ('row', 'column'), (contacts * rows, model.nv))
        self.msg_twists = [TwistStamped() for _ in config.contact_frames]
        self.twist_frame_is_contact = config.reference_frame == 'LOCAL'
        self.pub_twists = [node.create_publisher(TwistStamped, contact_twist_topic(frame), 10)
                           for frame in config.contact_frames]
        self.residual_norms: Optional[np.ndarray] = None
        """Per-contact norm of J_c v at the last update; None when it had no velocities."""

    @staticmethod
    def check_frames(model: RobotModel, config: NodeConfig) -> None:
        """Raise FrameError naming the parameter whose frame the model lacks or cannot use."""
        try:
            model.root_from_frame(config.base_frame or model.root_link)
        except FrameError as error:
            raise FrameError(f'parameter "base_frame": {error}') from None
        for parameter in ('links', 'contact_frames'):
            for name in getattr(config, parameter):
                try:
                    model.frame_id(name)
                except FrameError as error:
                    raise FrameError(f'parameter "{parameter}": {error}') from None

    def publish(self, stamp, world_frame: str, with_jacobian: bool) -> None:
        """Compute the kinematics of the held state and publish every output."""
        node, state = self.node, self.state
        k = self.kinematics.update(state.q, state.v if state.has_velocity else None)
        poses = self.msg_poses
        poses.header.stamp, poses.header.frame_id = stamp, world_frame
        conversions.fill_pose_array(poses, k.link_poses())
        node.pub_poses.publish(poses)
        com = self.msg_com
        com.header.stamp, com.header.frame_id = stamp, world_frame
        com.point.x, com.point.y, com.point.z = k.com().tolist()
        node.pub_com.publish(com)
        if with_jacobian:
            conversions.fill_array(self.msg_jacobian, k.contact_jacobian())
            node.pub_jacobian.publish(self.msg_jacobian)
        if not k.has_velocity:
            self.residual_norms = None
            return
        self._publish_velocities(k, stamp, world_frame)

    def _publish_velocities(self, k, stamp, world_frame: str) -> None:
        node = self.node
        velocity = self.msg_com_velocity
        velocity.header.stamp, velocity.header.frame_id = stamp, world_frame
        velocity.vector.x, velocity.vector.y, velocity.vector.z = k.com_velocity().tolist()
        node.pub_com_velocity.publish(velocity)
        residual = k.contact_residual()
        conversions.fill_array(self.msg_residual, residual)
        node.pub_residual.publish(self.msg_residual)
        twists = k.contact_velocities()
        for frame, msg, publisher, twist in zip(
                self.config.contact_frames, self.msg_twists, self.pub_twists, twists):
            msg.header.stamp = stamp
            msg.header.frame_id = frame if self.twist_frame_is_contact else world_frame
            conversions.fill_twist(msg, twist)
            publisher.publish(msg)
        rows = self.kinematics.contact_rows
        self.residual_norms = np.linalg.norm(residual.reshape(-1, rows), axis=1)

    def destroy(self) -> None:
        """Remove the per-contact publishers."""
        for publisher in self.pub_twists:
            self.node.destroy_publisher(publisher)
        self.pub_twists = []
