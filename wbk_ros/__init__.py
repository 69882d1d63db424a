# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Whole-body kinematics of floating-base robots for ROS 2."""
