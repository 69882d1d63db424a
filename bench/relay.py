# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Transport floor for the end-to-end stage: receives JointState and publishes a pre-built PoseArray.

It subscribes and publishes like wbk_node (same node name, topics and QoS; the odometry taken
and dropped) and computes nothing:
the PoseArray of `--poses` poses is built once and only its stamp is copied from the input. With
`--raw` it neither deserializes nor serializes: the JointState's stamp bytes are copied into the
PoseArray's CDR bytes, which are published as they are (the bare transport). With `--outputs
FILE` it publishes, raw, the node's own default messages captured from it in the same run: every
per-update topic for every joint state (stamp patched), the markers at their rate, the latched
ones once (the bare transport of the node's own outputs).
"""

import argparse
import importlib
import json
from pathlib import Path
import sys
import time

from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from wbk_ros.node.executors import EXECUTORS, make_executor, spin_until_shutdown
from wbk_ros.node.qos import INPUT_QOS, LATCHED_QOS, OUTPUT_QOS
from wbk_ros.wire import conversions
from wbk_ros.wire.cdr import STAMP_BYTES


def prebuilt_poses(poses: int) -> PoseArray:
    """Build the PoseArray every answer carries: `poses` poses in the odom frame."""
    msg = conversions.pose_array(poses)
    msg.header.frame_id = 'odom'
    return msg


def take_odometry(node: Node) -> None:
    """Subscribe the odometry as wbk_node does (raw bytes), dropping each message."""
    node.create_subscription(Odometry, 'odom', lambda data: None, INPUT_QOS, raw=True)


class Relay(Node):
    """Answers every joint state with the same PoseArray, stamped like the input."""

    def __init__(self, poses: int):
        super().__init__('wbk')
        self.msg = prebuilt_poses(poses)
        self.pub = self.create_publisher(PoseArray, '~/link_poses', OUTPUT_QOS)
        self.create_subscription(JointState, 'joint_states', self._on_joint_state, INPUT_QOS)
        take_odometry(self)

    def _on_joint_state(self, msg: JointState) -> None:
        self.msg.header.stamp = msg.header.stamp
        self.pub.publish(self.msg)


class RawRelay(Node):
    """Answers every joint state's bytes with the same PoseArray bytes, stamp copied across."""

    def __init__(self, poses: int):
        super().__init__('wbk')
        self.buffer = bytearray(serialize_message(prebuilt_poses(poses)))
        self.send = self.create_publisher(PoseArray, '~/link_poses', OUTPUT_QOS).handle.publish_raw
        self.create_subscription(JointState, 'joint_states', self._on_joint_state, INPUT_QOS,
                                 raw=True)
        take_odometry(self)

    def _on_joint_state(self, data: bytes) -> None:
        self.buffer[STAMP_BYTES] = data[STAMP_BYTES]
        self.send(self.buffer)


class OutputRelay(Node):
    """Answers every joint state with the node's own captured messages, stamps patched."""

    def __init__(self, outputs_file: str, markers_rate: float = 30.0):
        super().__init__('wbk')
        captured = json.loads(Path(outputs_file).read_text())
        self.per_update, self.markers = [], None
        for topic, type_name, kind, data in captured:
            msg_type = message_type(type_name)
            qos = LATCHED_QOS if kind == 'latched' else OUTPUT_QOS
            publish = self.create_publisher(msg_type, topic, qos).handle.publish_raw
            buffer = bytearray(bytes.fromhex(data))
            if kind == 'latched':
                publish(buffer)
            elif kind == 'markers':
                self.markers = (publish, buffer)
            else:
                self.per_update.append((publish, buffer))
        self.period_ns = int(1e9 / markers_rate)
        self.last_markers_ns = 0
        self.create_subscription(JointState, 'joint_states', self._on_joint_state, INPUT_QOS,
                                 raw=True)
        take_odometry(self)

    def _on_joint_state(self, data: bytes) -> None:
        stamp = data[STAMP_BYTES]
        for publish, buffer in self.per_update:
            buffer[STAMP_BYTES] = stamp
            publish(buffer)
        now = time.monotonic_ns()
        if self.markers is not None and now - self.last_markers_ns >= self.period_ns:
            publish, buffer = self.markers
            publish(buffer)
            self.last_markers_ns = now


def message_type(name: str) -> type:
    """Return the message class of `package/msg/Type`."""
    package, _, type_name = name.split('/')
    return getattr(importlib.import_module(f'{package}.msg'), type_name)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--executor', choices=sorted(EXECUTORS), default='single')
    parser.add_argument('--poses', type=int, default=60)
    parser.add_argument('--raw', action='store_true', help='CDR in, CDR out')
    parser.add_argument('--outputs', help="JSON of the node's captured outputs to relay")
    options = parser.parse_args(rclpy.utilities.remove_ros_args(sys.argv)[1:])
    rclpy.init()
    executor = make_executor(options.executor)
    if options.outputs:
        executor.add_node(OutputRelay(options.outputs))
    else:
        executor.add_node((RawRelay if options.raw else Relay)(options.poses))
    try:
        spin_until_shutdown(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
