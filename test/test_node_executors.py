# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Every executor the node offers dispatches timers when spun until shutdown, and then stops."""

import threading
import time

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException
from wbk_ros.node.executors import EXECUTORS, spin_until_shutdown


@pytest.mark.parametrize('name', sorted(EXECUTORS))
def test_spin_until_shutdown_dispatches_and_returns_on_shutdown(name):
    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node('ticker', context=context)
    ticks = []
    node.create_timer(0.01, lambda: ticks.append(time.monotonic()))
    executor = EXECUTORS[name](context=context)
    executor.add_node(node)
    stopped = threading.Event()

    def spin():
        try:
            spin_until_shutdown(executor)
        except ExternalShutdownException:
            pass
        stopped.set()

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    deadline = time.monotonic() + 5.0
    while len(ticks) < 10 and time.monotonic() < deadline:
        time.sleep(0.01)
    assert len(ticks) >= 10, f'{name}: {len(ticks)} timer callbacks in 5 s'
    rclpy.shutdown(context=context)
    assert stopped.wait(timeout=3.0), f'{name} kept spinning after shutdown'
    node.destroy_node()
