# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""A live status line for a running wbk_node: update rate, latency, residual per contact."""

import sys
from typing import TextIO

from geometry_msgs.msg import PoseArray
import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from wbk_ros.wire.conversions import stamp_ns


class StatusMonitor(Node):
    """Subscribes to a wbk node's outputs and rewrites one terminal line twice a second."""

    def __init__(self, target: str = 'wbk', out: TextIO = sys.stdout, **kwargs):
        super().__init__('wbk_status', **kwargs)
        self.out = out
        self.count = 0
        self.latencies = []
        self.residual = np.zeros(0)
        self.labels = []
        self.create_subscription(PoseArray, f'{target}/link_poses', self._on_poses, 10)
        self.create_subscription(
            Float64MultiArray, f'{target}/contact_residual', self._on_residual, 10)
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.5, self._print, clock=self.steady)
        self.last_print_ns = self.steady.now().nanoseconds

    def _on_poses(self, msg: PoseArray) -> None:
        self.count += 1
        self.latencies.append(self.get_clock().now().nanoseconds - stamp_ns(msg.header.stamp))

    def _on_residual(self, msg: Float64MultiArray) -> None:
        rows = msg.layout.dim[1].size if len(msg.layout.dim) == 2 else 1
        self.residual = np.linalg.norm(np.asarray(msg.data).reshape(-1, max(rows, 1)), axis=1)

    def _print(self) -> None:
        now = self.steady.now().nanoseconds
        rate = self.count / ((now - self.last_print_ns) * 1e-9)
        latency = np.median(self.latencies) * 1e-6 if self.latencies else float('nan')
        contacts = '  '.join(f'c{i} {norm:.2e} m/s' for i, norm in enumerate(self.residual))
        self.out.write(f'\rwbk  {rate:6.1f} Hz  latency {latency:6.2f} ms  |J_c v| {contacts}   ')
        self.out.flush()
        self.count, self.latencies, self.last_print_ns = 0, [], now
