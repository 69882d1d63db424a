# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The rclpy executors the node can spin with, by name."""

from rclpy.executors import Executor, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor

EXECUTORS = {
    'single': SingleThreadedExecutor,
    'multi': MultiThreadedExecutor,
    'events': EventsExecutor,
}
DEFAULT_EXECUTOR = 'single'


def make_executor(name: str) -> Executor:
    """Create an executor of the named kind."""
    return EXECUTORS[name]()
