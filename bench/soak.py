# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Soak: 1 000 000 node updates on Talos through the JointState callback; reports RSS growth."""

import argparse
import sys

from run_bench import inputs, ROBOTS, rss_mb
from support.messages import joint_state, odometry  # noqa: I100 (bench path set in run_bench)
from support.robots import robot_urdf
from wbk_ros.core import RobotModel


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--updates', type=int, default=1_000_000)
    options = parser.parse_args()
    import rclpy
    from rclpy.serialization import serialize_message
    from rclpy.parameter import Parameter
    from wbk_ros.node import WbkNode
    path, _, contacts = ROBOTS['talos']
    model = RobotModel.from_file(robot_urdf(path))
    q, v, names, positions, velocities = inputs(model)
    rclpy.init()
    node = WbkNode(parameter_overrides=[Parameter('urdf_path', value=str(robot_urdf(path))),
                                        Parameter('contact_frames', value=contacts[:2])])
    callbacks = {s.topic_name: s.callback for s in node.subscriptions}
    on_joint_state = callbacks['/joint_states']
    callbacks['/odom'](serialize_message(odometry(q[:7], v[:6], 'base_link')))
    msg = serialize_message(joint_state(names, positions, velocities))
    for _ in range(1000):
        on_joint_state(msg)
    start = rss_mb()
    for i in range(options.updates):
        on_joint_state(msg)
        if i % 200_000 == 0:
            print(f'{i:>8} updates  RSS {rss_mb():.1f} MB', flush=True)
    growth = rss_mb() - start
    print(f'{options.updates} updates: RSS growth {growth:.2f} MB '
          f'({"ok" if growth < 5 else "over"} the 5 MB bound)')
    node.destroy_node()
    rclpy.shutdown()
    return 0 if growth < 5 else 1


if __name__ == '__main__':
    sys.exit(main())
