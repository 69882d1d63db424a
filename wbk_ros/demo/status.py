# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A live status line for a running wbk_node: rate, latency, each contact's state and residual.

Given the demo's truth, it also shows how far the node's estimated base (`~/odometry`) has
drifted from it since the estimate's first pose, as a share of the distance walked since: the
estimate's world is the base where it started, so its start is aligned with the truth in
position and yaw (estimation.trajectory_error).
"""

import sys
from typing import Callable, Optional, TextIO

from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
import numpy as np
import pinocchio as pin
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray, UInt8MultiArray

from wbk_ros.estimation.trajectory_error import position_error, start_alignment
from wbk_ros.node.qos import LATCHED_QOS
from wbk_ros.wire.cdr import STAMP, STAMP_OFFSET
from wbk_ros.wire.conversions import stamp_ns
from wbk_ros.wire.inputs import odometry_pose

STATE_WORDS = ('swing', 'STANCE', 'unknown')
"""How the line shows each contact state (0 not in contact, 1 in contact, 2 unknown)."""


class StatusMonitor(Node):
    """Subscribes to a wbk node's outputs and rewrites one terminal line twice a second."""

    def __init__(self, target: str = 'wbk', out: TextIO = sys.stdout,
                 contacts: tuple = ('l_sole', 'r_sole'),
                 truth: Optional[Callable[[int], Optional[tuple]]] = None, **kwargs):
        """`truth(stamp_ns)` gives (true base position, distance walked) to judge ~/odometry."""
        super().__init__('wbk_status', **kwargs)
        self.out = out
        self.count = 0
        self.latencies = []
        self.residual = np.zeros(0)
        self.labels = contacts
        self.states = b''
        self.slips = 0
        self.create_subscription(PoseArray, f'{target}/link_poses', self._on_poses, 10)
        self.create_subscription(
            Float64MultiArray, f'{target}/contact_residual', self._on_residual, 10)
        self.create_subscription(UInt8MultiArray, f'{target}/contact_states', self._on_states,
                                 LATCHED_QOS)
        self.truth = truth
        self.drift: Optional[tuple] = None
        """(position error [m], distance walked [m]) of the last estimate judged."""
        self._alignment: Optional[tuple] = None
        """(truth_M_estimate world transform, distance walked) at the first estimate."""
        if truth is not None:
            self.create_subscription(Odometry, f'{target}/odometry', self._on_odometry, 10,
                                     raw=True)
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.5, self._print, clock=self.steady)
        self.last_print_ns = self.steady.now().nanoseconds

    def _on_poses(self, msg: PoseArray) -> None:
        self.count += 1
        self.latencies.append(self.get_clock().now().nanoseconds - stamp_ns(msg.header.stamp))

    def _on_residual(self, msg: Float64MultiArray) -> None:
        rows = msg.layout.dim[1].size if len(msg.layout.dim) == 2 else 1
        self.residual = np.linalg.norm(np.asarray(msg.data).reshape(-1, max(rows, 1)), axis=1)

    def _on_odometry(self, data: bytes) -> None:
        """Judge an estimate against the truth of its stamp (read from the bytes: cheap)."""
        sec, nanosec = STAMP.unpack_from(data, STAMP_OFFSET)
        known = self.truth(sec * 1_000_000_000 + nanosec)
        if known is None:
            return
        estimate = pin.XYZQUATToSE3(np.array(odometry_pose(data)))
        true_pose, distance = known
        truth = pin.XYZQUATToSE3(true_pose)
        if self._alignment is None:
            self._alignment = (start_alignment(truth, estimate), distance)
        align, start = self._alignment
        error = position_error(align, estimate, truth)
        self.drift = (float(np.linalg.norm(error[:2])), distance - start)

    def _drift_text(self) -> str:
        if self.drift is None:
            return ''
        error, distance = self.drift
        share = f' ({100 * error / distance:.2f} % of {distance:.1f} m)' if distance > 0 else ''
        return f'  drift {100 * error:.1f} cm{share}'

    def _on_states(self, msg: UInt8MultiArray) -> None:
        self.states = bytes(msg.data)

    def _contact(self, i: int, norm: float) -> str:
        name = self.labels[i] if i < len(self.labels) else f'c{i}'
        state = STATE_WORDS[self.states[i]] if i < len(self.states) else '-'
        return f'{name} {state:7s} {norm:.1e} m/s'

    def _print(self) -> None:
        now = self.steady.now().nanoseconds
        rate = self.count / ((now - self.last_print_ns) * 1e-9)
        latency = np.median(self.latencies) * 1e-6 if self.latencies else float('nan')
        contacts = '  '.join(self._contact(i, norm) for i, norm in enumerate(self.residual))
        self.out.write(f'\rwbk  {rate:6.1f} Hz  latency {latency:6.2f} ms  |J_c v| {contacts}'
                       f'{self._drift_text()}   ')
        self.out.flush()
        self.count, self.latencies, self.last_print_ns = 0, [], now
