# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""In-process ROS test harness: a wbk node, a tester node, and an executor spun on demand."""

from collections import Counter
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray, String

from wbk_ros.node import WbkNode
from wbk_ros.pipeline.ingest.events import ProcessorListener

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


class EventCounter(ProcessorListener):
    """Counts the processor's events by kind, keeping the last rejection's reason."""

    def __init__(self):
        self.counts = Counter()
        self.last_rejection = None

    def on_model(self, model) -> None:
        self.counts['model'] += 1

    def on_base(self, stamp_ns: int) -> None:
        self.counts['base'] += 1

    def on_imu(self, stamp_ns: int) -> None:
        self.counts['imu'] += 1

    def on_joints(self, stamp_ns: int) -> None:
        self.counts['joints'] += 1

    def on_update(self, result) -> None:
        self.counts['update'] += 1

    def on_rejection(self, reason: str, text: str) -> None:
        self.counts['rejection'] += 1
        self.last_rejection = reason

    def on_time_jump(self, stamp_ns: int) -> None:
        self.counts['time_jump'] += 1

    def total(self, *kinds: str) -> int:
        """Return how many events of the given kinds came so far."""
        return sum(self.counts[kind] for kind in kinds)


class Harness:
    """Publishes inputs to a WbkNode and collects what it publishes."""

    def __init__(self, parameters: dict, executor_class=SingleThreadedExecutor):
        self.context = Context()
        rclpy.init(context=self.context)
        overrides = [Parameter(name, value=value) for name, value in parameters.items()]
        self.node = WbkNode(message_info=executor_class is not EventsExecutor,
                            context=self.context, parameter_overrides=overrides)
        self.events = EventCounter()
        self.node.processor.add_listener(self.events)
        self.tester = rclpy.create_node('tester', context=self.context)
        self.executor = executor_class(context=self.context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.tester)
        self.received = {'poses': [], 'residual': [], 'names': [], 'diagnostics': []}
        t = self.tester
        self.pub_joints = t.create_publisher(JointState, 'joint_states', 10)
        self.pub_joints_b = None
        self.pub_odom = t.create_publisher(Odometry, 'odom', 10)
        self.pub_imu = t.create_publisher(Imu, 'imu', 10)
        self.pub_description = t.create_publisher(String, 'robot_description', LATCHED)
        t.create_subscription(PoseArray, 'wbk/link_poses', self.received['poses'].append, 100)
        t.create_subscription(Float64MultiArray, 'wbk/contact_residual',
                              self.received['residual'].append, 100)
        t.create_subscription(String, 'wbk/link_names', self.received['names'].append, LATCHED)
        t.create_subscription(DiagnosticArray, '/diagnostics',
                              self.received['diagnostics'].append, 10)

    def subscribe(self, msg_type, topic: str, qos=100) -> list:
        inbox = []
        self.tester.create_subscription(msg_type, topic, inbox.append, qos)
        return inbox

    def spin_until(self, predicate, timeout: float = 5.0) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.01)
        return predicate()

    def spin_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.01)

    def connected(self, timeout: float = 5.0) -> bool:
        """Wait until the node's subscriptions see the tester's publishers."""
        return self.spin_until(lambda: self.pub_joints.get_subscription_count() > 0
                               and self.pub_odom.get_subscription_count() > 0, timeout)

    def deliver(self, publisher, msg, kind: str, timeout: float = 5.0) -> None:
        """Publish `msg` and spin until the processor took it (`kind`) or refused it."""
        before = self.events.total(kind, 'rejection')
        publisher.publish(msg)
        assert self.spin_until(lambda: self.events.total(kind, 'rejection') > before, timeout)

    def send(self, odom=None, joints=None, expect_poses: bool = True, timeout: float = 5.0):
        """Publish odometry (waiting for it to land), then a joint state; returns new poses."""
        if odom is not None:
            self.deliver(self.pub_odom, odom, 'base', timeout)
        if joints is None:
            return None
        count = len(self.received['poses'])
        self.deliver(self.pub_joints, joints, 'joints', timeout)
        if expect_poses:
            assert self.spin_until(lambda: len(self.received['poses']) > count, timeout)
            return self.received['poses'][-1]
        return None

    def diagnostics(self, timeout: float = 3.0) -> dict:
        """Return the next diagnostics report as {status name suffix: (level, message, values)}."""
        count = len(self.received['diagnostics'])
        assert self.spin_until(lambda: len(self.received['diagnostics']) > count, timeout)
        report = self.received['diagnostics'][-1]
        return {status.name.split(': ', 1)[1]: (
            ord(status.level), status.message, {kv.key: kv.value for kv in status.values})
            for status in report.status}

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.tester.destroy_node()
        rclpy.shutdown(context=self.context)
