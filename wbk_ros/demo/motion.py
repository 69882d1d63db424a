# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The demo's messages at each instant, as the robot's drivers would send them (no rclpy node)."""

from dataclasses import dataclass
from typing import List, Optional, Tuple

from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
import numpy as np
from sensor_msgs.msg import JointState

from wbk_ros.core import RobotModel
from wbk_ros.demo.gait import GaitSample, SteppingGait
from wbk_ros.demo.imu import GaitImuTruth, SimulatedImu
from wbk_ros.demo.messages import (
    fill_imu,
    fill_messages,
    fill_wrenches,
    imu_message,
    sole_wrenches,
    WRENCH_TOPICS,
)

WALK_STRIDE = 0.15
"""Hip pitch [rad] each way of a walking step: about 0.29 m/s."""
WALK_TURN = 0.1
"""Yaw [rad] a walking step turns: a circle of about 4.6 m across."""


@dataclass(frozen=True)
class MotionOptions:
    """What the demo's robot does and which of its sensors publish."""

    walk: bool = False
    """Walk in a circle; else step in place."""
    odometry: bool = True
    joint_velocities: bool = True
    imu: bool = False
    position_noise: float = 0.0
    """Standard deviation [rad] of the encoders' noise on the published joint positions."""
    slip_step: Optional[int] = None
    with_efforts: bool = True
    seed: int = 0


class DemoMotion:
    """Each instant's messages, by topic, in the order a robot publishes them."""

    def __init__(self, model: RobotModel, options: MotionOptions = MotionOptions()):
        self.options = options
        stride, turn = (WALK_STRIDE, WALK_TURN) if options.walk else (0.0, 0.0)
        self.gait = SteppingGait(model, options.slip_step, options.with_efforts, stride, turn)
        self.imu = (SimulatedImu(GaitImuTruth(self.gait), seed=options.seed) if options.imu
                    else None)
        self._rng = np.random.default_rng(options.seed + 1)
        self.odometry = Odometry()
        self.odometry.header.frame_id, self.odometry.child_frame_id = 'odom', model.root_link
        self.joints = JointState(name=list(self.gait.joint_names))
        self.wrenches = sole_wrenches()
        self.imu_msg = imu_message()
        self.last: Optional[GaitSample] = None
        """The true state of the last instant."""

    @property
    def topics(self) -> List[Tuple[str, type]]:
        """(topic, message type) of everything published, in publishing order."""
        topics = [('imu', type(self.imu_msg))] if self.imu is not None else []
        if self.options.odometry:
            topics.append(('odom', Odometry))
        topics += [(topic, type(self.wrenches[side])) for side, topic in WRENCH_TOPICS.items()]
        return topics + [('joint_states', JointState)]

    def messages(self, t: float, stamp: Time) -> List[Tuple[str, object]]:
        """Return (topic, message) of the instant t [s] since start, each stamped `stamp`."""
        options = self.options
        sample = self.last = self.gait.sample(t)
        fill_messages(sample, stamp, self.odometry, self.joints)
        fill_wrenches(sample, stamp, self.wrenches)
        out = []
        if self.imu is not None:
            fill_imu(self.imu.sample(t), stamp, self.imu_msg)
            out.append(('imu', self.imu_msg))
        if options.odometry:
            out.append(('odom', self.odometry))
        out += [(topic, self.wrenches[side]) for side, topic in WRENCH_TOPICS.items()]
        if options.position_noise > 0:
            self.joints.position = (sample.joint_positions + self._rng.normal(
                scale=options.position_noise, size=len(sample.joint_positions))).tolist()
        if not options.joint_velocities:
            self.joints.velocity = []
        out.append(('joint_states', self.joints))
        return out
