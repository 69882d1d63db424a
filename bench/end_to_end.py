# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Stage 5: the node in its own process, driven at 1 kHz, against a relay that computes nothing.

A driver publishes JointState (stamp = now) at 1 kHz and Odometry at 500 Hz; a subscriber in the
same process records now - stamp of every `wbk/link_poses`. Over the measured window: p50/p99
latency, achieved rate, messages lost and the CPU share of the process under test.
"""

import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import threading
import time

from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.qos import QoSProfile
from rclpy.task import Future
from sensor_msgs.msg import JointState

from wbk_ros.node.qos import LATCHED_QOS as LATCHED
from wbk_ros.pipeline.encode import outputs
from wbk_ros.wire.cdr import STAMP, STAMP_OFFSET

HERE = Path(__file__).resolve().parent
JOINT_PERIOD_NS = 1_000_000
WARM_UP_S = 1.5
CLOCK_TICKS = os.sysconf('SC_CLK_TCK')


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process [s]."""
    with open(f'/proc/{pid}/stat') as stat:
        fields = stat.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def outputs_file(urdf: Path) -> Path:
    """Where the node's outputs captured by its first default run on a robot are kept."""
    return Path(tempfile.gettempdir()) / f'wbk_bench_outputs_{os.getpid()}_{urdf.stem}.json'


def target_command(kind: str, executor: str, urdf: Path, contacts: list, poses: int,
                   parameters: dict) -> list:
    """
    Return the command of the process under test.

    'node' (with `parameters`), 'relay', 'raw relay', or 'output relay' (the node's own captured
    outputs, raw).
    """
    if kind in ('relay', 'raw relay', 'output relay'):
        extra = {'raw relay': ['--raw'], 'output relay': ['--outputs', str(outputs_file(urdf))]}
        return [sys.executable, str(HERE / 'relay.py'), '--executor', executor,
                '--poses', str(poses), *extra.get(kind, [])]
    return [str(Path(sys.executable).parent / 'wbk_node'), '--executor', executor,
            '--ros-args', '-p', f'urdf_path:={urdf}',
            '-p', f'contact_frames:=[{", ".join(contacts)}]',
            *(argument for name, value in parameters.items()
              for argument in ('-p', f'{name}:={str(value).lower()}'))]


class Driver:
    """Publishes the inputs on a fixed schedule and records the latency of every output."""

    def __init__(self, names: list, positions: list, velocities: list, odom: Odometry,
                 efforts: list = (), capture: tuple = ()):
        """`capture`: (topic, message type, kind) of outputs whose last message is kept."""
        self.context = Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('driver', context=self.context)
        self.pub_joints = self.node.create_publisher(JointState, 'joint_states', 10)
        self.pub_odom = self.node.create_publisher(Odometry, 'odom', 10)
        self.joints = JointState(name=names, position=positions, velocity=velocities,
                                 effort=list(efforts))
        self.odom = odom
        self.received = []
        self.node.create_subscription(PoseArray, 'wbk/link_poses', self._on_poses,
                                      QoSProfile(depth=100), raw=True)
        self.captured: dict = {}
        """Topic -> the last bytes received on it, of the outputs to capture."""
        for topic, msg_type, kind in capture:
            qos = LATCHED if kind == 'latched' else QoSProfile(depth=10)
            self.node.create_subscription(
                msg_type, topic, lambda data, topic=topic: self.captured.__setitem__(
                    topic, bytes(data)), qos, raw=True)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.spinner = threading.Thread(target=self._spin, daemon=True)
        self.spinner.start()

    def _spin(self) -> None:
        never = Future()
        try:
            while self.context.ok():
                self.executor.spin_until_future_complete(never, timeout_sec=0.1)
        except ExternalShutdownException:
            pass

    def _on_poses(self, serialized: bytes) -> None:
        """Take the stamp straight from the CDR bytes: the subscriber must cost next to nothing."""
        now = time.time_ns()
        sec, nanosec = STAMP.unpack_from(serialized, STAMP_OFFSET)
        stamp = sec * 1_000_000_000 + nanosec
        self.received.append((stamp, now - stamp))

    def wait_for_target(self, timeout: float = 60.0) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.pub_joints.get_subscription_count() and \
                    self.node.count_publishers('wbk/link_poses'):
                return True
            time.sleep(0.05)
        return False

    def drive(self, seconds: float) -> tuple:
        """Publish for `seconds`; return (first stamp, last stamp, messages sent) [ns]."""
        count = int(seconds * 1e9 / JOINT_PERIOD_NS)
        start = time.monotonic_ns() + JOINT_PERIOD_NS
        stamps = []
        for i in range(count):
            delay = (start + i * JOINT_PERIOD_NS - time.monotonic_ns()) * 1e-9
            if delay > 0:
                time.sleep(delay)
            now = time.time_ns()
            sec, nanosec = divmod(now, 1_000_000_000)
            if i % 2 == 0:
                self.odom.header.stamp.sec, self.odom.header.stamp.nanosec = sec, nanosec
                self.pub_odom.publish(self.odom)
            self.joints.header.stamp.sec, self.joints.header.stamp.nanosec = sec, nanosec
            self.pub_joints.publish(self.joints)
            stamps.append(now)
        return stamps[0], stamps[-1], count

    def close(self) -> None:
        rclpy.shutdown(context=self.context)
        self.spinner.join(timeout=2)
        self.node.destroy_node()


def default_outputs(contacts: list) -> tuple:
    """(topic, type, kind) of wbk_node's default outputs: per update, markers, latched."""
    opened = [*outputs.FIXED_OUTPUTS, *outputs.COM_OUTPUTS, outputs.MARKERS,
              *map(outputs.contact_twist, contacts)]
    return tuple((f'/wbk/{output.topic[2:]}', output.msg_type,
                  'latched' if output.latched else 'markers' if output is outputs.MARKERS
                  else 'update') for output in opened if output is not outputs.CONTACT_JACOBIAN)


def save_outputs(captured: dict, capture: tuple, urdf: Path) -> None:
    """Write the captured outputs where the output relay of the robot reads them."""
    outputs_file(urdf).write_text(json.dumps([
        [topic, type_name(msg_type), kind, captured[topic].hex()]
        for topic, msg_type, kind in capture if topic in captured]))


def type_name(msg_type: type) -> str:
    return f'{msg_type.__module__.split(".")[0]}/msg/{msg_type.__name__}'


def run(kind: str, executor: str, driver_inputs: tuple, urdf: Path, contacts: list,
        poses: int, seconds: float, parameters: dict = None, capture: bool = False) -> dict:
    """
    Start the target process, drive it, and return the figures of the measured window.

    With `capture` the node's default outputs are captured for the output relay.
    """
    target = subprocess.Popen(target_command(kind, executor, urdf, contacts, poses,
                                             parameters or {}),
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    captured = default_outputs(contacts) if capture else ()
    driver = Driver(*driver_inputs, capture=captured)
    try:
        if not driver.wait_for_target():
            raise RuntimeError(f'{kind} did not come up: {target.stderr.read()[-500:]}')
        driver.drive(WARM_UP_S)
        cpu_before, wall_before = cpu_seconds(target.pid), time.monotonic()
        first, last, sent = driver.drive(seconds)
        time.sleep(0.2)
        cpu = (cpu_seconds(target.pid) - cpu_before) / (time.monotonic() - wall_before)
        if capture:
            save_outputs(driver.captured, captured, urdf)
    finally:
        target.send_signal(signal.SIGINT)
        target.wait(timeout=10)
        driver.close()
    window = [latency for stamp, latency in driver.received if first <= stamp <= last]
    latencies = np.array(window) * 1e-3
    return {'p50_us': float(np.percentile(latencies, 50)),
            'p99_us': float(np.percentile(latencies, 99)),
            'rate_hz': len(window) / ((last - first) * 1e-9) if last > first else 0.0,
            'sent': sent, 'lost': sent - len(window), 'cpu_percent': 100 * cpu}
