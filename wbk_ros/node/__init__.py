# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
wbk_node: the only rclpy node code. Subscriptions, parameters, publishers, executors, main.

Importing the package imports nothing else: the console script's main() must set its signal
handlers before rclpy and Pinocchio load. `WbkNode` is loaded on first use.
"""


def __getattr__(name: str):
    if name == 'WbkNode':
        from wbk_ros.node.node import WbkNode
        return WbkNode
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
