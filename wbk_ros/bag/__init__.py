# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_bag: the node's pipeline over a recorded rosbag2 bag, without a ROS graph."""
