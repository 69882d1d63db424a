# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Entry point of wbk_demo: the demo motion source, optionally with wbk_node and a status line."""

import argparse
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from wbk_ros.demo.motion import MotionOptions
from wbk_ros.demo.source import DemoSource
from wbk_ros.demo.status import StatusMonitor
from wbk_ros.resources import config_file

SLIP_STEP = 2
"""The step whose stance sole slides under --slip (from 1.6 s to 2.4 s)."""
POSITION_NOISE = 1e-3
"""Encoder noise [rad] on the joint positions of --no-joint-velocities."""


def parse_args(argv: list) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog='wbk_demo', description=__doc__)
    parser.add_argument('--rate', type=float, default=500.0, help='joint state rate [Hz]')
    parser.add_argument('--duration', type=float, default=0.0, help='stop after [s]; 0 = never')
    parser.add_argument('--with-node', action='store_true',
                        help='also start wbk_node on the demo robot, in its own process')
    parser.add_argument('--no-status', action='store_true', help='print no live status line')
    parser.add_argument('--detection', choices=('wrench', 'effort', 'fixed'), default='wrench',
                        help="the node's contact_detection (with --with-node)")
    parser.add_argument('--slip', action='store_true',
                        help=f'the stance sole slides during step {SLIP_STEP + 1}')
    parser.add_argument('--walk', action='store_true',
                        help='walk in a circle instead of stepping in place')
    parser.add_argument('--imu', action='store_true',
                        help='also publish a MEMS IMU on imu_link (noise and biases on)')
    parser.add_argument('--no-odom', action='store_true',
                        help='publish no odometry: the node estimates the base from the IMU '
                             '(implies --imu and --walk)')
    parser.add_argument('--no-joint-velocities', action='store_true',
                        help='joint states carry positions only (with 1 mrad encoder noise)')
    parser.add_argument('--record', type=Path, metavar='BAG',
                        help='write the motion as a rosbag2 bag (--duration s, default 10) '
                             'instead of publishing it')
    return parser.parse_args(argv)


def motion_options(options: argparse.Namespace) -> MotionOptions:
    """Return what the demo robot does and publishes, from the command line."""
    positions_only = options.no_joint_velocities
    return MotionOptions(walk=options.walk or options.no_odom, odometry=not options.no_odom,
                         joint_velocities=not positions_only,
                         imu=options.imu or options.no_odom,
                         position_noise=POSITION_NOISE if positions_only else 0.0,
                         slip_step=SLIP_STEP if options.slip else None,
                         with_efforts=options.detection == 'effort' or not options.with_node)


def start_node(detection: str, base_source: str) -> subprocess.Popen:
    """wbk_node in its own process, configured by config/demo.yaml and the demo's options."""
    return subprocess.Popen([sys.executable, '-m', 'wbk_ros.node.main', '--ros-args',
                             '--params-file', str(config_file('demo.yaml')),
                             '-p', f'contact_detection:={detection}',
                             '-p', f'base_source:={base_source}'], env=os.environ)


def stop(process: subprocess.Popen) -> int:
    process.send_signal(signal.SIGINT)
    try:
        return process.wait(timeout=10)
    except subprocess.TimeoutExpired:
        process.kill()
        return process.wait()


def main(args: list = None) -> int:
    """Publish the demo motion until Ctrl-C or --duration."""
    argv = sys.argv if args is None else args
    options = parse_args(rclpy.utilities.remove_ros_args(argv)[1:])
    if options.record is not None:
        from wbk_ros.demo.record import record
        count = record(options.record, options.duration or 10.0, options.rate,
                       motion_options(options))
        print(f'wrote {count} joint states of the demo motion to {options.record}')
        return 0
    motion = motion_options(options)
    node_process = (start_node(options.detection, 'odometry' if motion.odometry else 'imu')
                    if options.with_node else None)
    rclpy.init(args=argv)
    executor = SingleThreadedExecutor()
    source = DemoSource(options.rate, motion)
    nodes = [source]
    if not options.no_status:
        nodes.append(StatusMonitor(truth=None if motion.odometry else source.truth))
    for node in nodes:
        executor.add_node(node)
    deadline = time.monotonic() + options.duration if options.duration > 0 else None
    code = 0
    try:
        while rclpy.ok() and (deadline is None or time.monotonic() < deadline):
            executor.spin_once(timeout_sec=0.1)
            if node_process is not None and node_process.poll() is not None:
                code = node_process.returncode or 1
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        sys.stdout.write('\n')
        for node in nodes:
            node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown()
        if node_process is not None and node_process.poll() is None:
            code = stop(node_process)
    return code


if __name__ == '__main__':
    sys.exit(main())
