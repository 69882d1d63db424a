# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""A joint-state flood from its own process: `rate` Hz for `seconds`, then one final state."""

import json
import sys
import time

import rclpy
from sensor_msgs.msg import JointState


def main() -> int:
    names, flood, final, rate, seconds = json.loads(sys.argv[1])
    rclpy.init()
    node = rclpy.create_node('flood')
    publisher = node.create_publisher(JointState, 'joint_states', 10)
    deadline = time.monotonic() + 10.0
    while not publisher.get_subscription_count() and time.monotonic() < deadline:
        time.sleep(0.01)
    msg = JointState(name=names, position=flood)
    period_ns, start = int(1e9 / rate), time.monotonic_ns()
    sent = 0
    while time.monotonic_ns() - start < seconds * 1e9:
        delay = (start + sent * period_ns - time.monotonic_ns()) * 1e-9
        if delay > 0:
            time.sleep(delay)
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(time.time_ns(), 1_000_000_000)
        publisher.publish(msg)
        sent += 1
    time.sleep(0.2)
    msg.position = final
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(time.time_ns(), 1_000_000_000)
    publisher.publish(msg)
    print(json.dumps({'sent': sent, 'final': [msg.header.stamp.sec, msg.header.stamp.nanosec]}))
    time.sleep(0.5)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
