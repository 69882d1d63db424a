# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
`wbk_bag --tf`: the robot's transforms as robot_state_publisher and odometry would send them.

`/tf` carries world -> base (from the odometry) and parent -> child of every moving joint,
`rate` times a second of log time, from the updates; `/tf_static` the fixed joints, once per
model, offered transient local. Frames are the URDF links, as robot_state_publisher names them.
"""

from typing import Callable, Optional

import numpy as np
import pinocchio as pin
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

from wbk_ros.core import RobotModel
from wbk_ros.pipeline.encode.rate_cap import RateCap
from wbk_ros.pipeline.estimate.result import UpdateResult
from wbk_ros.pipeline.ingest.events import ProcessorListener
from wbk_ros.wire.tf_template import TransformsTemplate

try:
    from wbk_ros.core._placements import relative_poses as compiled_relative_poses
except ImportError:
    compiled_relative_poses = None

TF_TYPE = 'tf2_msgs/msg/TFMessage'
NO_TIME = QosTime(sec=0, nsec=0)
LATCHED = Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
              NO_TIME, NO_TIME, QosLiveliness.AUTOMATIC, NO_TIME, False)
"""What /tf_static offers, as tf2's static broadcaster does."""
MOVING = ('revolute', 'continuous', 'prismatic', 'floating', 'planar')


class TransformWriter(ProcessorListener):
    """
    Writes /tf from the updates at `rate` Hz of log time, and /tf_static once per model.

    The tree is robot_state_publisher's, rooted at the URDF's root link: world -> root from the
    held base (whatever frame the odometry named), then every joint, so each frame has one
    parent.
    """

    def __init__(self, rate: float, write_tf: Callable[[bytes], None],
                 write_static: Callable[[bytes], None], world_frame: Callable[[], str]):
        self._cap = RateCap(rate)
        self._write_tf, self._write_static = write_tf, write_static
        self._world_frame = world_frame
        self._root = ''
        """The URDF's root link: the child of the world -> robot transform."""
        self._joints: list = []
        """(parent link, child link) of every moving joint."""
        self._template: Optional[TransformsTemplate] = None
        self._template_frames: tuple = ()
        self._static: Optional[TransformsTemplate] = None

    def on_model(self, model: RobotModel) -> None:
        """Write the fixed joints on /tf_static; the moving ones go on /tf from now on."""
        fixed = [(parent, child) for _, kind, parent, child in model.urdf_joints
                 if kind not in MOVING]
        self._joints = [(parent, child) for _, kind, parent, child in model.urdf_joints
                        if kind in MOVING]
        self._template, self._root = None, model.root_link
        self._cap.restart()
        self._rows: Optional[tuple] = None
        """(parent rows, child rows) of the moving joints in the link poses, once known."""
        static = TransformsTemplate(fixed)
        placements = _neutral_placements(model)
        for values, (parent, child) in zip(static.values, fixed):
            values[:] = pin.SE3ToXYZQUAT(placements(parent).actInv(placements(child)))
        self._static = static
        """Written with the model's first /tf, at its log time and stamp."""

    def on_update(self, result: UpdateResult) -> None:
        """Write /tf for this update when a period has passed (or time ran back)."""
        if not result.with_base or not self._cap.due(result.received_ns):
            return
        self._cap.took(result.received_ns)
        k = result.kinematics
        frames = ((self._world_frame(), self._root), *self._joints)
        if self._template is None or frames != self._template_frames:
            self._template, self._template_frames = TransformsTemplate(frames), frames
            self._rows = None
        self._template.values[0][:] = pin.SE3ToXYZQUAT(k.frame_placement(frames[0][1]))
        self._write_joints(k)
        self._template.stamp(*result.stamp)
        if self._static is not None:
            self._static.stamp(*result.stamp)
            self._write_static(bytes(self._static.buffer))
            self._static = None
        self._write_tf(bytes(self._template.buffer))

    def _write_joints(self, k) -> None:
        """Write parent -> child of every moving joint, from the world poses of the links."""
        if self._rows is None:
            index = {name: row for row, name in enumerate(k.link_names)}
            if all(link in index for joint in self._joints for link in joint):
                self._rows = (np.array([index[p] for p, _ in self._joints], dtype=np.intp),
                              np.array([index[c] for _, c in self._joints], dtype=np.intp))
        if self._rows is None:
            for out, (parent, child) in zip(self._template.values[1:], self._joints):
                out[:] = pin.SE3ToXYZQUAT(k.frame_placement(parent).actInv(
                    k.frame_placement(child)))
            return
        poses = k.link_poses()
        if compiled_relative_poses is not None:
            compiled_relative_poses(poses, *self._rows, self._template.offsets[1:],
                                    self._template.buffer)
            return
        relative = relative_poses(poses[self._rows[0]], poses[self._rows[1]])
        for out, row in zip(self._template.values[1:], relative):
            out[:] = row


def relative_poses(parents: np.ndarray, children: np.ndarray) -> np.ndarray:
    """
    Return each child's pose in its parent's frame, [x y z qx qy qz qw] rows, vectorized.

    `parent^-1 * child`: translation `R_p^T (t_c - t_p)`, rotation `conj(q_p) (x) q_c`.
    """
    ux, uy, uz, w = -parents[:, 3], -parents[:, 4], -parents[:, 5], parents[:, 6]
    dx, dy, dz = (children[:, :3] - parents[:, :3]).T
    tx, ty, tz = 2.0 * (uy * dz - uz * dy), 2.0 * (uz * dx - ux * dz), 2.0 * (ux * dy - uy * dx)
    bx, by, bz, bw = children[:, 3], children[:, 4], children[:, 5], children[:, 6]
    out = np.empty_like(children)
    out[:, 0] = dx + w * tx + uy * tz - uz * ty
    out[:, 1] = dy + w * ty + uz * tx - ux * tz
    out[:, 2] = dz + w * tz + ux * ty - uy * tx
    out[:, 3] = w * bx + bw * ux + uy * bz - uz * by
    out[:, 4] = w * by + bw * uy + uz * bx - ux * bz
    out[:, 5] = w * bz + bw * uz + ux * by - uy * bx
    out[:, 6] = w * bw - ux * bx - uy * by - uz * bz
    return out


def _neutral_placements(model: RobotModel) -> Callable[[str], pin.SE3]:
    """Return the world placement of a link at the neutral configuration (fixed joints)."""
    data = model.pin_model.createData()
    pin.framesForwardKinematics(model.pin_model, data,
                                model.full_configuration(model.neutral()))
    return lambda link: pin.SE3(data.oMf[model.frame_id(link, 'link')])
