# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_node: the only rclpy node code. Subscriptions, parameters, publishers, executors, main."""

from wbk_ros.node.node import WbkNode

__all__ = ['WbkNode']
