# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The estimate of each update: kinematics, stance, contacts, leg odometry, the result."""
