# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The base from an IMU and the legs, and joint velocities from positions: numpy and Pinocchio."""
