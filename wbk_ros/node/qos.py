# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Quality of service of the node's inputs and outputs."""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions

INPUT_DEPTH = 50
"""Inputs queued while a callback runs: 50 ms at 1 kHz; a flood waits behind 50 at most."""
INPUT_QOS = QoSProfile(depth=INPUT_DEPTH, history=HistoryPolicy.KEEP_LAST,
                       reliability=ReliabilityPolicy.RELIABLE)
"""Reliable, as ROS publishers are by default: best effort lost joint states under stalls of
the machine (README, inputs)."""
INPUT_QOS_OVERRIDES = QoSOverridingOptions.with_default_policies()
"""Declares qos_overrides.<topic>.subscription.{depth,history,reliability} for the inputs: a
robot whose joint states or odometry come best effort sets reliability to best_effort."""
LATCHED_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
OUTPUT_QOS = QoSProfile(depth=10)
