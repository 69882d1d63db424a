# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""What the tests and the benchmark share: robots, messages, bags, sinks and the ROS harness."""
