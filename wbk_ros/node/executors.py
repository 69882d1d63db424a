# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The rclpy executors the node can spin with, by name, and how to spin each until shutdown."""

from rclpy.executors import Executor, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.task import Future

EXECUTORS = {
    'single': SingleThreadedExecutor,
    'multi': MultiThreadedExecutor,
    'events': EventsExecutor,
}
DEFAULT_EXECUTOR = 'events'
EVENTS_SLICE = 1.0
"""Seconds the events executor spins per call before checking for shutdown."""


def make_executor(name: str) -> Executor:
    """Create an executor of the named kind."""
    return EXECUTORS[name]()


def spin_until_shutdown(executor: Executor) -> None:
    """
    Spin until the context shuts down.

    rclpy 7.1's EventsExecutor.spin() (no timeout) dispatches nothing, not even timers, while
    spinning one CPU core; any call given a timeout works, so it spins in timed slices.
    """
    if isinstance(executor, (SingleThreadedExecutor, MultiThreadedExecutor)):
        executor.spin()
        return
    never = Future()
    while executor.context.ok():
        executor.spin_until_future_complete(never, timeout_sec=EVENTS_SLICE)
