# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The demo motion fed into an InputProcessor, as its topics would feed the node."""

import logging

from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
import numpy as np
import pinocchio as pin
from rclpy.serialization import deserialize_message, serialize_message
from support.recording_sink import RecordingSink
from support.robots import DEMO_URDF
from wbk_ros.core import RobotModel
from wbk_ros.demo.motion import DemoMotion, MotionOptions
from wbk_ros.pipeline.config.parameters import config_from_values
from wbk_ros.pipeline.ingest.logs import ThrottledLog
from wbk_ros.pipeline.ingest.processor import InputProcessor

CHI_SQUARE_3_99 = 11.345
"""The 99 % quantile of the chi-square distribution with 3 degrees of freedom."""
START_S = 1.0
"""Stamp [s] of the motion's first instant."""
DEMO_PARAMETERS = {'contact_frames': ['l_sole', 'r_sole'], 'contact_detection': 'wrench',
                   'markers_rate': 0.0}


def demo_processor(**parameters):
    """Return (processor, sink) on the demo humanoid with the demo's contacts."""
    sink = RecordingSink()
    p = InputProcessor(config_from_values({**DEMO_PARAMETERS, **parameters}), sink,
                       lambda: 0, ThrottledLog(logging.getLogger('test')))
    p.use_model(RobotModel.from_file(DEMO_URDF))
    return p, sink


def routes(p) -> dict:
    """Topic -> the processor's method taking that topic's bytes."""
    return {'imu': p.on_imu, 'odom': p.on_odometry, 'joint_states': p.on_joint_state,
            'contacts/l_sole/wrench': lambda data: p.on_wrench('l_sole', data),
            'contacts/r_sole/wrench': lambda data: p.on_wrench('r_sole', data)}


def stamp_of(seconds: float) -> Time:
    nanoseconds = int(round(seconds * 1e9))
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def feed(p, motion: DemoMotion, start: float, stop: float, rate: float, skip=(),
         change=None) -> dict:
    """Feed the instants in [start, stop) at `rate`; return {stamp [s]: true GaitSample}."""
    route, truth = routes(p), {}
    for k in range(int(round(start * rate)), int(round(stop * rate))):
        t = k / rate
        for topic, msg in motion.messages(t, stamp_of(START_S + t)):
            if topic in skip:
                continue
            data = serialize_message(msg) if change is None else change(topic, msg, t)
            route[topic](data)
        truth[round(START_S + t, 6)] = motion.last
    return truth


def walking_motion(**options) -> DemoMotion:
    """Return the demo walking with the IMU on, positions only, 1 mrad encoder noise."""
    values = {'walk': True, 'imu': True, 'odometry': False, 'joint_velocities': False,
              'position_noise': 1e-3, 'with_efforts': False}
    values.update(options)
    return DemoMotion(RobotModel.from_file(DEMO_URDF), MotionOptions(**values))


def estimates(sink) -> list:
    """Every ~/odometry sent, deserialized."""
    return [deserialize_message(data, Odometry) for data in sink.payloads('~/odometry')]


def pose_of(msg: Odometry) -> pin.SE3:
    pose = msg.pose.pose
    return pin.XYZQUATToSE3(np.array((pose.position.x, pose.position.y, pose.position.z,
                                      pose.orientation.x, pose.orientation.y,
                                      pose.orientation.z, pose.orientation.w)))


def stamp_seconds(msg) -> float:
    return round(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, 6)
