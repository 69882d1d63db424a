# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Bags written for tests with rosbags: a robot's motion as joint states and odometry."""
import math
from pathlib import Path

import numpy as np
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from std_msgs.msg import String
from support.messages import joint_state, odometry
from wbk_ros.bag.output.definitions import typestore

START_S = 100.0
"""Log time and stamp of the first joint state [s]."""


def motion(model, count: int, rate_hz: float = 1000.0, seed: int = 0) -> list:
    """
    Return (log_ns, topic, bytes) of a smooth motion: joint states at `rate_hz`, odometry at half.

    Every joint swings about a random offset; the base drifts and turns. Odometry of an instant
    comes just before its joint state, as a state estimator and a driver interleave.
    """
    rng = np.random.default_rng(seed)
    names = list(model.joint_names)
    offsets, amplitudes = rng.uniform(-0.5, 0.5, len(names)), rng.uniform(0.05, 0.3, len(names))
    frequencies = rng.uniform(0.5, 2.0, len(names))
    messages = []
    for i in range(count):
        t = START_S + i / rate_hz
        log_ns = int(round(t * 1e9))
        phase = 2 * math.pi * frequencies * (t - START_S)
        positions = offsets + amplitudes * np.sin(phase)
        velocities = amplitudes * 2 * math.pi * frequencies * np.cos(phase)
        if i % 2 == 0:
            yaw = 0.2 * (t - START_S)
            pose = [0.1 * (t - START_S), 0.0, 0.9, 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]
            twist = [0.1 * math.cos(yaw), -0.1 * math.sin(yaw), 0.0, 0.0, 0.0, 0.2]
            messages.append((log_ns, '/odom', serialize_message(
                odometry(pose, twist, model.root_link, t))))
        messages.append((log_ns, '/joint_states', serialize_message(
            joint_state(names, positions, velocities, t))))
    return messages


def write_bag(path: Path, messages: list, storage: str = 'mcap', urdf: str = '',
              namespace: str = '') -> Path:
    """Write (log_ns, topic, bytes) messages, after the URDF on <ns>/robot_description if given."""
    types = {f'{namespace}/{name}': kind for name, kind in (
        ('odom', 'nav_msgs/msg/Odometry'), ('joint_states', 'sensor_msgs/msg/JointState'),
        ('robot_description', 'std_msgs/msg/String'))}
    description = f'{namespace}/robot_description'
    plugin = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}[storage]
    with Writer(path, version=Writer.VERSION_LATEST, storage_plugin=plugin) as writer:
        connections = {topic: writer.add_connection(topic, kind, typestore=typestore())
                       for topic, kind in types.items()
                       if urdf or topic != description}
        if urdf:
            writer.write(connections[description], messages[0][0] - 1,
                         serialize_message(String(data=urdf)))
        for log_ns, topic, data in messages:
            writer.write(connections[topic], log_ns, data)
    return path


def read_bag(path: Path) -> dict:
    """Return {topic: [(log_ns, bytes), ...]} of a bag, in log-time order."""
    topics: dict = {}
    with Reader(path) as reader:
        for connection, log_ns, data in reader.messages():
            topics.setdefault(connection.topic, []).append((log_ns, bytes(data)))
    return topics
